"""Helpers shared by the stand-gated recovery rewards (method.md §5, r_rc).

"Before stand" = the shoulders are more than ε below the reference: ``shoulder_gap > ε``;
"after stand" is its complement, ``shoulder_gap ≤ ε``. ``shoulder_gap`` (m) is the state's mean
reference shoulder height minus the mean robot shoulder height (world z). ``ε = None`` uses the
state's ``stand_epsilon`` (``recovery.stand_epsilon``, the authors' 0.1 m).
"""

from __future__ import annotations

import numpy as np

from kfa.xp import namespace


def stand_epsilon(state, eps: float | None) -> float:
    """ε in m: ``eps``, or the state's ``stand_epsilon`` when None."""
    return state.stand_epsilon if eps is None else float(eps)


def before_stand(state, eps: float | None) -> np.ndarray:
    """(N,) bool: shoulder_gap > ε (the robot has not stood up yet)."""
    return state.shoulder_gap > stand_epsilon(state, eps)


def after_stand(state, eps: float | None) -> np.ndarray:
    """(N,) bool: shoulder_gap ≤ ε (the robot stands: shoulders at most ε below the reference)."""
    return state.shoulder_gap <= stand_epsilon(state, eps)


def xy_step(state, body: str | None) -> np.ndarray:
    """(N,) m: horizontal distance ‖p_xy − p_xy^prev‖ a body moved over the last control step
    (world frame); ``body`` None = the root (pelvis)."""
    xp = namespace(state.joint_pos)
    b = state.root if body is None else int(state.body_index([body])[0])
    d = state.body_pos_w[:, b, :2] - state.prev_body_pos_w[:, b, :2]
    return xp.sqrt(xp.sum(d * d, axis=-1))
