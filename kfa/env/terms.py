"""Term managers: rewards, terminations and observations built from registry plugins.

A term's config is ``{type: <plugin name, default = the key>, <manager keys>, <plugin params>}``;
manager keys are ``weight``, ``gate`` (rewards: one gate or a list, all of which must be open:
``always``, ``recovering`` = only while 1_rc, ``upright`` = only while 1_rc is clear,
``below_reference`` = only while the shoulders are more than ε below the reference, ``stood`` =
only once they are at most ε below it),
``stand_epsilon`` (rewards: ε in m of those two gates; null = ``recovery.stand_epsilon``) and
``ramp_steps`` (rewards: in training, the weight grows linearly from 0 to its value over the first
``ramp_steps`` control steps; an rsl-rl iteration is ``num_steps_per_env`` of them),
``patience_s`` and ``patience_episodes`` (terminations: ``recovery`` = the patience applies only
in episodes that started fallen, the others end at the first bad step; ``all``), ``episodes``
(terminations: ``tracking`` or ``recovery`` = the term ends only episodes of that kind; ``all``,
the default), ``noise`` (observations). Every plugin is a pure function ``fn(state, params) -> array`` over all
environments, in the array namespace of the state (numpy or torch, :mod:`kfa.xp`); the managers
keep that namespace and device.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Mapping, Sequence

import numpy as np
from omegaconf import DictConfig, OmegaConf

from kfa.env.state import GATES
from kfa.errors import ConfigError, PluginError
from kfa.ranges import FINITE, Range, check_value
from kfa.registry import REGISTRY
from kfa.xp import asarray_like, namespace

PATIENCE_EPISODES = ("all", "recovery")
EPISODE_KINDS = ("all", "tracking", "recovery")  # a termination term's ``episodes``
MANAGER_KEYS = {"reward": {"weight": float, "gate": str, "stand_epsilon": float, "ramp_steps": int},
                "termination": {"patience_s": float, "patience_episodes": str, "episodes": str},
                "observation": {"noise": float}}
CHOICES = {"gate": GATES, "patience_episodes": PATIENCE_EPISODES, "episodes": EPISODE_KINDS}
MANAGER_RANGES = {"weight": FINITE, "stand_epsilon": Range(ge=0, unit="m"), "ramp_steps": Range(ge=0),
                  "patience_s": Range(ge=0, unit="s"), "noise": Range(ge=0)}
EPSILON_GATES = ("below_reference", "stood")  # the gates stand_epsilon applies to


@dataclass
class Term:
    name: str
    fn: Callable[..., np.ndarray]
    params: Any
    settings: dict[str, float]
    key: str = ""
    kind: str = "reward"

    def __call__(self, state, deferred: list | None = None) -> np.ndarray:
        """The term's (N,) values ((N, ...) for observations), checked: a wrong shape, a
        non-finite value or an exception inside the plugin is a one-line error naming the term
        and the module it comes from. With ``deferred`` (a list), the finiteness check is queued there
        for :func:`check_finite` (one check, and one device sync, per manager and step, not per term)."""
        like = state.joint_pos
        try:
            out = self.fn(state, self.params)
            if type(out) is not type(like) and (namespace(out) is not namespace(like) or not hasattr(out, "shape")):
                # e.g. a numpy-only plugin on torch states
                out = asarray_like(out, like)
        except ConfigError as exc:  # a body or joint name the robot lacks, found at first use
            raise ConfigError(f"{self.key}: {exc}") from None
        except Exception as exc:
            msg = " ".join(str(exc).split())
            raise PluginError(f"{self.key}: {self.where()} raised {type(exc).__name__}: {msg}") from exc
        n = state.num_envs
        if (tuple(out.shape[:1]) != (n,)) or (self.kind != "observation" and tuple(out.shape) != (n,)):
            want = f"({n}, ...)" if self.kind == "observation" else f"({n},)"
            raise PluginError(f"{self.key}: {self.where()} returned shape {tuple(out.shape)}; expected {want}, one value per environment")
        if self.kind != "termination":
            if deferred is not None:
                deferred.append((self, out))
            else:
                self.check_finite(out)
        return out

    def check_finite(self, out) -> None:
        """PluginError naming the term when ``out`` holds NaN or inf."""
        xp = namespace(out)
        if not bool(xp.all(xp.isfinite(out))):
            n = out.shape[0]
            bad = int(xp.sum(xp.any(~xp.isfinite(xp.reshape(out, (n, -1))), axis=1)))
            raise PluginError(f"{self.key}: {self.where()} returned non-finite values (NaN or inf) in {bad} of {n} environments")

    def where(self) -> str:
        return f"{self.kind} plugin {getattr(self.fn, '__name__', self.name)!r} ({getattr(self.fn, '__module__', '?')})"


def check_finite(deferred: list) -> None:
    """The queued finiteness checks of one manager's terms, each on the term's own values: one
    check of them all joined (and one device sync) per step, and only on a failure the terms one
    by one, raising the first bad term's own error."""
    if not deferred:
        return
    outs = [out for _, out in deferred]
    xp, n = namespace(outs[0]), outs[0].shape[0]
    if bool(xp.all(xp.isfinite(xp.concat([xp.reshape(o, (n, -1)) for o in outs], axis=1)))):
        return
    for term, out in deferred:
        term.check_finite(out)


def build_groups(observation: Any) -> dict[str, list[Term]]:
    """The observation groups of an ``observation`` node (``{groups: {name: {terms: ...}}}``), each
    group's terms built and checked; errors name ``observation.groups.<group>.terms.<term>``."""
    groups = (observation or {}).get("groups") or {}
    if isinstance(groups, DictConfig):
        groups = OmegaConf.to_container(groups, resolve=True)
    out = {g: build_terms("observation", (body or {}).get("terms"), f"observation.groups.{g}.terms")
           for g, body in groups.items()}
    if not out:
        raise ConfigError("observation.groups: at least one group expected")
    return out


def build_term_sets(reward: Any, termination: Any, observation: Any) -> tuple[tuple[Term, ...], tuple[Term, ...],
                                                                          dict[str, tuple[Term, ...]]]:
    """The reward terms, termination terms and observation groups of the three manager nodes, built
    and checked (what a run spec holds and :class:`~kfa.env.tracking_env.TrackingEnv` takes)."""
    return (tuple(build_terms("reward", reward.get("terms"), "reward.terms")),
            tuple(build_terms("termination", termination.get("terms"), "termination.terms")),
            {g: tuple(terms) for g, terms in build_groups(observation).items()})


def build_terms(kind: str, terms: dict | DictConfig | None, key: str) -> list[Term]:
    """Validate and build the terms of one group; errors name ``key.<term>``."""
    if terms is None:
        return []
    if isinstance(terms, DictConfig):
        terms = OmegaConf.to_container(terms, resolve=True)
    out = []
    for name, body in terms.items():
        tkey = f"{key}.{name}"
        if body is None:  # a term disabled with `reward.terms.x=null`
            continue
        if not isinstance(body, dict):
            raise ConfigError(f"{tkey}: expected a mapping of parameters, got {body!r}")
        body = dict(body)
        if kind == "reward":
            body = legacy_stand_term(name, body)
        plugin = REGISTRY.get(kind, str(body.pop("type", name)), key=tkey)
        settings = {}
        for mk, typ in MANAGER_KEYS[kind].items():
            if mk not in body:
                continue
            value = body.pop(mk)
            if mk == "gate":
                settings[mk] = parse_gates(value, f"{tkey}.{mk}")
                continue
            if mk == "stand_epsilon" and value is None:  # the state's ε
                continue
            if mk in CHOICES:
                if value not in CHOICES[mk]:
                    raise ConfigError(f"{tkey}.{mk}: unknown {mk} {value!r}; expected one of {list(CHOICES[mk])}")
                settings[mk] = value
                continue
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ConfigError(f"{tkey}.{mk}: expected a number, got {value!r}")
            check_value(value, MANAGER_RANGES[mk], f"{tkey}.{mk}")
            settings[mk] = typ(value)
        if kind == "reward" and "weight" not in settings:
            raise ConfigError(f"{tkey}: missing 'weight'")
        if "stand_epsilon" in settings and not set(settings.get("gate", ())) & set(EPSILON_GATES):
            raise ConfigError(f"{tkey}.stand_epsilon: applies to the gates {list(EPSILON_GATES)}, and the term's gate "
                              f"is {list(settings.get('gate', ('always',)))}; add one (e.g. gate: below_reference) or "
                              f"remove stand_epsilon")
        known = ("type", *MANAGER_KEYS[kind])
        out.append(Term(name, plugin.obj, plugin.make_params(body, tkey, known), settings, tkey, kind))
    return out


# reward plugins of kfa before the stand gates moved into the manager: (the plain term, its gate).
# Runs recorded with them (resolved_config.yaml) evaluate and resume unchanged.
LEGACY_STAND_TERMS = {"penalty_action_rate_before_stand": ("action_rate", "below_reference"),
                      "penalty_xy_root_movement_before_stand": ("xy_root_movement", "below_reference"),
                      "penalty_xy_root_movement_after_stand": ("xy_root_movement", "stood"),
                      "feet_slip_after_stand": ("feet_slip", "stood")}


def legacy_stand_term(name: str, body: dict) -> dict:
    """A reward entry naming a former before/after-stand plugin (its ``type``, or its key without
    one) as the plain term behind the stand gate, its ``stand_epsilon`` parameter as the manager's."""
    legacy = str(body.get("type", name))
    if legacy not in LEGACY_STAND_TERMS or legacy in REGISTRY.names("reward"):
        return body
    plain, gate = LEGACY_STAND_TERMS[legacy]
    out = {k: v for k, v in body.items() if k not in ("type", "gate", "stand_epsilon")}
    gates = body.get("gate", "always")
    gates = [gates] if isinstance(gates, str) else list(gates)
    out.update(type=plain, gate=[g for g in gates if g != "always"] + [gate])
    if body.get("stand_epsilon") is not None:
        out["stand_epsilon"] = body["stand_epsilon"]
    return out


def parse_gates(value: Any, key: str) -> tuple[str, ...]:
    """A reward's ``gate`` (one name or a list of names from :data:`GATES`) as the tuple of gates
    that must all be open; ``always`` adds none."""
    names = [value] if isinstance(value, str) else value
    if not isinstance(names, (list, tuple)) or not names or not all(isinstance(g, str) for g in names):
        raise ConfigError(f"{key}: expected a gate or a list of gates from {list(GATES)}, got {value!r}")
    for g in names:
        if g not in GATES:
            raise ConfigError(f"{key}: unknown gate {g!r}; expected one of {list(GATES)}")
    return tuple(dict.fromkeys(g for g in names if g != "always"))


class RewardManager:
    """Σ_terms weight · ramp · gates · r_term · dt, with per-term episode sums for logging (gates: the
    product of the term's gate masks, ε its ``stand_epsilon``). ``ramp``
    is min(1, steps so far / ``ramp_steps``) for terms that set ``ramp_steps`` when ``training``,
    else 1."""

    def __init__(self, terms: Sequence[Term], num_envs: int, dt: float, training: bool = True) -> None:
        """``terms``: built and checked (:func:`build_terms`; a run spec's ``reward``)."""
        self.terms = list(terms)
        self.dt = dt
        self.training = training
        self.steps = 0  # compute() calls so far: the ramps' clock
        self.episode_sums = {t.name: np.zeros(num_envs) for t in self.terms}
        self.probe: Any = None  # a kfa.training.reward_scale.RewardScaleProbe while it measures
        self.probe_metrics: dict[str, float] | None = None  # its metrics, on the step that completed it

    @classmethod
    def from_config(cls, cfg: Any, num_envs: int, dt: float, training: bool = True) -> RewardManager:
        """From a ``reward`` config node (``{terms: {...}}``)."""
        return cls(build_terms("reward", cfg.get("terms"), "reward.terms"), num_envs, dt, training=training)

    def weights(self) -> dict[str, float]:
        """Each term's configured weight, by term name."""
        return {t.name: float(t.settings["weight"]) for t in self.terms}

    def compute(self, state) -> np.ndarray:
        """(N,) weighted reward of this step, in the state's namespace and float dtype."""
        like = state.joint_pos[:, 0]
        xp = namespace(like)
        if self.terms and namespace(next(iter(self.episode_sums.values()))) is not xp:
            self.episode_sums = {k: xp.zeros_like(like) for k in self.episode_sums}
        total = xp.zeros_like(like)
        deferred: list = []
        probing = self.probe is not None and self.probe.active
        parts = {}
        for t in self.terms:
            r = self.weight(t) * xp.astype(t(state, deferred), like.dtype) * self.dt
            for gate in t.settings.get("gate", ()):
                r = r * state.gate(gate, t.settings.get("stand_epsilon"))
            total += r
            self.episode_sums[t.name] += r
            if probing:
                parts[t.name] = r
        check_finite(deferred)
        self.probe_metrics = self.probe.add_step(parts, state.recovery_episode) if probing else None
        self.steps += 1
        return total

    def weight(self, term: Term) -> float:
        """The term's weight at this step, its ramp applied."""
        ramp = term.settings.get("ramp_steps", 0)
        if not ramp or not self.training:
            return term.settings["weight"]
        return term.settings["weight"] * min(1.0, self.steps / ramp)

    def pop_episode_sums(self, env_ids: np.ndarray, episode_len_s: np.ndarray) -> dict[str, float]:
        """Mean per-second reward of each term over the finished episodes, then zero them."""
        out = {}
        for name, s in self.episode_sums.items():
            xp = namespace(s)
            out[f"Episode_Reward/{name}"] = float(xp.mean(s[env_ids] / xp.clip(episode_len_s, min=1e-6)))
            s[env_ids] = 0.0
        return out


class TerminationManager:
    """OR of termination terms; a term with ``patience_s`` fires after that many seconds of its
    condition holding without a break (the recovery tolerance L(k) ≥ τ_bad of method.md §6): in
    every episode (``patience_episodes: all``, the default) or only in episodes that started
    fallen (``recovery``; the others end at the first bad step). A term with ``episodes:
    tracking`` (``recovery``) ends only episodes that started from the reference (fallen)."""

    def __init__(self, terms: Sequence[Term], num_envs: int, dt: float) -> None:
        """``terms``: built and checked (:func:`build_terms`; a run spec's ``termination``)."""
        self.terms = list(terms)
        self.dt = dt
        self.counters = {t.name: np.zeros(num_envs, dtype=int) for t in self.terms}
        self.last = {t.name: np.zeros(num_envs, dtype=bool) for t in self.terms}

    @classmethod
    def from_config(cls, cfg: Any, num_envs: int, dt: float) -> TerminationManager:
        """From a ``termination`` config node (``{terms: {...}}``)."""
        return cls(build_terms("termination", cfg.get("terms"), "termination.terms"), num_envs, dt)

    def compute(self, state) -> np.ndarray:
        """(N,) bool: some term fired, in the state's namespace."""
        xp = namespace(state.recovery_episode)
        if self.terms and namespace(next(iter(self.counters.values()))) is not xp:
            self.counters = {k: asarray_like(v, state.recovery_episode) for k, v in self.counters.items()}
            self.last = {k: asarray_like(v, state.recovery_episode) for k, v in self.last.items()}
        done = xp.zeros_like(state.recovery_episode)
        for t in self.terms:
            bad = xp.astype(t(state), xp.bool)
            c = self.counters[t.name]
            c[:] = xp.where(bad, c + 1, 0)
            patience = t.settings.get("patience_s", 0.0)
            if t.settings.get("patience_episodes", "all") == "recovery":
                patience = patience * xp.astype(state.recovery_episode, state.joint_pos.dtype)
            fire = (c * self.dt >= patience - 1e-9) & bad
            kind = t.settings.get("episodes", "all")
            if kind != "all":
                fire = fire & (state.recovery_episode if kind == "recovery" else ~state.recovery_episode)
            self.last[t.name] = fire
            done |= fire
        return done

    def reset(self, env_ids: np.ndarray) -> None:
        for c in self.counters.values():
            c[env_ids] = 0


class ObservationManager:
    """Named observation groups (e.g. ``policy``, ``critic``) of concatenated terms. Terms are
    pure functions of the state: one that several groups list with the same type and parameters
    is computed once per step and shared (each group adds its own noise)."""

    def __init__(self, groups: Mapping[str, Sequence[Term]], rng: np.random.Generator) -> None:
        """``groups``: built and checked (:func:`build_groups`; a run spec's ``observation``)."""
        self.groups = {g: list(terms) for g, terms in groups.items()}
        if not self.groups:
            raise ConfigError("observation.groups: at least one group expected")
        self._keys = {g: [(t.fn, repr(t.params)) for t in terms] for g, terms in self.groups.items()}
        self.rng = rng
        self._torch_gen = None  # noise on torch states: a generator on their device, seeded from rng
        self.sizes: dict[str, list[tuple[str, int]]] = {}  # per group: (term name, width), after compute

    @classmethod
    def from_config(cls, cfg: Any, rng: np.random.Generator) -> ObservationManager:
        """From an ``observation`` config node (``{groups: {name: {terms: {...}}}}``)."""
        return cls(build_groups(cfg), rng)

    def layout(self, group: str) -> list[tuple[str, int]]:
        """``group``'s concatenation order: (term name, width) pairs (known after one compute)."""
        if group not in self.sizes:
            raise ConfigError(f"observation.groups: no group {group!r} computed; known: {sorted(self.groups)}")
        return list(self.sizes[group])

    def compute(self, state, noise: bool) -> dict[str, np.ndarray]:
        """Groups of (N, width) float32 arrays in the state's namespace and device."""
        like = state.joint_pos
        xp = namespace(like)
        out = {}
        deferred: list = []
        computed: dict[tuple, Any] = {}
        for g, terms in self.groups.items():
            parts = []
            for t, key in zip(terms, self._keys[g]):
                if key not in computed:
                    computed[key] = xp.reshape(xp.astype(t(state, deferred), like.dtype), (state.num_envs, -1))
                v = computed[key]
                n = t.settings.get("noise", 0.0)
                if noise and n > 0:
                    v = v + self._uniform(n, v)
                parts.append(v)
            self.sizes[g] = [(t.name, int(p.shape[1])) for t, p in zip(terms, parts)]
            out[g] = xp.astype(xp.concat(parts, axis=1), xp.float32)
        check_finite(deferred)
        return out

    def _uniform(self, n: float, like):
        """U(−n, n) noise shaped like ``like``: numpy draws from ``rng``; other namespaces from a
        torch generator on ``like``'s device seeded once from ``rng``."""
        if isinstance(like, np.ndarray):
            return self.rng.uniform(-n, n, size=like.shape)
        import torch

        if self._torch_gen is None or self._torch_gen.device != like.device:
            self._torch_gen = torch.Generator(device=like.device).manual_seed(int(self.rng.integers(2**62)))
        return (torch.rand(like.shape, generator=self._torch_gen, device=like.device, dtype=like.dtype) * 2 - 1) * n
