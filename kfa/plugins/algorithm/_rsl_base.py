"""What kfa's rsl-rl algorithm plugins (``rsl_ppo``, ``rsl_sac``) share: the runner built on kfa's
env, logger and run folder; checkpoint loading with one-line errors; the training loop within an
iteration count and a wall-clock budget, with a progress bar; evaluation and ONNX export of the
trained actor. A subclass names its runner and adds what differs (``runner_cfg``,
``before_training``, ``train_record``, ``check_checkpoint``)."""

from __future__ import annotations

import contextlib
import copy
import logging
import time
from pathlib import Path
from typing import Any

import numpy as np
import torch
from tensordict import TensorDict
from tqdm import tqdm

import kfa
from kfa.errors import ConfigError
from kfa.plugins.algorithm._rsl_progress import after_each_logged_iteration
from kfa.plugins.algorithm._rsl_resume import KEY as RESUME_KEY
from kfa.plugins.algorithm._rsl_resume import restore_training_state, save_with_training_state
from kfa.plugins.algorithm._rsl_vecenv import RslVecEnv
from kfa.training.budget import CheckpointClock, WallClock, eta, learn_within_budget
from kfa.training.checkpoints import env_config_changes, find_checkpoint, keep_checkpoint, runner_from_checkpoint
from kfa.training.log_writers import log_writer_cfg

log = logging.getLogger("kfa")


class RslAlgorithm:
    """Base of the rsl-rl algorithm plugins; ``params`` has ``runner`` (rsl-rl's train_cfg),
    ``max_iterations``, ``max_time_s`` and ``device``."""

    trains = True
    name = "rsl"  # the plugin name, in messages
    label = "RL"  # the progress bar's
    runner_class = "OnPolicyRunner"  # in rsl_rl.runners
    final_obs = False  # the env returns pre-reset observations (off-policy bootstrapping)

    def __init__(self, params: Any, ctx: Any) -> None:
        self.p = params
        self.ctx = ctx
        self.runner = None
        self.actor = None

    def budget_record(self) -> dict[str, Any]:
        """The budget keys of this algorithm that ran (``metrics.json: budget.ran``, beside the env's)."""
        runner = self.p.runner or {}
        return {"device": str(self.p.device), "max_iterations": self.p.max_iterations,
                "num_steps_per_env": runner.get("num_steps_per_env"),
                "actor_hidden_dims": (runner.get("actor") or {}).get("hidden_dims"),
                "critic_hidden_dims": (runner.get("critic") or {}).get("hidden_dims"), "max_time_s": self.p.max_time_s}

    # -- the runner and its checkpoints ---------------------------------------------------------

    def runner_cfg(self, env) -> dict[str, Any]:
        """rsl-rl's train_cfg for ``env``: ``runner`` with kfa's logger and run name."""
        cfg = copy.deepcopy(self.p.runner)
        cfg["logger"] = log_writer_cfg(self.ctx)
        cfg["run_name"] = str(self.ctx.cfg.run_name)
        return cfg

    def build_runner(self, env, log_dir: Path | None | str = "default") -> Any:
        """The rsl-rl runner on ``env``, logging to the run's ``train/`` (``log_dir=None``: nowhere)."""
        import rsl_rl.runners

        vec = RslVecEnv(env, device=self.p.device, cfg={"kfa": "see resolved_config.yaml"})
        log_dir = str(self.ctx.run_dir / "train") if log_dir == "default" else log_dir
        runner = getattr(rsl_rl.runners, self.runner_class)(vec, self.runner_cfg(env), log_dir=log_dir,
                                                             device=self.p.device)
        runner.add_git_repo_to_log(kfa.__file__)
        return runner

    def check_checkpoint(self, ckpt: Path, key: str) -> None:
        """Raise a one-line ConfigError if ``ckpt`` was not written by this algorithm (default: no check)."""

    def _load(self, runner: Any, ckpt: Path, key: str = "resume", load_cfg: dict | None = None) -> dict | None:
        """Load ``ckpt`` into ``runner`` (all of it, or what ``load_cfg`` names) and return its ``infos``;
        a checkpoint that does not fit is one line naming ``key``."""
        self.check_checkpoint(ckpt, key)
        try:
            return runner.load(str(ckpt), load_cfg=load_cfg, map_location=str(runner.device))
        except (RuntimeError, KeyError, ValueError) as exc:
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
            raise ConfigError(f"{key}: {ckpt} does not match this config's networks or observations ({first})") from None

    def check_resume(self, path: Path) -> None:
        """Fail before anything is written if ``resume`` points at no checkpoint, at one another
        algorithm wrote, or at one whose networks do not match this config."""
        runner_from_checkpoint(self, path, final_obs=self.final_obs)

    # -- training -------------------------------------------------------------------------------

    def before_training(self, runner: Any, env: Any) -> None:
        """After the runner is built and before the first iteration, unless resuming (default: nothing)."""

    def train_record(self, runner: Any, env: Any) -> dict[str, Any]:
        """Algorithm-specific entries of the training record (default: none)."""
        return {}

    def train(self) -> dict[str, Any]:
        """Train for ``max_iterations`` (a resumed run continues to that number) or until
        ``max_time_s``; rsl-rl's console output goes to ``train/console.log``."""
        env = self.ctx.make_env(training=True, final_obs=self.final_obs)
        console = self.ctx.run_dir / "train" / "console.log"
        console.parent.mkdir(parents=True, exist_ok=True)
        clock, checkpoints = WallClock(self.p.max_time_s), CheckpointClock(self.p.save_every_s)
        console_log = open(console, "a")
        infos = None
        with contextlib.redirect_stdout(console_log):  # rsl-rl prints models and a block per iteration
            runner = self.build_runner(env)
            if self.ctx.resume is not None:
                infos = self._load(runner, find_checkpoint(Path(self.ctx.resume)))
            else:
                self.before_training(runner, env)
        start = 0 if runner.current_learning_iteration is None else runner.current_learning_iteration + 1
        if self.ctx.resume is not None:
            self._resume_env(runner, env, infos, start)
        undo_save = save_with_training_state(runner, env, self.ctx.cfg) if env.backend == "mujoco" else (lambda: None)
        todo = max(0, self.p.max_iterations - start)
        if todo == 0 and self.ctx.resume is not None:  # nothing to train: keep the evaluated checkpoint
            ckpt = find_checkpoint(Path(self.ctx.resume))
            keep_checkpoint(ckpt, console.parent)
            log.warning(f"resume: {ckpt} is at iteration {start - 1}, already at algo.max_iterations="
                        f"{self.p.max_iterations}; nothing to train, evaluating that checkpoint (copied to train/). "
                        f"Raise algo.max_iterations to train on; python -m kfa.eval evaluates without training.")
        bar = tqdm(total=self.p.max_iterations, initial=start, desc=f"train ({self.label})",
                   disable=not self.ctx.progress, unit="it", dynamic_ncols=True)
        every = max(1, self.p.max_iterations // 20)  # progress records when there is no progress bar
        t_start = time.monotonic()
        ran = {"last": start - 1}

        def on_logged(it: int, row: dict[str, float], loss: dict[str, float]) -> None:
            reward = row.get("Training/mean_reward", float("nan"))
            ep_len = row.get("Training/mean_episode_length", float("nan"))
            bar.set_postfix(reward=f"{reward:.2f}", ep_len=f"{ep_len:.0f}", **self.progress_postfix(loss))
            bar.update(1)
            if not self.ctx.progress and ((it + 1) % every == 0 or it + 1 == self.p.max_iterations):
                spent = time.monotonic() - t_start
                log.info("train: iteration %d/%d, mean reward %.2f, episode length %.0f steps, %.0f s, %s",
                         it + 1, self.p.max_iterations, reward, ep_len, spent,
                         eta(it + 1 - start, self.p.max_iterations - it - 1, spent))
            ran["last"] = it

        unhook = after_each_logged_iteration(runner, on_logged)
        stopped = None
        try:
            with contextlib.redirect_stdout(console_log):
                if todo > 0:
                    stopped = learn_within_budget(runner, todo, start == 0, lambda it: clock.spent, checkpoints)
        finally:
            unhook()
            undo_save()
            bar.close()
            console_log.close()
            env.close()
        if stopped is not None:
            log.info("train: algo.max_time_s=%g s spent after iteration %d of %d; stopped there (checkpoint "
                     "model_%d.pt)", self.p.max_time_s, stopped + 1, self.p.max_iterations, stopped)
        self.runner = runner
        self.actor = runner.get_inference_policy(device="cpu")
        iterations = ran["last"] + 1
        return {"iterations": iterations, "resumed_from": start if self.ctx.resume else None,
                "total_env_steps": int(iterations * self.p.runner["num_steps_per_env"] * env.num_envs),
                "train_time_s": round(clock.elapsed, 1), **self.train_record(runner, env)}

    def _resume_env(self, runner: Any, env: Any, infos: dict | None, start: int) -> None:
        """A resumed run's env: exactly as it was at the checkpoint when the checkpoint holds its state,
        otherwise fresh environments with the training clocks (ramps, the delay of fallen starts, a
        linear assist) moved to where they were."""
        state = (infos or {}).get(RESUME_KEY)
        changed = env_config_changes(state.get("env_config"), self.ctx.cfg) if state is not None else []
        if state is not None and env.backend == "mujoco" and not changed:
            restore_training_state(runner, env, state)
            log.info("resume: the environments, random generators and episode statistics continue where the "
                     "checkpoint was (bit-exact)")
            return
        env.resume_clocks(start * int(self.p.runner["num_steps_per_env"]))
        why = ("it holds no env state (written before kfa saved it)" if state is None else
               f"env.backend={env.backend}" if env.backend != "mujoco" else
               f"this run's {', '.join(changed)} differ from the checkpoint's")
        log.info("resume: the environments start afresh, not where the checkpoint was: %s", why)

    def progress_postfix(self, loss: dict[str, float]) -> dict[str, str]:
        """Extra progress-bar fields for an iteration with these losses (default: none)."""
        return {}

    # -- evaluation and export ------------------------------------------------------------------

    def load_checkpoint(self, path: Path) -> dict[str, Any]:
        """Prepare ``policy()`` from a checkpoint (file or run folder) without training (``kfa.eval``)."""
        ckpt, self.runner = runner_from_checkpoint(self, path, final_obs=self.final_obs)
        self.actor = self.runner.get_inference_policy(device="cpu")
        return {"checkpoint": str(ckpt), "iteration": self.runner.current_learning_iteration}

    def policy(self):
        """``act(env) -> (num_envs, num_actions)`` float64: the actor's deterministic action, on the CPU."""
        if self.actor is None:
            raise RuntimeError(f"{self.name}.policy() called before train()")
        actor = self.actor

        def act(env) -> np.ndarray:
            obs = TensorDict({k: torch.as_tensor(v, dtype=torch.float32) for k, v in env.obs.items()},
                             batch_size=[env.num_envs])
            with torch.inference_mode():
                return actor(obs).cpu().numpy().astype(np.float64)

        return act

    def onnx_module(self) -> torch.nn.Module:
        """rsl-rl's own export module of the trained actor (``as_onnx``: observation normaliser,
        network, deterministic output): raw ``policy`` observation (B, D) float32 → actions (B, J),
        env action units."""
        if self.runner is None:
            raise RuntimeError(f"{self.name}.onnx_module() called before train()")
        actor = self.runner.alg.get_policy()
        groups = list(getattr(actor, "obs_groups", []))
        if groups != ["policy"]:
            raise ConfigError(f"algo.runner.obs_groups.actor: policy.onnx takes observation group 'policy' alone, "
                              f"the actor reads {groups}")
        return actor.as_onnx().to("cpu").eval()
