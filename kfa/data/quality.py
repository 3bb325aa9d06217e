"""Per-clip quality report: how well a clip sits on the floor, and how much smoothing moved it.

Heights are world z (m), floor z = 0. Support frames are the frames that should touch the floor:
for a clip on its own (``info``), the frames that are not airborne (:mod:`kfa.data.classify`);
for a processed clip, the frames that ``fix-height`` put on the floor. The limits are those that
``process`` guarantees on flat ground (docs/data.md, "Quality"); a clip outside them is flagged.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from kfa.data.classify import ContactParams, airborne_mask, classify_heights
from kfa.motion.ground import GroundHeights, ground_heights
from kfa.motion.kinematics import BodyPoses, BodyStates, body_poses
from kfa.motion.motion import Motion

SUPPORT_LIMIT = 0.005  # m: support frames at most this far above or below the floor
PENETRATION_LIMIT = 0.001  # m: no point of the robot deeper than this below the floor
MOVED_THRESHOLD = 0.01  # m: a frame counts as moved when smoothing shifted some body by more


@dataclass
class ClipQuality:
    """support_error: m, largest |lowest point| over the support frames; penetration: m (≥ 0),
    deepest point below the floor; moved_frames: frames in which smoothing moved some body by more
    than 1 cm (None: not smoothed); label: "Ground" or "Jump"; notes: warnings that are not limit
    violations (e.g. a sloped floor flattened by fix-height)."""

    support_error: float
    penetration: float
    moved_frames: int | None
    label: str
    notes: list[str] = field(default_factory=list)

    def problems(self) -> list[str]:
        """What is outside the limits, one short phrase each (empty: within them)."""
        out = []
        if self.support_error > SUPPORT_LIMIT:
            out.append(f"support frames {1e3 * self.support_error:.1f} mm off the floor (limit {1e3 * SUPPORT_LIMIT:g} mm)")
        if self.penetration > PENETRATION_LIMIT:
            out.append(f"penetrates {1e3 * self.penetration:.1f} mm (limit {1e3 * PENETRATION_LIMIT:g} mm)")
        return out

    def summary(self) -> str:
        moved = "not smoothed" if self.moved_frames is None else f"{self.moved_frames} frame(s) moved > 1 cm by smoothing"
        return (f"{self.label}; support frames within {1e3 * self.support_error:.1f} mm of the floor; "
                f"penetration {1e3 * self.penetration:.1f} mm; {moved}")


def moved_frames(before: BodyStates | BodyPoses, after: BodyStates | BodyPoses,
                 threshold: float = MOVED_THRESHOLD) -> int:
    """Frames in which some body moved by more than ``threshold`` m between two FK results."""
    shift = np.linalg.norm(after.pos[:, 1:] - before.pos[:, 1:], axis=-1).max(axis=1)
    return int(np.sum(shift > threshold))


def clip_quality(heights: GroundHeights, support: np.ndarray, label: str, moved: int | None = None) -> ClipQuality:
    """Quality of a clip from its floor clearances and its (T,) support-frame mask."""
    low = heights.lowest
    err = float(np.abs(low[support]).max()) if support.any() else 0.0
    return ClipQuality(err, float(max(0.0, -low.min())), moved, label)


def standalone_quality(robot, motion: Motion, smoothed: Motion | None = None,
                       contact: ContactParams | None = None) -> ClipQuality:
    """Quality of ``motion`` as it is (support = not airborne); ``smoothed``: a smoothed copy whose
    moved frames are counted."""
    fk = body_poses(robot, motion)
    h = ground_heights(robot, motion, fk)
    label = classify_heights(h, motion.fps, contact).label
    moved = None if smoothed is None else moved_frames(fk, body_poses(robot, smoothed))
    return clip_quality(h, ~airborne_mask(h, motion.fps, contact), label, moved)


def smoothing_quality(robot, before: Motion, after: Motion, support_tol: float = 0.01,
                      contact: ContactParams | None = None) -> ClipQuality:
    """Quality of ``after``, a smoothed ``before``: support frames are those of ``before`` within
    ``support_tol`` m of the floor; moved frames are counted between the two."""
    pb, pa = body_poses(robot, before), body_poses(robot, after)
    return smoothed_quality(ground_heights(robot, before, pb).lowest, ground_heights(robot, after, pa), pb, pa,
                            after.fps, support_tol, contact)


def smoothed_quality(low_before: np.ndarray, heights_after: GroundHeights, before: BodyPoses, after: BodyPoses,
                     fps: float, support_tol: float = 0.01, contact: ContactParams | None = None) -> ClipQuality:
    """:func:`smoothing_quality` from what is already computed: ``low_before`` (T,) lowest
    collision point of the clip before smoothing (m), the floor clearances of the smoothed clip,
    the body poses of both."""
    label = classify_heights(heights_after, fps, contact).label
    return clip_quality(heights_after, low_before <= support_tol, label, moved_frames(before, after))


__all__ = ["SUPPORT_LIMIT", "PENETRATION_LIMIT", "MOVED_THRESHOLD", "ClipQuality", "moved_frames", "clip_quality",
           "standalone_quality", "smoothing_quality", "smoothed_quality"]
