"""First-use cache of generated GRSI state files.

Folder: ``$KFA_CACHE_DIR/grsi`` if KFA_CACHE_DIR is set, else ``$XDG_CACHE_HOME/kfa/grsi``, else
``~/.cache/kfa/grsi``. A file's name carries a hash of everything that changes its contents:
the file format, the generator version (:data:`kfa.grsi.store.GENERATOR`, bumped when the same
parameters give different states), kfa's version, the hash of the zero-torque compiled model and
every result-affecting field of :class:`GrsiParams` (num_states and seed included; batch_size and
nthread do not change the states and are left out).
"""

from __future__ import annotations

import hashlib
import json
import os
import sys
from pathlib import Path

import kfa
from kfa.grsi import store
from kfa.grsi.generate import generate_file
from kfa.grsi.model import model_hash, zero_torque_model
from kfa.grsi.params import GrsiParams


def cache_dir() -> Path:
    """The folder GRSI files are cached in (not created here)."""
    if os.environ.get("KFA_CACHE_DIR"):
        return Path(os.environ["KFA_CACHE_DIR"]).expanduser() / "grsi"
    if os.environ.get("XDG_CACHE_HOME"):
        return Path(os.environ["XDG_CACHE_HOME"]).expanduser() / "kfa" / "grsi"
    return Path.home() / ".cache" / "kfa" / "grsi"


def cache_key(robot, params: GrsiParams) -> str:
    """16 hex digits identifying the states ``params`` generate for ``robot``."""
    blob = json.dumps({"format": store.FORMAT, "generator": store.GENERATOR, "kfa": kfa.__version__,
                       "model": model_hash(zero_torque_model(robot)), "params": params.result_fields()}, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def cache_path(robot, params: GrsiParams) -> Path:
    """Where the states of ``params`` for ``robot`` are (or will be) cached."""
    return cache_dir() / f"grsi_{robot.cfg.name}_{params.num_states}_seed{params.seed}_{cache_key(robot, params)}.npz"


def ensure_states(robot, params: GrsiParams, progress: bool = True) -> Path:
    """The cached state file of ``params``, generated (with a progress bar) and written atomically
    on first use. Concurrent first uses each generate; the renames leave one complete file."""
    path = cache_path(robot, params)
    if not path.is_file():
        if progress:
            print(f"kfa.grsi: first use, generating {params.num_states} fallen states into {path}", file=sys.stderr)
        generate_file(robot, params, path, progress)
    return path
