"""``info``: the distribution of a GRSI state file, and the settling report of a generation.

Posture rule: take the axes of the anchor body (``torso_link``; x forward/chest, y left, z up
along the spine) in the world frame and find the one closest to world up (largest |z
component|). +x up: supine (chest up); −x up: prone (chest down); ±y up: side; +z up: sitting
(trunk upright: sitting, kneeling, squatting); −z up: inverted (head down).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from kfa.geometry import quat_to_mat
from kfa.grsi.poses import inspect_poses
from kfa.grsi.starts import START_NAMES
from kfa.grsi.store import SOURCE_NAMES, GrsiStates

POSTURES = ("supine", "prone", "side", "sitting", "inverted")
QUANTILES = (0, 5, 25, 50, 75, 95, 100)
STAGES = {"drops": "drops", "recombined": "recombined_candidates"}  # stage → its count of simulated states
DROP_REASONS = ("unsettled", "diverged", "moved", "penetrating")  # why a simulated state was not stored


def settle_report(counts: dict[str, int]) -> dict[str, dict[str, Any]]:
    """Per stage (drops, recombined) and in ``all``: states ``simulated``, ``settled`` (settled
    within the timeout and passed the rest check), ``settled_share``, ``dropped`` (not settled,
    or self-penetrating) with the count per reason, ``stored`` and ``surplus`` (settled beyond
    the requested count, not stored), from a generation's counts."""
    out: dict[str, dict[str, Any]] = {}
    for stage, total in STAGES.items():
        pre = "drops_" if stage == "drops" else "recombined_"
        reasons = {r: int(counts.get(pre + r, 0)) for r in DROP_REASONS}
        n = int(counts.get(total, 0))
        out[stage] = {"simulated": n, "settled": n - reasons["unsettled"] - reasons["diverged"] - reasons["moved"],
                      "dropped": sum(reasons.values()), "reasons": reasons, "stored": int(counts.get(pre + "kept", 0)),
                      "surplus": int(counts.get(pre + "surplus", 0))}
    out["all"] = {k: sum(out[s][k] for s in STAGES) for k in ("simulated", "settled", "dropped", "stored", "surplus")}
    out["all"]["reasons"] = {r: sum(out[s]["reasons"][r] for s in STAGES) for r in DROP_REASONS}
    for v in out.values():
        v["settled_share"] = v["settled"] / v["simulated"] if v["simulated"] else 0.0
    return out


def format_settle_report(r: dict[str, dict[str, Any]]) -> list[str]:
    """Lines of :func:`settle_report`: one in all, then one per stage."""
    def line(v: dict[str, Any]) -> str:
        why = ", ".join(f"{n} {k}" for k, n in v["reasons"].items())
        return (f"{v['settled']} of {v['simulated']} settled ({100 * v['settled_share']:.1f}%), "
                f"{v['dropped']} dropped ({why}), {v['stored']} stored, {v['surplus']} surplus")

    return [f"settling: {line(r['all'])}"] + [f"  {s:<11} {line(r[s])}" for s in STAGES if r[s]["simulated"]]


def posture(body_quat: np.ndarray) -> np.ndarray:
    """(N,) indices into POSTURES from (N, 4) wxyz world orientations of the torso."""
    up = quat_to_mat(body_quat)[:, 2, :]  # world z component of each body axis
    k = np.abs(up).argmax(axis=1)
    positive = up[np.arange(len(up)), k] > 0
    return np.select([(k == 0) & positive, k == 0, k == 1, positive], [0, 1, 2, 3], default=4)


def _quantiles(x: np.ndarray) -> dict[str, float]:
    return {f"q{q}": float(v) for q, v in zip(QUANTILES, np.percentile(x, QUANTILES))} if len(x) else {}


def summarize(states: GrsiStates, robot) -> dict[str, Any]:
    """Numbers ``info`` prints: counts by source, torso height quantiles (m), posture shares (by
    source, and of the drops by kind of start), speeds at the end of settling, rest-check motion,
    settle time, floor friction and sink, the settling report and the provenance counts."""
    rep = inspect_poses(robot, states.qpos)
    anchor = robot.body_id(robot.cfg.anchor_body)
    height = rep.body_pos[:, anchor, 2]
    pose = posture(rep.body_quat[:, anchor])
    out: dict[str, Any] = {
        "file": str(states.path), "states": states.num_states,
        "source": {name: int((states.source == k).sum()) for k, name in enumerate(SOURCE_NAMES)},
        "anchor_body": robot.cfg.anchor_body,
        "torso_height": _quantiles(height),
        "posture": {name: float((pose == k).mean()) for k, name in enumerate(POSTURES)},
        "posture_by_source": {src: {name: float((pose[states.source == s] == k).mean()) if (states.source == s).any()
                                    else 0.0 for k, name in enumerate(POSTURES)}
                              for s, src in enumerate(SOURCE_NAMES)},
        "lowest_point": (float(rep.lowest.min()), float(rep.lowest.max())),
    }
    ex = states.extra
    if "start" in ex:
        out["posture_by_start"] = {f"drop {name}": {p: float((pose[ex["start"] == k] == i).mean())
                                                    for i, p in enumerate(POSTURES)}
                                   for k, name in enumerate(START_NAMES) if (ex["start"] == k).any()}
    if "final_speed" in ex:
        out["final_speed"] = {src: {key: _quantiles(ex["final_speed"][states.source == s, c])
                                    for c, key in enumerate(("joint_max", "root_lin", "root_ang"))}
                              for s, src in enumerate(SOURCE_NAMES) if (states.source == s).any()}
    if "rest_motion" in ex:
        out["rest_motion"] = {src: {key: _quantiles(ex["rest_motion"][states.source == s, c])
                                    for c, key in enumerate(("joint", "body"))}
                              for s, src in enumerate(SOURCE_NAMES) if (states.source == s).any()}
    for key in ("settle_time", "friction", "sink"):
        if key in ex:
            out[key] = {src: _quantiles(ex[key][states.source == s]) for s, src in enumerate(SOURCE_NAMES)
                        if (states.source == s).any()}
    prov = states.provenance
    if prov.get("counts"):
        out["settling"] = settle_report(prov["counts"])
    out["provenance"] = {k: prov.get(k) for k in ("format", "generator", "kfa_version", "mujoco_version", "robot",
                                                 "model_hash", "seed", "counts", "physics_steps", "generation_seconds")}
    return out


def _q(d: dict[str, float], fmt: str = "{:.3f}") -> str:
    return "  ".join(f"{k}={fmt.format(v)}" for k, v in d.items())


def format_summary(s: dict[str, Any]) -> str:
    """The human-readable report of :func:`summarize`."""
    lines = [f"file:           {s['file']}",
             f"states:         {s['states']} ({', '.join(f'{n} {k}' for k, n in s['source'].items())})",
             f"{s['anchor_body']} height (m): {_q(s['torso_height'])}",
             "posture (rule: torso axis closest to world up; +x supine, -x prone, ±y side, +z sitting, -z inverted):",
             "  all            " + "  ".join(f"{k} {100 * v:5.1f}%" for k, v in s["posture"].items())]
    present = {src: shares for src, shares in s["posture_by_source"].items() if s["source"][src]}
    for src, shares in {**present, **s.get("posture_by_start", {})}.items():
        lines.append(f"  {src:<14} " + "  ".join(f"{k} {100 * v:5.1f}%" for k, v in shares.items()))
    lo, hi = s["lowest_point"]
    lines.append(f"lowest collision point: {lo:+.4f} .. {hi:+.4f} m")
    for src, parts in s.get("final_speed", {}).items():
        lines.append(f"speed at the end of settling, {src}:")
        for key, unit in (("joint_max", "rad/s"), ("root_lin", "m/s"), ("root_ang", "rad/s")):
            lines.append(f"  {key:<9} ({unit}): {_q(parts[key])}")
    for src, parts in s.get("rest_motion", {}).items():
        lines.append(f"moved in the rest check, {src}:")
        lines.append(f"  joint     (rad): {_q(parts['joint'])}")
        lines.append(f"  body      (m): {_q(parts['body'], '{:.4f}')}")
    for key, unit in (("settle_time", "s"), ("friction", ""), ("sink", "m")):
        for src, q in s.get(key, {}).items():
            lines.append(f"{key} {unit + ' ' if unit else ''}({src}): {_q(q, '{:.4f}' if key == 'sink' else '{:.2f}')}")
    p = s["provenance"]
    if "settling" in s:
        lines += format_settle_report(s["settling"])
    if p.get("counts") and not p.get("generator"):
        lines.append("generator 1 (before the settling fix): recombined states were re-settled for a fixed time, "
                     "not until settled, and stored even if still moving")
    if p.get("counts"):
        lines.append("generation counts: " + ", ".join(f"{k} {v}" for k, v in p["counts"].items()))
    lines.append(f"provenance: kfa {p.get('kfa_version')}, mujoco {p.get('mujoco_version')}, robot {p.get('robot')}, "
                 f"seed {p.get('seed')}, model sha256 {str(p.get('model_hash'))[:16]}…, "
                 f"{p.get('physics_steps')} physics steps, {p.get('generation_seconds')} s")
    return "\n".join(lines)
