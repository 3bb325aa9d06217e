"""Parameter checks shared by the event plugins (ParamError: kfa prefixes the config key)."""

from __future__ import annotations

from typing import Any

from kfa.errors import ParamError


def numbers(name: str, value: Any, n: int, unit: str, nonnegative: bool = True) -> list[float]:
    """``value`` as a list of ``n`` numbers (each >= 0 unless ``nonnegative`` is false)."""
    ok = isinstance(value, (list, tuple)) and len(value) == n and all(
        isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)
    if not ok:
        raise ParamError(name, f"expected {n} numbers ({unit}), got {value!r}")
    out = [float(v) for v in value]
    if nonnegative and min(out) < 0:
        raise ParamError(name, f"expected numbers >= 0 ({unit}), got {list(value)}")
    return out


def interval(name: str, value: Any, unit: str, low: float = 0.0, high: float | None = None) -> list[float]:
    """``value`` as [min, max] with low <= min <= max (<= high)."""
    lo, hi = numbers(name, value, 2, unit, nonnegative=False)
    if not (low <= lo <= hi and (high is None or hi <= high)):
        bound = f"{low} <= min <= max" + (f" <= {high}" if high is not None else "")
        raise ParamError(name, f"expected [min, max] with {bound} ({unit}), got {list(value)}")
    return [lo, hi]
