"""Training assist for getting up (kfa's extension; off in the paper's rows, method.md has none).

An ``assist`` plugin (``kfa/plugins/assist/<name>.py``, config group ``assist``) chooses, each
control step, which environments get an upward world-frame force on its ``bodies``: a fraction
``weight_fraction`` of the robot's weight m·g in all, split evenly over the bodies, applied at each
body's centre of mass for the whole control step (HoST pulls its robots up with a similar force;
RGMT anneals one away). The force is multiplied by the schedule's scale, which anneals it to zero:

* ``linear``: 1 → 0 over ``anneal_steps`` training control steps, counted from the first step at
  which fallen starts are drawn (``recovery.fallen_starts_after_steps``; step 0 without a delay):
  the force anneals while there are recovery episodes to push;
* ``adaptive``: starts at 1; after each ``window_episodes`` ended recovery episodes, it is multiplied
  by ``decay`` when more than ``stand_rate`` of them stood up (the shoulders came within ε of the
  reference height at some step), and it is set to 0 once it falls below ``min_scale``.

Only training environments are assisted: evaluation environments never are, and ``metrics.json``
records the assist a run trained with. A plugin is a parameter dataclass derived from
:class:`AssistParams` and a function ``fn(state, params) -> (N,)`` of factors in [0, 1] per
environment (0: no force), in the state's array namespace.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np

from kfa.env.sim import body_id
from kfa.errors import ConfigError, ParamError
from kfa.ranges import ranged
from kfa.xp import namespace, to_numpy

SCHEDULES = ("linear", "adaptive")
GRAVITY = 9.81  # m/s², MuJoCo's default |g|, as in the robot model


@dataclass
class AssistParams:
    """What the core needs from every assist plugin (plugins add their own fields)."""

    bodies: list[str] = field(default_factory=lambda: ["pelvis", "torso_link"])
    weight_fraction: float = ranged(0.6, ge=0, unit="m·g")  # the whole upward force, shared by the bodies
    schedule: str = "linear"  # linear | adaptive
    anneal_steps: int = ranged(4800, ge=1)  # linear: training control steps with fallen starts until the force is 0
    stand_rate: float = ranged(0.5, ge=0, le=1)  # adaptive: the stand-up rate that lets the force decay
    decay: float = ranged(0.8, gt=0, lt=1)  # adaptive: factor per window whose stand-up rate passed stand_rate
    window_episodes: int = ranged(64, ge=1)  # adaptive: ended recovery episodes per decision
    min_scale: float = ranged(0.05, ge=0, le=1)  # adaptive: below this the force is switched off

    def __post_init__(self) -> None:
        if self.schedule not in SCHEDULES:
            raise ParamError("schedule", f"expected one of {list(SCHEDULES)}, got {self.schedule!r}")
        if not self.bodies:
            raise ParamError("bodies", "at least one body to push")


class AssistSchedule:
    """The scale (0..1) of the assist force; see the module docstring."""

    def __init__(self, p: AssistParams, delay: int = 0) -> None:
        """``delay``: training control steps before the first fallen start (linear: full force until then)."""
        self.p = p
        self.delay = int(delay)
        self.scale = 1.0
        self.steps = 0
        self.stand_rate = float("nan")  # of the last full window (adaptive)
        self._ended = 0
        self._stood = 0

    def step(self) -> None:
        """One training control step."""
        self.steps += 1
        self._linear()

    def resume(self, steps: int) -> None:
        """A resumed run that has taken ``steps`` training control steps (linear: the scale they
        give; adaptive: its state is not in the checkpoint, so it starts again from full force)."""
        self.steps = int(steps)
        self._linear()

    def _linear(self) -> None:
        if self.p.schedule == "linear":
            self.scale = max(0.0, 1.0 - max(0, self.steps - self.delay) / self.p.anneal_steps)

    def episodes_ended(self, stood: np.ndarray) -> None:
        """Recovery episodes just ended; ``stood`` (n,) bool: whether each stood up at some step."""
        if self.p.schedule != "adaptive" or not len(stood):
            return
        self._ended += len(stood)
        self._stood += int(np.count_nonzero(stood))
        if self._ended >= self.p.window_episodes:
            self.stand_rate = self._stood / self._ended
            if self.stand_rate > self.p.stand_rate:
                self.scale *= self.p.decay
                if self.scale < self.p.min_scale:
                    self.scale = 0.0
            self._ended = self._stood = 0


class Assist:
    """The assist of one training env: per control step, the (N, nb, 3) world-frame forces (N)
    on ``body_ids`` (:meth:`forces`), and the episode bookkeeping of the adaptive schedule."""

    def __init__(self, choice: Any, model: mujoco.MjModel, num_envs: int, delay: int = 0) -> None:
        """``delay``: training control steps before the first fallen start (the linear schedule's start)."""
        self.fn, self.p = choice.plugin.obj, choice.params
        try:
            self.body_ids = np.array([body_id(model, b) for b in self.p.bodies], dtype=int)
        except ConfigError as exc:
            raise ConfigError(f"assist.bodies: {exc}") from None
        self.weight = float(np.sum(model.body_mass)) * GRAVITY  # N
        self.schedule = AssistSchedule(self.p, delay)
        self._stood = np.zeros(num_envs, dtype=bool)
        self._active = 0  # env-steps with a force since the last log
        self._steps = 0

    @property
    def force_per_body(self) -> float:
        """The upward force (N) on each body of a pushed environment at the schedule's scale now."""
        return float(self.schedule.scale * self.p.weight_fraction * self.weight / len(self.body_ids))

    def forces(self, state) -> Any:
        """(N, nb, 3) upward forces (N, world frame) for this control step, in the state's namespace
        (numpy or torch); advances the schedule by one step. No host copies on a device backend,
        except the stand-up flags of the adaptive schedule."""
        if self.p.schedule == "adaptive":
            self._stood |= to_numpy(state.recovery_episode) & (to_numpy(state.gate("stood")) > 0)
        factor = self.fn(state, self.p)  # (N,) in [0, 1]
        xp = namespace(factor)
        per_body = self.force_per_body
        if self.schedule.scale > 0:
            self._active = self._active + xp.sum(xp.astype(factor > 0, xp.int64))  # on the device until logged
        self._steps += state.num_envs
        self.schedule.step()
        f = xp.astype(factor, state.joint_pos.dtype) * per_body
        zeros = xp.zeros_like(f)
        up = xp.stack([zeros, zeros, f], axis=-1)  # (N, 3)
        return xp.broadcast_to(up[:, None, :], (state.num_envs, len(self.body_ids), 3))

    def episodes_ended(self, ids: np.ndarray, recovery: np.ndarray) -> None:
        """The episodes ``ids`` ended; ``recovery`` (n,) marks the recovery episodes among them."""
        self.schedule.episodes_ended(self._stood[ids][recovery])
        self._stood[ids] = False

    def log(self) -> dict[str, float]:
        """``Assist/*`` of the steps since the last call: the scale, the share of env-steps with a
        force, and (adaptive) the last window's stand-up rate."""
        out = {"Assist/scale": float(self.schedule.scale), "Assist/force_per_body_N": self.force_per_body,
               "Assist/active_step_share": float(self._active) / max(self._steps, 1)}
        if self.p.schedule == "adaptive" and np.isfinite(self.schedule.stand_rate):
            out["Assist/stand_rate"] = float(self.schedule.stand_rate)
        self._active = 0
        self._steps = 0
        return out

    def record(self) -> dict[str, Any]:
        """What ``metrics.json`` keeps of the assist a run trained with."""
        return {"bodies": list(self.p.bodies), "weight_fraction": self.p.weight_fraction,
                "schedule": self.p.schedule, "final_scale": float(self.schedule.scale),
                "training_control_steps": int(self.schedule.steps), "in_evaluation": False}
