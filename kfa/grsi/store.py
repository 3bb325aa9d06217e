"""The GRSI state file (.npz): writing it atomically, and loading it with validation.

Keys (M states, nq = 7 + J):
  qpos (M, nq) float64      root xyz (m; xy = 0, the consumer places it), root quaternion wxyz,
                            joints (rad) in the robot's joint order
  joint_names (J,) str      the robot's joint order
  source (M,) int8          0 = pure drop, 1 = recombined (SOURCE_NAMES)
  provenance () str         JSON: generator version, kfa and MuJoCo versions, model hash, every
                            parameter, seed, counts dropped per reason
optional, written by kfa.grsi generate:
  parent (M, 2) int64       recombined: rows of the (orientation, joints) drops; drops: -1
  friction (M,) float64     floor friction of the last simulation of the state
  settle_time (M,) float64  s simulated (drop: until settled; recombined: the re-settle)
  final_speed (M, 3)        largest joint speed (rad/s), root linear (m/s) and angular (rad/s)
                            speed over the last checked chunk
  sink (M,) float64         m the lowest point sat below the floor before re-grounding
  start (M,) int8           drops: kind of start, 0 = uniform orientation, 1 = standing pose
                            dropped from a height (START_NAMES); recombined: -1
  rest_motion (M, 2)        rest check: largest joint displacement (rad) and body-origin
                            displacement (m) after rest_check_time s released at rest
"""

from __future__ import annotations

import hashlib
import json
import zipfile
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from kfa.errors import KfaError
from kfa.files import atomic_write
from kfa.grsi.poses import inspect_poses

FORMAT = "kfa.grsi/1"
GENERATOR = 2  # 2: every state settled (recombined ones re-settled until settled) and rest-checked
SOURCE_NAMES = ("drop", "recombined")
REQUIRED = ("qpos", "joint_names", "source", "provenance")
OPTIONAL = ("parent", "friction", "settle_time", "final_speed", "sink", "start", "rest_motion")
LIMIT_TOL = 1e-3  # rad a stored joint may exceed its limit
FLOOR_TOL = 1e-3  # m the lowest collision point may sit below the floor
QUAT_TOL = 1e-3  # |‖q‖ − 1| of the root quaternion


class GrsiFileError(KfaError):
    """A GRSI state file is missing, unreadable or inconsistent with the robot."""


@dataclass
class GrsiStates:
    """Validated fallen states: qpos (M, nq) world frame (root xy = 0), source (M,) (0 = drop,
    1 = recombined), provenance (the file's JSON as a dict), path, extra (the optional arrays)."""

    snapshot = False  # fixed once built: not part of an env's resumable state (kfa.env.snapshot)

    qpos: np.ndarray
    source: np.ndarray
    provenance: dict[str, Any]
    path: Path
    extra: dict[str, np.ndarray] = field(default_factory=dict)

    @property
    def num_states(self) -> int:
        return len(self.qpos)


def save_states(path: str | Path, robot, arrays: dict[str, np.ndarray], provenance: dict[str, Any]) -> Path:
    """Write ``arrays`` (qpos, source and any optional keys) with the robot's joint names and the
    provenance as one .npz, atomically (temp file, then rename)."""
    path = Path(path)
    payload = {k: np.asarray(v) for k, v in arrays.items()}
    payload["joint_names"] = np.array(robot.joint_names)
    payload["provenance"] = np.array(json.dumps(provenance, sort_keys=True))

    def write(tmp: Path) -> None:
        with open(tmp, "wb") as f:
            np.savez(f, **payload)

    atomic_write(path, write)
    return path


def states_sha256(path: str | Path) -> str:
    """SHA-256 of a state file's arrays (every key but ``provenance``: name, dtype, shape, bytes),
    so a file regenerated elsewhere from the same parameters, whose provenance records another
    commit and generation time, has the same digest when its states are the same."""
    path = Path(path)
    z = _read(path)
    h = hashlib.sha256()
    for key in sorted(k for k in z if k != "provenance"):
        a = np.ascontiguousarray(z[key])
        h.update(f"{key}|{a.dtype.str}|{a.shape}|".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def _fail(path: Path, msg: str) -> GrsiFileError:
    return GrsiFileError(f"{path}: {msg}")


def _read(path: Path) -> dict[str, np.ndarray]:
    if not path.is_file():
        where = "" if Path(path).is_absolute() else f", relative to the working directory {Path.cwd()}"
        raise _fail(path, f"no such GRSI state file (expected an .npz written by `python -m kfa.grsi generate`{where})")
    expected = "expected a state file from `python -m kfa.grsi generate`"
    if not zipfile.is_zipfile(path):
        raise _fail(path, f"not a readable .npz file (not a zip archive); {expected}")
    try:
        with np.load(path, allow_pickle=False) as z:
            return {k: z[k] for k in z.files}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile, zlib.error) as exc:
        reason = "holds Python objects, expected numeric arrays" if "pickle" in str(exc) else f"corrupt: {type(exc).__name__}"
        raise _fail(path, f"not a readable .npz file ({reason}); {expected}") from None


def load_states(path: str | Path, robot) -> GrsiStates:
    """Load and validate a GRSI state file for ``robot``: the keys :data:`REQUIRED`, the robot's
    joint names in its order, finite values, unit root quaternions, joints within their limits
    (± LIMIT_TOL rad) and no collision point below the floor (FLOOR_TOL m). Any failure raises
    :class:`GrsiFileError` with one line naming the file and what was expected."""
    path = Path(path)
    z = _read(path)
    missing = [k for k in REQUIRED if k not in z]
    if missing:
        raise _fail(path, f"not a GRSI state file: missing {missing} (expected keys {list(REQUIRED)}, "
                          f"found {sorted(z)})")
    names = [str(n) for n in np.atleast_1d(z["joint_names"])]
    if names != list(robot.joint_names):
        diff = next((i for i, (a, b) in enumerate(zip(names, robot.joint_names)) if a != b),
                    min(len(names), robot.num_joints))
        got = names[diff] if diff < len(names) else "<none>"
        want = robot.joint_names[diff] if diff < robot.num_joints else "<none>"
        raise _fail(path, f"joint_names differ from robot {robot.cfg.name!r} ({len(names)} vs {robot.num_joints} "
                          f"joints; first difference at {diff}: {got!r}, expected {want!r})")
    qpos = z["qpos"]
    nq = robot.model.nq
    if qpos.ndim != 2 or qpos.shape[1] != nq or len(qpos) == 0 or not np.issubdtype(qpos.dtype, np.floating):
        raise _fail(path, f"qpos must be a non-empty float array (M, {nq}), got {qpos.dtype} {qpos.shape}")
    source = z["source"]
    if source.shape != (len(qpos),) or not np.isin(source, np.arange(len(SOURCE_NAMES))).all():
        raise _fail(path, f"source must be ({len(qpos)},) with values in {{0 = drop, 1 = recombined}}, "
                          f"got {source.dtype} {source.shape}")
    bad = ~np.isfinite(qpos).all(axis=1)
    if bad.any():
        raise _fail(path, f"{int(bad.sum())} state(s) have non-finite qpos (first: row {int(np.argmax(bad))})")
    norm_err = np.abs(np.linalg.norm(qpos[:, 3:7], axis=1) - 1.0)
    if norm_err.max() > QUAT_TOL:
        raise _fail(path, f"root quaternion of row {int(norm_err.argmax())} is not unit (|‖q‖ − 1| = "
                          f"{norm_err.max():.3g} > {QUAT_TOL})")
    j = qpos[:, robot.qpos_adr]
    lo, hi = robot.joint_range[:, 0], robot.joint_range[:, 1]
    excess = np.maximum(lo - j, j - hi)
    if excess.max() > LIMIT_TOL:
        r, c = np.unravel_index(int(excess.argmax()), excess.shape)
        raise _fail(path, f"row {r}: {robot.joint_names[c]} = {j[r, c]:.4f} rad is outside its limits "
                          f"[{lo[c]:.4f}, {hi[c]:.4f}] (tolerance {LIMIT_TOL} rad)")
    lowest = inspect_poses(robot, qpos).lowest
    if lowest.min() < -FLOOR_TOL:
        r = int(lowest.argmin())
        raise _fail(path, f"row {r} penetrates the floor: lowest collision point at {lowest[r]:.4f} m "
                          f"(expected >= -{FLOOR_TOL} m)")
    try:
        prov = json.loads(str(z["provenance"]))
    except json.JSONDecodeError as exc:
        raise _fail(path, f"provenance is not JSON ({exc.msg})") from None
    if not isinstance(prov, dict):
        raise _fail(path, "provenance must be a JSON object")
    extra = {k: z[k] for k in OPTIONAL if k in z and len(z[k]) == len(qpos)}
    return GrsiStates(qpos=qpos.astype(np.float64), source=source.astype(np.int8), provenance=prov, path=path,
                      extra=extra)
