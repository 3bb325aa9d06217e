"""The implementation of the ``rsl_sac`` algorithm plugin (``kfa/plugins/algorithm/rsl_sac.py``:
its parameters and registration, importable without torch)."""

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

from kfa.errors import ConfigError
from kfa.plugins.algorithm.rsl_progress import after_each_logged_iteration
from kfa.plugins.algorithm.rsl_sac import Params
from kfa.training_support import WallClock, find_checkpoint, log_writer_cfg, learn_within_budget, keep_checkpoint, runner_from_checkpoint

log = logging.getLogger("kfa")

# what rsl-rl's SAC.save() writes; a checkpoint without these was not written by SAC
_SAC_KEYS = ("actor_state_dict", "critic_state_dict", "target_critic_state_dict", "log_alpha",
             "actor_optimizer_state_dict", "critic_optimizer_state_dict", "alpha_optimizer_state_dict",
             "num_env_steps", "num_critic_updates")


class RslSac:
    trains = True

    def __init__(self, params: Params, ctx: Any) -> None:
        self.p = params
        self.ctx = ctx
        self.runner = None
        self.actor = None

    # -- resumption ---------------------------------------------------------------------------

    def check_resume(self, path: Path) -> None:
        """Fail before anything is written if ``resume`` points at no checkpoint, at one another
        algorithm wrote (e.g. rsl_ppo), or at one whose networks do not match this config."""
        runner_from_checkpoint(self, path, final_obs=True)

    @staticmethod
    def _load(runner: Any, ckpt: Path) -> None:
        try:
            saved = torch.load(ckpt, weights_only=False, map_location="cpu")
        except Exception as exc:
            raise ConfigError(f"resume: {ckpt} is not a readable torch checkpoint ({type(exc).__name__})") from None
        missing = [k for k in _SAC_KEYS if not isinstance(saved, dict) or k not in saved]
        if missing:
            kind = "rsl_ppo" if isinstance(saved, dict) and "optimizer_state_dict" in saved else "another algorithm"
            keys = ", ".join(missing[:3]) + (", ..." if len(missing) > 3 else "")
            raise ConfigError(f"resume: {ckpt} is not an rsl_sac checkpoint (written by {kind}: no {keys}); "
                              "algo=rsl_sac resumes only rsl_sac checkpoints")
        try:
            runner.load(str(ckpt), map_location=str(runner.device))
        except (RuntimeError, KeyError, ValueError) as exc:
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
            raise ConfigError(f"resume: {ckpt} does not match this config's networks or observations "
                              f"({first})") from None

    # -- training -----------------------------------------------------------------------------

    def action_bounds(self, env) -> np.ndarray:
        """(J,) half-width of the squashed action range around 0 (the default pose), env action units."""
        if self.p.action_bound is not None:
            return np.full(env.num_actions, float(self.p.action_bound))
        return env.robot.joint_reach / np.asarray(env.action_scale, float)

    def runner_cfg(self, env) -> dict[str, Any]:
        """rsl-rl's train_cfg: ``runner`` with the replay sizes for ``env.num_envs`` environments
        and the action bounds of ``env``'s robot."""
        cfg = copy.deepcopy(self.p.runner)
        alg = cfg.setdefault("algorithm", {})
        alg["replay_buffer_capacity"] = int(self.p.replay_steps_per_env) * int(env.num_envs)
        alg["num_warmup_transitions"] = int(self.p.warmup_steps_per_env) * int(env.num_envs)
        bound = self.action_bounds(env)
        dist = cfg.setdefault("actor", {}).setdefault("distribution_cfg", {})
        dist["action_range"] = [(-bound).tolist(), bound.tolist()]
        cfg["logger"] = log_writer_cfg(self.ctx)
        cfg["run_name"] = str(self.ctx.cfg.run_name)
        return cfg

    def build_runner(self, env, log_dir: Path | None | str = "default") -> Any:
        from rsl_rl.runners import OffPolicyRunner

        import kfa
        from kfa.env.rsl_vecenv import RslVecEnv

        vec = RslVecEnv(env, device=self.p.device, cfg={"kfa": "see resolved_config.yaml"})
        log_dir = str(self.ctx.run_dir / "train") if log_dir == "default" else log_dir
        runner = OffPolicyRunner(vec, self.runner_cfg(env), log_dir=log_dir, device=self.p.device)
        runner.add_git_repo_to_log(kfa.__file__)
        return runner

    def train(self) -> dict[str, Any]:
        env = self.ctx.make_env(training=True, final_obs=True)  # SAC bootstraps time-outs from the true final obs
        console = self.ctx.run_dir / "train" / "console.log"
        console.parent.mkdir(parents=True, exist_ok=True)
        clock = WallClock(self.p.max_time_s)
        console_log = open(console, "a")
        with contextlib.redirect_stdout(console_log):  # rsl-rl prints models and a block per iteration
            runner = self.build_runner(env)
            if self.ctx.resume is not None:
                self._load(runner, find_checkpoint(Path(self.ctx.resume)))
        start = 0 if runner.current_learning_iteration is None else runner.current_learning_iteration + 1
        todo = max(0, self.p.max_iterations - start)
        if todo == 0 and self.ctx.resume is not None:  # nothing to train: keep the evaluated checkpoint
            ckpt = find_checkpoint(Path(self.ctx.resume))
            keep_checkpoint(ckpt, console.parent)
            log.warning(f"resume: {ckpt} is at iteration {start - 1}, already at algo.max_iterations="
                        f"{self.p.max_iterations}; nothing to train, evaluating that checkpoint (copied to train/). "
                        f"Raise algo.max_iterations to train on.")
        bar = tqdm(total=self.p.max_iterations, initial=start, desc="train (SAC)", disable=not self.ctx.progress,
                   unit="it", dynamic_ncols=True)
        every = max(1, self.p.max_iterations // 20)  # progress records when there is no progress bar
        t_start = time.monotonic()
        ran = {"last": start - 1}

        def on_logged(it: int, row: dict[str, float], loss: dict[str, float]) -> None:
            reward = row.get("Training/mean_reward", float("nan"))
            ep_len = row.get("Training/mean_episode_length", float("nan"))
            bar.set_postfix(reward=f"{reward:.2f}", ep_len=f"{ep_len:.0f}", updating="yes" if loss else "warm-up")
            bar.update(1)
            if not self.ctx.progress and ((it + 1) % every == 0 or it + 1 == self.p.max_iterations):
                log.info("train: iteration %d/%d, mean reward %.2f, episode length %.0f steps, %.0f s",
                         it + 1, self.p.max_iterations, reward, ep_len, time.monotonic() - t_start)
            ran["last"] = it

        unhook = after_each_logged_iteration(runner, on_logged)
        stopped = None
        try:
            with contextlib.redirect_stdout(console_log):
                if todo > 0:
                    stopped = learn_within_budget(runner, todo, start == 0, lambda it: clock.spent)
        finally:
            unhook()
            bar.close()
            console_log.close()
            env.close()
        if stopped is not None:
            log.info("train: algo.max_time_s=%g s spent after iteration %d of %d; stopped there (checkpoint "
                     "model_%d.pt)", self.p.max_time_s, stopped + 1, self.p.max_iterations, stopped)
        self.runner = runner
        self.actor = runner.get_inference_policy(device="cpu")
        iterations = ran["last"] + 1
        alg = runner.alg
        return {"iterations": iterations, "resumed_from": start if self.ctx.resume else None,
                "total_env_steps": int(iterations * self.p.runner["num_steps_per_env"] * env.num_envs),
                "train_time_s": round(clock.elapsed, 1),
                "replay_capacity": int(alg.storage.num_slots * alg.storage.num_envs),
                "warmup_transitions": int(alg.num_warmup_transitions),
                "gradient_updates": int(alg.num_critic_updates),  # critic steps (the actor: every 2nd)
                "action_bound": [round(float(x), 3) for x in self.action_bounds(env)]}

    # -- evaluation and export ----------------------------------------------------------------

    def load_checkpoint(self, path: Path) -> dict[str, Any]:
        """Prepare ``policy()`` from a checkpoint (file or run folder) without training (``kfa.eval``)."""
        ckpt, self.runner = runner_from_checkpoint(self, path, final_obs=True)
        self.actor = self.runner.get_inference_policy(device="cpu")
        return {"checkpoint": str(ckpt), "iteration": self.runner.current_learning_iteration}

    def policy(self):
        """``act(env) -> (num_envs, num_actions)`` float64: the deterministic action (the squashed
        mean of the actor), on the CPU."""
        if self.actor is None:
            raise RuntimeError("rsl_sac.policy() called before train()")
        actor = self.actor

        def act(env) -> np.ndarray:
            obs = TensorDict({k: torch.as_tensor(v, dtype=torch.float32) for k, v in env.obs.items()},
                             batch_size=[env.num_envs])
            with torch.inference_mode():
                return actor(obs).cpu().numpy().astype(np.float64)

        return act

    def onnx_module(self) -> torch.nn.Module:
        """A CPU module mapping the raw ``policy`` observation (B, D) float32 (the actor's observation
        groups concatenated in order) to the deterministic actions (B, J), observation
        normalisation inside; rsl-rl's own export wrapper of the actor."""
        if self.actor is None:
            raise RuntimeError("rsl_sac.onnx_module() called before train()")
        module = self.actor.as_onnx().to("cpu")
        module.eval()
        return module
