"""Shared fixtures. ``../shared`` (next to the repository) holds optional real data; tests that
use it skip cleanly when it is absent."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from warm_process import run_module

if os.environ.get("PYTEST_XDIST_WORKER"):  # one thread per worker (and its subprocesses): torch's threads would
    os.environ.setdefault("OMP_NUM_THREADS", "1")  # spin against the other workers' on a small machine
    os.environ.setdefault("MKL_NUM_THREADS", "1")

REPO = Path(__file__).resolve().parents[1]
SHARED = REPO.parent / "shared"
SHARED_MOTIONS = SHARED / "motions"


@pytest.fixture(scope="session")
def _grsi_cache(tmp_path_factory):
    """One GRSI cache for the whole test session (generated on first use), never the user's."""
    return tmp_path_factory.mktemp("kfa_cache")


@pytest.fixture(autouse=True)
def _test_cache(_grsi_cache, monkeypatch):
    monkeypatch.setenv("KFA_CACHE_DIR", str(_grsi_cache))


@pytest.fixture(autouse=True)
def _quiet_wandb(tmp_path, monkeypatch):
    monkeypatch.setenv("WANDB_MODE", "disabled")
    monkeypatch.setenv("WANDB_SILENT", "true")
    for var in ("WANDB_DIR", "WANDB_CACHE_DIR", "WANDB_CONFIG_DIR", "WANDB_DATA_DIR"):
        monkeypatch.setenv(var, str(tmp_path / "wandb_home"))


@pytest.fixture(scope="session")
def robot():
    from kfa.robot import default_robot

    return default_robot()


@pytest.fixture(scope="session")
def default_motion(robot):
    from kfa.motion import load_motion
    from kfa.motion.default_motion import SHIPPED

    return load_motion(SHIPPED, robot)


def shared_motion(name: str) -> Path:
    path = SHARED_MOTIONS / name
    if not path.is_file():
        pytest.skip(f"optional real data {path} is not present")
    return path


def compose(overrides: list[str] | None = None):
    """Compose kfa's config exactly as ``python -m kfa.run`` would (no Hydra run dir)."""
    from hydra import compose as hydra_compose
    from hydra import initialize_config_module

    from kfa.launch.schema import register_schema

    register_schema()
    with initialize_config_module(version_base="1.3", config_module="kfa.conf"):
        return hydra_compose(config_name="config", overrides=list(overrides or []))


@pytest.fixture
def make_env(robot, default_motion):
    """Factory for small TrackingEnvs from composed configs; closes them afterwards."""
    from kfa.env.tracking_env import TrackingEnv, env_config

    made = []

    def factory(overrides=None, num_envs=4, motion=None, training=True, seed=0, final_obs=False):
        cfg = compose(["compute=smoke", *(overrides or [])])
        env = TrackingEnv.from_config(robot, motion or default_motion, env_config(cfg.env, num_envs=num_envs, num_threads=1),
                                      cfg.reward, cfg.termination, cfg.observation, cfg.sampler, cfg.init_state,
                                      seed=seed, training=training, recovery=cfg.recovery, final_obs=final_obs)
        made.append(env)
        return env

    yield factory
    for e in made:
        e.close()


def exact_reset(env, t0):
    """Reset every environment exactly onto the reference frames ``t0`` (no noise)."""
    env.reset(np.arange(env.num_envs), np.broadcast_to(np.asarray(t0), (env.num_envs,)).copy(), noise_scale=0.0)
    return env.state


@pytest.fixture(scope="session")
def smoke_run(tmp_path_factory):
    """One ``compute=smoke`` training of ablation_beyondmimic, shared by the end-to-end tests that
    only read its run folder (they write their own outputs elsewhere)."""
    run_dir = tmp_path_factory.mktemp("smoke_run") / "train"
    res = run_kfa(["+experiment=ablation_beyondmimic", "compute=smoke", "eval.video=true", f"hydra.run.dir={run_dir}"],
                  cwd=REPO)
    assert res.returncode == 0, res.stderr[-3000:]
    return run_dir


def run_kfa(args: list[str], cwd: Path, timeout: int = 600, env: dict | None = None):
    """``python -m kfa.run *args`` in ``cwd`` (a process of its own; see tests/warm_process.py)."""
    return run_module("kfa.run", args, cwd, timeout, env)


def reward_term(name: str, **params):
    """The registered reward ``name`` with ``params`` as a function of the state."""
    from kfa.registry import REGISTRY

    p = REGISTRY.get("reward", name)
    return lambda state: p.obj(state, p.make_params(params, name))
