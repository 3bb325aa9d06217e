"""The typed top of kfa's config (stored in Hydra's ConfigStore as ``kfa_schema``).

Core nodes (robot, motion, env, eval, compute) are dataclasses, so a misspelt key or a wrong type
fails while Hydra composes the config. Plugin nodes (reward, termination, observation, sampler,
init_state, recovery.fallen, domain_rand.events, algo, assist, logger) are validated against each plugin's own parameter dataclass by
:func:`validate_config` before anything is simulated.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional

from hydra.core.config_store import ConfigStore
from omegaconf import DictConfig, OmegaConf

from kfa.env.events import DomainRandConfig, domain_rand_config
from kfa.env.recovery import RecoveryConfig, recovery_config
from kfa.env.sim_warp import warp_device
from kfa.env.terms import build_term_sets
from kfa.env.tracking_env import EnvConfig, env_config, resolve_backend
from kfa.errors import ConfigError
from kfa.evaluation.config import EvalConfig
from kfa.launch.spec import ComputeConfig, MotionConfig, RunSpec
from kfa.ranges import Range, check_value, ranged
from kfa.registry import REGISTRY, validate_params
from kfa.robot import RobotConfig, robot_config


@dataclass
class KfaConfig:
    seed: int = ranged(0, ge=0, lt=2**32)
    run_name: str = "kfa"
    resume: Optional[str] = None
    robot: RobotConfig = field(default_factory=RobotConfig)
    motion: MotionConfig = field(default_factory=MotionConfig)
    env: EnvConfig = field(default_factory=EnvConfig)
    eval: EvalConfig = field(default_factory=EvalConfig)
    compute: ComputeConfig = field(default_factory=ComputeConfig)
    reward: Any = None
    termination: Any = None
    observation: Any = None
    sampler: Any = None
    clip_sampler: Any = None
    init_state: Any = None
    recovery: RecoveryConfig = field(default_factory=RecoveryConfig)
    domain_rand: DomainRandConfig = field(default_factory=DomainRandConfig)
    algo: Any = None
    assist: Any = None  # kfa.env.assist: {} (none) or {name: <assist plugin>, <params>}
    logger: Any = None
    # keys an experiment needs from the command line: {dotted key: what to give}; each must be non-null
    requires: dict[str, str] = field(default_factory=dict)


def register_schema() -> None:
    ConfigStore.instance().store(name="kfa_schema", node=KfaConfig)


LOGGERS = ("none", "tensorboard", "wandb")
SEED_RANGE = Range(ge=0, lt=2**32)  # numpy and torch seeds


def validate_config(cfg: DictConfig) -> RunSpec:
    """Check every plugin name and parameter of a composed config, and the range of every
    numeric value (kfa.ranges); raises ConfigError. Returns the run's :class:`RunSpec`."""
    seed = OmegaConf.select(cfg, "seed")
    check_value(seed, SEED_RANGE, "seed")
    check_required(cfg)
    compute = validate_params(ComputeConfig, cfg.compute, "compute")  # first: env.num_envs etc. interpolate compute.*
    check_algorithm_compute(cfg)
    robot = robot_config(cfg.robot)
    motion = validate_params(MotionConfig, cfg.motion, "motion")
    reward, termination, observation = build_term_sets(cfg.reward, cfg.termination, cfg.observation)
    sampler = REGISTRY.named("sampler", cfg.sampler, "sampler")
    clip_sampler = REGISTRY.named("clip_sampler", cfg.get("clip_sampler") or {"name": "uniform"}, "clip_sampler")
    init_state = REGISTRY.named("init_state", cfg.init_state, "init_state")
    recovery = recovery_config(cfg.recovery)
    domain_rand = domain_rand_config(cfg.get("domain_rand"))
    algo = REGISTRY.named("algorithm", cfg.algo, "algo")
    assist = REGISTRY.named("assist", cfg.assist, "assist") if cfg.get("assist") else None
    if assist is not None and recovery.p_reference >= 1.0:
        raise ConfigError("assist: it pushes recovery episodes only, and this run has none (recovery.p_reference = 1); "
                          "use it with a recovery experiment (e.g. +experiment=ablation_recover assist=hoist)")
    name = cfg.logger.get("name") if cfg.logger is not None else None
    if name not in LOGGERS:
        raise ConfigError(f"logger.name: unknown logger {name!r}; known: {list(LOGGERS)}")
    env = env_config(cfg.env)
    eval_cfg = validate_params(EvalConfig, cfg.eval, "eval")
    REGISTRY.get("termination", eval_cfg.recovered_termination, key="eval.recovered_termination")
    check_devices(cfg)
    check_backend(env, cfg)
    return RunSpec(cfg=cfg, seed=int(seed), run_name=str(cfg.run_name),
                   resume=Path(str(cfg.resume)).expanduser() if cfg.resume else None, compute=compute, robot=robot,
                   motion=motion, env=env, eval=eval_cfg, recovery=recovery, domain_rand=domain_rand,
                   reward=reward, termination=termination, observation=observation, sampler=sampler,
                   init_state=init_state, algo=algo, assist=assist, clip_sampler=clip_sampler, logger=str(name))


def check_algorithm_compute(cfg: DictConfig) -> None:
    """Every ``compute.<node>`` an algorithm plugin declares (``compute_node = (name, dataclass)`` on the
    plugin object, e.g. FastSAC's budget and sizes) is checked against its dataclass when present."""
    for name in REGISTRY.names("algorithm"):
        declared = getattr(REGISTRY.get("algorithm", name).obj, "compute_node", None)
        if declared is not None and OmegaConf.select(cfg, f"compute.{declared[0]}") is not None:
            validate_params(declared[1], cfg.compute[declared[0]], f"compute.{declared[0]}")


def check_required(cfg: DictConfig) -> None:
    """Every key of ``requires`` (an experiment's mandatory overrides) is set."""
    for key, what in (cfg.get("requires") or {}).items():
        if OmegaConf.select(cfg, str(key), default=None) is None:
            raise ConfigError(f"{key}: +experiment={cfg.run_name} needs it: {what}")


def check_backend(env: Any, cfg: DictConfig) -> None:
    """``env.backend`` resolvable, and for MuJoCo Warp: installed and on an existing device."""
    if resolve_backend(env) != "mujoco_warp":
        return
    warp_device(env.device)


def _device_keys(node: Any, prefix: str = "") -> list[tuple[str, str]]:
    """(key, value) of every config key named ``device``, depth first."""
    out = []
    if isinstance(node, DictConfig):
        for k in node.keys():
            key = f"{prefix}.{k}" if prefix else str(k)
            if k == "device" and isinstance(node.get(k), str):
                out.append((key, node.get(k)))
            else:
                out += _device_keys(node.get(k), key)
    return out


def check_devices(cfg: DictConfig) -> None:
    """Every ``device`` key must name a device this torch build has (one line otherwise)."""
    keys = sorted(_device_keys(cfg), key=lambda kv: not kv[0].startswith("compute."))  # the key users set first
    if all(dev == "cpu" for _, dev in keys):  # always there: no need to import torch to know
        return
    import torch

    for key, dev in keys:
        try:
            d = torch.device(dev)
        except (RuntimeError, TypeError) as exc:
            raise ConfigError(f"{key}: {dev!r} is not a torch device ({exc})") from None
        if d.type == "cuda" and not torch.cuda.is_available():
            build = "a CPU-only build" if torch.version.cuda is None else "a CUDA build, but no GPU is visible"
            raise ConfigError(f"{key}: {dev!r} requested but torch {torch.__version__} is {build}; install a CUDA build "
                              "of torch on a machine with an NVIDIA GPU, or use compute=cpu")
        if d.type == "cuda" and d.index is not None and d.index >= torch.cuda.device_count():
            raise ConfigError(f"{key}: {dev!r} requested but only {torch.cuda.device_count()} CUDA device(s) are visible")
