"""The G1 motion-tracking environment: N MuJoCo environments, one reference motion, and reward,
termination and observation terms from the registry. Numpy in, numpy out; see
``kfa.plugins.algorithm._rsl_vecenv`` for the rsl-rl adapter.

Per control step: actions → PD targets (default pose + scale·a) → ``decimation`` physics steps →
one shared :class:`TrackingState` → terminations, time-outs, rewards → resets → observations.
Episodes start from the reference or, with probability 1 − ``recovery.p_reference``, from a fallen
state (``kfa.env.recovery``). Domain randomisation (``domain_rand``: events at startup, resets and
intervals; ``kfa.env.events``) is on only where the caller passes it (training environments).

Backends (``env.backend``): ``mujoco`` (CPU MuJoCo through ``mujoco.rollout``; numpy float64
state) or ``mujoco_warp`` (``kfa.env.sim_warp``; the state, terms, rewards and observations stay
torch float32 tensors on ``env.device``). Host-side parts (sampler, init-state sources, episode
statistics) get only the ids of resetting environments and their few values.
"""

from __future__ import annotations

import importlib.util
import logging
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import numpy as np
from omegaconf import OmegaConf

from kfa.env.assist import Assist
from kfa.env.events import EventManager, domain_rand_config
from kfa.env.library_sampler import LibrarySampler
from kfa.env.recovery import RecoveryConfig, StartMix, fallen_source, recovery_checked, recovery_config
from kfa.env.reference import Reference
from kfa.env.sim import BatchedSim, build_sim_model
from kfa.env.sim_warp import WarpSim
from kfa.env.snapshot import Snapshot, capture, restore
from kfa.env.state import TrackingState
from kfa.env.terms import ObservationManager, RewardManager, Term, TerminationManager, build_term_sets
from kfa.errors import ConfigError
from kfa.motion.library import MotionLibrary
from kfa.ranges import ranged
from kfa.registry import REGISTRY, Choice, validate_params
from kfa.xp import to_numpy


@dataclass
class EnvConfig:
    num_envs: int = ranged(64, ge=1)
    physics_dt: float = ranged(0.005, gt=0, le=0.05, unit="s")  # 200 Hz
    decimation: int = ranged(4, ge=1)  # physics steps per control step (50 Hz)
    episode_length_s: float = ranged(10.0, gt=0, unit="s")
    action_scale: Any = ranged(1.0, gt=0)  # float, or {joint regex: scale}
    num_threads: int = ranged(2, ge=1)  # MuJoCo rollout threads
    observation_noise: bool = True  # training only; evaluation never adds noise
    nonfinite_qvel: float = ranged(1.0e3, gt=0)  # |qvel| above this counts as a diverged simulation
    # holosoma's motion command (the authors' 0.2 and 0.95): an episode starts at frame 0 with this
    # probability instead of the sampler's frame; while at frame 0, the reference holds there each
    # training step with the freeze probability (geometric: 19 held steps on average at 0.95)
    start_at_frame_zero_prob: float = ranged(0.0, ge=0, le=1)
    freeze_at_frame_zero_prob: float = ranged(0.0, ge=0, lt=1)
    end_of_motion: str = "timeout"  # timeout: end the episode (bootstrapped); terminate: end it as a failure (holosoma, no bootstrap); restart: the episode goes on at a new frame (tracking: BeyondMimic's re-initialisation at the reference; recovery: the robot stays as it is)
    backend: str = "mujoco"  # mujoco (CPU) | mujoco_warp | auto (mujoco_warp when CUDA and mujoco-warp are there)
    device: str = "cpu"  # mujoco_warp only: cpu | cuda | cuda:<n>
    nconmax: int = ranged(96, ge=1, unit="MuJoCo Warp buffer size per world")  # mujoco_warp only: contacts per world (one pool of nconmax × num_envs)
    njmax: int = ranged(384, ge=1, unit="MuJoCo Warp buffer size per world")  # mujoco_warp only: constraint rows per world

END_OF_MOTION = ("timeout", "restart", "terminate")
BACKENDS = ("mujoco", "mujoco_warp", "auto")


def resolve_backend(env: EnvConfig) -> str:
    """``env.backend`` with ``auto`` decided: mujoco_warp when the device is CUDA, CUDA is present and
    mujoco-warp is installed, mujoco otherwise (logged either way). Bad values raise ConfigError."""
    if env.backend not in BACKENDS:
        raise ConfigError(f"env.backend: expected one of {list(BACKENDS)}, got {env.backend!r}")
    if env.backend != "auto":
        return env.backend
    import torch

    if not str(env.device).startswith("cuda"):
        backend, level, why = "mujoco", logging.INFO, f"env.device={env.device}, so CPU MuJoCo"
    elif not torch.cuda.is_available():
        backend, level, why = "mujoco", logging.INFO, "no CUDA device, so CPU MuJoCo"
    elif importlib.util.find_spec("mujoco_warp") is None:
        backend, level, why = "mujoco", logging.WARNING, ("CUDA is present but mujoco-warp is not installed "
                                                          "(pip install -e '.[gpu]'); simulating on CPU MuJoCo")
    else:
        backend, level, why = "mujoco_warp", logging.INFO, f"MuJoCo Warp on {env.device}"
    if why not in _LOGGED:  # once per process, not once per env
        _LOGGED.add(why)
        logging.getLogger("kfa").log(level, "env.backend=auto: %s", why)
    return backend


_LOGGED: set[str] = set()


def make_sim(env: EnvConfig, model, backend: str):
    """The batched simulator of ``backend`` for ``model``."""
    if backend == "mujoco_warp":
        return WarpSim(model, env.num_envs, env.decimation, env.device, env.nconmax, env.njmax)
    return BatchedSim(model, env.num_envs, env.decimation, env.num_threads)


def reference_of(robot, motion: Any, control_dt: float) -> Reference:
    """The reference an env tracks: ``motion`` itself when it is a built Reference, else built
    from a Motion or a MotionLibrary at the control rate."""
    if isinstance(motion, Reference):
        return motion
    if isinstance(motion, MotionLibrary):
        return Reference.build_library(robot, motion, control_dt)
    return Reference.build(robot, motion, control_dt)


@dataclass
class StepResult:
    obs: dict[str, np.ndarray]
    reward: np.ndarray
    terminated: np.ndarray
    truncated: np.ndarray
    info: dict[str, Any] = field(default_factory=dict)


def _check_inputs(**given: Any) -> None:
    """A one-line TypeError for a config node where :class:`TrackingEnv` takes a checked input."""
    for name, value in given.items():
        if value is None and name in ("assist", "clip_sampler", "domain_rand"):
            continue
        want = {"recovery": RecoveryConfig, "domain_rand": tuple}.get(name, Choice)
        if not isinstance(value, want) or (name == "recovery" and not recovery_checked(value)):
            raise TypeError(f"TrackingEnv: {name} must be checked ({want.__name__}, as a run spec holds it), got "
                            f"{type(value).__name__}; build an env from config nodes with TrackingEnv.from_config")


class TrackingEnv:
    def __init__(self, robot, motion, env: EnvConfig, reward: Sequence[Term], termination: Sequence[Term],
                 observation: Mapping[str, Sequence[Term]], sampler: Choice, init_state: Choice, seed: int = 0,
                 training: bool = True, recovery: RecoveryConfig | None = None, final_obs: bool = False,
                 domain_rand: tuple | None = None, init_noise_scale: float = 1.0, assist: Choice | None = None,
                 clip_sampler: Choice | None = None) -> None:
        """An env from checked inputs, as a run spec holds them (kfa.launch.spec.RunSpec; config
        nodes: :meth:`from_config`): the built ``reward`` and ``termination`` terms and
        ``observation`` groups (kfa.env.terms), the ``sampler``, ``init_state``, ``assist`` and
        ``clip_sampler`` plugins with their parameters (:class:`~kfa.registry.Choice`), ``recovery``
        from :func:`~kfa.env.recovery.recovery_config` (None: tracking only) and ``domain_rand`` as
        ``(DomainRandConfig, terms)`` (None or no terms: no randomisation; ``events`` is None).
        ``init_noise_scale``: multiplies the init-state sources' noise at every automatic reset
        (evaluation's ``eval.init_noise_scale``; 0: exactly on the reference). ``final_obs``: also
        return, in ``step``'s ``info["final_obs"]``, the observation groups before the automatic reset
        (rows of done environments; off-policy learners bootstrap time-outs from them). ``assist``
        applies in training envs only. ``motion``: a Motion, a MotionLibrary (kfa.motion.library;
        episodes draw a clip with ``clip_sampler``, default uniform, then a frame in it with
        ``sampler``) or an already built Reference of this robot at this control rate (shared
        between envs)."""
        recovery = RecoveryConfig() if recovery is None else recovery
        _check_inputs(sampler=sampler, init_state=init_state, assist=assist, clip_sampler=clip_sampler,
                      recovery=recovery, domain_rand=domain_rand)
        self.cfg = env
        self.robot = robot
        self.training = training
        self.final_obs = final_obs
        self.num_envs = env.num_envs
        self.dt = env.physics_dt * env.decimation
        self.ref = reference_of(robot, motion, self.dt)
        self.max_episode_steps = int(round(env.episode_length_s / self.dt))
        rng = np.random.default_rng(seed)
        r_sampler, r_init, r_obs, r_fallen, self._r_start = rng.spawn(5)
        model, self.layout = build_sim_model(robot, env.physics_dt)
        self.backend = resolve_backend(env)
        dr_cfg, dr_terms = domain_rand if domain_rand is not None else (None, [])
        self.sim = make_sim(env, model, self.backend)
        self.xp = self.sim.xp
        dev = self.sim.to_device
        self.action_scale = self._action_scale(env.action_scale)
        self._default_pos, self._scale = dev(robot.default_joint_pos), dev(self.action_scale)
        lay = self.layout
        self._cols = {k: dev(getattr(lay, k)) for k in ("joint_pos", "joint_vel", "pos", "quat", "lin_vel", "ang_vel",
                                                         "contact", "com")}
        self._ref = {k: dev(getattr(self.ref, k)) for k in ("joint_pos", "joint_vel", "body_pos", "body_quat",
                                                              "body_lin_vel", "body_ang_vel")}
        self.rewards = RewardManager(reward, self.num_envs, self.dt, training=training)
        self.terminations = TerminationManager(termination, self.num_envs, self.dt)
        self.observations = ObservationManager(observation, r_obs)
        self.sampler = LibrarySampler(sampler, clip_sampler, self.ref, self.ref.clip_weights, 1.0 / self.dt, r_sampler)
        self._clip_first, self._clip_last = dev(self.ref.clip_start), dev(self.ref.clip_last)
        self._episode_t0 = np.zeros(self.num_envs, dtype=int)  # global start frame of each episode (host)
        plugin, params = init_state
        self.init_state = plugin.obj(params, robot, self.ref, r_init)
        self.init_noise_scale = float(init_noise_scale)
        self.recovery = recovery
        self.fallen = fallen_source(self.recovery, robot, self.ref, r_fallen)
        self.start_mix = StartMix(self.recovery, training)
        if env.end_of_motion not in END_OF_MOTION:
            raise ConfigError(f"env.end_of_motion: expected one of {list(END_OF_MOTION)}, got {env.end_of_motion!r}")
        self.state = self._initial_state()
        self.state.body_index(self.state.shoulder_bodies)  # robot.shoulder_bodies must be tracked
        if self.xp is not np:
            self.state = self.state.map_arrays(dev)
        # a stream of its own, spawned after the others: without events nothing else changes
        self.events = EventManager(dr_cfg, dr_terms, self.sim, robot, self.dt, rng.spawn(1)[0]) if dr_terms else None
        self.assist = Assist(assist, model, self.num_envs, delay=self.start_mix.delay) if training and assist else None
        self._r_motion = rng.spawn(1)[0]  # frame-0 starts and holds; spawned last, so the other streams stay as they were
        self._step_counts = [0, 0, 0, 0]  # env-steps, 1_rc, below-reference and recovery-episode steps since the last log (on device)
        self.nonfinite_resets = 0
        self.obs: dict[str, np.ndarray] = {}
        self.reset()

    @classmethod
    def from_config(cls, robot, motion, env: EnvConfig, reward: Any, termination: Any, observation: Any,
                    sampler: Any, init_state: Any, seed: int = 0, training: bool = True, recovery: Any = None,
                    final_obs: bool = False, domain_rand: Any = None, init_noise_scale: float = 1.0,
                    assist: Any = None, clip_sampler: Any = None) -> TrackingEnv:
        """An env from config nodes, as composed (DictConfig or dicts; scripts, tests, benchmarks):
        ``reward`` and ``termination`` ``{terms: ...}``, ``observation`` ``{groups: ...}``; the plugin
        nodes ``{name: ..., <params>}`` (or their checked Choice); ``recovery`` and ``domain_rand``
        nodes (or their checked forms). Errors name the config key. The rest as :meth:`__init__`."""
        return cls(robot, motion, env, *build_term_sets(reward, termination, observation),
                   REGISTRY.chosen("sampler", sampler, "sampler"),
                   REGISTRY.chosen("init_state", init_state, "init_state"), seed=seed, training=training,
                   recovery=recovery_config(recovery), final_obs=final_obs,
                   domain_rand=domain_rand if isinstance(domain_rand, tuple) else domain_rand_config(domain_rand),
                   init_noise_scale=init_noise_scale,
                   assist=REGISTRY.chosen("assist", assist, "assist") if assist else None,
                   clip_sampler=REGISTRY.chosen("clip_sampler", clip_sampler, "clip_sampler") if clip_sampler else None)

    # -- setup ----------------------------------------------------------------------------------
    def _initial_state(self) -> TrackingState:
        """The shared state before the first reset: names, constants, zero actions and counters."""
        robot, n, J = self.robot, self.num_envs, self.robot.num_joints
        tb = list(robot.cfg.tracked_bodies)
        return TrackingState(
            dt=self.dt, body_names=tuple(tb), joint_names=tuple(robot.joint_names),
            contact_body_names=tuple(self.layout.contact_bodies), feet_bodies=tuple(robot.cfg.feet_bodies),
            hand_bodies=tuple(robot.cfg.hand_bodies), anchor=tb.index(robot.cfg.anchor_body),
            root=tb.index(robot.cfg.root_body), default_joint_pos=robot.default_joint_pos,
            joint_limits=robot.joint_range, shoulder_bodies=tuple(robot.cfg.shoulder_bodies),
            shoulder_threshold=self.recovery.shoulder_threshold, stand_epsilon=self.recovery.stand_epsilon,
            action=np.zeros((n, J)), prev_action=np.zeros((n, J)), prev_prev_action=np.zeros((n, J)),
            time_idx=np.zeros(n, dtype=int), clip=np.zeros(n, dtype=int), episode_step=np.zeros(n, dtype=int),
            recovery_episode=np.zeros(n, dtype=bool),
        )

    def _action_scale(self, scale: Any) -> np.ndarray:
        if isinstance(scale, (int, float)):
            return np.full(self.robot.num_joints, float(scale))
        out = np.full(self.robot.num_joints, np.nan)
        for pat, val in dict(scale).items():
            out[self.robot.joint_index([pat], "env.action_scale")] = float(val)
        if np.isnan(out).any():
            missing = [n for n, v in zip(self.robot.joint_names, out) if np.isnan(v)]
            raise ConfigError(f"env.action_scale: no scale for joints {missing}")
        return out

    def resume_clocks(self, steps: int) -> None:
        """A resumed training run: the training control steps already taken (``steps``) set the
        clocks that count them: the reward ramps (``ramp_steps``), the delay of fallen starts
        (``recovery.fallen_starts_after_steps``) and a linear assist schedule. State these clocks
        do not count is not restored: an adapted p_reference starts again from ``p_reference``, an
        adaptive assist from full force."""
        steps = int(steps)
        self.rewards.steps = steps
        self.start_mix.steps = min(steps, self.start_mix.delay)
        if self.assist is not None:
            self.assist.schedule.resume(steps)

    snapshot_skip = ("_ref",)  # the reference's arrays on the state's device: fixed once built

    def snapshot(self) -> Snapshot:
        """Everything that decides this env's future (physics state, episode state, random generators,
        samplers, events, term managers; kfa.env.snapshot), for a checkpoint. CPU MuJoCo backend only."""
        if self.backend != "mujoco":
            raise ValueError(f"env.backend={self.backend}: an env snapshot needs the CPU MuJoCo backend")
        return capture(self)

    def restore(self, snapshot: Snapshot) -> None:
        """Continue exactly where :meth:`snapshot` was taken, in an env built from the same config."""
        restore(self, snapshot)
        if self.events is not None:
            self.events.restored()

    @property
    def num_actions(self) -> int:
        return self.robot.num_joints

    def close(self) -> None:
        self.sim.close()

    # -- state ----------------------------------------------------------------------------------
    def _refresh_state(self, ids: np.ndarray | None = None, placed: bool = False) -> None:
        """Fill the shared state from the sensors and the reference (only ``ids`` when given).
        ``placed``: these environments were just (re)placed, so their previous-step quantities
        are their current ones."""
        s, c, ref = self.state, self._cols, self._ref
        sd = self.sim.sensordata if ids is None else self.sim.sensordata[ids]
        t = s.time_idx if ids is None else s.time_idx[ids]
        values = {
            "joint_pos": sd[:, c["joint_pos"]], "joint_vel": sd[:, c["joint_vel"]],
            "body_pos_w": sd[:, c["pos"]], "body_quat_w": sd[:, c["quat"]],
            "body_lin_vel_w": sd[:, c["lin_vel"]], "body_ang_vel_w": sd[:, c["ang_vel"]],
            "contact_force_w": sd[:, c["contact"]], "com_w": sd[:, c["com"]],
            "ref_joint_pos": ref["joint_pos"][t], "ref_joint_vel": ref["joint_vel"][t],
            "ref_body_pos_w": ref["body_pos"][t], "ref_body_quat_w": ref["body_quat"][t],
            "ref_body_lin_vel_w": ref["body_lin_vel"][t], "ref_body_ang_vel_w": ref["body_ang_vel"][t],
        }
        for name, v in values.items():
            if ids is None:
                setattr(s, name, v)
            else:
                getattr(s, name)[ids] = v
        s.update_relative(ids)
        s.update_recovery(ids)
        if placed or s.prev_body_pos_w is None:
            if ids is None or s.prev_body_pos_w is None:
                s.prev_body_pos_w, s.prev_com_w = self._copy(s.body_pos_w), self._copy(s.com_w)
            else:
                s.prev_body_pos_w[ids], s.prev_com_w[ids] = s.body_pos_w[ids], s.com_w[ids]

    def _start_frames(self, n: int) -> np.ndarray:
        """``n`` episode start frames: the sampler's, each set to its clip's first frame with
        ``start_at_frame_zero_prob``."""
        t0 = self.sampler.sample(n)
        p = self.cfg.start_at_frame_zero_prob
        return np.where(self._r_motion.random(n) < p, self.ref.clip_start[self.ref.clip_of(t0)], t0) if p > 0 else t0

    def _place(self, ids: np.ndarray, t0: np.ndarray | None, noise_scale: float | None = None) -> None:
        """Put ``ids`` on sampled (or given) reference frames with the init-state source, its noise
        times ``noise_scale`` (default ``init_noise_scale``)."""
        t0 = self._start_frames(len(ids)) if t0 is None else np.asarray(t0, dtype=int)
        scale = self.init_noise_scale if noise_scale is None else float(noise_scale)
        qpos, qvel = self.init_state.sample(t0, scale)
        fallen = np.zeros(len(ids), dtype=bool)
        if self.fallen is not None:
            fallen = self._r_start.random(len(ids)) >= self.start_mix.p
            if fallen.any():
                qpos[fallen], qvel[fallen] = self.fallen.sample(t0[fallen], scale)
        self.set_episode_state(ids, t0, qpos, qvel, fallen)

    def _restart(self, ids: np.ndarray) -> np.ndarray:
        """``end_of_motion: restart``: the episodes ``ids`` go on at newly sampled reference frames
        and keep their kind. A tracking episode is re-initialised at the reference by the
        reference init-state source (BeyondMimic); a recovery episode keeps the robot's state and
        its termination clocks, so neither its kind nor its physics state jumps. Returns the ids
        whose physics state was re-initialised."""
        t0 = self._start_frames(len(ids))
        fallen = to_numpy(self.state.recovery_episode)[ids]
        tracking = ~fallen
        if tracking.any():
            qpos, qvel = self.init_state.sample(t0[tracking], self.init_noise_scale)
            self.set_episode_state(ids[tracking], t0[tracking], qpos, qvel, np.zeros(int(tracking.sum()), dtype=bool))
        if fallen.any():
            self.state.time_idx[ids[fallen]] = self.sim.to_device(t0[fallen])
            self.state.clip[ids[fallen]] = self.sim.to_device(self.ref.clip_of(t0[fallen]))
        return ids[tracking]

    def set_episode_state(self, ids: np.ndarray, t0: np.ndarray, qpos: np.ndarray, qvel: np.ndarray,
                          fallen: np.ndarray) -> None:
        """Put ``ids`` in the given physics state (qpos (n, nq), qvel (n, nv); world frame, wxyz)
        at reference frames ``t0`` (global frames of the reference store); ``fallen`` marks
        recovery episodes. Shared state is refreshed by the caller (``reset`` does both)."""
        self.sim.set_state(ids, qpos, qvel)
        t0 = np.asarray(t0, dtype=int)
        self.state.time_idx[ids] = self.sim.to_device(t0)
        self.state.clip[ids] = self.sim.to_device(self.ref.clip_of(t0))
        self._episode_t0[ids] = t0
        self.state.recovery_episode[ids] = self.sim.to_device(np.asarray(fallen))
        self.terminations.reset(ids)

    def reset(self, env_ids: np.ndarray | None = None, t0: np.ndarray | None = None,
              states: tuple[np.ndarray, np.ndarray] | None = None,
              noise_scale: float | None = None) -> dict[str, np.ndarray]:
        """Start new episodes for ``env_ids`` (all by default) at sampled (or given) frames, from the
        init-state sources (their noise times ``noise_scale``, default ``init_noise_scale``; 0:
        exactly on the reference) or, with ``states`` = (qpos, qvel), from those fallen states."""
        ids = np.arange(self.num_envs) if env_ids is None else np.asarray(env_ids, dtype=int)
        if len(ids):
            self._begin(ids, t0, states, noise_scale)
        self._refresh_state(None if env_ids is None or self.state.joint_pos is None else ids, placed=True)
        return self.observe()

    def _begin(self, ids: np.ndarray, t0: np.ndarray | None = None,
               states: tuple[np.ndarray, np.ndarray] | None = None, noise_scale: float | None = None) -> None:
        """New episodes for ``ids``: placed (see :meth:`reset`), step counter and actions zeroed;
        with domain randomisation, their model variants and reset events first."""
        if self.events is not None:
            self.events.reset(ids)
        if states is None:
            self._place(ids, t0, noise_scale)
        else:
            t0 = self._start_frames(len(ids)) if t0 is None else np.asarray(t0, dtype=int)
            self.set_episode_state(ids, t0, *states, np.ones(len(ids), dtype=bool))
        s = self.state
        s.episode_step[ids] = 0
        for a in (s.action, s.prev_action, s.prev_prev_action):
            a[ids] = 0.0

    # -- stepping -------------------------------------------------------------------------------
    def advance(self, actions: np.ndarray) -> np.ndarray:
        """Apply ``actions`` for one control step and refresh the shared state; no rewards,
        terminations or resets. Returns the (N,) mask of diverged (non-finite) simulations,
        whose state is replaced by a finite one."""
        s = self.state
        actions = self._actions(actions)
        s.prev_prev_action = s.prev_action
        s.prev_action = s.action
        s.action = actions
        s.prev_body_pos_w, s.prev_com_w = s.body_pos_w, s.com_w
        targets = self._default_pos + self._scale * actions
        if self.events is not None:  # interval events (pushes), then delayed and biased PD targets
            self.events.interval()
            targets = self.events.pd_targets(targets)
        if self.assist is not None:  # the get-up force of this control step (training only)
            self.sim.set_body_forces(self.assist.body_ids, self.assist.forces(s))
        self.sim.step(targets)
        diverged = self.sim.diverged(self.cfg.nonfinite_qvel)
        n_diverged = int(self.xp.sum(self.xp.astype(diverged, self.xp.int64)))
        if n_diverged:  # replace by a finite state so no NaN reaches terms or the learner
            self.sim.sanitize(diverged)
            self.nonfinite_resets += n_diverged
        s.episode_step = s.episode_step + 1
        step = 1
        if self.training and self.cfg.freeze_at_frame_zero_prob > 0:  # the reference holds at frame 0
            held = self.sim.to_device(self._r_motion.random(self.num_envs) < self.cfg.freeze_at_frame_zero_prob)
            step = self.xp.where((s.time_idx == self._clip_first[s.clip]) & held, 0, 1)
        s.time_idx = self.xp.minimum(s.time_idx + step, self._clip_last[s.clip])
        self._refresh_state()
        return diverged

    def step(self, actions: np.ndarray) -> StepResult:
        """One control step with rewards, terminations, time-outs and automatic resets."""
        s, xp = self.state, self.xp
        diverged = self.advance(actions)
        failed = self.terminations.compute(s) | diverged
        at_end = s.time_idx >= self._clip_last[s.clip]
        motion_end = at_end & ~failed if self.cfg.end_of_motion == "terminate" else xp.zeros_like(at_end)
        terminated = failed | motion_end  # terminate: holosoma's motion_ends, a termination (no bootstrap)
        restart = at_end & ~terminated if self.cfg.end_of_motion == "restart" else xp.zeros_like(at_end)
        truncated = ((s.episode_step >= self.max_episode_steps) | (at_end & ~restart)) & ~terminated
        restart &= ~truncated
        reward = xp.where(diverged, 0.0, self.rewards.compute(s))
        self.sampler.update(to_numpy(s.time_idx[failed]))  # every step, also when nothing failed
        done = terminated | truncated
        info: dict[str, Any] = {"time_outs": truncated, "diverged": diverged}
        restart_ids = np.flatnonzero(to_numpy(restart))
        replaced = self._restart(restart_ids) if len(restart_ids) else restart_ids
        counts = self._step_counts
        counts[0] += s.num_envs
        counts[1] = counts[1] + xp.sum(xp.astype(s.recovering, xp.int64))
        counts[2] = counts[2] + xp.sum(xp.astype(s.shoulder_gap > s.stand_epsilon, xp.int64))
        in_recovery = xp.sum(xp.astype(s.recovery_episode, xp.int64))
        counts[3] = counts[3] + in_recovery
        if self.start_mix.counting:
            self.start_mix.update(1.0 - float(in_recovery) / s.num_envs)
        ids = np.flatnonzero(to_numpy(done))
        if len(ids):
            self._clips_ended(ids, to_numpy(failed)[ids])
            info["log"] = self._episode_log(ids, truncated, diverged, motion_end)
            if self.assist is not None:
                self.assist.episodes_ended(ids, to_numpy(s.recovery_episode)[ids])
                info["log"].update(self.assist.log())
        if self.rewards.probe_metrics:  # the reward-scale report just completed (kfa.training.reward_scale)
            info.setdefault("log", {}).update(self.rewards.probe_metrics)
        moved = np.union1d(ids, replaced)
        kept = np.setdiff1d(restart_ids, moved)
        if len(ids) and self.final_obs:  # the true last observation, before the reset replaces it
            info["final_obs"] = self.observe()
        if len(ids):
            self._begin(ids)
        if len(moved):
            self._refresh_state(moved, placed=True)
        if len(kept):  # recovery episodes that restarted: only their reference moved
            self._refresh_state(kept)
        self.observe()
        return StepResult(self.obs, reward, terminated, truncated, info)

    def _clips_ended(self, ids: np.ndarray, failed: np.ndarray) -> None:
        """Tell the clip sampler which clips the episodes ``ids`` ended on, whether a termination
        ended them, and the share of their possible frames (start to the clip's end, at most the
        episode length) they tracked."""
        if self.sampler.single:
            return
        s = self.state
        clips = to_numpy(s.clip)[ids]
        t0 = self._episode_t0[ids]
        possible = np.minimum(self.ref.clip_last[clips] - t0, self.max_episode_steps)
        progress = (to_numpy(s.time_idx)[ids] - t0) / np.maximum(possible, 1)
        self.sampler.episodes_ended(clips, failed, progress)

    def _episode_log(self, ids: np.ndarray, truncated: np.ndarray, diverged: np.ndarray,
                     motion_end: np.ndarray) -> dict[str, float]:
        """Per-episode statistics of the episodes ``ids`` that just ended: reward sums, the share
        each termination ended and the mean length (all, and split by episode kind: tracking or
        recovery), the share of env-steps each kind had since the last log, sampler, 1_rc shares."""
        s = self.state
        steps = to_numpy(s.episode_step)[ids]
        log = self.rewards.pop_episode_sums(ids, self.sim.to_device(steps * self.dt))
        ended = {t.name: to_numpy(self.terminations.last[t.name]) for t in self.terminations.terms}
        ended.update(time_out=to_numpy(truncated), diverged=to_numpy(diverged))
        if self.cfg.end_of_motion == "terminate":
            ended["motion_end"] = to_numpy(motion_end)
        rec = to_numpy(s.recovery_episode)[ids]
        kinds = {"recovery": rec, "tracking": ~rec} if self.fallen else {}
        for name, mask in ended.items():
            log[f"Episode_Termination/{name}"] = float(mask[ids].mean())
            for kind, sel in kinds.items():
                if sel.any():
                    log[f"Episode_Termination/{name}/{kind}"] = float(mask[ids][sel].mean())
        log["Episode/length_s"] = float(np.mean(steps) * self.dt)
        for kind, sel in kinds.items():
            if sel.any():
                log[f"Episode/length_s/{kind}"] = float(np.mean(steps[sel]) * self.dt)
        n, rc, below, in_recovery = (float(c) for c in self._step_counts)
        if self.fallen is not None:
            log["Episode/recovery_share"] = float(rec.mean())
            log["Episode/step_share/recovery"] = in_recovery / max(n, 1.0)
            log["Episode/step_share/tracking"] = 1.0 - in_recovery / max(n, 1.0)
            log["Recovery/p_reference"] = float(self.start_mix.p)
        log["Recovery/rc_step_share"] = rc / max(n, 1.0)
        log["Recovery/below_reference_step_share"] = below / max(n, 1.0)
        self._step_counts = [0, 0, 0, 0]
        log.update(self.sampler.stats())
        return log

    def _copy(self, a):
        return a.copy() if isinstance(a, np.ndarray) else a.clone()

    def _actions(self, actions):
        """(N, J) policy actions (numpy or torch) in the backend's namespace, NaN/inf replaced by 0."""
        host = self.xp is np
        actions = np.asarray(to_numpy(actions), dtype=float) if host else self.sim.to_device(actions)
        if tuple(actions.shape) != (self.num_envs, self.num_actions):
            raise ValueError(f"actions: expected shape {(self.num_envs, self.num_actions)}, got {tuple(actions.shape)}")
        bad = ~self.xp.isfinite(actions)
        return self.xp.where(bad, 0.0, actions)

    def observe(self) -> dict[str, np.ndarray]:
        """Recompute the observation groups from the current state."""
        self.obs = self.observations.compute(self.state, noise=self.training and self.cfg.observation_noise)
        return self.obs


def env_config(cfg: Any, **overrides: Any) -> EnvConfig:
    """EnvConfig from the ``env`` config node (unknown keys are an error)."""

    base = OmegaConf.to_container(cfg, resolve=True) if not isinstance(cfg, dict) else dict(cfg)
    return validate_params(EnvConfig, {**base, **overrides}, "env")
