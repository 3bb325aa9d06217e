"""The failure test of method.md §9 and the per-trial metrics up to a failure, shared by tracking and push trials."""

from __future__ import annotations

from typing import Any

import numpy as np

from kfa.evaluation.config import EvalConfig
from kfa.geometry import quat_angle, quat_conj, quat_mul


def _root_relative_angle(state) -> np.ndarray:
    """(N, B−1) angle between robot and reference orientations relative to the root, for every
    tracked body but the root itself (whose relative orientation is the identity in both)."""
    r = state.root
    others = np.delete(np.arange(len(state.body_names)), r)
    rob = quat_mul(quat_conj(state.body_quat_w[:, r:r + 1]), state.body_quat_w[:, others])
    ref = quat_mul(quat_conj(state.ref_body_quat_w[:, r:r + 1]), state.ref_body_quat_w[:, others])
    return quat_angle(rob, ref)



class TrialMeter:
    """The failure test of method.md §9 and the metrics up to the failure, for a batch of trials
    stepped together: E_mpboe (``e_ori`` / ``e_count``), smoothness and the loop step of each
    trial's first failure (``failed_at``, −1 while it tracks)."""

    def __init__(self, n: int, cfg: EvalConfig) -> None:
        self.cfg = cfg
        self.failed_at = np.full(n, -1)
        self.e_ori = np.zeros(n)
        self.e_count = np.zeros(n)
        self.smooth = np.zeros(n)
        self.prev_a: np.ndarray | None = None

    def step(self, k: int, s: Any, diverged: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Test loop step ``k``'s state ``s`` (``diverged``: (N,) simulations reset as non-finite) and
        accumulate. Returns (alive before this step, bad, counted = alive and not bad, the largest
        tracked-body position error in m)."""
        cfg = self.cfg
        alive = self.failed_at < 0
        pos_err = np.linalg.norm(s.ref_body_pos_rel - s.body_pos_w, axis=-1).max(axis=-1)
        ori_err = quat_angle(s.ref_body_quat_rel[:, s.anchor], s.body_quat_w[:, s.anchor])
        bad = (pos_err > cfg.body_pos_threshold) | (ori_err > cfg.ori_threshold) | diverged
        count = alive & ~bad
        self.e_ori += np.where(count, _root_relative_angle(s).mean(axis=-1), 0.0)
        self.e_count += count
        if self.prev_a is not None:
            self.smooth += np.where(count, np.linalg.norm(s.action - self.prev_a, axis=-1), 0.0)
        self.prev_a = s.action.copy()
        self.failed_at = np.where(alive & bad, k, self.failed_at)
        return alive, bad, count, pos_err

    def all_failed(self) -> bool:
        return bool((self.failed_at >= 0).all())

    def e_mpboe(self, i: int) -> float:
        """Trial ``i``'s E_mpboe (1e-2 rad) up to its failure."""
        return float(100.0 * self.e_ori[i] / max(self.e_count[i], 1))

    def smoothness(self, i: int) -> float:
        """Trial ``i``'s mean ‖a_t − a_{t−1}‖₂ up to its failure."""
        return float(self.smooth[i] / max(self.e_count[i] - 1, 1))
