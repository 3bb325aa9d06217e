"""Provenance of a run: kfa's git commit, package versions, host."""

from __future__ import annotations

import importlib.metadata
import platform
import subprocess
from pathlib import Path
from typing import Any

import kfa
from kfa import DISTRIBUTION

PACKAGES = (DISTRIBUTION, "mujoco", "torch", "rsl-rl-lib", "hydra-core", "omegaconf", "numpy", "scipy", "tensordict",
            "wandb", "onnxruntime")


def git_commit(path: Path) -> dict[str, Any]:
    """The commit checked out at ``path`` and whether tracked files differ from it (``dirty``; untracked
    files do not count, as in ``git describe --dirty``); ``None`` values outside a git checkout."""

    def git(*args: str) -> str | None:
        try:
            return subprocess.run(["git", *args], cwd=path, capture_output=True, text=True, timeout=5,
                                  check=True).stdout.strip()
        except (OSError, subprocess.SubprocessError):
            return None

    commit = git("rev-parse", "HEAD")
    dirty = git("status", "--porcelain", "--untracked-files=no")
    return {"commit": commit, "dirty": bool(dirty) if dirty is not None else None}


def provenance() -> dict[str, Any]:
    versions = {}
    for p in PACKAGES:
        try:
            versions[p] = importlib.metadata.version(p)
        except importlib.metadata.PackageNotFoundError:
            versions[p] = None
    return {"kfa_git": git_commit(Path(kfa.__file__).resolve().parent), "packages": versions,
            "python": platform.python_version(), "platform": platform.platform()}
