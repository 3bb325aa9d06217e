"""GRSI generation (method.md §4): zero-torque drops with randomised floor friction, settled under
gravity, re-grounded, then recombined over (root orientation × joint angles) up to the requested
number of states. Every stored state is settled: what does not settle is dropped and counted.

Stages (every value a field of :class:`~kfa.grsi.params.GrsiParams`):
1. drops: start poses from :func:`kfa.grsi.starts.sample_drop_starts` (uniform orientation, or
   the standing pose from a height, ``standing_fraction``), each on a floor friction drawn from
   ``friction_levels`` values, released at rest and stepped until settled (dropped at ``timeout``);
2. each settled state: joints clipped into their limits, root xy set to 0, root z shifted so the
   lowest collision point touches the floor; dropped when self-contacts penetrate deeper than
   ``penetration_tol``; then the rest check: released at rest under zero torque on the same floor
   for ``rest_check_time``, dropped when a joint moved more than ``rest_joint_tol`` or a body
   origin more than ``rest_body_tol``;
3. recombination: orientation of drop i with the joints of drop j (i ≠ j, pairs without
   repetition), grounded, re-settled under zero torque on a random floor friction until settled
   (dropped at ``resettle_timeout``), then grounded and checked as in 2.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
from tqdm import tqdm

import kfa
from kfa.errors import KfaError
from kfa.grsi.model import friction_levels, model_hash, with_floor_friction, zero_torque_model
from kfa.grsi.params import GrsiParams
from kfa.grsi.poses import ground, inspect_poses
from kfa.grsi.settle import DIVERGED, OK, TIMEOUT, Criterion, Settler
from kfa.grsi.starts import sample_drop_starts
from kfa.grsi.store import FORMAT, GENERATOR, save_states
from kfa.provenance import provenance


@dataclass
class GrsiResult:
    """Generated states (the file's arrays), the counts per outcome and the cost."""

    arrays: dict[str, np.ndarray]
    counts: dict[str, int]
    physics_steps: int
    seconds: float
    model_hash: str
    params: GrsiParams
    simulations: int = 0
    timings: dict[str, float] = field(default_factory=dict)

    def provenance(self, robot) -> dict[str, Any]:
        return {"format": FORMAT, "generator": GENERATOR, "kfa_version": kfa.__version__,
                "mujoco_version": mujoco.__version__, "robot": robot.cfg.name, "mjcf": robot.mjcf_path.name,
                "model_hash": self.model_hash, "timestep": float(robot.model.opt.timestep), "params": asdict(self.params),
                "seed": self.params.seed, "counts": self.counts, "physics_steps": self.physics_steps,
                "generation_seconds": round(self.seconds, 2), "environment": provenance()}


class _Pieces:
    """Accepted states collected over rounds, in order."""

    def __init__(self) -> None:
        self.parts: list[dict[str, np.ndarray]] = []

    def add(self, **arrays: np.ndarray) -> None:
        self.parts.append(arrays)

    def __len__(self) -> int:
        return sum(len(p["qpos"]) for p in self.parts)

    def joined(self, limit: int) -> dict[str, np.ndarray]:
        keys = self.parts[0].keys()
        return {k: np.concatenate([p[k] for p in self.parts])[:limit] for k in keys}


COUNTS = ("drops", "drops_kept", "drops_unsettled", "drops_diverged", "drops_penetrating", "drops_moved",
          "drops_surplus", "recombined_candidates", "recombined_kept", "recombined_unsettled", "recombined_diverged",
          "recombined_penetrating", "recombined_moved", "recombined_surplus")


def _drops_needed(num_states: int) -> int:
    """Fewest settled drops n whose ordered pairs n(n − 1) are at least twice the states still
    missing (room for rejected recombinations); at most ``num_states``."""
    n = 2
    while n < num_states and n * (n - 1) < 2 * (num_states - n):
        n += 1
    return min(n, num_states)


class _Run:
    """One generation: the model variants, the simulator, the random streams and the tallies."""

    def __init__(self, robot, p: GrsiParams, sim: Settler, mus: np.ndarray) -> None:
        self.robot, self.p, self.sim, self.mus = robot, p, sim, mus
        self.crit = Criterion(p.joint_speed_tol, p.root_lin_speed_tol, p.root_ang_speed_tol, p.hold_time)
        self.rng_start, self.rng_fric, self.rng_pair, self.rng_standing = np.random.default_rng(p.seed).spawn(4)
        self.counts = dict.fromkeys(COUNTS, 0)
        self.steps = self.sims = 0

    def rest_motion(self, qpos: np.ndarray, midx: np.ndarray) -> np.ndarray:
        """(N, 2): largest joint displacement (rad) and largest body-origin displacement (m, world)
        of the poses ``qpos`` released at rest under zero torque on models ``midx`` for
        ``rest_check_time`` s (inf where diverged)."""
        res = self.sim.run(qpos, midx, self.p.rest_check_time)
        self.steps += res.steps
        moved = np.full((len(qpos), 2), np.inf)
        ok = np.flatnonzero(res.status == OK)
        if not len(ok):
            return moved
        J = self.robot.qpos_adr
        moved[ok, 0] = np.abs(res.qpos[ok][:, J] - qpos[ok][:, J]).max(axis=1, initial=0.0)
        before, after = inspect_poses(self.robot, qpos[ok]).body_pos, inspect_poses(self.robot, res.qpos[ok]).body_pos
        moved[ok, 1] = np.linalg.norm(after - before, axis=2).max(axis=1, initial=0.0)
        return moved

    def simulate(self, q0: np.ndarray, duration: float, prefix: str, source: int, parent: np.ndarray,
                 start: np.ndarray, bar=None) -> dict[str, np.ndarray]:
        """Settle ``q0`` on random floor frictions (dropped at ``duration`` s), ground what settled,
        drop what penetrates itself or moves in the rest check; the accepted states' arrays, in the
        order of ``q0``."""
        midx = self.rng_fric.integers(0, len(self.mus), len(q0))
        res = self.sim.run(q0, midx, duration, self.crit, bar)
        self.steps += res.steps
        self.sims += len(q0)
        c, p = self.counts, self.p
        c[f"{prefix}unsettled"] += int((res.status == TIMEOUT).sum())
        c[f"{prefix}diverged"] += int((res.status == DIVERGED).sum())
        ok = np.flatnonzero(res.status == OK)
        g = ground(self.robot, res.qpos[ok])
        clear = g.self_penetration <= p.penetration_tol
        c[f"{prefix}penetrating"] += int((~clear).sum())
        ok, g_qpos, sink = ok[clear], g.qpos[clear], g.sink[clear]
        moved = self.rest_motion(g_qpos, midx[ok])
        still = (moved[:, 0] <= p.rest_joint_tol) & (moved[:, 1] <= p.rest_body_tol)
        c[f"{prefix}moved"] += int((~still).sum())
        idx = ok[still]
        return dict(qpos=g_qpos[still], source=np.full(len(idx), source, np.int8), start=start[idx],
                    parent=parent[idx], friction=self.mus[midx[idx]], settle_time=res.time[idx],
                    final_speed=res.speed[idx], sink=sink[still], rest_motion=moved[still])

    def drops(self, progress: bool) -> dict[str, np.ndarray]:
        """Settled, grounded drops (at most num_states): one round of ``drop_fraction``·num_states
        drops, more rounds only while too few settled."""
        p, M = self.p, self.p.num_states
        need = _drops_needed(M) if p.recombine else M
        n = math.ceil(p.drop_fraction * M) if p.recombine else M
        got = _Pieces()
        with tqdm(total=n, desc="grsi drops", unit="state", disable=None if progress else True, leave=False) as bar:  # None: off when not a terminal
            for _ in range(self.p.max_rounds):
                q0, kind = sample_drop_starts(self.robot, p, self.rng_start, self.rng_standing, n)
                got.add(**self.simulate(q0, p.timeout, "drops_", 0, np.full((n, 2), -1), kind, bar))
                self.counts["drops"] += n
                if len(got) >= need:
                    D = got.joined(M)
                    self.counts["drops_kept"] = len(D["qpos"])
                    self.counts["drops_surplus"] = len(got) - len(D["qpos"])
                    return D
                n = math.ceil((need - len(got)) / max(len(got) / self.counts["drops"], 0.05))
                bar.total += n
                bar.refresh()
        raise KfaError(f"grsi: only {len(got)} of {self.counts['drops']} drops settled in {p.max_rounds} rounds "
                       f"(need {need}); relax the settling thresholds or the rest-check tolerances, or raise timeout")

    def recombine(self, D: dict[str, np.ndarray], missing: int, progress: bool) -> dict[str, np.ndarray]:
        """``missing`` states from (orientation of drop i, joints of drop j), i ≠ j, each ordered
        pair at most once; rows i, j of ``D`` are recorded as ``parent``."""
        p, J = self.p, self.robot.qpos_adr
        nd = len(D["qpos"])
        pairs = nd * (nd - 1)
        used = np.zeros(0, dtype=np.int64)
        got = _Pieces()
        with tqdm(total=0, desc="grsi recombine", unit="state", disable=None if progress else True, leave=False) as bar:  # None: off when not a terminal; counts simulated candidates
            for _ in range(p.max_rounds):
                need = missing - len(got)
                n = min(pairs - len(used), math.ceil(need * p.recombine_oversample))
                if need <= 0 or n <= 0:
                    break
                flat = self.rng_pair.choice(pairs, size=min(pairs, n + len(used)), replace=False)
                flat = flat[~np.isin(flat, used)][:n]
                used = np.concatenate([used, flat])
                i, j = flat // (nd - 1), flat % (nd - 1)
                j = j + (j >= i)
                q = np.zeros((n, self.robot.model.nq))
                q[:, 3:7] = D["qpos"][i, 3:7]
                q[:, J] = D["qpos"][j][:, J]
                bar.total += n
                bar.refresh()
                got.add(**self.simulate(ground(self.robot, q).qpos, p.resettle_timeout, "recombined_", 1,
                                        np.stack([i, j], axis=1), np.full(n, -1, np.int8), bar))
                self.counts["recombined_candidates"] += n
        if len(got) < missing:
            raise KfaError(f"grsi: only {len(got)} of {missing} recombined states passed from {nd} settled drops "
                           f"({self.counts['recombined_candidates']} tried); raise drop_fraction or resettle_timeout")
        R = got.joined(missing)
        self.counts["recombined_kept"] = missing
        self.counts["recombined_surplus"] = len(got) - missing
        return R


def generate_states(robot, p: GrsiParams, progress: bool = True) -> GrsiResult:
    """Generate ``p.num_states`` fallen states for ``robot`` (see the module docstring)."""
    try:
        p.check()
    except ValueError as exc:
        raise KfaError(f"grsi: {exc}") from None
    t_start = time.perf_counter()
    base = zero_torque_model(robot)
    mus = friction_levels(p.friction_min, p.friction_max, p.friction_levels)
    models = [with_floor_friction(base, robot.cfg.floor_geom, float(mu)) for mu in mus]
    timings: dict[str, float] = {}
    with Settler(models, p.nthread, p.chunk_steps, p.batch_size, p.diverge_speed) as sim:
        run = _Run(robot, p, sim, mus)
        t0 = time.perf_counter()
        arrays = run.drops(progress)
        timings["drops"] = time.perf_counter() - t0
        missing = p.num_states - len(arrays["qpos"])
        if missing > 0:
            t0 = time.perf_counter()
            R = run.recombine(arrays, missing, progress)
            arrays = {k: np.concatenate([arrays[k], R[k]]) for k in arrays}
            timings["recombine"] = time.perf_counter() - t0
    return GrsiResult(arrays, run.counts, run.steps, time.perf_counter() - t_start, model_hash(base), p, run.sims,
                      timings)


def generate_file(robot, p: GrsiParams, out: str | Path, progress: bool = True) -> GrsiResult:
    """Generate and write the state file ``out`` atomically; returns the result."""
    res = generate_states(robot, p, progress)
    save_states(out, robot, res.arrays, res.provenance(robot))
    return res
