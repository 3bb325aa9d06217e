"""Every parameter of GRSI generation, with its default, unit and help text (one dataclass).

The CLI flags of ``python -m kfa.grsi generate`` and the ``generate`` mapping of the ``grsi``
init-state plugin are both built from :class:`GrsiParams`; docs/grsi.md lists the same fields.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field, replace
from typing import Any

from kfa.errors import ConfigError
from kfa.registry import validate_params


def _p(default: Any, help: str, affects_result: bool = True) -> Any:
    return field(default=default, metadata={"help": help, "affects_result": affects_result})


@dataclass(frozen=True)
class GrsiParams:
    """Gravity-based fallen initial states (method.md §4). Lengths in m, times in s, angles in
    rad, speeds in m/s or rad/s; world frame z up."""

    num_states: int = _p(1024, "states in the output file (the authors' sets: 1024 and 8192)")
    seed: int = _p(0, "random seed; the same seed and parameters give identical states")
    drop_fraction: float = _p(0.25, "drops simulated per output state; the rest is filled by recombination "
                                    "(≥ 1: drops only as long as enough settle)")
    recombine: bool = _p(True, "fill up to num_states by recombining (orientation, joints) of settled drops; "
                               "off: keep dropping until num_states drops have settled")
    root_height_min: float = _p(0.3, "m, lowest root (pelvis) height of a uniform-orientation drop start, before lifting")
    root_height_max: float = _p(1.0, "m, highest root (pelvis) height of a uniform-orientation drop start, before lifting")
    min_clearance: float = _p(0.02, "m, uniform-orientation starts are lifted until their lowest collision point is at "
                                    "least this high")
    default_pose_mix: float = _p(0.0, "joint start = (1 − w)·U(joint limits) + w·default pose; "
                                      "0: uniform in the limits")
    standing_fraction: float = _p(0.0, "share of drop starts from the standing pose dropped from a height (the "
                                       "paper's 'dropped from varying heights'); the rest uniform on SO(3)")
    drop_height_min: float = _p(0.0, "m, standing drops: lowest height of the lowest collision point (the soles) "
                                     "above the floor at release")
    drop_height_max: float = _p(1.0, "m, standing drops: highest height of the lowest collision point at release")
    standing_tilt: float = _p(0.2, "rad, standing drops: trunk tilt from upright, U[0, this] about a uniformly "
                                   "drawn horizontal axis (yaw uniform)")
    standing_joint_noise: float = _p(0.1, "rad, standing drops: joints = default pose + U[−this, this], clipped into "
                                          "the limits")
    start_penetration_tol: float = _p(0.005, "m, a start pose whose self-contacts penetrate deeper is redrawn")
    max_start_tries: int = _p(100, "draws per start pose before giving up on a self-penetration-free one")
    friction_min: float = _p(0.3, "lowest floor friction coefficient (authors' DR: U[0.3, 1.6])")
    friction_max: float = _p(1.6, "highest floor friction coefficient")
    friction_levels: int = _p(8, "floor frictions simulated: the centres of this many equal bins of "
                                 "[friction_min, friction_max]; each drop picks one uniformly")
    joint_speed_tol: float = _p(0.1, "rad/s, settled: every joint slower than this ...")
    root_lin_speed_tol: float = _p(0.05, "m/s, ... and the root (pelvis) slower than this ...")
    root_ang_speed_tol: float = _p(0.1, "rad/s, ... and turning slower than this ...")
    hold_time: float = _p(0.5, "s, ... at every physics step for this long")
    timeout: float = _p(6.0, "s, a drop not settled by then is dropped (reason: unsettled)")
    resettle_timeout: float = _p(6.0, "s, a recombined state not settled by then is dropped (reason: unsettled)")
    diverge_speed: float = _p(100.0, "m/s or rad/s, any generalised speed above this (or a non-finite state) "
                                     "counts as diverged")
    penetration_tol: float = _p(0.01, "m, after re-grounding, states whose self-contacts penetrate deeper "
                                      "are dropped (the floor contact is exact by construction)")
    rest_check_time: float = _p(0.5, "s, rest check: each settled, re-grounded state is released at rest under "
                                     "zero torque on its floor friction for this long ...")
    rest_joint_tol: float = _p(0.1, "rad, ... and dropped (reason: moved) if a joint then moved more than this ...")
    rest_body_tol: float = _p(0.02, "m, ... or a body origin moved more than this")
    recombine_oversample: float = _p(1.2, "recombination candidates simulated per missing state (some are rejected)")
    max_rounds: int = _p(10, "rounds of drops or recombinations before generation gives up")
    chunk_steps: int = _p(20, "physics steps per rollout call; velocities are checked between calls")
    batch_size: int = _p(256, "states simulated together (a finished slot is refilled)", affects_result=False)
    nthread: int = _p(2, "mujoco.rollout threads (a persistent pool)", affects_result=False)

    def check(self) -> None:
        """Raise ValueError naming the first field with an impossible value."""
        positive = ("num_states", "friction_levels", "chunk_steps", "batch_size", "nthread", "max_start_tries",
                    "max_rounds", "drop_fraction", "joint_speed_tol", "root_lin_speed_tol", "root_ang_speed_tol",
                    "timeout", "resettle_timeout", "diverge_speed", "recombine_oversample", "rest_check_time",
                    "rest_joint_tol", "rest_body_tol")
        for k in positive:
            if not getattr(self, k) > 0:
                raise ValueError(f"{k}: must be > 0, got {getattr(self, k)}")
        for k in ("min_clearance", "start_penetration_tol", "penetration_tol", "hold_time", "friction_min",
                  "drop_height_min", "standing_joint_noise"):
            if not getattr(self, k) >= 0:
                raise ValueError(f"{k}: must be >= 0, got {getattr(self, k)}")
        for k, hi in (("default_pose_mix", 1.0), ("standing_fraction", 1.0), ("standing_tilt", math.pi)):
            if not 0.0 <= getattr(self, k) <= hi:
                raise ValueError(f"{k}: must be in [0, {hi:g}], got {getattr(self, k)}")
        for lo, hi in (("root_height_min", "root_height_max"), ("friction_min", "friction_max"),
                       ("drop_height_min", "drop_height_max")):
            if getattr(self, hi) < getattr(self, lo):
                raise ValueError(f"{hi}: must be >= {lo} ({getattr(self, lo)}), got {getattr(self, hi)}")
        for k in ("timeout", "resettle_timeout"):
            if self.hold_time > getattr(self, k):
                raise ValueError(f"hold_time: must be <= {k} ({getattr(self, k)}), got {self.hold_time}")
        if self.recombine_oversample < 1.0:
            raise ValueError(f"recombine_oversample: must be >= 1, got {self.recombine_oversample}")

    def result_fields(self) -> dict[str, Any]:
        """The fields that change the generated states (all but batch size and threads)."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.metadata["affects_result"]}


def params_from_config(generate: dict, num_states: int, seed: int, key: str) -> "GrsiParams":
    """:class:`GrsiParams` from a config node's ``generate`` overrides plus its size and seed;
    errors are one line naming ``key`` (e.g. ``init_state.generate.timeout: must be > 0``)."""

    for k in ("num_states", "seed"):
        if k in generate:
            raise ConfigError(f"{key}.generate.{k}: set {key}.{k} instead")
    gp = replace(validate_params(GrsiParams, dict(generate), f"{key}.generate"), num_states=int(num_states),
                 seed=int(seed))
    try:
        gp.check()
    except ValueError as exc:
        raise ConfigError(f"{key}.generate.{exc}") from None
    return gp
