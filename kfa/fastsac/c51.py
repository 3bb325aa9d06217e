"""The categorical (C51) projection of a shifted return distribution onto fixed atoms, the share
of target mass it clips at the support's ends, and a support derived from the reward scale."""

from __future__ import annotations

import torch


def shift(rewards: torch.Tensor, bootstrap: torch.Tensor, discount: float, support: torch.Tensor) -> torch.Tensor:
    """The target atoms r + bootstrap·γ·z (B, K) of rewards, bootstrap (B,) and support (K,)."""
    return rewards[:, None] + (bootstrap * discount)[:, None] * support[None, :]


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
    target = shift(rewards, bootstrap, discount, support)
    b = ((target.clamp(v_min, v_max) - v_min) / dz).clamp(0, k - 1)
    lower, upper = b.floor(), b.ceil()
    on_atom = (upper == lower).to(probs.dtype)
    w_lower = probs * (upper - b + on_atom)
    w_upper = probs * (b - lower)
    out = torch.zeros_like(probs)
    out.scatter_add_(1, lower.long(), w_lower)
    out.scatter_add_(1, upper.long(), w_upper)
    return out


def clipped_mass(probs: torch.Tensor, rewards: torch.Tensor, bootstrap: torch.Tensor, discount: float,
                 support: torch.Tensor) -> torch.Tensor:
    """(2,): the mean share of target mass (arguments as :func:`project`) that lies below v_min and
    above v_max, which :func:`project` clips onto the first and the last atom."""
    target = shift(rewards, bootstrap, discount, support)
    low = (probs * (target < support[0])).sum(-1).mean()
    high = (probs * (target > support[-1])).sum(-1).mean()
    return torch.stack([low, high])


def support_from_rewards(rewards: torch.Tensor, gamma: float, margin: float) -> tuple[float, float]:
    """[v_min, v_max] = margin · (min(r, 0), max(r, 0)) / (1 − γ) over per-step rewards ``rewards``:
    every discounted return of rewards in their range lies inside, ``margin`` ≥ 1 widens it."""
    lo, hi = min(float(rewards.min()), 0.0), max(float(rewards.max()), 0.0)
    if lo == hi:
        raise ValueError("every reward is 0: no reward scale to derive a C51 support from")
    return margin * lo / (1.0 - gamma), margin * hi / (1.0 - gamma)
