"""Reading and writing motion files through the ``motion_format`` plugins.

Every loader returns a :class:`Motion` whose joints are mapped by name; ``load_motion`` then
reorders them to the robot and optionally resamples.
"""

from __future__ import annotations

import zipfile
import zlib
from pathlib import Path
from typing import Any

import numpy as np

from kfa.errors import MotionFileError, missing_file
from kfa.files import atomic_write
from kfa.motion.motion import Motion
from kfa.registry import REGISTRY


def read_npz(path: Path) -> dict[str, np.ndarray]:
    """All arrays of an ``.npz`` file. A missing file, or one that is not an archive of plain
    numeric arrays, raises MotionFileError ``<path>: not a motion file (<reason>)``."""
    if not path.is_file():
        raise MotionFileError(missing_file(path, "motion file"))
    if not zipfile.is_zipfile(path):
        raise MotionFileError(f"{path}: not a motion file (not a readable .npz archive)")
    try:
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
    except ValueError as exc:
        reason = ("holds Python objects, expected numeric arrays" if "pickle" in str(exc)
                  else "not a readable .npz archive: corrupt array")
        raise MotionFileError(f"{path}: not a motion file ({reason})") from None
    except (zipfile.BadZipFile, OSError, EOFError, zlib.error):
        raise MotionFileError(f"{path}: not a motion file (not a readable .npz archive)") from None
    other = sorted(k for k, v in arrays.items() if not isinstance(v, np.ndarray))
    if not arrays or other:
        found = f"members {other} are not .npy arrays" if other else "archive is empty"
        raise MotionFileError(f"{path}: not a motion file (zip archive without arrays: {found})")
    return arrays


def require(arrays: dict[str, np.ndarray], keys: list[str], path: Path) -> None:
    missing = [k for k in keys if k not in arrays]
    if missing:
        raise MotionFileError(f"{path}: missing key(s) {missing}; found {sorted(arrays)}")


def scalar_fps(value: Any, path: Path) -> float:
    arr = np.asarray(value, dtype=float).ravel()
    if arr.size != 1:
        raise MotionFileError(f"{path}: fps must be a single number, got shape {np.shape(value)}")
    fps = float(arr[0])
    if not np.isfinite(fps) or fps <= 0:
        raise MotionFileError(f"{path}: fps must be > 0, got {fps}")
    return fps


def detect_format(path: str | Path) -> str:
    """Name of the motion_format plugin that claims ``path`` (by suffix, then by content)."""
    path = resolve_motion_path(path)
    candidates = []
    for name in REGISTRY.names("motion_format"):
        fmt = REGISTRY.get("motion_format", name).obj
        if path.suffix.lower() in fmt.suffixes:
            candidates.append((name, fmt))
    if not candidates:
        raise MotionFileError(f"{path}: unknown motion file type {path.suffix!r}; supported: "
                              f"{sorted({s for n in REGISTRY.names('motion_format') for s in REGISTRY.get('motion_format', n).obj.suffixes})}")
    if len(candidates) == 1:
        return candidates[0][0]
    arrays = read_npz(path) if path.suffix.lower() == ".npz" else {}
    for name, fmt in candidates:
        if fmt.detect(arrays):
            return name
    raise MotionFileError(f"{path}: keys {sorted(arrays)} match no known layout "
                          f"({', '.join(f'{n}: {f.signature}' for n, f in candidates)})")


SHIPPED_MOTIONS = {"default": "default_horse_punch_single_leg.npz"}  # names any command accepts as a motion path


def resolve_motion_path(path: str | Path) -> Path:
    """``path`` as a file: a shipped motion's name (``default``: kfa's default motion) becomes that
    file inside the installed package; anything else is a path (``~`` expanded; relative paths are
    read against the working directory)."""
    text = str(path)
    if text in SHIPPED_MOTIONS:
        return Path(__file__).resolve().parent.parent / "assets" / "motions" / SHIPPED_MOTIONS[text]
    return Path(text).expanduser()


def load_motion(path: str | Path, robot=None, fmt: str = "auto", fps: float | None = None) -> Motion:
    """Load a motion file (or a shipped motion by name, see :func:`resolve_motion_path`); with
    ``robot``, joints are reordered to the robot's joint order and the quaternion convention is
    checked by forward kinematics. ``fps`` resamples."""
    path = resolve_motion_path(path)
    if not path.exists():
        raise MotionFileError(f"{missing_file(path, 'motion file')}; kfa's shipped motions by name: "
                              f"{sorted(SHIPPED_MOTIONS)} (e.g. motion.path=default)")
    name = detect_format(path) if fmt == "auto" else fmt
    motion = REGISTRY.get("motion_format", name, key="motion.format").obj.load(path, robot)
    if robot is not None:
        motion = motion.reorder(robot.joint_names)
    if fps is not None:
        motion = motion.resample(fps)
    return motion


def save_motion(motion: Motion, path: str | Path, fmt: str, robot=None) -> None:
    """Write ``motion`` with the ``fmt`` plugin, atomically."""
    path = Path(path)
    plugin = REGISTRY.get("motion_format", fmt, key="format").obj
    atomic_write(path, lambda tmp: plugin.save(motion, tmp, robot))
