"""FastSAC's learner settings (sizes, losses, optimisers), importable without torch."""

from __future__ import annotations

from dataclasses import dataclass

from kfa.ranges import ranged


@dataclass
class LearnerConfig:
    actor_hidden_dims: list[int] = ranged(factory=lambda: [512, 256, 128], ge=1)
    critic_hidden_dims: list[int] = ranged(factory=lambda: [768, 384, 192], ge=1)
    num_critics: int = ranged(2, ge=1)
    num_atoms: int = ranged(501, ge=2)  # a C51 support needs two atoms
    v_min: float = ranged(-20.0)  # < v_max, checked by the plugin
    v_max: float = ranged(20.0)
    log_std_min: float = ranged(-5.0)
    log_std_max: float = ranged(0.0)
    layer_norm: bool = True
    gamma: float = ranged(0.99, ge=0, lt=1)
    tau: float = ranged(0.05, gt=0, le=1)
    alpha_init: float = ranged(0.001, gt=0)
    autotune_alpha: bool = True
    target_entropy_ratio: float = ranged(0.5)  # H_target = −ratio · |A|
    actor_lr: float = ranged(3.0e-4, gt=0)
    critic_lr: float = ranged(3.0e-4, gt=0)
    alpha_lr: float = ranged(3.0e-4, gt=0)
    betas: list[float] = ranged(factory=lambda: [0.9, 0.95], ge=0, lt=1)
    weight_decay: float = ranged(0.001, ge=0)
    alpha_weight_decay: float = ranged(0.0, ge=0)  # AdamW's default (0.01) would pull log α toward 0 (α → 1)
    max_grad_norm: float = ranged(0.0, ge=0)  # 0: no clipping
    obs_normalization: bool = True
    anchor_weight: float = ranged(0.0, ge=0)  # warm starts: weight of Σ_j ((a − a_start) / scale_j)² toward the starting actor
    amp: bool = False  # bf16 autocast (CUDA only; a no-op on CPU)
