"""Start poses of the drops (world frame z up, floor at z = 0): uniform orientation with random
joints lifted just clear of the floor, or the standing pose dropped from a random height."""

from __future__ import annotations

from typing import Callable

import numpy as np

from kfa.errors import KfaError
from kfa.geometry import axis_angle_to_quat, quat_mul
from kfa.grsi.params import GrsiParams
from kfa.grsi.poses import inspect_poses

START_NAMES = ("so3", "standing")  # kinds of drop start, the values of a state file's ``start``
SO3, STANDING = 0, 1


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


def standing_joints(robot, p: GrsiParams, rng: np.random.Generator, n: int) -> np.ndarray:
    """(n, J) rad: the default pose + U[−standing_joint_noise, standing_joint_noise], clipped into
    the joint limits."""
    noise = rng.uniform(-p.standing_joint_noise, p.standing_joint_noise, size=(n, robot.num_joints))
    return np.clip(robot.default_joint_pos + noise, robot.joint_range[:, 0], robot.joint_range[:, 1])


def tilted_quats(rng: np.random.Generator, n: int, max_tilt: float) -> np.ndarray:
    """(n, 4) wxyz: yaw uniform in [−π, π), then a tilt of U[0, max_tilt] rad about a uniformly
    drawn horizontal world axis."""
    yaw = rng.uniform(-np.pi, np.pi, n)
    tilt = rng.uniform(0.0, max_tilt, n)
    phi = rng.uniform(-np.pi, np.pi, n)
    zeros = np.zeros(n)
    q_yaw = axis_angle_to_quat(np.stack([zeros, zeros, yaw], axis=1))
    q_tilt = axis_angle_to_quat(tilt[:, None] * np.stack([np.cos(phi), np.sin(phi), zeros], axis=1))
    return quat_mul(q_tilt, q_yaw)


def _draw_clear(robot, p: GrsiParams, q: np.ndarray, z0: np.ndarray, joints: Callable[[int], np.ndarray],
                lift: Callable[[np.ndarray, np.ndarray], np.ndarray]) -> np.ndarray:
    """Fill the joints of ``q`` (n, nq; orientation set) with ``joints(k)`` draws, root z = ``z0``
    shifted by ``lift(rows, lowest)`` m, redrawing rows whose self-contacts penetrate deeper than
    ``start_penetration_tol`` (at most ``max_start_tries`` draws)."""
    todo = np.arange(len(q))
    for _ in range(p.max_start_tries):
        if not len(todo):
            return q
        q[np.ix_(todo, robot.qpos_adr)] = joints(len(todo))
        q[todo, 2] = z0[todo]
        rep = inspect_poses(robot, q[todo])
        q[todo, 2] += lift(todo, rep.lowest)
        todo = todo[rep.self_penetration > p.start_penetration_tol]
    if not len(todo):
        return q
    raise KfaError(f"grsi: no start pose without self-penetration deeper than start_penetration_tol = "
                   f"{p.start_penetration_tol} m in {p.max_start_tries} draws; raise it or default_pose_mix")


def sample_starts(robot, p: GrsiParams, rng: np.random.Generator, n: int) -> np.ndarray:
    """(n, nq) uniform-orientation drop starts: root xy = 0, root z ~ U[root_height_min,
    root_height_max] then lifted until the lowest collision point is at least ``min_clearance``
    above the floor, orientation uniform on SO(3), joints from :func:`random_joints`. A draw whose
    self-contacts penetrate deeper than ``start_penetration_tol`` (uniform joints often put an arm
    through the torso) is redrawn, at most ``max_start_tries`` times."""
    q = np.zeros((n, robot.model.nq))
    z0 = rng.uniform(p.root_height_min, p.root_height_max, size=n)
    q[:, 3:7] = random_quats(rng, n)
    return _draw_clear(robot, p, q, z0, lambda k: random_joints(robot, p, rng, k),
                       lambda rows, lowest: np.maximum(0.0, p.min_clearance - lowest))


def sample_standing_starts(robot, p: GrsiParams, rng: np.random.Generator, n: int) -> np.ndarray:
    """(n, nq) standing drop starts: root xy = 0, orientation from :func:`tilted_quats`, joints from
    :func:`standing_joints`, root z such that the lowest collision point (the soles, unless the
    tilt lifts them) is U[drop_height_min, drop_height_max] above the floor."""
    q = np.zeros((n, robot.model.nq))
    h = rng.uniform(p.drop_height_min, p.drop_height_max, size=n)
    q[:, 3:7] = tilted_quats(rng, n, p.standing_tilt)
    return _draw_clear(robot, p, q, np.zeros(n), lambda k: standing_joints(robot, p, rng, k),
                       lambda rows, lowest: h[rows] - lowest)


def sample_drop_starts(robot, p: GrsiParams, rng_so3: np.random.Generator, rng_standing: np.random.Generator,
                       n: int) -> tuple[np.ndarray, np.ndarray]:
    """(qpos (n, nq), kind (n,) int8 in :data:`START_NAMES`): each start is a standing drop with
    probability ``standing_fraction`` (drawn from ``rng_standing``, which also draws those poses),
    else a uniform-orientation start from ``rng_so3``. With standing_fraction 0 the starts are
    those of :func:`sample_starts` on ``rng_so3``."""
    kind = np.where(rng_standing.random(n) < p.standing_fraction, STANDING, SO3).astype(np.int8)
    q = np.zeros((n, robot.model.nq))
    so3, standing = np.flatnonzero(kind == SO3), np.flatnonzero(kind == STANDING)
    q[so3] = sample_starts(robot, p, rng_so3, len(so3))
    q[standing] = sample_standing_starts(robot, p, rng_standing, len(standing))
    return q, kind
