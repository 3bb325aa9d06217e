"""The recovery task's episode starts (method.md §2): each episode draws z ~ Bernoulli(p_reference);
z = 1 starts from the reference init-state source (``init_state``), z = 0 from the fallen source
(``recovery.fallen``, e.g. ``grsi``) while the reference still starts at the sampled t0."""

from __future__ import annotations

import inspect
from dataclasses import asdict, dataclass, replace
from typing import Any, Optional

from kfa.errors import ConfigError
from kfa.ranges import ranged
from kfa.registry import REGISTRY, Choice, validate_params


@dataclass
class RecoveryConfig:
    """The ``recovery`` node. Config, fixed once built: not part of an env's resumable state
    (kfa.env.snapshot), so a resumed run reads its own."""

    snapshot = False
    p_reference: float = ranged(1.0, ge=0, le=1)  # probability of a reference start; 1.0: tracking only, no recovery episodes
    fallen: Any = None  # init_state plugin node of the fallen starts, e.g. {name: grsi}; checked (recovery_config): its Choice
    shoulder_threshold: float = ranged(0.5, ge=0, unit="m")  # τ_h (m): 1_rc = |h_ref − h_robot| > τ_h, h = mean shoulder height (paper: 1.0)
    stand_epsilon: float = ranged(0.1, ge=0, unit="m")  # ε (m) of the below_reference / stood gates (below_reference: h_ref − h_robot > ε) of terms that set none
    # target share of training env-steps in tracking episodes: p_reference (its start value) then
    # adapts every control step, p ← clip(p + share_gain · (target − this step's tracking share),
    # p_reference_min, p_reference_max); null: the paper's fixed p_reference
    tracking_step_share: Optional[float] = ranged(None, gt=0, lt=1)
    share_gain: float = ranged(0.01, gt=0, le=1)
    p_reference_min: float = ranged(0.05, ge=0, le=1)
    p_reference_max: float = ranged(0.95, ge=0, le=1)
    # a curriculum from tracking to recovery in one run: the first N training control steps start every
    # episode from the reference (p = 1), then p_reference (or the adapted share) takes over; 0: from
    # the start (the paper's). Evaluation ignores it; a resumed run counts again from 0
    fallen_starts_after_steps: int = ranged(0, ge=0)


def recovery_checked(cfg: RecoveryConfig) -> bool:
    """Whether ``cfg`` came from :func:`recovery_config`: its ``fallen`` is a Choice, or there is none."""
    return cfg.fallen is None or isinstance(cfg.fallen, Choice)


def recovery_config(node: Any) -> RecoveryConfig:
    """Validated :class:`RecoveryConfig` from the ``recovery`` config node (None: tracking only;
    a RecoveryConfig is checked again), its ``fallen`` source resolved to its plugin and checked
    parameters (a :class:`~kfa.registry.Choice`; None without fallen starts)."""
    if isinstance(node, RecoveryConfig):
        if recovery_checked(node):
            return node
        node = asdict(node)
    cfg = validate_params(RecoveryConfig, node, "recovery")
    if cfg.p_reference < 1.0 and not cfg.fallen:
        raise ConfigError("recovery.fallen: an init_state source for fallen starts (e.g. {name: grsi}) is "
                          f"required when recovery.p_reference < 1 (got {cfg.p_reference})")
    if cfg.p_reference_min > cfg.p_reference_max:
        raise ConfigError(f"recovery.p_reference_min: must be <= p_reference_max ({cfg.p_reference_max}), "
                          f"got {cfg.p_reference_min}")
    fallen = REGISTRY.named("init_state", cfg.fallen, "recovery.fallen") if cfg.fallen else None
    return replace(cfg, fallen=fallen)


class StartMix:
    """The probability p of a reference start: ``p_reference``, or, with ``tracking_step_share``,
    adapted step by step towards that share of env-steps in tracking episodes (training only).
    In training, p is 1 for the first ``fallen_starts_after_steps`` control steps."""

    def __init__(self, cfg: RecoveryConfig, training: bool) -> None:
        self.cfg = cfg
        self.adaptive = training and cfg.tracking_step_share is not None and cfg.p_reference < 1.0
        self.delay = cfg.fallen_starts_after_steps if training and cfg.p_reference < 1.0 else 0
        self.steps = 0
        self._p = cfg.p_reference

    @property
    def p(self) -> float:
        return 1.0 if self.steps < self.delay else self._p

    @property
    def counting(self) -> bool:
        """Whether :meth:`update` changes anything (an adapted share or a delay still running)."""
        return self.adaptive or self.steps < self.delay

    def update(self, tracking_share: float) -> None:
        """One control step in which ``tracking_share`` of the envs were in tracking episodes."""
        if self.steps < self.delay:
            self.steps += 1
            return
        if self.adaptive:
            c = self.cfg
            self._p = min(c.p_reference_max, max(c.p_reference_min,
                                                 self._p + c.share_gain * (c.tracking_step_share - tracking_share)))


def fallen_source(cfg: RecoveryConfig, robot, reference, rng) -> Any:
    """The fallen init-state plugin instance of a checked ``cfg`` (:func:`recovery_config`), or None
    when every episode starts from the reference."""
    if cfg.p_reference >= 1.0:
        return None
    plugin, params = cfg.fallen
    if "key" in inspect.signature(plugin.obj).parameters:  # lets the source name this node in its errors
        return plugin.obj(params, robot, reference, rng, key="recovery.fallen")
    return plugin.obj(params, robot, reference, rng)
