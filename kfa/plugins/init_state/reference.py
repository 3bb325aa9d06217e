"""Initial state = the reference state at t0 plus uniform noise (method.md §4): joints ±0.1 rad
(clipped to the joint range), root position ±(0.05, 0.05, 0.01) m, root roll/pitch/yaw
±(0.1, 0.1, 0.2) rad, root linear velocity ±(0.1, 0.1, 0.05) m/s and angular ±0.1 rad/s (world frame)."""

from dataclasses import dataclass

import numpy as np

from kfa.geometry import quat_apply, quat_apply_inv, quat_from_euler_xyz, quat_mul
from kfa.ranges import ranged
from kfa.registry import register


@dataclass
class Params:
    joint_pos: float = ranged(0.1, ge=0, unit="rad")
    root_pos: list[float] = ranged(factory=lambda: [0.05, 0.05, 0.01], ge=0, unit="m")
    root_rpy: list[float] = ranged(factory=lambda: [0.1, 0.1, 0.2], ge=0, unit="rad")
    root_lin_vel: list[float] = ranged(factory=lambda: [0.1, 0.1, 0.05], ge=0, unit="m/s")
    root_ang_vel: float = ranged(0.1, ge=0, unit="rad/s")
    scale: float = ranged(1.0, ge=0)  # multiplies every range (0: the exact reference state)


@register("init_state", "reference", params=Params)
class ReferenceInitState:
    def __init__(self, params: Params, robot, reference, rng: np.random.Generator) -> None:
        self.p = params
        self.robot = robot
        self.ref = reference
        self.rng = rng

    def sample(self, t0: np.ndarray, noise_scale: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
        """(qpos (n, nq), qvel (n, nv)) for reference frames t0, every range times ``scale`` and
        ``noise_scale`` (the env's: evaluation's ``eval.init_noise_scale``, 0 for exact starts)."""
        p, ref, rob = self.p, self.ref, self.robot
        n = len(t0)
        k = p.scale * float(noise_scale)
        u = lambda r, *shape: self.rng.uniform(-1.0, 1.0, size=(n, *shape)) * np.asarray(r) * k  # noqa: E731
        m = rob.model
        qpos = np.zeros((n, m.nq))
        qvel = np.zeros((n, m.nv))
        qpos[:, 0:3] = ref.root_pos[t0] + u(p.root_pos, 3)
        rpy = u(p.root_rpy, 3)
        qpos[:, 3:7] = quat_mul(quat_from_euler_xyz(rpy[:, 0], rpy[:, 1], rpy[:, 2]), ref.root_quat[t0])
        lo, hi = rob.joint_range[:, 0], rob.joint_range[:, 1]
        qpos[:, rob.qpos_adr] = np.clip(ref.joint_pos[t0] + u(p.joint_pos, rob.num_joints), lo, hi)
        qvel[:, 0:3] = ref.root_lin_vel[t0] + u(p.root_lin_vel, 3)
        # free-joint angular velocity is in the root frame: noise in the world frame, as the linear
        # velocity, then expressed in the (noise-rotated) root frame
        ang_w = quat_apply(ref.root_quat[t0], ref.root_ang_vel_b[t0]) + u(p.root_ang_vel, 3)
        qvel[:, 3:6] = quat_apply_inv(qpos[:, 3:7], ang_w)
        qvel[:, rob.qvel_adr] = ref.joint_vel[t0]
        return qpos, qvel
