"""Per-frame floor clearances of a clip, computed once by forward kinematics and reused.

Heights are world z (m). Shifting the root by Δz shifts every height here by Δz, so the height
correction never needs to recompute them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from kfa.motion.kinematics import forward_kinematics, lowest_point
from kfa.motion.motion import Motion

GROUND_MODES = ("collision", "bodies")


@dataclass
class GroundHeights:
    """lowest: (T,) lowest point of the collision geometry; feet: (T, F) lowest point of each foot's
    collision geometry (order of ``robot.cfg.feet_bodies``); bodies: (T,) lowest body origin, or
    None when not computed."""

    lowest: np.ndarray
    feet: np.ndarray
    bodies: np.ndarray | None = None

    def shifted(self, dz: np.ndarray) -> "GroundHeights":
        """Heights after adding ``dz`` (T,) to the root height."""
        return GroundHeights(self.lowest + dz, self.feet + dz[:, None],
                             None if self.bodies is None else self.bodies + dz)

    def zmin(self, ground: str) -> np.ndarray:
        """(T,) z_min of Algorithm 1: ``collision`` (lowest collision point) or ``bodies`` (lowest body origin)."""
        if ground == "collision":
            return self.lowest
        if ground == "bodies":
            if self.bodies is None:
                raise ValueError("body-origin heights were not computed (ground_heights(..., bodies=True))")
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


def ground_heights(robot, motion: Motion, bodies: bool = False) -> GroundHeights:
    """Floor clearances of ``motion`` (joints in the robot's order) on ``robot``."""
    feet = foot_geoms(robot)
    feet_z = np.stack([lowest_point(robot, motion, g) for g in feet], axis=1)
    others = np.setdiff1d(robot.collision_geoms, np.concatenate(feet))
    lowest = feet_z.min(axis=1)
    if others.size:
        lowest = np.minimum(lowest, lowest_point(robot, motion, others))
    body_z = forward_kinematics(robot, motion).pos[:, 1:, 2].min(axis=1) if bodies else None
    return GroundHeights(lowest, feet_z, body_z)


__all__ = ["GROUND_MODES", "GroundHeights", "foot_geoms", "ground_heights"]
