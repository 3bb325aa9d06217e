"""Per-frame floor clearances of a clip, computed once by forward kinematics and reused.

Heights are world z (m). Shifting the root by Δz shifts every height here by Δz, so the height
correction never needs to recompute them. Collision geometry follows
:func:`kfa.motion.kinematics.lowest_point` (spheres and capsules exact, other primitives by their
bounding sphere), evaluated for all frames at once from the body poses of one FK pass.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from kfa.motion.kinematics import BodyPoses, BodyStates, body_poses, geom_lowest
from kfa.motion.motion import Motion

GROUND_MODES = ("collision", "bodies")


@dataclass
class GroundHeights:
    """lowest: (T,) lowest point of the collision geometry; feet: (T, F) lowest point of each foot's
    collision geometry (order of ``robot.cfg.feet_bodies``); bodies: (T,) lowest body origin."""

    lowest: np.ndarray
    feet: np.ndarray
    bodies: np.ndarray

    def shifted(self, dz: np.ndarray) -> "GroundHeights":
        """Heights after adding ``dz`` (T,) to the root height."""
        return GroundHeights(self.lowest + dz, self.feet + dz[:, None], self.bodies + dz)

    def zmin(self, ground: str) -> np.ndarray:
        """(T,) z_min of Algorithm 1: ``collision`` (lowest collision point) or ``bodies`` (lowest body origin)."""
        if ground == "collision":
            return self.lowest
        if ground == "bodies":
            return self.bodies
        raise ValueError(f"ground must be one of {GROUND_MODES}, got {ground!r}")


def foot_geoms(robot) -> list[np.ndarray]:
    """Collision geom ids of each body in ``robot.cfg.feet_bodies``."""
    m = robot.model
    geoms = robot.collision_geoms
    out = []
    for name in robot.cfg.feet_bodies:
        ids = geoms[m.geom_bodyid[geoms] == robot.body_id(name)]
        if ids.size == 0:
            raise ValueError(f"robot.feet_bodies: body {name!r} has no collision geometry")
        out.append(ids)
    return out


def ground_heights(robot, motion: Motion, fk: BodyStates | BodyPoses | None = None) -> GroundHeights:
    """Floor clearances of ``motion`` (joints in the robot's order) on ``robot``; ``fk`` reuses
    body poses (or states) of the same motion, else one FK pass computes them."""
    fk = body_poses(robot, motion) if fk is None else fk
    geoms = robot.collision_geoms
    z = geom_lowest(robot, fk.pos, fk.quat, geoms)
    col = {g: i for i, g in enumerate(geoms)}
    feet = np.stack([z[:, [col[g] for g in ids]].min(axis=1) for ids in foot_geoms(robot)], axis=1)
    return GroundHeights(z.min(axis=1), feet, fk.pos[:, 1:, 2].min(axis=1))


__all__ = ["GROUND_MODES", "GroundHeights", "foot_geoms", "geom_lowest", "ground_heights"]
