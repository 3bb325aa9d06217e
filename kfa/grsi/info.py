"""``info``: the distribution of a GRSI state file.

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
from kfa.grsi.store import SOURCE_NAMES, GrsiStates

POSTURES = ("supine", "prone", "side", "sitting", "inverted")
QUANTILES = (0, 5, 25, 50, 75, 95, 100)


def posture(body_quat: np.ndarray) -> np.ndarray:
    """(N,) indices into POSTURES from (N, 4) wxyz world orientations of the torso."""
    up = quat_to_mat(body_quat)[:, 2, :]  # world z component of each body axis
    k = np.abs(up).argmax(axis=1)
    positive = up[np.arange(len(up)), k] > 0
    return np.select([(k == 0) & positive, k == 0, k == 1, positive], [0, 1, 2, 3], default=4)


def _quantiles(x: np.ndarray) -> dict[str, float]:
    return {f"q{q}": float(v) for q, v in zip(QUANTILES, np.percentile(x, QUANTILES))} if len(x) else {}


def summarize(states: GrsiStates, robot) -> dict[str, Any]:
    """Numbers ``info`` prints: counts by source, torso height quantiles (m), posture shares,
    speeds at the end of settling, settle time, floor friction and sink, provenance counts."""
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
    if "final_speed" in ex:
        out["final_speed"] = {src: {key: _quantiles(ex["final_speed"][states.source == s, c])
                                    for c, key in enumerate(("joint_max", "root_lin", "root_ang"))}
                              for s, src in enumerate(SOURCE_NAMES) if (states.source == s).any()}
    for key in ("settle_time", "friction", "sink"):
        if key in ex:
            out[key] = {src: _quantiles(ex[key][states.source == s]) for s, src in enumerate(SOURCE_NAMES)
                        if (states.source == s).any()}
    prov = states.provenance
    out["provenance"] = {k: prov.get(k) for k in ("format", "kfa_version", "mujoco_version", "robot", "model_hash",
                                                 "seed", "counts", "physics_steps", "generation_seconds")}
    return out


def _q(d: dict[str, float], fmt: str = "{:.3f}") -> str:
    return "  ".join(f"{k}={fmt.format(v)}" for k, v in d.items())


def format_summary(s: dict[str, Any]) -> str:
    """The human-readable report of :func:`summarize`."""
    lines = [f"file:           {s['file']}",
             f"states:         {s['states']} ({', '.join(f'{n} {k}' for k, n in s['source'].items())})",
             f"{s['anchor_body']} height (m): {_q(s['torso_height'])}",
             "posture (rule: torso axis closest to world up; +x supine, -x prone, ±y side, +z sitting, -z inverted):",
             "  all          " + "  ".join(f"{k} {100 * v:5.1f}%" for k, v in s["posture"].items())]
    for src, shares in s["posture_by_source"].items():
        lines.append(f"  {src:<12} " + "  ".join(f"{k} {100 * v:5.1f}%" for k, v in shares.items()))
    lo, hi = s["lowest_point"]
    lines.append(f"lowest collision point: {lo:+.4f} .. {hi:+.4f} m")
    for src, parts in s.get("final_speed", {}).items():
        lines.append(f"speed at the end of settling, {src}:")
        for key, unit in (("joint_max", "rad/s"), ("root_lin", "m/s"), ("root_ang", "rad/s")):
            lines.append(f"  {key:<9} ({unit}): {_q(parts[key])}")
    for key, unit in (("settle_time", "s"), ("friction", ""), ("sink", "m")):
        for src, q in s.get(key, {}).items():
            lines.append(f"{key} {unit + ' ' if unit else ''}({src}): {_q(q, '{:.4f}' if key == 'sink' else '{:.2f}')}")
    p = s["provenance"]
    if p.get("counts"):
        lines.append("generation counts: " + ", ".join(f"{k} {v}" for k, v in p["counts"].items()))
    lines.append(f"provenance: kfa {p.get('kfa_version')}, mujoco {p.get('mujoco_version')}, robot {p.get('robot')}, "
                 f"seed {p.get('seed')}, model sha256 {str(p.get('model_hash'))[:16]}…, "
                 f"{p.get('physics_steps')} physics steps, {p.get('generation_seconds')} s")
    return "\n".join(lines)
