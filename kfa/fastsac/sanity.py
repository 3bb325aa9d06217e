"""Sanity checks of FastSAC's learner on small problems (minutes on a 2-core CPU, seconds per test).

Run ``python -m kfa.fastsac.sanity`` after changing the learner. It trains kfa's own
:class:`~kfa.fastsac.agent.FastSacLearner` and :class:`~kfa.fastsac.replay.ReplayBuffer` (no copies)
on two problems and prints what they measure:

* **point reach**: a batched 2-D point mass. The observation is (position, goal) in m, the action
  in [-1, 1]² moves the point by 0.1·a m per step, the reward is 0.1·(1 − |p − goal|) per step,
  episodes time out after 50 steps (bootstrapped) and fail when the point leaves the 1.5 m box
  (not bootstrapped). With γ = 0 the greedy action is optimal, so it checks the actor, the critics
  and the C51 expectation together without any bootstrapping.
* **constant-reward backup**: the critics alone, trained on random states and actions with a
  constant reward r and no terminations, must reach E[Z] = r / (1 − γ); the spread of Z shows
  how slowly a wide C51 support collapses (the initial spread is about (v_max − v_min)/√12). A
  plain MSE critic with the same trunk and target updates runs beside it as the rate to match.
"""

from __future__ import annotations

import argparse
import copy
import math
import time

import torch

from kfa.fastsac.agent import FastSacLearner, LearnerConfig
from kfa.fastsac.networks import mlp
from kfa.fastsac.replay import ReplayBuffer

REACH_STEPS = 50  # episode length (time-out), control steps
REACH_STEP_M = 0.1  # displacement per unit action, m


class PointReach:
    """``num_envs`` 2-D point masses with goals, on CPU; :meth:`step` auto-resets finished ones."""

    obs_dim, num_actions = 4, 2

    def __init__(self, num_envs: int, seed: int = 0) -> None:
        self.gen = torch.Generator().manual_seed(seed)
        self.pos = torch.zeros(num_envs, 2)
        self.goal = torch.zeros(num_envs, 2)
        self.t = torch.zeros(num_envs, dtype=torch.long)
        self._reset(torch.ones(num_envs, dtype=torch.bool))

    def _reset(self, ids: torch.Tensor) -> None:
        k = int(ids.sum())
        self.pos[ids] = torch.rand(k, 2, generator=self.gen) * 2 - 1
        self.goal[ids] = torch.rand(k, 2, generator=self.gen) * 2 - 1
        self.t[ids] = 0

    @property
    def obs(self) -> torch.Tensor:
        return torch.cat([self.pos, self.goal], 1)

    def step(self, actions: torch.Tensor) -> dict[str, torch.Tensor]:
        """One step; returns reward, the next observation before any reset, terminated, truncated."""
        self.pos = self.pos + REACH_STEP_M * actions.clamp(-1, 1)
        self.t += 1
        reward = 0.1 * (1.0 - (self.pos - self.goal).norm(dim=1))
        terminated = self.pos.abs().amax(1) > 1.5
        truncated = (self.t >= REACH_STEPS) & ~terminated
        out = {"reward": reward, "next_obs": self.obs, "terminated": terminated, "truncated": truncated}
        self._reset(terminated | truncated)
        return out


def train_reach(cfg: LearnerConfig, env_steps: int, num_envs: int = 32, batch_size: int = 1024,
                num_updates: int = 2, policy_frequency: int = 2, seed: int = 0) -> FastSacLearner:
    """FastSAC's loop (act, store, ``num_updates`` critic updates, the actor every
    ``policy_frequency``-th) on :class:`PointReach`; returns the trained learner."""
    torch.manual_seed(seed)
    env = PointReach(num_envs, seed)
    learner = FastSacLearner(cfg, env.obs_dim, env.obs_dim, env.num_actions, torch.ones(2), torch.zeros(2))
    replay = ReplayBuffer(num_envs, 1024, env.obs_dim, env.obs_dim, env.num_actions)
    sampler = torch.Generator().manual_seed(seed)
    for _ in range(env_steps):
        obs = env.obs
        actions = learner.act(obs)
        res = env.step(actions)
        replay.add(obs=obs, critic_obs=obs, actions=actions, rewards=res["reward"], next_obs=res["next_obs"],
                   next_critic_obs=res["next_obs"], terminated=res["terminated"], truncated=res["truncated"])
        if replay.added > 10:
            drawn = learner.normalize_batch(replay.sample(max(1, batch_size // num_envs), sampler, batches=num_updates))
            learner.update_batches(drawn, policy_frequency)
    return learner


@torch.no_grad()
def reach_distance(learner: FastSacLearner, trials: int = 256, seed: int = 1) -> tuple[float, float]:
    """Mean start and final goal distance (m) of the deterministic policy over one episode."""
    env = PointReach(trials, seed)
    start = float((env.pos - env.goal).norm(dim=1).mean())
    pos = env.pos.clone()
    for _ in range(REACH_STEPS):
        pos = pos + REACH_STEP_M * learner.act(torch.cat([pos, env.goal], 1), deterministic=True).clamp(-1, 1)
    return start, float((pos - env.goal).norm(dim=1).mean())


def constant_backup(cfg: LearnerConfig, updates: int, reward: float = 0.1, batch: int = 1024, every: int = 500,
                    seed: int = 0) -> list[tuple[int, float, float]]:
    """Critic updates on random (s, a, s') with a constant reward; (update, mean E[Z], mean std of Z)
    of the first critic every ``every`` updates."""
    torch.manual_seed(seed)
    learner = FastSacLearner(cfg, 4, 4, 2, torch.ones(2), torch.zeros(2))
    gen = torch.Generator().manual_seed(seed)
    rows = []
    for i in range(1, updates + 1):
        obs = torch.rand(batch, 4, generator=gen) * 2 - 1
        nxt = torch.rand(batch, 4, generator=gen) * 2 - 1
        b = {"obs": obs, "critic_obs": obs, "next_obs": nxt, "next_critic_obs": nxt,
             "actions": torch.rand(batch, 2, generator=gen) * 2 - 1, "rewards": torch.full((batch,), reward),
             "terminated": torch.zeros(batch, dtype=torch.bool)}
        learner.update_critics(b)
        if i % every == 0 or i == updates:
            with torch.no_grad():
                critic = learner.critics.members[0]
                p = torch.softmax(critic(obs, b["actions"]), -1)
                mean = (p * critic.support).sum(-1)
                std = (p * (critic.support - mean[:, None]) ** 2).sum(-1).sqrt()
            rows.append((i, float(mean.mean()), float(std.mean())))
    return rows


def mse_backup(cfg: LearnerConfig, updates: int, reward: float = 0.1, batch: int = 1024, every: int = 500,
               seed: int = 0) -> list[tuple[int, float]]:
    """The same backup with a plain scalar critic (same trunk, AdamW and Polyak target, MSE to
    r + γ·Q_target): the rate E[Z] should match. (update, mean Q) every ``every`` updates."""
    torch.manual_seed(seed)
    trunk, width = mlp(4 + 2, cfg.critic_hidden_dims, cfg.layer_norm)
    critic = torch.nn.Sequential(trunk, torch.nn.Linear(width, 1))
    target = copy.deepcopy(critic).requires_grad_(False)
    opt = torch.optim.AdamW(critic.parameters(), lr=cfg.critic_lr, betas=tuple(cfg.betas), weight_decay=cfg.weight_decay)
    gen = torch.Generator().manual_seed(seed)
    rows = []
    for i in range(1, updates + 1):
        x = torch.cat([torch.rand(batch, 4, generator=gen) * 2 - 1, torch.rand(batch, 2, generator=gen) * 2 - 1], 1)
        nxt = torch.cat([torch.rand(batch, 4, generator=gen) * 2 - 1, torch.rand(batch, 2, generator=gen) * 2 - 1], 1)
        with torch.no_grad():
            y = reward + cfg.gamma * target(nxt).squeeze(-1)
        q = critic(x).squeeze(-1)
        loss = (q - y).pow(2).mean()
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
        with torch.no_grad():
            for p, t in zip(critic.parameters(), target.parameters()):
                t.mul_(1 - cfg.tau).add_(p, alpha=cfg.tau)
        if i % every == 0 or i == updates:
            rows.append((i, float(q.detach().mean())))
    return rows


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(prog="python -m kfa.fastsac.sanity", description=__doc__.split("\n\n")[0])
    ap.add_argument("--env-steps", type=int, default=500, help="point-reach env steps per row (32 envs, 2 updates each)")
    ap.add_argument("--backup-updates", type=int, default=3000, help="critic updates of the constant-reward backup")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    for key in ("env_steps", "backup_updates"):
        if getattr(args, key) < 1:
            ap.error(f"--{key.replace('_', '-')}: must be >= 1, got {getattr(args, key)}")
    torch.set_num_threads(max(1, min(2, torch.get_num_threads())))
    small = dict(actor_hidden_dims=[128, 128, 128], critic_hidden_dims=[128, 128, 128], num_atoms=51)
    print(f"point reach, {args.env_steps} env steps x 32 envs, 2 critic updates per step, nets 128-128-128; "
          "deterministic policy's goal distance (m) after one episode")
    print("| gamma | tau | atoms | support | start | final | s |\n| --- | --- | --- | --- | --- | --- | --- |")
    for gamma, tau, atoms in ((0.0, 0.05, 51), (0.99, 0.05, 51), (0.99, 0.05, 501), (0.97, 0.125, 51)):
        cfg = LearnerConfig(**{**small, "num_atoms": atoms, "gamma": gamma, "tau": tau})
        t0 = time.monotonic()
        learner = train_reach(cfg, args.env_steps, seed=args.seed)
        start, final = reach_distance(learner)
        print(f"| {gamma} | {tau} | {atoms} | [{cfg.v_min:g}, {cfg.v_max:g}] | {start:.3f} | {final:.3f} | "
              f"{time.monotonic() - t0:.0f} |", flush=True)
    for gamma, tau in ((0.99, 0.05), (0.97, 0.125)):
        cfg = LearnerConfig(**{**small, "num_atoms": 101, "gamma": gamma, "tau": tau, "obs_normalization": False,
                               "autotune_alpha": False})
        spread = (cfg.v_max - cfg.v_min) / math.sqrt(12)
        print(f"\nconstant reward 0.1, gamma {gamma}, tau {tau}, 101 atoms on [{cfg.v_min:g}, {cfg.v_max:g}]: "
              f"E[Z] should reach {0.1 / (1 - gamma):.3g}; predicted spread {spread:.1f}·γ^(τ·updates)")
        print("| updates | E[Z] | std of Z | predicted std | MSE critic's Q |\n| --- | --- | --- | --- | --- |")
        mse = dict(mse_backup(cfg, args.backup_updates, seed=args.seed))
        for n, mean, std in constant_backup(cfg, args.backup_updates, seed=args.seed):
            print(f"| {n} | {mean:.3f} | {std:.3f} | {spread * gamma ** (n * tau):.3f} | {mse[n]:.3f} |", flush=True)


if __name__ == "__main__":
    main()


__all__ = ["PointReach", "train_reach", "reach_distance", "constant_backup", "mse_backup", "main"]
