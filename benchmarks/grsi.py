"""GRSI generation speed (states/s) against raw ``mujoco.rollout`` free-fall stepping of the same
zero-torque model with the same batch size, chunk length and thread count, measured in the same run.

    python benchmarks/grsi.py [--num-states 1024 8192] [--threads 2] [--batch 256]

The raw side steps as many physics steps as the generation needed (drops and re-settles), from
freshly drawn drop starts restarted after the generation's mean simulated time per state, with
the state fed back between chunks and nothing else. The ratio (= raw time / generation time) is
the share of generation time spent in physics; what is left is kfa's work (start sampling,
speed checks, refills, grounding, recombination). Target ratio ≥ 0.7; target time for 8192
states ≤ 180 s on 2 cores.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np


def raw_rollout_seconds(robot, params, total_steps: int, steps_per_state: float) -> float:
    """Seconds ``mujoco.rollout`` takes for ``total_steps`` zero-torque physics steps in batches of
    ``params.batch_size`` states, ``params.chunk_steps`` steps per call."""
    import mujoco
    from mujoco import rollout

    from kfa.grsi.model import friction_levels, with_floor_friction, zero_torque_model
    from kfa.grsi.starts import sample_starts

    base = zero_torque_model(robot)
    models = [with_floor_friction(base, robot.cfg.floor_geom, float(mu))
              for mu in friction_levels(params.friction_min, params.friction_max, params.friction_levels)]
    rng = np.random.default_rng(12345)
    B, chunk = params.batch_size, params.chunk_steps
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    nstate = mujoco.mj_stateSize(base, spec)
    starts = np.zeros((B, nstate))
    starts[:, 1:1 + base.nq] = sample_starts(robot, params, rng, B)
    batch_models = [models[k] for k in rng.integers(0, len(models), B)]
    datas = [mujoco.MjData(base) for _ in range(params.nthread)]
    ctrl = np.zeros((B, chunk, base.nu))
    out = np.zeros((B, chunk, nstate))
    calls = math.ceil(total_steps / (B * chunk))
    per_episode = max(1, round(steps_per_state / chunk))
    state = starts.copy()
    with rollout.Rollout(nthread=params.nthread) as pool:
        t = time.perf_counter()
        for k in range(calls):
            if k % per_episode == 0:
                state[:] = starts
            pool.rollout(batch_models, datas, state, ctrl, nstep=chunk, state=out, skip_checks=True)
            state[:] = out[:, -1]
        return time.perf_counter() - t


def main() -> None:
    from kfa.grsi.generate import generate_states
    from kfa.grsi.params import GrsiParams
    from kfa.robot import default_robot

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--num-states", type=int, nargs="+", default=[1024, 8192])
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--batch", type=int, default=256)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    robot = default_robot()
    warm_up = GrsiParams(num_states=16, nthread=args.threads, batch_size=args.batch)
    generate_states(robot, warm_up, progress=False)
    print(f"{'states':>7} {'gen s':>7} {'gen states/s':>13} {'physics steps':>14} {'gen steps/s':>12} "
          f"{'raw s':>7} {'raw states/s':>13} {'ratio':>6}")
    for n in args.num_states:
        p = GrsiParams(num_states=n, seed=args.seed, nthread=args.threads, batch_size=args.batch)
        res = generate_states(robot, p, progress=False)
        raw = raw_rollout_seconds(robot, p, res.physics_steps, res.physics_steps / res.simulations)
        print(f"{n:>7} {res.seconds:>7.1f} {n / res.seconds:>13.1f} {res.physics_steps:>14} "
              f"{res.physics_steps / res.seconds:>12.0f} {raw:>7.1f} {n / raw:>13.1f} {raw / res.seconds:>6.2f}")


if __name__ == "__main__":
    main()
