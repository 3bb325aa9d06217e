"""The robot: kfa's G1 MJCF, with gains, armature, effort limits and default pose from config.

Frames: MuJoCo world (z up). Joint order = the model's actuator order (the G1 convention);
everything outside kfa is mapped by joint name.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from functools import cached_property
from importlib import resources
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
from omegaconf import OmegaConf

from kfa.errors import ConfigError
from kfa.ranges import check_ranges, ranged

ASSETS = Path(__file__).resolve().parent / "assets"


@dataclass
class ActuatorGroup:
    """PD gains for joints whose names match any of ``joints`` (regular expressions)."""

    joints: list[str]
    kp: float = ranged(ge=0, unit="N·m/rad")
    kd: float = ranged(ge=0, unit="N·m·s/rad")
    armature: float = ranged(ge=0, unit="kg·m²")
    effort: float = ranged(gt=0, unit="N·m")


@dataclass
class RobotConfig:
    name: str = "g1_29dof"
    mjcf: str | None = None  # None: the MJCF shipped in kfa/assets/robots/g1/
    root_body: str = "pelvis"
    anchor_body: str = "torso_link"
    default_root_height: float = ranged(0.76, gt=0, unit="m")
    default_joint_pos: dict[str, float] = ranged(factory=dict, ge=-math.pi, le=math.pi, unit="rad")  # regex → angle
    actuators: dict[str, ActuatorGroup] = field(default_factory=dict)
    tracked_bodies: list[str] = field(default_factory=list)
    feet_bodies: list[str] = field(default_factory=list)
    hand_bodies: list[str] = field(default_factory=list)
    shoulder_bodies: list[str] = field(default_factory=list)
    floor_geom: str = "floor"


def _match_all(patterns: dict[str, Any] | list[str], names: list[str], key: str) -> dict[str, Any]:
    """Map each name to the value of the first pattern that fully matches it."""
    out: dict[str, Any] = {}
    items = patterns.items() if isinstance(patterns, dict) else ((p, p) for p in patterns)
    for pat, val in items:
        rx = re.compile(pat)
        hits = [n for n in names if rx.fullmatch(n)]
        if not hits:
            raise ConfigError(f"{key}: pattern {pat!r} matches no name of the robot")
        for n in hits:
            out.setdefault(n, val)
    return out


class Robot:
    """Compiled robot model plus name ↔ index maps. Build once, share everywhere."""

    snapshot = False  # fixed once built: not part of an env's resumable state (kfa.env.snapshot)

    def __init__(self, cfg: RobotConfig) -> None:
        self.cfg = cfg
        self.mjcf_path = Path(cfg.mjcf) if cfg.mjcf else ASSETS / "robots" / "g1" / "g1_29dof.xml"
        if not self.mjcf_path.is_file():
            raise ConfigError(f"robot.mjcf: no such file {self.mjcf_path}")
        self.spec = mujoco.MjSpec.from_file(str(self.mjcf_path))
        self.model = self.spec.compile()
        m = self.model
        self.joint_names: list[str] = [m.actuator(i).name for i in range(m.nu)]
        self.joint_ids = np.array([m.actuator_trnid[i, 0] for i in range(m.nu)])
        self.qpos_adr = m.jnt_qposadr[self.joint_ids]
        self.qvel_adr = m.jnt_dofadr[self.joint_ids]
        self.num_joints = m.nu
        self.body_names: list[str] = [m.body(i).name for i in range(m.nbody)]
        self._apply_gains()
        self.default_joint_pos = self._default_pose()
        for key in ("tracked_bodies", "feet_bodies", "hand_bodies", "shoulder_bodies"):
            for b in getattr(cfg, key):
                self.body_id(b, f"robot.{key}")
        self.body_id(cfg.anchor_body, "robot.anchor_body")
        self.body_id(cfg.root_body, "robot.root_body")

    # -- configuration -------------------------------------------------------------------------
    def _apply_gains(self) -> None:
        m = self.model
        groups = {n: g for name, g in self.cfg.actuators.items() for n in [name]}
        per_joint: dict[str, ActuatorGroup] = {}
        for name, g in groups.items():
            g = g if isinstance(g, ActuatorGroup) else ActuatorGroup(**g)
            for j, grp in _match_all({p: g for p in g.joints}, self.joint_names, f"robot.actuators.{name}.joints").items():
                per_joint.setdefault(j, grp)
        missing = [j for j in self.joint_names if j not in per_joint]
        if self.cfg.actuators and missing:
            raise ConfigError(f"robot.actuators: no gains for joints {missing}")
        kp = np.array([per_joint[j].kp for j in self.joint_names]) if per_joint else m.actuator_gainprm[:, 0].copy()
        kd = np.array([per_joint[j].kd for j in self.joint_names]) if per_joint else -m.actuator_biasprm[:, 2].copy()
        effort = np.array([per_joint[j].effort for j in self.joint_names]) if per_joint else m.actuator_forcerange[:, 1].copy()
        if per_joint:
            m.dof_armature[self.qvel_adr] = [per_joint[j].armature for j in self.joint_names]
        self.kp, self.kd, self.effort = kp, kd, effort
        set_pd_gains(m, kp, kd, effort)
        self.armature = m.dof_armature[self.qvel_adr].copy()

    def _default_pose(self) -> np.ndarray:
        q = np.zeros(self.num_joints)
        vals = _match_all(dict(self.cfg.default_joint_pos), self.joint_names, "robot.default_joint_pos")
        for j, v in vals.items():
            q[self.joint_names.index(j)] = float(v)
        return q

    # -- lookups ------------------------------------------------------------------------------
    def body_id(self, name: str, key: str = "body") -> int:
        try:
            return self.body_names.index(name)
        except ValueError:
            raise ConfigError(f"{key}: the robot has no body {name!r}") from None

    def body_ids(self, names: list[str], key: str = "bodies") -> np.ndarray:
        return np.array([self.body_id(n, key) for n in names], dtype=int)

    def joint_index(self, names: list[str], key: str = "joints") -> np.ndarray:
        """Indices into the robot's joint order for names (regular expressions allowed)."""
        return match_joints(self.joint_names, names, key)

    @cached_property
    def joint_range(self) -> np.ndarray:
        """(J, 2) lower/upper joint limits (rad)."""
        return self.model.jnt_range[self.joint_ids].copy()

    @cached_property
    def joint_reach(self) -> np.ndarray:
        """(J,) distance (rad) from each joint's default position to its farthest limit."""
        lo, hi = self.joint_range[:, 0], self.joint_range[:, 1]
        return np.maximum(np.abs(lo - self.default_joint_pos), np.abs(hi - self.default_joint_pos))

    @cached_property
    def collision_geoms(self) -> np.ndarray:
        """Ids of geoms that can collide (contype or conaffinity set), the floor excluded."""
        m = self.model
        floor = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, self.cfg.floor_geom)
        ids = [g for g in range(m.ngeom) if (m.geom_contype[g] or m.geom_conaffinity[g]) and g != floor]
        return np.array(ids, dtype=int)

    def default_qpos(self) -> np.ndarray:
        q = np.zeros(self.model.nq)
        q[2] = self.cfg.default_root_height
        q[3] = 1.0
        q[self.qpos_adr] = self.default_joint_pos
        return q


def match_joints(joint_names, patterns, key: str = "joints") -> np.ndarray:
    """Sorted indices of the joints whose names fully match any of the regular expressions."""
    out: list[int] = []
    for pat in patterns:
        rx = re.compile(pat)
        hits = [i for i, n in enumerate(joint_names) if rx.fullmatch(n)]
        if not hits:
            raise ConfigError(f"{key}: pattern {pat!r} matches no joint of the robot")
        out += [h for h in hits if h not in out]
    return np.array(sorted(out), dtype=int)


def set_pd_gains(m: mujoco.MjModel, kp: np.ndarray, kd: np.ndarray, effort: np.ndarray) -> None:
    """Make every actuator a PD servo: τ = clip(kp·(target − q) − kd·q̇, ±effort)."""
    m.actuator_gaintype[:] = mujoco.mjtGain.mjGAIN_FIXED
    m.actuator_biastype[:] = mujoco.mjtBias.mjBIAS_AFFINE
    m.actuator_gainprm[:, :] = 0.0
    m.actuator_biasprm[:, :] = 0.0
    m.actuator_gainprm[:, 0] = kp
    m.actuator_biasprm[:, 1] = -kp
    m.actuator_biasprm[:, 2] = -kd
    m.actuator_forcelimited[:] = 1
    m.actuator_forcerange[:, 0] = -effort
    m.actuator_forcerange[:, 1] = effort
    m.actuator_ctrllimited[:] = 0


def robot_config(cfg: Any) -> RobotConfig:
    """A checked RobotConfig (declared ranges of gains and poses) from a config node or a dict."""
    d = OmegaConf.to_container(cfg, resolve=True) if not isinstance(cfg, dict) else dict(cfg)
    try:
        d["actuators"] = {k: ActuatorGroup(**v) for k, v in (d.get("actuators") or {}).items()}
        rc = RobotConfig(**d)
    except TypeError as exc:
        raise ConfigError(f"robot: {exc}") from None
    check_ranges(rc, "robot")
    return rc


def robot_from_config(cfg: Any) -> Robot:
    """Build a Robot from a checked RobotConfig, a Hydra/OmegaConf node or a plain dict."""
    return Robot(cfg if isinstance(cfg, RobotConfig) else robot_config(cfg))


def default_robot(name: str = "g1_29dof") -> Robot:
    """The robot as configured by ``conf/robot/<name>.yaml`` (for tools that run outside Hydra)."""
    path = Path(str(resources.files("kfa.conf"))) / "robot" / f"{name}.yaml"
    if not path.is_file():
        raise ConfigError(f"robot: no config {path}")
    return robot_from_config(OmegaConf.load(path))
