"""Events: domain randomisation at startup, at episode resets or at intervals (method.md §8).

In the spirit of IsaacLab's and mjlab's ``EventTermCfg``: every term of ``domain_rand.events`` is a
registry plugin of kind ``event`` (``kfa/plugins/event/<name>.py``: a parameter dataclass and a
function ``fn(events, ids, rng, params)``) run in one of three modes:

* ``startup``: once, when the environment is built;
* ``reset``: for the environments whose episode starts, with their ids;
* ``interval``: whenever an environment's clock runs out; the clock is re-sampled from
  U[``interval_range_s``] (s) per environment after each firing and at each reset.

``events`` is the :class:`EventManager` (the per-environment arrays, the simulator, the pool of
model variants), ``ids`` the environments concerned, ``rng`` the term's own seeded numpy Generator
(one stream per term, spawned from the environment's seed). Every term works on whole arrays of
environments (no per-environment Python loops), with numpy operations that have array-API
equivalents (indexing, ``where``, uniform draws).

**Model events** (friction, restitution, torso CoM, PD gains) change ``MjModel`` fields. They run at
startup on a pool of K = ``domain_rand.num_variants`` model variants (IsaacLab's material
"buckets"): ``ids`` are variant ids and the function writes batched model fields, (K, ...) arrays
named like MjModel's fields (:meth:`ModelPool.field`); the pool then realises them as K MjModels.
Every environment draws a variant (uniformly) at each reset (``sim.set_variants``): ``mujoco.rollout``
steps it with that variant's MjModel (``BatchedSim.models``); MuJoCo Warp copies the variant's row of
each batched field into that world's row of its per-world model fields (``WarpSim.use_pool``). With
K = num_envs every environment has its own sample. **Data events** (pushes, action delay, joint
position bias) act on batched (N, ...) host arrays: the root velocity in the simulator state,
:attr:`EventManager.action_delay`, :attr:`EventManager.target_offset`; on MuJoCo Warp the rows that
events change are mirrored to the device, and the PD-target history lives there.
"""

from __future__ import annotations

import copy
import typing
from dataclasses import dataclass
from typing import Any, Callable

import mujoco
import numpy as np
from omegaconf import DictConfig, OmegaConf

from kfa.env.sim import body_id
from kfa.errors import ConfigError, PluginError
from kfa.ranges import Range, check_value, ranged
from kfa.registry import REGISTRY, validate_params
from kfa.xp import asarray_like

MODES = ("startup", "reset", "interval")
MANAGER_KEYS = ("type", "mode", "interval_range_s")


@dataclass
class DomainRandConfig:
    """The ``domain_rand`` config node (``conf/domain_rand/<set>.yaml``)."""

    num_variants: int = ranged(16, ge=1)  # K model variants that realise the model events (K ≪ num_envs)
    events: Any = None  # {key: {type?, mode?, interval_range_s?, <plugin params>}}


def event_spec(*modes: str, model: bool = False) -> Callable[[Callable], Callable]:
    """Declare an event function's modes (the first is its default) and whether it is a model
    event (it writes batched model fields of the pool, at startup)."""
    if not modes or any(m not in MODES for m in modes):
        raise ValueError(f"event modes must be some of {list(MODES)}, got {list(modes)}")
    if model and tuple(modes) != ("startup",):
        raise ValueError("model events run at startup on the pool of model variants")

    def deco(fn: Callable) -> Callable:
        fn.event_modes = tuple(modes)
        fn.model_event = bool(model)
        return fn

    return deco


@dataclass
class EventTerm:
    name: str
    key: str  # config key, e.g. domain_rand.events.push
    fn: Callable[..., None]
    params: Any
    mode: str
    interval_range_s: tuple[float, float] | None = None

    @property
    def model_event(self) -> bool:
        return bool(getattr(self.fn, "model_event", False))

    def where(self) -> str:
        return f"event plugin {getattr(self.fn, '__name__', self.name)!r} ({getattr(self.fn, '__module__', '?')})"

    def __call__(self, events: "EventManager", ids: np.ndarray, rng: np.random.Generator) -> None:
        """Run the term on ``ids``; a bad name found at first use or an exception inside the
        plugin is one line naming the term."""
        try:
            self.fn(events, ids, rng, self.params)
        except ConfigError as exc:
            raise ConfigError(f"{self.key}: {exc}") from None
        except Exception as exc:
            msg = " ".join(str(exc).split())
            raise PluginError(f"{self.key}: {self.where()} raised {type(exc).__name__}: {msg}") from exc


def _interval_range(value: Any, key: str) -> tuple[float, float]:
    numbers = isinstance(value, (list, tuple)) and len(value) == 2 and all(
        isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)
    if not numbers:
        raise ConfigError(f"{key}: expected two numbers [min, max] (s), got {value!r}")
    check_value(list(value), Range(gt=0, unit="s"), key)
    lo, hi = float(value[0]), float(value[1])
    if not 0.0 < lo <= hi:
        raise ConfigError(f"{key}: expected 0 < min <= max (s), got {list(value)}")
    return lo, hi


def _check_number_lists(schema: type | None, values: dict, key: str) -> None:
    """Parameters declared as lists of numbers must hold numbers (OmegaConf would name the list
    element, ``push.1``, instead of the parameter)."""
    if schema is None:
        return
    try:
        hints = typing.get_type_hints(schema)
    except Exception:
        return
    for name, value in values.items():
        hint = hints.get(name)
        if typing.get_origin(hint) not in (list, tuple) or not isinstance(value, (list, tuple)):
            continue
        args = typing.get_args(hint)
        if args and args[0] in (float, int) and not all(
                isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
            what = "numbers" if args[0] is float else "integers"
            raise ConfigError(f"{key}.{name}: expected a list of {what}, got {list(value)!r}")


def domain_rand_config(node: Any, key: str = "domain_rand") -> tuple[DomainRandConfig, list[EventTerm]]:
    """The validated ``domain_rand`` node and its event terms (None or no events: ``[]``). Unknown
    events, parameters and modes, and ranges that are not numbers, raise a one-line ConfigError
    naming the key."""
    if node is None:
        return DomainRandConfig(events={}), []
    d = OmegaConf.to_container(node, resolve=True) if isinstance(node, DictConfig) else node
    if not isinstance(d, dict):
        raise ConfigError(f"{key}: expected a mapping with num_variants and events, got {d!r}")
    cfg: DomainRandConfig = validate_params(DomainRandConfig, d, key)
    if isinstance(cfg.num_variants, bool) or cfg.num_variants < 1:
        raise ConfigError(f"{key}.num_variants: must be an integer >= 1, got {cfg.num_variants!r}")
    events = cfg.events if cfg.events is not None else {}
    if not isinstance(events, dict):
        raise ConfigError(f"{key}.events: expected a mapping {{name: {{params}}}}, got {events!r}")
    terms = []
    for name, body in events.items():
        tkey = f"{key}.events.{name}"
        if body is None:  # an event disabled with domain_rand.events.<name>=null
            continue
        if not isinstance(body, dict):
            raise ConfigError(f"{tkey}: expected a mapping of parameters, got {body!r}")
        body = dict(body)
        plugin = REGISTRY.get("event", str(body.pop("type", name)), key=tkey)
        modes = tuple(getattr(plugin.obj, "event_modes", MODES))
        mode = body.pop("mode", modes[0])
        if mode not in modes:
            why = (" (a model event: it runs at startup on the pool of model variants and every environment "
                   "draws a variant at each reset)") if getattr(plugin.obj, "model_event", False) else ""
            raise ConfigError(f"{tkey}.mode: expected one of {list(modes)}{why}, got {mode!r}")
        interval = body.pop("interval_range_s", None)
        if mode == "interval":
            if interval is None:
                raise ConfigError(f"{tkey}.interval_range_s: required with mode interval ([min, max] s)")
            interval = _interval_range(interval, f"{tkey}.interval_range_s")
        elif interval is not None:
            raise ConfigError(f"{tkey}.interval_range_s: only for mode interval (this term's mode is {mode!r})")
        _check_number_lists(plugin.params, body, tkey)
        params = plugin.make_params(body, tkey, MANAGER_KEYS)
        terms.append(EventTerm(str(name), tkey, plugin.obj, params, str(mode), interval))
    return cfg, terms


class ModelPool:
    """K variants of one compiled model. Model events write batched model fields: (K, ...) arrays
    named like MjModel's fields, made on first use from the nominal model (:meth:`field`);
    :meth:`realise` copies them into K MjModels. What an event sampled per variant is kept in
    ``values[name]`` (K, ...) for logs and checks."""

    def __init__(self, base: mujoco.MjModel, num_variants: int) -> None:
        self.base = base
        self.num_variants = int(num_variants)
        self.fields: dict[str, np.ndarray] = {}
        self.values: dict[str, np.ndarray] = {}
        self.models: list[mujoco.MjModel] = [base] * self.num_variants

    def field(self, name: str) -> np.ndarray:
        """The batched (K, ...) copy of the model field ``name`` (e.g. ``geom_friction``)."""
        if name not in self.fields:
            if not hasattr(self.base, name):
                raise ConfigError(f"MjModel has no field {name!r}")
            base = np.asarray(getattr(self.base, name))
            self.fields[name] = np.repeat(base[None], self.num_variants, axis=0)
        return self.fields[name]

    def record(self, name: str, ids: np.ndarray, values: np.ndarray) -> None:
        """Keep the quantity ``name`` an event sampled for the variants ``ids``."""
        values = np.asarray(values, dtype=float)
        if name not in self.values:
            self.values[name] = np.full((self.num_variants, *values.shape[1:]), np.nan)
        self.values[name][ids] = values

    def realise(self) -> None:
        """K MjModels (copies of the nominal one) carrying the batched fields. Constants MuJoCo
        computes at compile time from qpos0 (``body_invweight0`` and the like) stay the nominal
        model's, as with MuJoCo Warp's batched model fields."""
        models = []
        for k in range(self.num_variants):
            m = copy.copy(self.base)  # mj_copyModel: a deep copy
            for name, arr in self.fields.items():
                getattr(m, name)[...] = arr[k]
            models.append(m)
        self.models = models


class EventManager:
    """The event terms of one batch of N environments and their per-environment state:

    * ``variant`` (N,): the model variant each environment steps with (drawn at each reset);
    * ``target_offset`` (N, J) rad: added to the PD targets (joint position bias);
    * ``action_delay`` (N,) control steps: the PD targets applied are those of that many steps ago;
    * ``last_push`` (N, 6): the last root-velocity push (world frame: m/s, rad/s), ``push_count`` (N,)
      pushes in the current episode.
    """

    def __init__(self, cfg: DomainRandConfig, terms: list[EventTerm], sim, robot, dt: float,
                 rng: np.random.Generator) -> None:
        self.cfg = cfg
        self.terms = terms
        self.sim = sim
        self.robot = robot
        self.dt = float(dt)
        self.num_envs = n = sim.num_envs
        J = robot.num_joints
        streams = rng.spawn(len(terms) + 1)
        self._variant_rng = streams[0]
        self._rng = {t.name: r for t, r in zip(terms, streams[1:])}
        self._rows = np.arange(n)
        self.default_targets = np.asarray(robot.default_joint_pos, dtype=float)  # PD targets of action 0
        self.variant = np.zeros(n, dtype=int)
        self.target_offset = np.zeros((n, J))
        self.action_delay = np.zeros(n, dtype=int)
        self.last_push = np.zeros((n, 6))
        self.push_count = np.zeros(n, dtype=int)
        self._history: np.ndarray | None = None  # (D+1, N, J) PD targets of the last D+1 control steps
        self._interval = [t for t in terms if t.mode == "interval"]
        self.time_left = {t.name: np.zeros(n) for t in self._interval}
        m = sim.model
        self.floor_geom = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, robot.cfg.floor_geom)
        self.floor_pairs = np.flatnonzero((m.pair_geom1 == self.floor_geom) | (m.pair_geom2 == self.floor_geom))
        self.pool = ModelPool(m, cfg.num_variants) if any(t.model_event for t in terms) else None
        for t in terms:
            if t.mode == "startup":
                t(self, np.arange(self.pool.num_variants) if t.model_event else self._rows.copy(), self._rng[t.name])
        if self.pool is not None:
            self.pool.realise()
            sim.use_pool(self.pool)
        self._device = sim.xp is not np  # mirror the data-event arrays on the simulator's device
        if self._device:
            self._dev = {"offset": sim.to_device(self.target_offset), "delay": sim.to_device(self.action_delay),
                         "rows": sim.to_device(self._rows), "default": sim.to_device(self.default_targets)}
            if self._history is not None:
                self._history = sim.to_device(self._history)

    # -- helpers for event plugins --------------------------------------------------------------
    def body_id(self, name: str) -> int:
        """Body id of ``name`` in the simulated model (one-line error naming the known bodies)."""
        return body_id(self.sim.model, name)

    def joint_index(self, patterns) -> np.ndarray:
        """Robot joint indices (robot order) matching the regular expressions ``patterns``."""
        return self.robot.joint_index(list(patterns), "joints")

    def actuators(self, patterns) -> np.ndarray:
        """Actuator ids driving the robot joints that match ``patterns``."""
        m = self.sim.model
        wanted = {self.robot.joint_names[j] for j in self.joint_index(patterns)}
        return np.array([a for a in range(m.nu) if m.joint(int(m.actuator_trnid[a, 0])).name in wanted], dtype=int)

    def require_action_history(self, max_steps: int) -> None:
        """Keep the PD targets of the last ``max_steps`` control steps (action delay)."""
        depth = int(max_steps) + 1
        if self._history is None or self._history.shape[0] < depth:
            self._history = np.broadcast_to(self.default_targets, (depth, self.num_envs, len(self.default_targets))).copy()
            if getattr(self, "_device", False):
                self._history = self.sim.to_device(self._history)

    def push_root(self, ids: np.ndarray, dv: np.ndarray) -> None:
        """Add (n, 6) world-frame root velocity (linear m/s, angular rad/s) to ``ids``."""
        self.sim.add_root_velocity(ids, dv[:, :3], dv[:, 3:])
        self.last_push[ids] = dv
        self.push_count[ids] += 1

    # -- called by the environment --------------------------------------------------------------
    def restored(self) -> None:
        """After :func:`kfa.env.snapshot.restore` wrote ``variant``: step every environment with its variant again."""
        if self.pool is not None:
            self.sim.set_variants(self._rows, self.variant, self.pool)

    def reset(self, ids: np.ndarray) -> None:
        """Episode starts of ``ids`` (before their state is placed): draw their model variants, run
        the reset events, restart their interval clocks and action history."""
        if self.pool is not None:
            v = self._variant_rng.integers(0, self.pool.num_variants, size=len(ids))
            self.variant[ids] = v
            self.sim.set_variants(ids, v, self.pool)
        for t in self.terms:
            if t.mode == "reset":
                t(self, ids, self._rng[t.name])
            elif t.mode == "interval":
                self.time_left[t.name][ids] = self._rng[t.name].uniform(*t.interval_range_s, size=len(ids))
        if self._history is not None:
            self._history[:, ids] = self._dev["default"] if self._device else self.default_targets
        self.push_count[ids] = 0
        self._mirror(ids)

    def _mirror(self, ids: np.ndarray) -> None:
        """Copy the rows ``ids`` of the data-event arrays to the device (MuJoCo Warp only)."""
        if self._device and len(ids):
            rows = self.sim.to_device(np.asarray(ids))
            self._dev["offset"][rows] = asarray_like(self.target_offset[ids], self._dev["offset"])
            self._dev["delay"][rows] = asarray_like(self.action_delay[ids], self._dev["delay"])

    def interval(self) -> None:
        """Advance the interval clocks by one control step and fire the events that are due
        (called before the physics step)."""
        for t in self._interval:
            left = self.time_left[t.name]
            left -= self.dt
            due = np.flatnonzero(left <= 1e-9)
            if len(due):
                rng = self._rng[t.name]
                t(self, due, rng)
                left[due] = rng.uniform(*t.interval_range_s, size=len(due))
                self._mirror(due)

    def pd_targets(self, targets: np.ndarray) -> np.ndarray:
        """The (N, J) PD targets the actuators receive: ``targets`` of ``action_delay`` control steps
        ago, plus ``target_offset`` (numpy, or tensors on the MuJoCo Warp device)."""
        offset, delay, rows = ((self._dev["offset"], self._dev["delay"], self._dev["rows"]) if self._device
                               else (self.target_offset, self.action_delay, self._rows))
        if self._history is not None:
            h = self._history
            h[1:] = h[:-1].clone() if self._device else h[:-1]
            h[0] = targets
            targets = h[delay, rows]
        return targets + offset
