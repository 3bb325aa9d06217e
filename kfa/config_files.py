"""Where kfa's Hydra configs live (``conf/`` in a checkout, ``kfa/conf`` in an installed wheel)."""

from __future__ import annotations

from importlib import resources
from pathlib import Path


def conf_dir() -> Path:
    return Path(str(resources.files("kfa.conf")))
