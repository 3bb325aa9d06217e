"""Contact-phase agreement and per-body position error quantiles, accumulated during evaluation.

Contact phase, per foot (``robot.feet_bodies``): the robot's foot is in contact when the vertical
MuJoCo contact force on it exceeds ``force_threshold`` (N); the reference foot is in contact when
its lowest collision point is within ``height_threshold`` (m) of the floor z = 0. Agreement is the
share of evaluated frames (each trial up to its failure) in which the two states are equal; a
policy that keeps a foot planted while the reference lifts it (a single-leg stance tracked on two
feet) loses exactly those frames. Body position error: ‖p_ref − p‖ (m, world frame, the reference
re-anchored as in the failure test) of each tracked body, as quantiles over the same frames.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from kfa.motion.ground import ground_heights

QUANTILES = (0.5, 0.9, 0.99)


def reference_foot_contact(robot, reference, height_threshold: float) -> np.ndarray:
    """(T, F) bool: reference frames (control rate) in which each foot touches the floor."""
    return ground_heights(robot, reference.motion).feet <= height_threshold


class ContactBodyMeter:
    """Accumulates, per trial, contact agreement per foot and the tracked bodies' position errors."""

    def __init__(self, robot, env, force_threshold: float, height_threshold: float) -> None:
        s = env.state
        self.feet = list(robot.cfg.feet_bodies)
        self.foot_idx = s.contact_index(self.feet)
        self.ref_contact = reference_foot_contact(robot, env.ref, height_threshold)
        self.force_threshold = force_threshold
        self.height_threshold = height_threshold
        self.body_names = list(s.body_names)
        n, f = env.num_envs, len(self.feet)
        self.agree = np.zeros((n, f))
        self.robot_on = np.zeros((n, f))
        self.ref_on = np.zeros((n, f))
        self.frames = np.zeros(n)
        self.errors: list[np.ndarray] = []  # (B,) rows of counted frames, all trials

    def add(self, state, count: np.ndarray) -> None:
        """Record the current step for the trials where ``count`` (N,) is True."""
        robot_on = np.abs(state.contact_force_w[:, self.foot_idx, 2]) > self.force_threshold
        ref_on = self.ref_contact[state.time_idx]
        c = count[:, None]
        self.agree += c & (robot_on == ref_on)
        self.robot_on += c & robot_on
        self.ref_on += c & ref_on
        self.frames += count
        err = np.linalg.norm(state.ref_body_pos_rel - state.body_pos_w, axis=-1)
        if count.any():
            self.errors.append(err[count])

    def trial(self, i: int) -> dict[str, Any]:
        """Per-trial contact agreement: overall (mean over feet) and per foot."""
        frames = max(self.frames[i], 1.0)
        per_foot = {f: float(self.agree[i, k] / frames) for k, f in enumerate(self.feet)}
        return {"overall": float(np.mean(list(per_foot.values()))), "per_foot": per_foot}

    def summary(self) -> tuple[dict[str, Any], dict[str, Any]]:
        """(contact_phase, body_pos_error_m) for metrics.json, over all trials' evaluated frames."""
        frames = max(self.frames.sum(), 1.0)
        share = lambda x: {f: float(x[:, k].sum() / frames) for k, f in enumerate(self.feet)}  # noqa: E731
        per_foot = share(self.agree)
        contact = {
            "overall": float(np.mean(list(per_foot.values()))),
            "per_foot": per_foot,
            "robot_contact_share": share(self.robot_on),
            "reference_contact_share": share(self.ref_on),
            "force_threshold_n": self.force_threshold,
            "height_threshold_m": self.height_threshold,
            "frames": int(self.frames.sum()),
        }
        err = np.concatenate(self.errors) if self.errors else np.full((1, len(self.body_names)), np.nan)
        q = np.quantile(err, QUANTILES, axis=0)  # (Q, B)
        bodies = {b: [float(v) for v in q[:, j]] for j, b in enumerate(self.body_names)}
        overall = [float(v) for v in np.quantile(err, QUANTILES)]
        return contact, {"quantiles": list(QUANTILES), "all_bodies": overall, "bodies": bodies,
                         "frames": int(err.shape[0]) if self.errors else 0}


DEFINITIONS = {
    "contact_phase": "per foot, share of evaluated frames in which the robot's contact state (vertical contact force > "
                     "eval.contact_force_threshold N) equals the reference's (foot's lowest collision point within "
                     "eval.contact_height_threshold m of the floor); overall = mean over feet",
    "body_pos_error_m": "quantiles over evaluated frames (all trials, up to each failure) of ||p_ref - p|| per tracked body, "
                        "m, world frame, reference re-anchored as in the failure test",
}

__all__ = ["QUANTILES", "reference_foot_contact", "ContactBodyMeter", "DEFINITIONS"]
