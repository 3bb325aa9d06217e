"""Plugin registry: every reward, termination, observation, sampler, init-state source, algorithm,
motion format and event (domain randomisation, ``kfa.env.events``) is registered here by name, with
a typed parameter dataclass.

In-tree plugins live one per file under ``kfa/plugins/<kind>/``; external packages register
theirs through the ``kfa.plugins`` entry-point group (the entry point names a module to import)
and ship their YAML through Hydra's search path.
"""

from __future__ import annotations

import copy
import dataclasses
import difflib
import functools
import importlib
import importlib.metadata
import json
import pkgutil
import sys
import types
import typing
from dataclasses import dataclass
from typing import Any, Callable, NamedTuple

from omegaconf import DictConfig, ListConfig, OmegaConf
from omegaconf.errors import OmegaConfBaseException

from kfa import DISTRIBUTION
from kfa.errors import ConfigError, ParamError
from kfa.ranges import check_fields, is_recording

KINDS = ("reward", "termination", "observation", "sampler", "init_state", "algorithm", "motion_format", "event",
         "assist", "clip_sampler")
ENTRY_POINT_GROUP = "kfa.plugins"


@dataclass(frozen=True)
class Plugin:
    """One registered plugin: the object (function or class), its kind, name and parameter schema."""

    kind: str
    name: str
    obj: Any
    params: type | None

    def make_params(self, values: dict | DictConfig | None, key: str, also_known: tuple[str, ...] = ()) -> Any:
        """Validate ``values`` against the parameter dataclass; ``key`` names the config node and
        ``also_known`` lists sibling keys the caller consumes (offered as spelling hints)."""
        return validate_params(self.params, values, key, also_known)


class Choice(NamedTuple):
    """A config node's plugin and its validated parameters (what :meth:`Registry.named` returns)."""

    plugin: Plugin
    params: Any


class Registry:
    """Name → plugin maps, one per kind."""

    def __init__(self) -> None:
        self._plugins: dict[str, dict[str, Plugin]] = {k: {} for k in KINDS}
        self._loaded_kinds: set[str] = set()
        self._entry_points_loaded = False
        self._entry_point_errors: list[str] = []

    def register(self, kind: str, name: str, params: type | None = None) -> Callable[[Any], Any]:
        """Decorator: ``@register("reward", "feet_slip", params=FeetSlipParams)``."""
        if kind not in self._plugins:
            raise ValueError(f"unknown plugin kind {kind!r}; known: {list(KINDS)}")
        if params is not None and not dataclasses.is_dataclass(params):
            raise TypeError(f"params of {kind} {name!r} must be a dataclass, got {params!r}")

        def deco(obj: Any) -> Any:
            old = self._plugins[kind].get(name)
            if old is not None and old.obj is not obj and _qualname(old.obj) != _qualname(obj):
                raise ConfigError(f"{kind} plugin name {name!r} is registered twice: by {_qualname(old.obj)} "
                                  f"({source_package(old.obj)}) and by {_qualname(obj)} ({source_package(obj)}); "
                                  "rename one")
            self._plugins[kind][name] = Plugin(kind, name, obj, params)
            return obj

        return deco

    def get(self, kind: str, name: str, key: str | None = None) -> Plugin:
        """Look a plugin up; unknown names fail with the known names and the closest match."""
        self.load(kind)
        table = self._plugins[kind]
        if name not in table:
            known = sorted(table)
            close = difflib.get_close_matches(str(name), known, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            where = f" ({key})" if key else ""
            broken = f"; {'; '.join(self._entry_point_errors)}" if self._entry_point_errors else ""
            raise ConfigError(f"unknown {kind} {name!r}{where}; known: {known}{hint}{broken}")
        return table[name]

    def named(self, kind: str, node: Any, key: str) -> Choice:
        """The plugin a ``{name: <plugin>, <params>...}`` config node selects, with its validated
        parameters; ``key`` names the node in errors."""
        d = OmegaConf.to_container(node, resolve=True) if isinstance(node, DictConfig) else dict(node or {})
        name = d.pop("name", None)
        if name is None:
            raise ConfigError(f"{key}.name: missing (which {kind} plugin to use)")
        plugin = self.get(kind, str(name), key=f"{key}.name")
        return Choice(plugin, plugin.make_params(d, key))

    def chosen(self, kind: str, node: Any, key: str) -> Choice:
        """``node`` itself when it is already a :class:`Choice` (a validated run spec's), else :meth:`named`."""
        return node if isinstance(node, Choice) else self.named(kind, node, key)

    def packages(self) -> set[str]:
        """Top-level modules of every registered plugin: ``kfa`` and each plugin package's."""
        return {"kfa"} | {(getattr(p.obj, "__module__", "") or "kfa").split(".")[0]
                          for table in self._plugins.values() for p in table.values()}

    def names(self, kind: str) -> list[str]:
        self.load(kind)
        return sorted(self._plugins[kind])

    def load(self, kind: str) -> None:
        """Import the in-tree plugins of ``kind`` (``kfa/plugins/<kind>/``) and every
        ``kfa.plugins`` entry point, once each. Kinds load lazily, so reading a motion file does
        not import the learning stack."""
        if kind not in self._loaded_kinds:
            self._loaded_kinds.add(kind)
            pkg = importlib.import_module(f"kfa.plugins.{kind}")
            for info in pkgutil.iter_modules(pkg.__path__, prefix=f"{pkg.__name__}."):
                if not info.name.rsplit(".", 1)[-1].startswith("_"):  # _x.py: a plugin's implementation, loaded on use
                    importlib.import_module(info.name)
        if self._entry_points_loaded:
            return
        self._entry_points_loaded = True
        for ep in importlib.metadata.entry_points(group=ENTRY_POINT_GROUP):
            dist = getattr(getattr(ep, "dist", None), "name", None)
            if dist:
                _entry_point_dists[ep.value.split(":")[0].split(".")[0]] = dist
            try:
                ep.load()
            except ConfigError:  # e.g. a name clash: the package is wrong whatever is looked up
                raise
            except Exception as exc:  # a broken package: warn, and name it if a lookup then fails
                msg = " ".join(f"{type(exc).__name__}: {exc}".split())
                self._entry_point_errors.append(f"kfa.plugins entry point {ep.name!r} ({ep.value}) failed to load: {msg}")
                print(f"kfa: warning: {self._entry_point_errors[-1]}", file=sys.stderr)


_distributions: dict[str, list[str]] = {}  # top-level module → distributions, read once per process
_entry_point_dists: dict[str, str] = {}  # top-level module of a kfa.plugins entry point → its distribution


def deferred(target: str) -> Any:
    """The object ``"package.module:name"`` names, imported now: a plugin registered from a light
    module hands its heavy implementation (torch, rsl-rl) over this way, so that loading the
    registry imports none of it."""
    module, _, name = target.partition(":")
    return getattr(importlib.import_module(module), name)


def source_package(obj: Any) -> str:
    """The installed distribution that ships ``obj`` (kfa's for in-tree plugins, the entry point's
    for external ones), else its top-level module. Only a plugin registered some other way needs
    the module → distribution map, which scans every installed distribution: it is read once."""
    top = (getattr(obj, "__module__", "") or "?").split(".")[0]
    if top == "kfa":
        return DISTRIBUTION
    if top in _entry_point_dists:
        return _entry_point_dists[top]
    if not _distributions:
        _distributions.update(importlib.metadata.packages_distributions())
    dists = _distributions.get(top)
    return dists[0] if dists else top


def _qualname(obj: Any) -> str:
    return f"{getattr(obj, '__module__', '?')}.{getattr(obj, '__qualname__', repr(obj))}"


def validate_params(schema: type | None, values: dict | DictConfig | None, key: str,
                    also_known: tuple[str, ...] = ()) -> Any:
    """Merge ``values`` into the dataclass ``schema``; misspelt keys and wrong types raise ConfigError.
    A run validates the same parameters many times (its spec, then every env it builds): a success
    is remembered by (schema, values) and handed out as a copy; failures are checked every time."""
    values = {} if values is None else values
    if isinstance(values, DictConfig):
        values = OmegaConf.to_container(values, resolve=True)
    try:
        memo = (schema, json.dumps(values, sort_keys=True))
    except (TypeError, ValueError):  # values json cannot spell (checked each time)
        return _validate_params(schema, values, key, also_known)
    if is_recording():  # kfa.ranges.recording() observes the checks themselves
        return _validate_params(schema, values, key, also_known)
    if memo not in _VALIDATED:
        if len(_VALIDATED) >= _VALIDATED_MAX:
            _VALIDATED.clear()
        _VALIDATED[memo] = _validate_params(schema, values, key, also_known)
    return copy.deepcopy(_VALIDATED[memo])


_VALIDATED: dict[tuple[Any, str], Any] = {}
_VALIDATED_MAX = 4096


def _validate_params(schema: type | None, values: dict, key: str, also_known: tuple[str, ...]) -> Any:
    fields = [f.name for f in dataclasses.fields(schema)] if schema is not None else []
    for k in values:
        if k not in fields:
            close = difflib.get_close_matches(k, fields + list(also_known), n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            expected = f"expected one of {fields + list(also_known)}" if fields or also_known else "it takes no parameters"
            raise ConfigError(f"{key}: unknown parameter {k!r}{hint}; {expected}")
    if schema is None:
        return None
    hints = _field_types(schema)
    for k, v in values.items():
        _check_shape(hints.get(k), v, f"{key}.{k}")
    try:
        merged = OmegaConf.merge(_template(schema), values)
    except ParamError as exc:  # a plugin's own check in __post_init__
        raise ConfigError(f"{key}.{exc.param}: {exc.message}") from None
    except OmegaConfBaseException as exc:
        sub = getattr(exc, "key", None)
        if sub in hints:
            raise ConfigError(f"{key}.{sub}: expected {_type_name(hints[sub])}, got {values.get(sub)!r}") from None
        msg = str(getattr(exc, "msg", None) or exc).splitlines()[0]
        raise ConfigError(f"{key}.{sub}: {msg}" if sub else f"{key}: {msg}") from None
    missing = sorted(OmegaConf.missing_keys(merged))
    if missing:
        raise ConfigError(f"{key}: missing required parameter(s) {missing}")
    check_fields(schema, OmegaConf.to_container(merged, resolve=True), key)  # declared ranges (kfa.ranges), no NaN
    try:
        return OmegaConf.to_object(merged)
    except ParamError as exc:
        raise ConfigError(f"{key}.{exc.param}: {exc.message}") from None


@functools.lru_cache(maxsize=None)
def _template(schema: type) -> DictConfig:
    """``OmegaConf.structured(schema)``, built once per schema (``merge`` copies it, never changes it)."""
    return OmegaConf.structured(schema)


def _field_types(schema: type) -> dict[str, Any]:
    try:
        return typing.get_type_hints(schema)
    except Exception:  # unresolvable annotations: fall back to OmegaConf's own messages
        return {}


def _strip_optional(t: Any) -> tuple[Any, bool]:
    if typing.get_origin(t) in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(t) if a is not type(None)]
        if len(args) == 1:
            return args[0], True
    return t, False


def _type_name(t: Any) -> str:
    """A reader's name of a field type: 'a number', 'a list of str', 'a mapping', ..."""
    t, optional = _strip_optional(t)
    origin = typing.get_origin(t)
    if origin in (list, tuple):
        args = typing.get_args(t)
        name = f"a list of {getattr(args[0], '__name__', str(args[0]))}" if args else "a list"
    elif origin is dict or t is dict:
        name = "a mapping"
    elif t is float:
        name = "a number"
    elif t is int:
        name = "an integer"
    elif t is bool:
        name = "true or false"
    elif t is str:
        name = "a string"
    else:
        name = getattr(t, "__name__", str(t))
    return f"{name} or null" if optional else name


def _check_shape(t: Any, value: Any, key: str) -> None:
    """Lists and mappings must be given as such (a bare string where a list is expected is the
    usual slip: ``joints: ".*_knee_joint"``); numbers must not be booleans."""
    if t is None:
        return
    base, optional = _strip_optional(t)
    if value is None and optional:
        return
    origin = typing.get_origin(base) or base
    hint = ""
    if origin in (list, tuple) and not isinstance(value, (list, tuple, ListConfig)):
        hint = f" (write [{value!r}])" if isinstance(value, str) else ""
    elif origin is dict and not isinstance(value, (dict, DictConfig)):
        pass
    elif base in (float, int) and isinstance(value, bool):
        pass
    else:
        return
    raise ConfigError(f"{key}: expected {_type_name(t)}, got {value!r}{hint}")


REGISTRY = Registry()
register = REGISTRY.register
get_plugin = REGISTRY.get
