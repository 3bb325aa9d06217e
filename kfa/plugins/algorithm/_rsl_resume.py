"""What a resumed rsl-rl run needs beyond rsl-rl's own checkpoint (networks, optimiser and its
learning rate, iteration) to continue bit-exactly: the env's state (:mod:`kfa.env.snapshot`: physics,
episodes, samplers, events, term managers and their random generators), torch's, numpy's and
Python's global random generators (PPO samples its actions from torch's), and the logger's running
episode statistics. It is stored in the checkpoint's ``infos["kfa_resume"]`` with the env config it
belongs to; a checkpoint without it (older kfa, the MuJoCo Warp backend), or a resume whose env
config differs (a changed reward weight, say), continues with fresh environments."""

from __future__ import annotations

import random
from typing import Any, Callable

import numpy as np
import torch

from kfa.env.snapshot import capture, restore
from kfa.training.checkpoints import env_config_record

KEY = "kfa_resume"
LOGGER_FIELDS = ("cur_episode_length", "cur_step_sums", "length_buffer", "step_buffers", "tot_timesteps")


def training_state(runner: Any, env: Any, cfg: Any) -> dict[str, Any]:
    """The state of ``env`` and of the random generators and logger of ``runner`` at an iteration's
    end, with the env config (``cfg``'s sections that shape the envs) it belongs to."""
    rng = {"torch": torch.get_rng_state(), "numpy": np.random.get_state(), "python": random.getstate()}
    if torch.cuda.is_available():
        rng["cuda"] = torch.cuda.get_rng_state_all()
    logger = {k: getattr(runner.logger, k) for k in LOGGER_FIELDS if hasattr(runner.logger, k)}
    return {"env": env.snapshot(), "env_config": env_config_record(cfg), "rng": rng, "logger": capture(logger)}


def restore_training_state(runner: Any, env: Any, state: dict[str, Any]) -> None:
    """Put ``state`` (from :func:`training_state` of a run of the same config) back into ``runner`` and ``env``."""
    env.restore(state["env"])
    rng = state["rng"]
    torch.set_rng_state(rng["torch"])
    np.random.set_state(rng["numpy"])
    random.setstate(rng["python"])
    if "cuda" in rng and torch.cuda.is_available():
        torch.cuda.set_rng_state_all(rng["cuda"])
    fields = {k: getattr(runner.logger, k) for k in LOGGER_FIELDS if hasattr(runner.logger, k)}
    restore(fields, state["logger"])
    for k, v in fields.items():
        setattr(runner.logger, k, v)


def save_with_training_state(runner: Any, env: Any, cfg: Any) -> Callable[[], None]:
    """Make every ``runner.save`` (rsl-rl's interval and final saves, kfa's wall-clock ones) store
    :func:`training_state` too. Returns the function that undoes it."""
    save = runner.save

    def saving(path: str, infos: dict | None = None) -> None:
        save(path, infos={**(infos or {}), KEY: training_state(runner, env, cfg)})

    runner.save = saving
    return lambda: setattr(runner, "save", save)
