"""Helpers shared by tracking rewards: r = exp(−err / σ²)."""

from __future__ import annotations

import numpy as np

from kfa.xp import namespace


def exp_kernel(err: np.ndarray, std: float) -> np.ndarray:
    xp = namespace(err)
    return xp.exp(-err / (std * std))


def bodies_or_all(state, bodies: list[str]) -> np.ndarray | slice:
    """Indices on the tracked-body axis for ``bodies``; all tracked bodies when empty."""
    return state.body_index(bodies) if bodies else slice(None)


def mean_squared_distance(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(N,) mean over bodies of ‖a_b − b_b‖² for (N, B, 3) arrays."""
    xp = namespace(a)
    return xp.mean(xp.sum((a - b) ** 2, axis=-1), axis=-1)
