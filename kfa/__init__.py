"""kfa: KungFuAthlete-style motion tracking and fall recovery for the Unitree G1 on MuJoCo."""

import os as _os
import sys as _sys

# Offscreen rendering (evaluation videos) on a headless Linux machine: MuJoCo picks its OpenGL
# backend when it is first imported, so choose EGL here unless the user chose one.
if _sys.platform.startswith("linux") and not _os.environ.get("DISPLAY"):
    _os.environ.setdefault("MUJOCO_GL", "egl")

__version__ = "0.1.0"
DISTRIBUTION = "kfa-humanoid"  # the name pip knows kfa by (pyproject.toml); PyPI's "kfa" is another project
