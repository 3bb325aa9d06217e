"""Array-API helpers: one term source for numpy (CPU MuJoCo backend) and torch (MuJoCo Warp).

Terms and geometry call ``xp = namespace(x)`` on an input array and then use only array-API
functions (``xp.sum(x, axis=-1)``, ``xp.where``, ``xp.linalg.vector_norm``, ...). For numpy
arrays ``namespace`` returns numpy itself (numpy ≥ 2.1 carries the array-API names in its main
namespace; no wrapper on the CPU hot path), for anything else array-api-compat's namespace
(``array_api_compat.torch`` for torch tensors, on their device).
"""

from __future__ import annotations

from typing import Any

import array_api_compat
import numpy as np


def namespace(*arrays: Any):
    """The array namespace of ``arrays`` (numpy for numpy arrays and Python scalars)."""
    for a in arrays:
        if isinstance(a, np.ndarray) or np.isscalar(a) or a is None:
            continue
        return array_api_compat.array_namespace(a)
    return np


def device(x: Any) -> Any:
    """The device ``x`` lives on ("cpu" for numpy)."""
    if isinstance(x, np.ndarray):
        return "cpu"
    return array_api_compat.device(x)


def asarray_like(value: Any, like: Any, dtype: Any = None) -> Any:
    """``value`` (numbers, numpy or any array) as an array of ``like``'s namespace, device and, unless
    ``dtype`` is given, floating dtype (integer and bool values keep their kind)."""
    xp = namespace(like)
    if xp is np:
        out = np.asarray(value)
        if dtype is not None:
            return out.astype(dtype, copy=False)
        return out.astype(like.dtype, copy=False) if np.issubdtype(out.dtype, np.floating) else out
    src = np.asarray(value) if isinstance(value, (list, tuple, float, int)) else value
    if dtype is None and isinstance(src, np.ndarray):
        dtype = like.dtype if np.issubdtype(src.dtype, np.floating) else None
    return xp.asarray(src, dtype=dtype, device=device(like))


def to_numpy(x: Any) -> np.ndarray:
    """A numpy copy (or the array itself) of ``x`` on the host."""
    if isinstance(x, np.ndarray):
        return x
    if hasattr(x, "detach"):
        return x.detach().cpu().numpy()
    return np.asarray(x)
