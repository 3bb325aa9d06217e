"""MuJoCo Warp backend: N worlds of the same compiled model (``kfa.env.sim.build_sim_model``: same
MJCF, PD actuators, sensors and contact settings) stepped by ``mujoco_warp`` on a CUDA device or on
the CPU. The interface is :class:`kfa.env.sim.BatchedSim`'s; ``qpos``, ``qvel`` and ``sensordata``
are float32 torch tensors that share memory with the warp arrays (no host copy per step).

Sensor timing matches the CPU backend: ``mujoco_warp.step`` computes the sensors in its forward
pass before integrating, so after a control step ``sensordata`` describes the start of its last
physics substep, as ``mujoco.rollout`` records it.

Contacts of all worlds share one pool of ``nconmax`` × N contacts; constraints are limited to
``njmax`` per world. A fallen G1 measured on the CPU backend has up to 39 contacts and 185
constraint rows (12 random falls, 2 s each), so the defaults (96, 384) leave twice that. An
overflow is never silent: the step raises :class:`SimOverflowError` naming the setting to raise.
"""

from __future__ import annotations

import contextlib
import copy
import dataclasses

import mujoco
import numpy as np

from kfa.env.sim import FLOAT32_MAX
from kfa.errors import ConfigError, KfaError
from kfa.geometry import quat_apply_inv, quat_normalize

INSTALL_HINT = "pip install -e '.[gpu]' (mujoco-warp), or env.backend=mujoco"


class SimOverflowError(KfaError, RuntimeError):
    """MuJoCo Warp ran out of contact or constraint buffer space."""


def import_warp():
    """(warp, mujoco_warp), or a ConfigError saying what to install."""
    try:
        import warp

        warp.config.log_level = warp.LOG_WARNING  # before mujoco_warp initialises warp: no banner, no module-load lines
        import mujoco_warp
    except ImportError as exc:
        raise ConfigError(f"env.backend=mujoco_warp: {exc.name or 'mujoco_warp'} is not installed; {INSTALL_HINT}") from None
    return warp, mujoco_warp


def warp_device(device: str) -> str:
    """The warp device for kfa's ``env.device`` ("cpu", "cuda", "cuda:1"); ConfigError when CUDA is asked
    for and absent."""
    wp, _ = import_warp()
    if str(device).startswith("cuda"):
        wp.init()
        if wp.get_cuda_device_count() == 0:
            raise ConfigError(f"env.device={device}: MuJoCo Warp finds no CUDA device; use compute=cpu "
                              "(warp on the CPU, slow) or env.backend=mujoco")
        return "cuda:0" if str(device) == "cuda" else str(device)
    if str(device) != "cpu":
        raise ConfigError(f"env.device: expected cpu, cuda or cuda:<n>, got {device!r}")
    return "cpu"


class WarpSim:
    """N MuJoCo Warp worlds; ``step(targets)`` advances each by ``decimation`` physics steps."""

    backend = "mujoco_warp"

    def __init__(self, model: mujoco.MjModel, num_envs: int, decimation: int, device: str = "cpu",
                 nconmax: int = 96, njmax: int = 384) -> None:
        import torch

        self.wp, self.mjw = import_warp()
        import array_api_compat.torch as xp_torch

        self.xp = xp_torch
        if nconmax < 1 or njmax < 1:
            raise ConfigError(f"env.nconmax / env.njmax: must be >= 1, got {nconmax} / {njmax}")
        self.device = warp_device(device)
        self.torch_device = torch.device(self.device)
        self.model = model
        self.num_envs = num_envs
        self.decimation = decimation
        self.nconmax, self.njmax = int(nconmax), int(njmax)
        m = _warp_compatible(model)
        wp, mjw = self.wp, self.mjw
        with self._scope():
            self.m = mjw.put_model(m)
            self.m.opt.warn_overflow = 0  # kfa raises its own error (``_check_overflow``)
            d0 = mujoco.MjData(m)
            mujoco.mj_forward(m, d0)
            self.d = mjw.put_data(m, d0, nworld=num_envs, nconmax=self.nconmax, njmax=self.njmax)
        self.qpos = wp.to_torch(self.d.qpos)  # (N, nq) float32 views of the warp arrays
        self.qvel = wp.to_torch(self.d.qvel)
        self.ctrl = wp.to_torch(self.d.ctrl)
        self.sensordata = wp.to_torch(self.d.sensordata)
        self.xfrc_applied = wp.to_torch(self.d.xfrc_applied)  # (N, nbody, 6): world-frame force, torque
        self._overflow = wp.to_torch(self.d.overflow)
        self._reset_mask = torch.zeros(num_envs, dtype=torch.bool, device=self.torch_device)
        self._reset_wp = wp.from_torch(self._reset_mask)
        free = np.flatnonzero(model.jnt_type == mujoco.mjtJoint.mjJNT_FREE)
        self.root_qpos_adr = int(model.jnt_qposadr[free[0]]) if len(free) else None
        self.root_dof_adr = int(model.jnt_dofadr[free[0]]) if len(free) else None
        self._graph = None
        self._fields: dict = {}  # per-world model fields of domain randomisation (use_pool)
        self._overflow_bits = int(mjw.OverflowType.NEFC | mjw.OverflowType.NJMAX_NNZ | mjw.OverflowType.BROADPHASE
                                  | mjw.OverflowType.NARROWPHASE | mjw.OverflowType.CCD)

    def _scope(self):
        """Warp's device and, on CUDA, torch's current stream: warp kernels and the torch ops that read
        and write the shared arrays (the env's terms, resets) are ordered on one stream."""
        stack = contextlib.ExitStack()
        stack.enter_context(self.wp.ScopedDevice(self.device))
        if self.device.startswith("cuda"):
            import torch

            stack.enter_context(self.wp.ScopedStream(self.wp.stream_from_torch(torch.cuda.current_stream())))
        return stack

    # -- arrays --------------------------------------------------------------------------------
    def to_device(self, a):
        """A host array as a torch tensor on this backend's device (floats as float32)."""
        import torch

        t = torch.as_tensor(np.ascontiguousarray(a) if isinstance(a, np.ndarray) else a, device=self.torch_device)
        return t.to(torch.float32) if t.is_floating_point() else t

    def use_pool(self, pool) -> None:
        """Take domain randomisation's model variants (``kfa.env.events.ModelPool``): every batched
        field the events wrote becomes a per-world model field (``put_model(batch_sizes=...)``), filled
        row by row from the variants at resets (:meth:`set_variants`). A field MuJoCo Warp keeps
        shared by all worlds (e.g. ``geom_priority``) is set once when every variant agrees on it."""
        host = _warp_compatible(self.model)
        spec = {f.name: getattr(f.type, "shape", ()) for f in dataclasses.fields(self.mjw.Model)}
        batched = {}
        for name, arr in pool.fields.items():
            if spec.get(name, ())[:1] == ("*",):
                batched[name] = arr
            elif (arr == arr[:1]).all():
                getattr(host, name)[...] = arr[0]
            else:
                raise ConfigError(f"domain_rand: MuJoCo Warp has one {name} for all worlds, but the model variants "
                                  "differ in it; use env.backend=mujoco for this event")
        with self._scope():
            self.m = self.mjw.put_model(host, batch_sizes={k: self.num_envs for k in batched})
            self.m.opt.warn_overflow = 0
        self._fields = {k: self.wp.to_torch(getattr(self.m, k)) for k in batched}
        self._variants = {k: self.to_device(v).to(self._fields[k].dtype) for k, v in batched.items()}
        self._graph = None  # the captured graph holds the old model's arrays

    def set_variants(self, env_ids, variants, pool) -> None:
        """Worlds ``env_ids`` step with the pool's variants ``variants`` from now on (their rows of
        every batched model field are overwritten on the device)."""
        ids, v = self.to_device(np.asarray(env_ids)), self.to_device(np.asarray(variants))
        for k, view in self._fields.items():
            view[ids] = self._variants[k][v].reshape((len(ids), *view.shape[1:]))

    def close(self) -> None:
        self._graph = None

    # -- stepping ------------------------------------------------------------------------------
    def _substeps(self) -> None:
        for _ in range(self.decimation):
            self.mjw.step(self.m, self.d)

    def step(self, targets) -> None:
        """Hold PD targets (N, nu) for ``decimation`` physics steps in every world. On CUDA the
        substeps run as one captured CUDA graph after the first (compiling) call."""
        self.ctrl.copy_(self.to_device(targets))
        wp = self.wp
        with self._scope():
            if self.device.startswith("cuda"):
                if self._graph is None:
                    self._substeps()  # compiles the kernels outside the capture
                    with wp.ScopedCapture() as cap:
                        self._substeps()
                    self._graph = cap.graph
                else:
                    wp.capture_launch(self._graph)
            else:
                self._substeps()
        self._check_overflow()

    def _check_overflow(self) -> None:
        bad = (self._overflow & self._overflow_bits) != 0
        if bool(bad.any()):
            mjw = self.mjw
            bits = int(self._overflow[bad][0])
            what = []
            if bits & int(mjw.OverflowType.NEFC | mjw.OverflowType.NJMAX_NNZ):
                what.append(f"constraint rows per world exceeded env.njmax={self.njmax}")
            if bits & int(mjw.OverflowType.BROADPHASE | mjw.OverflowType.NARROWPHASE | mjw.OverflowType.CCD):
                what.append(f"contacts exceeded the pool of env.nconmax={self.nconmax} per world")
            raise SimOverflowError(f"MuJoCo Warp buffer overflow in {int(bad.sum())} of {self.num_envs} envs: "
                                   f"{'; '.join(what)}; raise that setting (contacts would be dropped otherwise)")

    def diverged(self, qvel_limit: float):
        """(N,) bool tensor: as :meth:`kfa.env.sim.BatchedSim.diverged` (state, |qvel| and sensors)."""
        import torch

        finite = torch.isfinite(self.qpos).all(dim=1) & torch.isfinite(self.qvel).all(dim=1)
        sensors_ok = (self.sensordata.abs() <= FLOAT32_MAX).all(dim=1)
        return ~finite | (self.qvel.abs() > qvel_limit).any(dim=1) | ~sensors_ok

    def sanitize(self, mask) -> None:
        """Replace non-finite values of the worlds in ``mask`` by 0 (state and sensors), and sensor
        values too large for float32 as well."""
        import torch

        for a in (self.qpos, self.qvel):
            a[mask] = torch.nan_to_num(a[mask], nan=0.0, posinf=0.0, neginf=0.0)
        sensors = self.sensordata[mask]
        self.sensordata[mask] = torch.where(sensors.abs() <= FLOAT32_MAX, sensors, torch.zeros_like(sensors))

    def add_root_velocity(self, env_ids, lin_vel_w, ang_vel_w=None) -> None:
        """As :meth:`kfa.env.sim.BatchedSim.add_root_velocity` (world-frame velocities)."""
        if self.root_dof_adr is None:
            raise ValueError("the model has no free joint: no root velocity to push")
        v = self.root_dof_adr
        ids = self.to_device(np.asarray(env_ids))
        self.qvel[ids, v:v + 3] += self.to_device(lin_vel_w)
        if ang_vel_w is not None:
            a = self.root_qpos_adr + 3
            quat = quat_normalize(self.qpos[ids, a:a + 4])
            self.qvel[ids, v + 3:v + 6] += quat_apply_inv(quat, self.to_device(ang_vel_w))

    def set_body_forces(self, body_ids, force_w) -> None:
        """As :meth:`kfa.env.sim.BatchedSim.set_body_forces`: (N, nb, 3) world-frame forces (N) at
        the centres of mass of ``body_ids``, held until set again."""
        self.xfrc_applied.zero_()
        self.xfrc_applied[:, self.to_device(np.asarray(body_ids, dtype=np.int64)), :3] = self.to_device(force_w)

    def set_state(self, env_ids, qpos, qvel) -> None:
        """Reset the worlds ``env_ids`` (``mujoco_warp.reset_data``: time, warm start, actuator state),
        write their qpos (n, nq) and qvel (n, nv), and recompute their sensors; the other worlds'
        sensors are kept (a forward pass there would move them to the post-step instant)."""
        ids = self.to_device(np.asarray(env_ids, dtype=np.int64))
        if ids.numel() == 0:
            return
        mjw = self.mjw
        self._reset_mask.zero_()
        self._reset_mask[ids] = True
        keep = self.sensordata.clone()
        with self._scope():
            mjw.reset_data(self.m, self.d, reset=self._reset_wp)
            self.qpos[ids] = self.to_device(qpos)
            self.qvel[ids] = self.to_device(qvel)
            mjw.forward(self.m, self.d)
        self.sensordata[~self._reset_mask] = keep[~self._reset_mask]


def _warp_compatible(model: mujoco.MjModel) -> mujoco.MjModel:
    """A copy of ``model`` without the flags MuJoCo Warp rejects. ``mjDSBL_AUTORESET`` only matters to
    CPU MuJoCo: warp never resets a diverged world itself, so NaNs surface to the env either way."""
    m = copy.copy(model)
    m.opt.disableflags &= ~int(mujoco.mjtDisableBit.mjDSBL_AUTORESET)
    return m
