"""The categorical (C51) projection of a shifted return distribution onto fixed atoms."""

from __future__ import annotations

import torch


def project(probs: torch.Tensor, rewards: torch.Tensor, bootstrap: torch.Tensor, discount: float,
            support: torch.Tensor) -> torch.Tensor:
    """Project Z' = r + bootstrap·γ·z (each atom z carrying ``probs``) back onto ``support``.

    probs (B, K) sums to 1 per row; rewards, bootstrap (B,), bootstrap 1 to bootstrap and 0 at a
    failure; support (K,) evenly spaced. Targets outside [v_min, v_max] are clipped. A target on
    an atom puts its whole mass there (the neighbour split would give it twice). Rows of the
    result sum to 1.
    """
    k = support.numel()
    v_min, v_max = support[0], support[-1]
    dz = (v_max - v_min) / (k - 1)
    target = rewards[:, None] + (bootstrap * discount)[:, None] * support[None, :]
    b = ((target.clamp(v_min, v_max) - v_min) / dz).clamp(0, k - 1)
    lower, upper = b.floor(), b.ceil()
    on_atom = (upper == lower).to(probs.dtype)
    w_lower = probs * (upper - b + on_atom)
    w_upper = probs * (b - lower)
    out = torch.zeros_like(probs)
    out.scatter_add_(1, lower.long(), w_lower)
    out.scatter_add_(1, upper.long(), w_upper)
    return out
