"""The recovery task's episode starts (method.md §2): each episode draws z ~ Bernoulli(p_reference);
z = 1 starts from the reference init-state source (``init_state``), z = 0 from the fallen source
(``recovery.fallen``, e.g. ``grsi``) while the reference still starts at the sampled t0."""

from __future__ import annotations

import inspect
from dataclasses import dataclass
from typing import Any

from kfa.errors import ConfigError
from kfa.ranges import ranged
from kfa.registry import REGISTRY, validate_params


@dataclass
class RecoveryConfig:
    p_reference: float = ranged(1.0, ge=0, le=1)  # probability of a reference start; 1.0: tracking only, no recovery episodes
    fallen: Any = None  # init_state plugin node of the fallen starts, e.g. {name: grsi}
    shoulder_threshold: float = ranged(0.5, ge=0, unit="m")  # τ_h (m): 1_rc = |h_ref − h_robot| > τ_h, h = mean shoulder height (paper: 1.0)
    stand_epsilon: float = ranged(0.1, ge=0, unit="m")  # ε (m): the below_reference gate fires while h_ref − h_robot > ε


def recovery_config(node: Any) -> RecoveryConfig:
    """Validated :class:`RecoveryConfig` from the ``recovery`` config node (None: tracking only)."""
    cfg = validate_params(RecoveryConfig, node, "recovery")
    if cfg.p_reference < 1.0:
        if not cfg.fallen:
            raise ConfigError("recovery.fallen: an init_state source for fallen starts (e.g. {name: grsi}) is "
                              f"required when recovery.p_reference < 1 (got {cfg.p_reference})")
        REGISTRY.named("init_state", cfg.fallen, "recovery.fallen")
    return cfg


def fallen_source(cfg: RecoveryConfig, robot, reference, rng) -> Any:
    """The fallen init-state plugin instance, or None when every episode starts from the reference."""
    if cfg.p_reference >= 1.0:
        return None
    plugin, params = REGISTRY.named("init_state", cfg.fallen, "recovery.fallen")
    if "key" in inspect.signature(plugin.obj).parameters:  # lets the source name this node in its errors
        return plugin.obj(params, robot, reference, rng, key="recovery.fallen")
    return plugin.obj(params, robot, reference, rng)
