"""Everything that decides an environment's future, as plain values, and back: what a checkpoint
needs so that a resumed training continues bit-exactly (``resume=``).

:func:`capture` walks an object graph from a root (a :class:`~kfa.env.tracking_env.TrackingEnv`)
through the attributes of kfa's objects (and those of plugin packages) and through dicts, lists and tuples, and records every
value that changes as the env steps: numpy arrays, numpy and Python random generators, torch
tensors and generators, and plain scalars and strings, each under its attribute path (``sim.state``,
``sampler.frames.0.anchors``, ...). Objects of other libraries (MuJoCo models and data, which the
state arrays rebuild; configs; functions) are not entered, nor are kfa classes that set
``snapshot = False`` (data fixed once built: the robot, motions, the reference store, GRSI states)
or the attributes a class names in ``snapshot_skip``. :func:`restore` writes such a record
into a freshly built object of the same config: arrays in place where their shape matches (so
views that share memory keep sharing it), everything else by assignment.
"""

from __future__ import annotations

import copy
import random
from collections import deque
from typing import Any

import numpy as np

from kfa.registry import REGISTRY

Snapshot = dict[tuple[str, ...], Any]  # attribute path (names, dict keys, list indices) -> record
_SCALARS = (bool, int, float, str, type(None), np.generic)


def _torch():
    import sys

    return sys.modules.get("torch")  # only where torch is loaded already (the warp backend, the learners)


def _walked(obj: Any, packages: set[str]) -> bool:
    """An object of kfa's or of a plugin package's (``packages``) that may hold changing state (a
    class sets ``snapshot = False`` to be left out: data fixed once built, such as the reference store)."""
    top = (type(obj).__module__ or "").split(".")[0]
    return top in packages and hasattr(obj, "__dict__") and getattr(type(obj), "snapshot", True) is not False


def _fixed(obj: Any) -> bool:
    """An object of a class that sets ``snapshot = False``: fixed once built, never recorded or restored."""
    return getattr(type(obj), "snapshot", True) is False


def _is_leaf(value: Any) -> bool:
    """Whether ``value`` is stored as it is (see :func:`_leaf`), without copying it to find out."""
    torch = _torch()
    kinds = (np.ndarray, np.random.Generator, random.Random, deque, *_SCALARS)
    return isinstance(value, kinds) or (torch is not None and isinstance(value, (torch.Tensor, torch.Generator)))


def _leaf(value: Any) -> tuple[bool, Any]:
    """(True, its record) for a value that is stored as it is, (False, None) for a container."""
    if not _is_leaf(value):
        return False, None
    if isinstance(value, np.ndarray):
        return True, ("ndarray", value.copy())
    if isinstance(value, np.random.Generator):
        return True, ("generator", value.bit_generator.state)
    if isinstance(value, random.Random):
        return True, ("random", value.getstate())
    if isinstance(value, _SCALARS):
        return True, ("value", value)
    if isinstance(value, deque):
        return True, ("value", copy.deepcopy(value))
    torch = _torch()
    if isinstance(value, torch.Tensor):
        return True, ("tensor", value.detach().clone())
    return True, ("torch_generator", value.get_state())


def _children(obj: Any, packages: set[str]) -> list[tuple[str, Any]] | None:
    """The named parts of a container to walk into, or None for an object that is not walked."""
    if isinstance(obj, dict):
        return [(str(k), v) for k, v in obj.items() if isinstance(k, (str, int))]
    if isinstance(obj, tuple):  # immutable: its scalars change only with the tuple, recorded above it
        return [(str(i), v) for i, v in enumerate(obj) if not isinstance(v, _SCALARS)]
    if isinstance(obj, list):
        return [(str(i), v) for i, v in enumerate(obj)]
    if _walked(obj, packages):
        skip = getattr(type(obj), "snapshot_skip", ())  # attributes a class keeps fixed once built
        return [(k, v) for k, v in vars(obj).items() if k not in skip]
    return None


def capture(root: Any) -> Snapshot:
    """The record of every changing value reachable from ``root`` (see the module docstring)."""
    out: Snapshot = {}
    seen: set[int] = set()
    packages = REGISTRY.packages()

    def walk(obj: Any, path: tuple[str, ...]) -> None:
        is_leaf, record = _leaf(obj)
        if is_leaf:
            out[path] = record
            return
        if id(obj) in seen:
            return
        parts = _children(obj, packages)
        if parts is None:
            return
        seen.add(id(obj))
        if isinstance(obj, list) and all(_is_leaf(v) for v in obj):
            out[path] = ("value", copy.deepcopy(obj))  # a list of scalars or arrays is one value (it may grow)
            return
        if isinstance(obj, tuple) and all(isinstance(v, _SCALARS) for v in obj):
            out[path] = ("value", obj)
            return
        for name, value in parts:
            walk(value, path + (name,))

    walk(root, ())
    return out


def _get(obj: Any, name: str) -> Any:
    if isinstance(obj, dict):
        key = name if name in obj else int(name)
        return obj[key]
    if isinstance(obj, (list, tuple)):
        return obj[int(name)]
    return getattr(obj, name)


def _set(obj: Any, name: str, value: Any) -> None:
    if isinstance(obj, dict):
        obj[name if name in obj or not name.lstrip("-").isdigit() else int(name)] = value
    elif isinstance(obj, list):
        obj[int(name)] = value
    else:
        setattr(obj, name, value)


def restore(root: Any, snapshot: Snapshot) -> None:
    """Write ``snapshot`` (from :func:`capture` of an object built from the same config) into ``root``.
    A path that ``root`` lacks is a ValueError naming it: the checkpoint is of another config."""
    for path, (kind, value) in snapshot.items():
        *parents, name = path
        where = ".".join(path)
        holder = root
        try:
            for part in parents:
                holder = _get(holder, part)
                if _fixed(holder):  # config a checkpoint of an older kfa recorded: the new run's own applies
                    break
            if _fixed(holder):
                continue
            grows = isinstance(holder, dict) and name not in holder and not (name.isdigit() and int(name) in holder)
            current = None if kind == "value" or grows else _get(holder, name)
        except (AttributeError, KeyError, IndexError, ValueError):
            raise ValueError(f"the env has no {where!r}; the checkpoint's env was built from another config") from None
        if kind in ("generator", "torch_generator", "random"):
            if current is None:
                raise ValueError(f"the env has no random generator {where!r}; the checkpoint's env was built from another config")
            if kind == "generator":
                current.bit_generator.state = value
            elif kind == "random":
                current.setstate(value)
            else:
                current.set_state(value)
        elif kind == "ndarray" and isinstance(current, np.ndarray) and current.shape == value.shape \
                and current.dtype == value.dtype and current.flags.writeable:
            current[...] = value  # in place: arrays that view it keep doing so
        elif kind == "tensor" and current is not None and tuple(current.shape) == tuple(value.shape) \
                and current.dtype == value.dtype:
            current.copy_(value)
        elif isinstance(holder, tuple):
            if kind != "ndarray" or current is None or current.flags.writeable or not np.array_equal(current, value):
                raise ValueError(f"{where!r}: a part of a tuple differs; the checkpoint's env was built from another config")
        else:
            try:
                _set(holder, name, value.clone() if kind == "tensor" else copy.deepcopy(value))
            except (AttributeError, TypeError):
                raise ValueError(f"the env cannot take {where!r}; the checkpoint's env was built from another config") from None
