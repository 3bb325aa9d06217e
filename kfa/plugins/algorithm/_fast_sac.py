"""The implementation of the ``fast_sac`` algorithm plugin (``kfa/plugins/algorithm/fast_sac.py``:
its parameters and registration, importable without torch)."""

from __future__ import annotations

import collections
import contextlib
import logging
from pathlib import Path
from typing import Any

import numpy as np
import torch
from tqdm import tqdm

from kfa.env.snapshot import capture, restore
from kfa.errors import ConfigError
from kfa.fastsac import warm_start
from kfa.fastsac.agent import FastSacLearner, PolicyModule
from kfa.fastsac.c51 import support_from_rewards
from kfa.fastsac.replay import ReplayBuffer
from kfa.files import atomic_write
from kfa.plugins.algorithm.fast_sac import Params
from kfa.policies.holosoma_onnx import PolicyFileError, extract_motion, load_policy
from kfa.training.budget import CheckpointClock, WallClock, eta
from kfa.training.checkpoints import (
    env_config_changes,
    env_config_record,
    find_checkpoint,
    init_from_record,
    keep_checkpoint,
    resolve_init_from,
)
from kfa.training.log_writers import make_log_writer
from kfa.xp import to_numpy

log = logging.getLogger("kfa")
ALGORITHM = "fast_sac"
CLIPPED_WARN_SHARE = 0.05  # share of C51 target mass clipped at one end above which the run warns


def action_bounds(robot: Any, env_action_scale: np.ndarray) -> tuple[torch.Tensor, torch.Tensor]:
    """Per-joint tanh scale and bias (env action units): a = ±scale reaches the joint limit
    farthest from the default pose (PD target = default + env_action_scale · a)."""
    scale = robot.joint_reach / np.asarray(env_action_scale, dtype=float)
    return torch.as_tensor(scale, dtype=torch.float32), torch.zeros(len(scale))


class _EpisodeStats:
    """Returns and lengths of the last 100 finished episodes, and per-term episode logs."""

    def __init__(self, num_envs: int) -> None:
        self.ret = np.zeros(num_envs)
        self.length = np.zeros(num_envs, dtype=int)
        self.returns: collections.deque = collections.deque(maxlen=100)
        self.lengths: collections.deque = collections.deque(maxlen=100)
        self.logs: dict[str, list[float]] = collections.defaultdict(list)

    def add(self, reward: np.ndarray, done: np.ndarray, info: dict) -> None:
        self.ret += reward
        self.length += 1
        ids = np.flatnonzero(done)
        self.returns.extend(self.ret[ids].tolist())
        self.lengths.extend(self.length[ids].tolist())
        self.ret[ids] = 0.0
        self.length[ids] = 0
        for k, v in (info.get("log") or {}).items():
            self.logs[k].append(float(v))

    def pop(self) -> dict[str, float]:
        out = {k: float(np.mean(v)) for k, v in self.logs.items()}
        self.logs.clear()
        if self.returns:
            out["Training/mean_reward"] = float(np.mean(self.returns))
            out["Training/mean_episode_length"] = float(np.mean(self.lengths))
        return out


class SupportWatch:
    """Warns (one line, once per end of the C51 support and run) when a metrics row's share of
    target mass clipped at v_min or v_max exceeds ``CLIPPED_WARN_SHARE``."""

    def __init__(self, gamma: float, margin: float, from_reward: bool) -> None:
        self.gamma, self.margin, self.from_reward = gamma, margin, from_reward
        self.warned: set[str] = set()

    def check(self, row: dict[str, float], support: tuple[float, float], rewards: torch.Tensor,
              step: int) -> list[str]:
        """Log and return the new warnings for ``row``; ``rewards`` are the replay's stored rewards."""
        out = []
        for i, end in enumerate(("v_min", "v_max")):
            share = row.get(f"C51/target_mass_{end}", 0.0)
            if share <= CLIPPED_WARN_SHARE or end in self.warned:
                continue
            self.warned.add(end)
            side, atom = ("below", "first") if i == 0 else ("above", "last")
            msg = (f"C51 support: {100 * share:.1f} % of the critics' target mass fell {side} algo.{end}="
                   f"{support[i]:g} and was clipped onto its {atom} atom (metrics row at env step {step}; above "
                   f"{100 * CLIPPED_WARN_SHARE:g} % the values are biased toward {end}): {self._todo(i, support, rewards)} "
                   f"(docs/config.md#fastsac)")
            log.warning(msg)
            out.append(msg)
        return out

    def _todo(self, i: int, support: tuple[float, float], rewards: torch.Tensor) -> str:
        end = ("v_min", "v_max")[i]
        if self.from_reward:
            return f"raise algo.support_margin (now {self.margin:g}) or set algo.{end} with algo.support_from_reward=false"
        lo, hi = float(rewards.min()), float(rewards.max())
        fit = support_from_rewards(rewards, self.gamma, self.margin)[i] if (lo, hi) != (0.0, 0.0) else support[i]
        if (fit < support[0]) if i == 0 else (fit > support[1]):
            return (f"set algo.{end}={fit:.0f} (the replay's rewards, {lo:.3g} to {hi:.3g} per step, at gamma "
                    f"{self.gamma:g} with margin {self.margin:g}) or algo.support_from_reward=true")
        return f"move algo.{end} outward (the entropy term -gamma·alpha·log pi adds to the rewards)"


class FastSac:
    trains = True

    def __init__(self, params: Params, ctx: Any) -> None:
        self.p = params
        self.ctx = ctx
        self.learner: FastSacLearner | None = None
        num_envs = int(ctx.cfg.env.num_envs)
        capacity = params.buffer_size_per_env * num_envs
        if params.batch_size > capacity:
            raise ConfigError(f"algo.batch_size: {params.batch_size} is larger than the replay can hold "
                              f"(algo.buffer_size_per_env {params.buffer_size_per_env} × env.num_envs {num_envs} "
                              f"= {capacity} transitions)")
        groups = set(ctx.cfg.observation.groups)
        missing = {"policy", "critic"} - groups
        if missing:
            raise ConfigError(f"observation.groups: fast_sac reads groups 'policy' (actor) and 'critic'; "
                              f"missing {sorted(missing)}")
        self.source: tuple[Path, str] | None = None
        self.onnx_actor = self.source_policy = None
        if params.init_from:
            self._prepare_init_from(params.init_from)

    # -- warm start -----------------------------------------------------------------------------
    def _prepare_init_from(self, init_from: str) -> None:
        """Read ``algo.init_from`` (one line for a missing or unfit file); a released ONNX with
        ``motion.path`` null makes the run track the reference baked into it."""
        self.source = resolve_init_from(init_from)
        file, kind = self.source
        if kind == "checkpoint":
            return
        try:
            self.source_policy = load_policy(file)
        except PolicyFileError as exc:
            raise ConfigError(f"{warm_start.KEY}: {exc}") from None
        self.onnx_actor = warm_start.read_onnx_actor(file)
        if not self.ctx.cfg.motion.path:
            self.ctx.motion = extract_motion(self.source_policy, self.ctx.robot)
            log.info("%s: motion.path is null, so the run tracks the reference baked into %s", warm_start.KEY, file.name)

    def _warm_start(self, learner: FastSacLearner, env) -> None:
        """Load ``algo.init_from`` into a fresh learner (checked field by field first)."""
        file, kind = self.source
        if kind == "onnx":
            scale, _ = action_bounds(self.ctx.robot, env.action_scale)
            warm_start.check_onnx_fits(self.onnx_actor, self.source_policy, self.ctx.robot, env, self.ctx.cfg,
                                       scale.numpy())
            warm_start.load_onnx_actor(learner, self.onnx_actor, env.action_scale, self.p.init_log_std,
                                       self.p.init_normalizer_update)
            return
        state = self._read_checkpoint(file, warm_start.KEY)["learner"]
        try:
            learner.load_networks(state)
        except (RuntimeError, KeyError, ValueError) as exc:
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
            raise ConfigError(f"{warm_start.KEY}: {file} does not match this config's networks or observations "
                              f"({first})") from None

    def check_init_from(self) -> None:
        """Fail before anything is written if ``algo.init_from`` does not fit this run (a resumed run
        takes its networks from the resumed checkpoint instead)."""
        if self.source is None or self.ctx.resume is not None:
            return
        env = self.ctx.make_env(num_envs=1, training=True)
        try:
            self._warm_start(self._learner(env), env)
        finally:
            env.close()

    def budget_record(self) -> dict[str, Any]:
        """The budget keys of this algorithm that ran (``metrics.json: budget.ran``, beside the env's)."""
        p = self.p
        return {"device": str(p.device), "max_steps": p.max_steps, "max_time_s": p.max_time_s,
                "batch_size": p.batch_size, "num_updates": p.num_updates, "num_atoms": p.num_atoms,
                "actor_hidden_dims": list(p.actor_hidden_dims), "critic_hidden_dims": list(p.critic_hidden_dims)}

    def provenance_record(self) -> dict[str, Any]:
        """``init_from``: the file a warm start read (path, SHA-256, kind) and how it was used."""
        return init_from_record(self.source, self.p.init_from, critic_warmup_updates=self.p.critic_warmup_updates,
                                anchor_weight=self.p.anchor_weight,
                                normalizer="updating" if self.p.init_normalizer_update else "frozen",
                                init_log_std=self.p.init_log_std)

    # -- construction ---------------------------------------------------------------------------
    def _learner(self, env) -> FastSacLearner:
        obs = env.obs
        scale, bias = action_bounds(self.ctx.robot, env.action_scale)
        return FastSacLearner(self.p.learner_config(), obs["policy"].shape[1], obs["critic"].shape[1],
                              env.num_actions, scale, bias, device=self.p.device)

    def _read_checkpoint(self, path: Path, key: str = "resume") -> dict:
        try:
            ckpt = torch.load(path, map_location=self.p.device, weights_only=False)
        except Exception as exc:
            raise ConfigError(f"{key}: {path} is not a readable checkpoint ({type(exc).__name__}: {exc})") from None
        if not isinstance(ckpt, dict) or ckpt.get("algorithm") != ALGORITHM:
            keys = sorted(ckpt)[:4] if isinstance(ckpt, dict) else type(ckpt).__name__
            made_by = ("rsl-rl" if isinstance(ckpt, dict) and "actor_state_dict" in ckpt else
                       ckpt.get("algorithm", "another program") if isinstance(ckpt, dict) else "another program")
            raise ConfigError(f"{key}: {path} is a {made_by} checkpoint (keys {keys}), not a fast_sac one; "
                              f"algo=fast_sac starts only from fast_sac runs")
        return ckpt

    def _restore(self, learner: FastSacLearner, ckpt: dict, path: Path) -> None:
        try:
            learner.load_state_dict(ckpt["learner"])
        except (RuntimeError, KeyError, ValueError) as exc:
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
            raise ConfigError(f"resume: {path} does not match this config's networks or observations ({first})") from None

    def check_resume(self, path: Path) -> None:
        """Fail before anything is written if ``resume`` is no fast_sac checkpoint of these networks."""
        ckpt_path = find_checkpoint(Path(path))
        env = self.ctx.make_env(num_envs=1, training=True)
        try:
            self._restore(self._learner(env), self._read_checkpoint(ckpt_path), ckpt_path)
        finally:
            env.close()

    # -- checkpoints ----------------------------------------------------------------------------
    def _save(self, learner: FastSacLearner, replay: ReplayBuffer, step: int, sampler: torch.Generator,
              train_dir: Path, env: Any, stats: "_EpisodeStats") -> Path:
        """``model_<step>.pt``: networks, optimisers, random generators, the env's state (CPU MuJoCo:
        kfa.env.snapshot) and the episode statistics; with ``algo.save_replay`` also ``replay_<step>.pt``."""
        state = {"algorithm": ALGORITHM, "step": step, "learner": learner.state_dict(),
                 "rng": {"torch": torch.get_rng_state(), "replay": sampler.get_state()},
                 "env": env.snapshot() if env.backend == "mujoco" else None, "stats": capture(stats),
                 "env_config": env_config_record(self.ctx.cfg),
                 "params": {"num_atoms": self.p.num_atoms, "v_min": learner.support_range[0],
                            "v_max": learner.support_range[1], "batch_size": self.p.batch_size}}
        path = train_dir / f"model_{step}.pt"
        atomic_write(path, lambda tmp: torch.save(state, tmp))
        if self.p.save_replay:
            atomic_write(train_dir / f"replay_{step}.pt", lambda tmp: torch.save(replay.state_dict(), tmp))
        return path

    # -- training -------------------------------------------------------------------------------
    def train(self) -> dict[str, Any]:
        p, ctx = self.p, self.ctx
        dev = torch.device(p.device)
        env = ctx.make_env(training=True, final_obs=True)
        train_dir = ctx.run_dir / "train"
        train_dir.mkdir(parents=True, exist_ok=True)
        learner = self._learner(env)
        sampler = torch.Generator(device=dev)
        sampler.manual_seed(int(ctx.seed))
        replay = ReplayBuffer(env.num_envs, p.buffer_size_per_env, env.obs["policy"].shape[1],
                              env.obs["critic"].shape[1], env.num_actions, device=dev)
        stats = _EpisodeStats(env.num_envs)
        start, critics_loaded = self._begin(learner, replay, sampler, env, stats, train_dir)
        per_env = max(1, p.batch_size // env.num_envs)
        critic_step, actor_step = learner.update_critics, learner.update_actor
        if p.compile:
            critic_step, actor_step = torch.compile(critic_step), torch.compile(actor_step)
        writer = make_log_writer(ctx, train_dir)
        watch = SupportWatch(p.gamma, p.support_margin, p.support_from_reward)
        clock, checkpoints = WallClock(p.max_time_s), CheckpointClock(p.save_every_s)
        losses: dict[str, list[torch.Tensor]] = collections.defaultdict(list)
        bar = tqdm(total=p.max_steps, initial=min(start, p.max_steps), desc="train (FastSAC)",
                   disable=not ctx.progress, unit="step", dynamic_ncols=True)
        every = max(1, p.max_steps // 20)
        to_t = lambda a: torch.as_tensor(a, device=dev)  # noqa: E731
        step = start
        try:
            while step < p.max_steps and not clock.spent:
                self._collect(env, learner, replay, stats, to_t)
                step += 1
                if replay.added > p.learning_starts:  # also after a resume that refilled the replay
                    if p.support_from_reward and learner.critic_updates == 0 and not critics_loaded:
                        self._support_from_replay(learner, replay)
                    learner.freeze_policy = learner.critic_updates < p.critic_warmup_updates
                    drawn = learner.normalize_batch(replay.sample(per_env, sampler, batches=p.num_updates))
                    for update in learner.update_batches(drawn, p.policy_frequency, critic_step, actor_step):
                        for k, v in update.items():
                            losses[k].append(v)
                bar.update(1)
                if step % p.log_interval == 0 or step == p.max_steps or clock.spent:
                    row = self._log_row(stats, losses, learner, step, env.num_envs, clock.elapsed)
                    for k, v in row.items():
                        writer.add_scalar(k, v, step)
                    watch.check(row, learner.support_range, replay.data["rewards"][:, : len(replay)], step)
                    writer.flush_row()
                    bar.set_postfix(reward=f"{row.get('Training/mean_reward', float('nan')):.2f}",
                                    ep_len=f"{row.get('Training/mean_episode_length', float('nan')):.0f}")
                if not ctx.progress and (step % every == 0 or step == p.max_steps):
                    self._log_progress(stats, learner, step, start, clock.elapsed)
                if step % p.save_interval == 0 or checkpoints.due():
                    self._save(learner, replay, step, sampler, train_dir, env, stats)
                    checkpoints.saved()
            if step > start:
                self._save(learner, replay, step, sampler, train_dir, env, stats)
            if clock.spent and step < p.max_steps:
                log.info("train: algo.max_time_s=%g s spent after env step %d of %d; stopped there", p.max_time_s,
                         step, p.max_steps)
        finally:
            bar.close()
            with contextlib.suppress(Exception):
                writer.stop()
            env.close()
        self.learner = learner
        return {"env_steps": step, "resumed_from": start if ctx.resume else None,
                "total_env_steps": int(step * env.num_envs), "gradient_updates": learner.critic_updates,
                "actor_updates": learner.actor_updates, "c51_support": list(learner.support_range),
                "train_time_s": round(clock.elapsed, 1), **self.provenance_record()}

    def _begin(self, learner: FastSacLearner, replay: ReplayBuffer, sampler: torch.Generator, env: Any,
               stats: "_EpisodeStats", train_dir: Path) -> tuple[int, bool]:
        """Where training starts: a resumed checkpoint (its step, replay and clocks) or a warm start
        (``algo.init_from``) or scratch. Returns the first env step and whether the critics were loaded."""
        p, ctx = self.p, self.ctx
        start = 0
        if ctx.resume is not None:
            start, ckpt = self._resume(learner, replay, sampler, train_dir)
            changed = env_config_changes(ckpt.get("env_config"), ctx.cfg) if ckpt.get("env") is not None else []
            if ckpt.get("env") is not None and env.backend == "mujoco" and not changed:
                env.restore(ckpt["env"])
                restore(stats, ckpt["stats"])
                log.info("resume: the environments and episode statistics continue where the checkpoint was%s",
                         " (bit-exact: with the replay buffer)" if replay.added else " (the replay buffer refills)")
            else:
                env.resume_clocks(start)  # one vectorised env step is one control step
                if changed:
                    log.info("resume: the environments start afresh: this run's %s differ from the checkpoint's",
                             ", ".join(changed))
        elif self.source is not None:
            self._warm_start(learner, env)
            log.info("%s: %s (%s)%s", warm_start.KEY, self.source[0], self.source[1],
                     f"; the first {p.critic_warmup_updates} critic updates leave the actor frozen"
                     if p.critic_warmup_updates else "")
        learner.freeze_obs_norm = self.source is not None and not p.init_normalizer_update
        if self.source is not None and ctx.resume is None and p.anchor_weight > 0:
            learner.set_anchor()
        critics_loaded = ctx.resume is not None or (self.source is not None and self.source[1] == "checkpoint")
        return start, critics_loaded

    def _log_progress(self, stats: "_EpisodeStats", learner: FastSacLearner, step: int, start: int,
                      elapsed: float) -> None:
        """One progress line for runs without a progress bar (logs, sweeps), with its ETA."""
        p = self.p
        log.info("train: env step %d/%d, %d updates, mean return %.2f, episode length %.0f steps, %.0f s, %s",
                 step, p.max_steps, learner.critic_updates,
                 np.mean(stats.returns) if stats.returns else float("nan"),
                 np.mean(stats.lengths) if stats.lengths else float("nan"), elapsed,
                 eta(step - start, p.max_steps - step, elapsed))

    def _resume(self, learner: FastSacLearner, replay: ReplayBuffer, sampler: torch.Generator,
                train_dir: Path) -> tuple[int, dict]:
        """Restore networks, optimisers, RNG states and (when saved) the replay buffer from the
        ``resume`` checkpoint; returns its env step and the checkpoint."""
        p = self.p
        ckpt_path = find_checkpoint(Path(self.ctx.resume))
        ckpt = self._read_checkpoint(ckpt_path)
        self._restore(learner, ckpt, ckpt_path)
        start = int(ckpt["step"])
        torch.set_rng_state(ckpt["rng"]["torch"])
        sampler.set_state(ckpt["rng"]["replay"])
        replay_file = ckpt_path.with_name(f"replay_{start}.pt")
        if replay_file.is_file():
            replay.load_state_dict(torch.load(replay_file, map_location=torch.device(p.device), weights_only=False))
        log.info("resume: %s at env step %d (%s)", ckpt_path, start,
                 "with its replay buffer" if replay_file.is_file() else "replay buffer refilled from scratch")
        if start >= p.max_steps:
            keep_checkpoint(ckpt_path, train_dir)
            log.warning("resume: %s is at env step %d, already at algo.max_steps=%d; nothing to train, "
                        "evaluating that checkpoint (copied to train/)", ckpt_path, start, p.max_steps)
        return start, ckpt

    @staticmethod
    def _collect(env: Any, learner: FastSacLearner, replay: ReplayBuffer, stats: "_EpisodeStats", to_t) -> None:
        """One env step of the exploring actor into the replay buffer (time-outs bootstrap from the
        true final observation) and the episode statistics."""
        obs_a, obs_c = to_t(env.obs["policy"]), to_t(env.obs["critic"])
        actions = learner.act(obs_a)
        res = env.step(actions if env.xp is not np else actions.cpu().numpy().astype(np.float64))
        next_a, next_c = to_t(res.obs["policy"]), to_t(res.obs["critic"])
        truncated = to_t(res.truncated)
        if "final_obs" in res.info:
            t = truncated[:, None]
            next_a = torch.where(t, to_t(res.info["final_obs"]["policy"]), next_a)
            next_c = torch.where(t, to_t(res.info["final_obs"]["critic"]), next_c)
        replay.add(obs=obs_a, critic_obs=obs_c, actions=actions, rewards=to_t(res.reward).float(),
                   next_obs=next_a, next_critic_obs=next_c, terminated=to_t(res.terminated), truncated=truncated)
        stats.add(to_numpy(res.reward), to_numpy(res.terminated | res.truncated), res.info)

    def _support_from_replay(self, learner: FastSacLearner, replay: ReplayBuffer) -> None:
        """``support_from_reward``: the critics' support from the rewards stored so far."""
        rewards = replay.data["rewards"][:, : len(replay)]
        try:
            v_min, v_max = support_from_rewards(rewards, self.p.gamma, self.p.support_margin)
        except ValueError as exc:
            log.warning("algo.support_from_reward: %s; keeping [algo.v_min, algo.v_max] = [%g, %g]", exc,
                        *learner.support_range)
            return
        learner.set_support(v_min, v_max)
        log.info("algo.support_from_reward: C51 support [%.4g, %.4g] from %d rewards in [%.3g, %.3g] per step "
                 "(gamma %g, margin %g)", v_min, v_max, rewards.numel(), float(rewards.min()), float(rewards.max()),
                 self.p.gamma, self.p.support_margin)

    @staticmethod
    def _log_row(stats: _EpisodeStats, losses: dict, learner: FastSacLearner, step: int, num_envs: int,
                 elapsed: float) -> dict[str, float]:
        row = stats.pop()
        names = {"critic_loss": "Loss/critic", "actor_loss": "Loss/actor", "alpha_loss": "Loss/alpha",
                 "entropy": "Policy/entropy", "alpha": "Policy/alpha"}
        for k, vals in losses.items():
            row[names.get(k, k if "/" in k else f"Loss/{k}")] = float(torch.stack(vals).float().mean())
        losses.clear()
        row["Policy/actor_frozen"] = float(learner.freeze_policy)
        row.update({"Perf/total_env_steps": float(step * num_envs), "Perf/gradient_updates": float(learner.critic_updates),
                    "Perf/wall_time_s": float(elapsed)})
        return row

    # -- evaluation and export ------------------------------------------------------------------
    def load_checkpoint(self, path: Path) -> dict[str, Any]:
        """Prepare ``policy()`` from a checkpoint (file or run folder) without training (``kfa.eval``)."""
        ckpt_path = find_checkpoint(Path(path))
        env = self.ctx.make_env(num_envs=1, training=False)
        try:
            learner = self._learner(env)
        finally:
            env.close()
        ckpt = self._read_checkpoint(ckpt_path)
        self._restore(learner, ckpt, ckpt_path)
        self.learner = learner
        return {"checkpoint": str(ckpt_path), "env_steps": int(ckpt["step"])}

    def policy(self):
        if self.learner is None:
            raise RuntimeError("fast_sac.policy() called before train()")
        module = PolicyModule(self.learner)

        def act(env) -> np.ndarray:
            with torch.inference_mode():
                return module(torch.as_tensor(env.obs["policy"])).numpy().astype(np.float64)

        return act

    def onnx_module(self) -> torch.nn.Module:
        """Raw policy observation (B, D) → deterministic action (B, J), normaliser inside."""
        if self.learner is None:
            raise RuntimeError("fast_sac.onnx_module() called before train()")
        return PolicyModule(self.learner)
