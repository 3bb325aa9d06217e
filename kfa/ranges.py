"""Declared ranges of numeric config values, checked when a config node is validated.

A parameter dataclass declares the range of a numeric field in the field's metadata::

    from kfa.ranges import ranged

    @dataclass
    class Params:
        std: float = ranged(0.3, gt=0, unit="m")        # must be > 0 (m)
        weight: float = ranged(1.0)                     # any finite number, declared so
        hidden_dims: list[int] = ranged(factory=lambda: [256, 128], ge=1)   # each element

:func:`kfa.registry.validate_params` checks every declared range (elements of lists and values of
mappings alike) and rejects NaN and infinities in any numeric field, so a bad value ends as one
line, ``<key>.<field>: must be > 0 (m), got -0.3``. A mapping field (``rsl_ppo``'s ``runner``) may
declare ``ranged(factory=dict, paths={"algorithm.gamma": Range(ge=0, le=1), ...})``.
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
from contextvars import ContextVar
from dataclasses import dataclass
from typing import Any, Callable, Iterator

from kfa.errors import ConfigError

_MISSING = dataclasses.MISSING


@dataclass(frozen=True)
class Range:
    """An interval of allowed values (open or closed ends; no bound = unbounded on that side)."""

    ge: float | None = None
    gt: float | None = None
    le: float | None = None
    lt: float | None = None
    unit: str = ""

    def __str__(self) -> str:
        low, opening = (self.ge, "[") if self.ge is not None else (self.gt, "(")
        high, closing = (self.le, "]") if self.le is not None else (self.lt, ")")
        if low is not None and high is not None:  # bounded on both sides: an interval
            text = f"in {opening}{_num(low)}, {_num(high)}{closing}"
            return f"{text} ({self.unit})" if self.unit else text
        parts = [f">= {_num(self.ge)}" if self.ge is not None else "", f"> {_num(self.gt)}" if self.gt is not None else "",
                 f"<= {_num(self.le)}" if self.le is not None else "", f"< {_num(self.lt)}" if self.lt is not None else ""]
        text = " and ".join(p for p in parts if p) or "any finite number"
        return f"{text} ({self.unit})" if self.unit else text

    def problem(self, value: Any) -> str | None:
        """Why ``value`` (a number) is out of range, or None."""
        v = float(value)
        if not math.isfinite(v):
            return f"must be a finite number, got {value}"
        bad = ((self.ge is not None and v < self.ge) or (self.gt is not None and v <= self.gt)
               or (self.le is not None and v > self.le) or (self.lt is not None and v >= self.lt))
        return f"must be {self}, got {value}" if bad else None


FINITE = Range()


def ranged(default: Any = _MISSING, *, factory: Callable[[], Any] | None = None, ge: float | None = None,
           gt: float | None = None, le: float | None = None, lt: float | None = None, unit: str = "",
           paths: dict[str, Range] | None = None) -> Any:
    """A dataclass field with a declared range (see the module docstring)."""
    meta = {"range": paths if paths is not None else Range(ge, gt, le, lt, unit)}
    if factory is not None:
        return dataclasses.field(default_factory=factory, metadata=meta)
    return dataclasses.field(default=default, metadata=meta)


_SEEN: ContextVar[dict[str, Range | None] | None] = ContextVar("kfa_ranges_seen", default=None)


@contextlib.contextmanager
def recording() -> Iterator[dict[str, Range | None]]:
    """Collect ``{config key: declared Range or None}`` for every numeric value validated inside."""
    seen: dict[str, Range | None] = {}
    token = _SEEN.set(seen)
    try:
        yield seen
    finally:
        _SEEN.reset(token)


def is_recording() -> bool:
    """Inside :func:`recording` (checks must then run, not be remembered)."""
    return _SEEN.get() is not None


def note(key: str, rng: Range | None) -> None:
    """Record that the numeric value at ``key`` was checked against ``rng`` (None: undeclared)."""
    seen = _SEEN.get()
    if seen is not None:
        seen[key] = rng


def is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def check_value(value: Any, rng: Range | None, key: str) -> None:
    """Check a number, or every number in a list or mapping, against ``rng``; raises ConfigError."""
    if is_number(value):
        note(key, rng)
        problem = (rng or FINITE).problem(value)
        if problem:
            raise ConfigError(f"{key}: {problem}")
    elif dataclasses.is_dataclass(value) and not isinstance(value, type):
        check_ranges(value, key)
    elif isinstance(value, (list, tuple)):
        for i, v in enumerate(value):
            check_value(v, rng, f"{key}[{i}]")
    elif isinstance(value, dict):
        for k, v in value.items():
            check_value(v, rng, f"{key}.{k}")


def _select(tree: Any, path: str) -> tuple[bool, Any]:
    node = tree
    for part in path.split("."):
        if not isinstance(node, dict) or part not in node:
            return False, None
        node = node[part]
    return True, node


def _check_field(f: dataclasses.Field, value: Any, key: str) -> None:
    """One field's value against its declared range (or its mapping of ranges by path)."""
    rng = f.metadata.get("range")
    if isinstance(rng, dict):
        for path, sub in rng.items():
            found, v = _select(value, path)
            if found:
                check_value(v, sub, f"{key}.{path}")
    else:
        check_value(value, rng, key)


def check_ranges(obj: Any, key: str) -> None:
    """Check every numeric field of the dataclass instance ``obj`` (nested dataclasses too)."""
    for f in dataclasses.fields(obj):
        _check_field(f, getattr(obj, f.name), f"{key}.{f.name}" if key else f.name)


def _nested_schema(f: dataclasses.Field) -> type | None:
    """The dataclass a field holds (known from its default), else None."""
    default = f.default if f.default is not _MISSING else (
        f.default_factory() if f.default_factory is not _MISSING else None)
    return type(default) if dataclasses.is_dataclass(default) and not isinstance(default, type) else None


def check_fields(schema: type, values: dict, key: str) -> None:
    """Check the plain ``values`` meant for the dataclass ``schema`` before it is built (so that a
    range is reported before any cross-field check of its ``__post_init__``)."""
    for f in dataclasses.fields(schema):
        if f.name not in values:
            continue
        fkey = f"{key}.{f.name}" if key else f.name
        nested = _nested_schema(f)
        if nested is not None and isinstance(values[f.name], dict):
            check_fields(nested, values[f.name], fkey)
        else:
            _check_field(f, values[f.name], fkey)


def _num(x: float) -> str:
    return str(int(x)) if float(x).is_integer() else repr(x)
