"""Start poses of the drops: random orientation, random joints, varied heights, above the floor."""

from __future__ import annotations

import numpy as np

from kfa.errors import KfaError
from kfa.grsi.params import GrsiParams
from kfa.grsi.poses import inspect_poses


def random_quats(rng: np.random.Generator, n: int) -> np.ndarray:
    """(n, 4) wxyz quaternions uniform on SO(3) (normalised 4-D Gaussians), w ≥ 0."""
    q = rng.standard_normal((n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    return q * np.where(q[:, :1] < 0, -1.0, 1.0)


def random_joints(robot, p: GrsiParams, rng: np.random.Generator, n: int) -> np.ndarray:
    """(n, J) rad: uniform within the joint limits, mixed toward the default pose by
    ``default_pose_mix`` (q = (1 − w)·u + w·q_default, which stays within the limits)."""
    lo, hi = robot.joint_range[:, 0], robot.joint_range[:, 1]
    u = rng.uniform(lo, hi, size=(n, robot.num_joints))
    w = p.default_pose_mix
    return (1.0 - w) * u + w * robot.default_joint_pos


def sample_starts(robot, p: GrsiParams, rng: np.random.Generator, n: int) -> np.ndarray:
    """(n, nq) drop starts: root xy = 0, root z ~ U[root_height_min, root_height_max] then lifted
    until the lowest collision point is at least ``min_clearance`` above the floor, orientation
    uniform on SO(3), joints from :func:`random_joints`. A draw whose self-contacts penetrate
    deeper than ``start_penetration_tol`` (uniform joints often put an arm through the torso)
    is redrawn, at most ``max_start_tries`` times."""
    q = np.zeros((n, robot.model.nq))
    z0 = rng.uniform(p.root_height_min, p.root_height_max, size=n)
    q[:, 3:7] = random_quats(rng, n)
    todo = np.arange(n)
    for _ in range(p.max_start_tries):
        q[np.ix_(todo, robot.qpos_adr)] = random_joints(robot, p, rng, len(todo))
        q[todo, 2] = z0[todo]
        rep = inspect_poses(robot, q[todo])
        q[todo, 2] += np.maximum(0.0, p.min_clearance - rep.lowest)
        todo = todo[rep.self_penetration > p.start_penetration_tol]
        if not len(todo):
            return q
    raise KfaError(f"grsi: no start pose without self-penetration deeper than start_penetration_tol = "
                   f"{p.start_penetration_tol} m in {p.max_start_tries} draws; raise it or default_pose_mix")
