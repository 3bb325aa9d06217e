"""GRSI: gravity-based fallen initial states (method.md §4, docs/grsi.md).

Public API (importing this package is cheap: MuJoCo work starts only when called):
  GrsiParams                      every generation parameter, with defaults
  params_from_config(...)         GrsiParams from a config node's generate/num_states/seed
  generate_states(robot, params)  run the drops and recombination → GrsiResult
  generate_file(robot, params, out)  … and write the state file atomically
  load_states(path, robot)        validated GrsiStates (raises GrsiFileError, a KfaError)
  ensure_states(robot, params)    path of the cached state file, generated on first use
  cache_dir()                     where the cache lives
"""

from __future__ import annotations

from typing import Any

from kfa.grsi.cache import cache_dir, cache_path, ensure_states
from kfa.grsi.params import GrsiParams, params_from_config
from kfa.grsi.store import SOURCE_NAMES, GrsiFileError, GrsiStates, load_states, save_states

__all__ = ["GrsiParams", "params_from_config", "GrsiStates", "GrsiFileError", "GrsiResult", "SOURCE_NAMES", "cache_dir", "cache_path",
           "ensure_states", "generate_file", "generate_states", "load_states", "save_states"]


def __getattr__(name: str) -> Any:
    if name in ("generate_states", "generate_file", "GrsiResult"):
        from kfa.grsi import generate

        return getattr(generate, name)
    raise AttributeError(f"module 'kfa.grsi' has no attribute {name!r}")
