"""Batched MuJoCo simulation: N copies of the robot stepped by ``mujoco.rollout`` in native threads.

The physics state of every environment lives in one (N, nstate) array; one control step runs
``decimation`` physics steps with a constant PD target and returns the sensor readings of the last
one. Sensors (added here, per tracked body: framepos, framequat, framelinvel, frameangvel; per
collision body: net contact force; the whole-robot centre of mass) give every body state without Python forward kinematics.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from mujoco import rollout

from kfa.errors import ConfigError
from kfa.geometry import quat_apply_inv
from kfa.robot import set_pd_gains

STATE_SPEC = mujoco.mjtState.mjSTATE_FULLPHYSICS
CONTROL_SPEC = mujoco.mjtState.mjSTATE_CTRL  # rollout's default: the PD targets alone
FLOAT32_MAX = float(np.finfo(np.float32).max)  # larger sensor values would be inf as observations


@dataclass
class SensorLayout:
    """Columns of sensordata: joint states (J), body states (B tracked bodies) and contact forces
    (C bodies). All readings of one step describe the same instant (see :class:`BatchedSim`)."""

    snapshot = False  # fixed once built: not part of an env's resumable state (kfa.env.snapshot)

    joint_pos: np.ndarray  # (J,) column indices, robot joint order
    joint_vel: np.ndarray  # (J,)
    pos: np.ndarray  # (B, 3) column indices
    quat: np.ndarray  # (B, 4)
    lin_vel: np.ndarray  # (B, 3)
    ang_vel: np.ndarray  # (B, 3)
    contact: np.ndarray  # (C, 3) net contact force, world frame
    contact_bodies: list[str]
    com: np.ndarray  # (3,) whole-robot centre of mass (subtree of the root body), world frame


def body_id(model: mujoco.MjModel, name: str) -> int:
    """Body id of ``name`` in a simulated model (one-line ConfigError naming the known bodies)."""
    bid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, str(name))
    if bid < 0:
        names = [model.body(i).name for i in range(1, model.nbody)]
        raise ConfigError(f"body {name!r} is not in the robot model; bodies: {names}")
    return int(bid)


def contact_bodies(model: mujoco.MjModel, floor_geom: str) -> list[str]:
    """Bodies that own at least one collision geom (the floor excluded)."""
    floor = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, floor_geom)
    out = []
    for g in range(model.ngeom):
        if g == floor or not (model.geom_contype[g] or model.geom_conaffinity[g]):
            continue
        name = model.body(model.geom_bodyid[g]).name
        if name not in out:
            out.append(name)
    return out


def build_sim_model(robot, timestep: float) -> tuple[mujoco.MjModel, SensorLayout]:
    """Compile the robot with kfa's sensors and the configured gains."""
    spec = robot.spec.copy() if hasattr(robot.spec, "copy") else mujoco.MjSpec.from_file(str(robot.mjcf_path))
    S = mujoco.mjtSensor
    xbody = mujoco.mjtObj.mjOBJ_XBODY
    for j in robot.joint_names:
        spec.add_sensor(name=f"kfa_jointpos_{j}", type=S.mjSENS_JOINTPOS, objtype=mujoco.mjtObj.mjOBJ_JOINT, objname=j)
        spec.add_sensor(name=f"kfa_jointvel_{j}", type=S.mjSENS_JOINTVEL, objtype=mujoco.mjtObj.mjOBJ_JOINT, objname=j)
    for b in robot.cfg.tracked_bodies:
        for kind, t in (("pos", S.mjSENS_FRAMEPOS), ("quat", S.mjSENS_FRAMEQUAT),
                        ("linvel", S.mjSENS_FRAMELINVEL), ("angvel", S.mjSENS_FRAMEANGVEL)):
            spec.add_sensor(name=f"kfa_{kind}_{b}", type=t, objtype=xbody, objname=b)
    cbodies = contact_bodies(robot.model, robot.cfg.floor_geom)
    for b in cbodies:
        # intprm: data = force (bit 1), reduce = netforce (3), num = 1
        spec.add_sensor(name=f"kfa_contact_{b}", type=S.mjSENS_CONTACT, objtype=mujoco.mjtObj.mjOBJ_BODY,
                        objname=b, intprm=[1 << 1, 3, 1])
    spec.add_sensor(name="kfa_com", type=S.mjSENS_SUBTREECOM, objtype=mujoco.mjtObj.mjOBJ_BODY,
                    objname=robot.cfg.root_body)
    model = spec.compile()
    model.opt.timestep = timestep
    # a diverging simulation must surface as NaN so the environment can reset it and count it,
    # instead of MuJoCo silently resetting it to the model's qpos0
    model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_AUTORESET
    model.dof_armature[:] = robot.model.dof_armature
    set_pd_gains(model, robot.kp, robot.kd, robot.effort)

    def cols(prefix: str, names: list[str], width: int) -> np.ndarray:
        out = []
        for n in names:
            sid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SENSOR, f"kfa_{prefix}_{n}" if n else f"kfa_{prefix}")
            adr = model.sensor_adr[sid]
            assert model.sensor_dim[sid] == width, (prefix, n, model.sensor_dim[sid])
            out.append(np.arange(adr, adr + width))
        return np.array(out, dtype=int).reshape(len(names), width)

    tb = list(robot.cfg.tracked_bodies)
    jn = list(robot.joint_names)
    layout = SensorLayout(cols("jointpos", jn, 1)[:, 0], cols("jointvel", jn, 1)[:, 0], cols("pos", tb, 3), cols("quat", tb, 4), cols("linvel", tb, 3), cols("angvel", tb, 3),
                          cols("contact", cbodies, 3), cbodies, cols("com", [""], 3)[0])
    return model, layout


class BatchedSim:
    """N MuJoCo environments; ``step(targets)`` advances each by ``decimation`` physics steps.

    ``mujoco.rollout`` records the sensors of each physics step as ``mj_step`` computes them, i.e.
    before that step's integration: after a control step, ``sensordata`` describes the state at the
    start of its last physics substep (5 ms before ``state``), like a sensor latency of one substep.
    kfa reads every robot quantity (joints and bodies) from ``sensordata`` so each step is one
    consistent snapshot; ``state`` is only fed back to the simulator.

    ``models`` is the per-environment model list that ``rollout`` (and ``set_state``) use: ``model``
    for every environment unless domain randomisation assigns model variants (``set_variants``; see
    ``kfa.env.events``). All variants share ``model``'s sizes.
    """

    def __init__(self, model: mujoco.MjModel, num_envs: int, decimation: int, nthread: int) -> None:
        self.model = model
        self.num_envs = num_envs
        self.decimation = decimation
        self.nthread = max(1, nthread)
        self.datas = [mujoco.MjData(model) for _ in range(self.nthread)]
        self.scratch = mujoco.MjData(model)
        self.nstate = mujoco.mj_stateSize(model, STATE_SPEC)
        self.qpos_slice = slice(1, 1 + model.nq)
        self.qvel_slice = slice(1 + model.nq, 1 + model.nq + model.nv)
        self.state = np.zeros((num_envs, self.nstate))
        self.sensordata = np.zeros((num_envs, model.nsensordata))
        self._ctrl = np.zeros((num_envs, decimation, model.nu))
        self._state_out = np.zeros((num_envs, decimation, self.nstate))
        self._sens_out = np.zeros((num_envs, decimation, model.nsensordata))
        self._pool = rollout.Rollout(nthread=self.nthread) if self.nthread > 1 else None
        self._xfrc: np.ndarray | None = None  # (N, decimation, nu + 6·nbody) controls with body forces, once used
        self.models: list[mujoco.MjModel] = [model] * num_envs
        free = np.flatnonzero(model.jnt_type == mujoco.mjtJoint.mjJNT_FREE)
        self.root_qpos_adr = int(model.jnt_qposadr[free[0]]) if len(free) else None
        self.root_dof_adr = int(model.jnt_dofadr[free[0]]) if len(free) else None

    xp = np  # the array namespace of qpos, qvel and sensordata
    backend = "mujoco"
    snapshot_skip = ("_ctrl", "_state_out", "_sens_out")  # rollout buffers, rewritten whole at every step

    def to_device(self, a: np.ndarray) -> np.ndarray:
        """Host arrays stay numpy on this backend."""
        return a

    def diverged(self, qvel_limit: float) -> np.ndarray:
        """(N,) bool: a non-finite physics state, |qvel| above ``qvel_limit`` (rad/s, m/s), or a
        sensor value that is non-finite or too large for float32 (observations are float32)."""
        return (~np.isfinite(self.state).all(axis=1) | (np.abs(self.qvel) > qvel_limit).any(axis=1)
                | ~(np.abs(self.sensordata) <= FLOAT32_MAX).all(axis=1))

    def sanitize(self, mask: np.ndarray) -> None:
        """Replace non-finite values of the environments in ``mask`` by 0 (state and sensors), and
        sensor values too large for float32 as well."""
        self.state[mask] = np.nan_to_num(self.state[mask], nan=0.0, posinf=0.0, neginf=0.0)
        sensors = self.sensordata[mask]
        self.sensordata[mask] = np.where(np.abs(sensors) <= FLOAT32_MAX, sensors, 0.0)

    def close(self) -> None:
        if self._pool is not None:
            self._pool.close()
            self._pool = None

    @property
    def qpos(self) -> np.ndarray:
        return self.state[:, self.qpos_slice]

    @property
    def qvel(self) -> np.ndarray:
        return self.state[:, self.qvel_slice]

    def use_pool(self, pool) -> None:
        """Domain randomisation's model variants (``kfa.env.events.ModelPool``, realised as MjModels)."""

    def set_variants(self, env_ids: np.ndarray, variants: np.ndarray, pool) -> None:
        """Step ``env_ids`` with the pool's model variants ``variants`` (one each) from now on."""
        for i, k in zip(env_ids, variants):  # resets only: a few environments per step
            self.models[i] = pool.models[k]

    def add_root_velocity(self, env_ids: np.ndarray, lin_vel_w: np.ndarray, ang_vel_w: np.ndarray | None = None) -> None:
        """Add (n, 3) linear and optionally (n, 3) angular velocity, both world frame (m/s, rad/s), to
        the root (free joint) velocity of ``env_ids``: MuJoCo's free-joint qvel holds the linear part
        in the world frame and the angular part in the root body frame, so the angular part is rotated
        by the root orientation's inverse. Positions and the other joints are untouched."""
        if self.root_dof_adr is None:
            raise ValueError("the model has no free joint: no root velocity to push")
        v = self.root_dof_adr
        qv = self.state[:, self.qvel_slice]  # a view: writes go to the state
        qv[env_ids, v:v + 3] += lin_vel_w
        if ang_vel_w is not None:
            a = self.root_qpos_adr + 3
            quat = self.state[env_ids, self.qpos_slice][:, a:a + 4]
            qv[env_ids, v + 3:v + 6] += quat_apply_inv(quat / np.linalg.norm(quat, axis=-1, keepdims=True), ang_vel_w)

    def set_body_forces(self, body_ids: np.ndarray, force_w: np.ndarray) -> None:
        """Hold (N, nb, 3) world-frame forces (N) at the centres of mass of ``body_ids`` (MuJoCo's
        ``xfrc_applied``) during every following control step, until set again. Before the first
        call, steps pass the PD targets alone (the same physics as without this method)."""
        m = self.model
        if self._xfrc is None:
            self._xfrc = np.zeros((self.num_envs, self.decimation, m.nu + 6 * m.nbody))
        xf = self._xfrc[:, :, m.nu:].reshape(self.num_envs, self.decimation, m.nbody, 6)
        xf[...] = 0.0
        xf[:, :, body_ids, :3] = np.asarray(force_w)[:, None]

    def step(self, targets: np.ndarray) -> None:
        """Hold PD targets (N, nu) for ``decimation`` physics steps in every environment."""
        if self._xfrc is None:
            control, spec = self._ctrl, CONTROL_SPEC
            control[:] = targets[:, None, :]
        else:
            control, spec = self._xfrc, CONTROL_SPEC | mujoco.mjtState.mjSTATE_XFRC_APPLIED
            control[:, :, :self.model.nu] = targets[:, None, :]
        if self._pool is not None:
            self._pool.rollout(self.models, self.datas, self.state, control, control_spec=spec,
                               nstep=self.decimation, state=self._state_out, sensordata=self._sens_out,
                               skip_checks=True)
        else:
            rollout.rollout(self.models, self.datas[0], self.state, control, control_spec=spec,
                            nstep=self.decimation, state=self._state_out, sensordata=self._sens_out,
                            skip_checks=True)
        self.state[:] = self._state_out[:, -1]
        self.sensordata[:] = self._sens_out[:, -1]

    def set_state(self, env_ids: np.ndarray, qpos: np.ndarray, qvel: np.ndarray) -> None:
        """Overwrite the physics state of ``env_ids`` and recompute their sensors (mj_forward)."""
        d = self.scratch
        for k, i in enumerate(env_ids):  # resets only: a few environments per step
            m = self.models[i]
            mujoco.mj_resetData(m, d)
            d.qpos[:] = qpos[k]
            d.qvel[:] = qvel[k]
            mujoco.mj_forward(m, d)
            mujoco.mj_getState(m, d, self.state[i], STATE_SPEC)
            self.sensordata[i] = d.sensordata
