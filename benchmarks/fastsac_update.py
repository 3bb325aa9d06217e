"""FastSAC update throughput: kfa's updates (replay sampling, observation normalisation, the
update rules, loss bookkeeping) against a bare torch loop of the same networks and batch on
pre-made tensors, measured in the same run.

    python benchmarks/fastsac_update.py [--sizes cpu gpu] [--device cpu] [--threads 2] [--seconds 8]

For each size preset (``compute.fast_sac`` of conf/compute/<size>.yaml) it prints critic
updates/s of both and the ratio kfa / bare. Target on CPU: ratio ≥ 0.8 (kfa's overhead ≤ 20 %).
The bare loop is written here from the same formulas: two C51 critics with their own targets,
the squashed-Gaussian actor (every ``policy_frequency``-th update), the temperature and Polyak
steps, all with AdamW. Finishes in under 2 minutes on 2 cores.
"""

from __future__ import annotations

import argparse
import copy
import math
import time

import torch
from torch import nn


def trunk(inputs: int, hidden: list[int]) -> nn.Sequential:
    layers: list[nn.Module] = []
    for h in hidden:
        layers += [nn.Linear(inputs, h), nn.LayerNorm(h), nn.SiLU()]
        inputs = h
    return nn.Sequential(*layers)


class BareSac:
    """The same computation as kfa.fastsac.agent, inline and without kfa's classes."""

    def __init__(self, obs_dim, critic_dim, act_dim, actor_h, critic_h, atoms, device, policy_frequency=2):
        self.actor = nn.Sequential(trunk(obs_dim, actor_h), nn.Linear(actor_h[-1], 2 * act_dim)).to(device)
        self.critics = nn.ModuleList(nn.Sequential(trunk(critic_dim + act_dim, critic_h), nn.Linear(critic_h[-1], atoms))
                                     for _ in range(2)).to(device)
        self.targets = copy.deepcopy(self.critics).requires_grad_(False)
        self.log_alpha = torch.tensor([math.log(1e-3)], device=device, requires_grad=True)
        kw = dict(lr=3e-4, betas=(0.9, 0.95))
        self.opt_a = torch.optim.AdamW(self.actor.parameters(), weight_decay=1e-3, **kw)
        self.opt_c = torch.optim.AdamW(self.critics.parameters(), weight_decay=1e-3, **kw)
        self.opt_t = torch.optim.AdamW([self.log_alpha], weight_decay=0.0, **kw)
        self.support = torch.linspace(-20, 20, atoms, device=device)
        self.scale = torch.ones(act_dim, device=device)
        self.act_dim, self.pf, self.n = act_dim, policy_frequency, 0

    def sample(self, obs):
        mean, ls = self.actor(obs).split(self.act_dim, -1)
        ls = -5.0 + 2.5 * (torch.tanh(ls) + 1.0)
        u = mean + ls.exp() * torch.randn_like(mean)
        t = torch.tanh(u)
        lp = (-0.5 * ((u - mean) / ls.exp()) ** 2 - ls - 0.5 * math.log(2 * math.pi)
              - torch.log(1 - t * t + 1e-6) - torch.log(self.scale + 1e-6)).sum(-1)
        return t * self.scale, lp

    def update(self, b):
        k = self.support.numel()
        dz = 40.0 / (k - 1)
        with torch.no_grad():
            na, nlp = self.sample(b["next_obs"])
            boot = (~b["terminated"]).float()
            r = b["rewards"] - 0.99 * boot * self.log_alpha.exp() * nlp
            tz = (r[:, None] + 0.99 * boot[:, None] * self.support).clamp(-20, 20)
            pos = ((tz + 20) / dz).clamp(0, k - 1)
            lo, hi = pos.floor(), pos.ceil()
            same = (lo == hi).float()
            targets = []
            for t in self.targets:
                p = torch.softmax(t(torch.cat([b["next_critic_obs"], na], -1)), -1)
                m = torch.zeros_like(p)
                m.scatter_add_(1, lo.long(), p * (hi - pos + same))
                m.scatter_add_(1, hi.long(), p * (pos - lo))
                targets.append(m)
        x = torch.cat([b["critic_obs"], b["actions"]], -1)
        loss = sum(-(tg * torch.log_softmax(c(x), -1)).sum(-1).mean() for c, tg in zip(self.critics, targets))
        self.opt_c.zero_grad(set_to_none=True)
        loss.backward()
        self.opt_c.step()
        a_loss = (-self.log_alpha.exp() * (nlp + (-0.5 * self.act_dim))).mean()
        self.opt_t.zero_grad(set_to_none=True)
        a_loss.backward()
        self.opt_t.step()
        with torch.no_grad():
            dst, src = list(self.targets.parameters()), list(self.critics.parameters())
            torch._foreach_mul_(dst, 0.95)
            torch._foreach_add_(dst, src, alpha=0.05)
        self.n += 1
        if self.n % self.pf == 0:
            a, lp = self.sample(b["obs"])
            xa = torch.cat([b["critic_obs"], a], -1)
            q = torch.stack([(torch.softmax(c(xa), -1) * self.support).sum(-1) for c in self.critics]).mean(0)
            pl = (self.log_alpha.exp().detach() * lp - q).mean()
            self.opt_a.zero_grad(set_to_none=True)
            pl.backward()
            self.opt_a.step()


def env_dims() -> tuple[int, int, int]:
    """Policy and critic observation widths and action count of the default experiment."""
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
    from conftest import compose

    from kfa.env.tracking_env import TrackingEnv, env_config
    from kfa.motion.default_motion import SHIPPED
    from kfa.motion.io import load_motion
    from kfa.robot import robot_from_config

    cfg = compose(["+experiment=ablation_beyondmimic", "compute=smoke"])
    robot = robot_from_config(cfg.robot)
    env = TrackingEnv.from_config(robot, load_motion(SHIPPED, robot), env_config(cfg.env, num_envs=1, num_threads=1), cfg.reward,
                                  cfg.termination, cfg.observation, cfg.sampler, cfg.init_state)
    dims = env.obs["policy"].shape[1], env.obs["critic"].shape[1], env.num_actions
    env.close()
    return dims


def preset(name: str) -> dict:
    from pathlib import Path

    from omegaconf import OmegaConf

    return OmegaConf.to_container(OmegaConf.load(Path(__file__).resolve().parents[1] / "conf" / "compute" / f"{name}.yaml"))["fast_sac"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", nargs="+", default=["cpu", "gpu"])
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--seconds", type=float, default=8.0, help="measuring time per side and size (at least 3 updates)")
    ap.add_argument("--num-envs", type=int, default=256)
    args = ap.parse_args()
    torch.set_num_threads(args.threads)

    from kfa.fastsac.agent import FastSacLearner, LearnerConfig
    from kfa.fastsac.replay import ReplayBuffer

    obs_dim, critic_dim, act_dim = env_dims()
    dev = torch.device(args.device)
    print(f"FastSAC update throughput on {dev} ({args.threads} torch threads); obs {obs_dim}, critic obs {critic_dim}, "
          f"actions {act_dim}, {args.num_envs} envs")
    for size in args.sizes:
        s = preset(size)
        E = args.num_envs
        per_env = max(1, s["batch_size"] // E)
        B = per_env * E
        torch.manual_seed(0)
        lr = FastSacLearner(LearnerConfig(actor_hidden_dims=s["actor_hidden_dims"], critic_hidden_dims=s["critic_hidden_dims"],
                                          num_atoms=s["num_atoms"]), obs_dim, critic_dim, act_dim, torch.ones(act_dim),
                            torch.zeros(act_dim), device=args.device)
        rb = ReplayBuffer(E, 64, obs_dim, critic_dim, act_dim, device=dev)
        g = torch.Generator(device=dev).manual_seed(0)
        for _ in range(64):
            rb.add(obs=torch.randn(E, obs_dim, device=dev), critic_obs=torch.randn(E, critic_dim, device=dev),
                   actions=torch.rand(E, act_dim, device=dev) - 0.5, rewards=torch.randn(E, device=dev) * 0.1,
                   next_obs=torch.randn(E, obs_dim, device=dev), next_critic_obs=torch.randn(E, critic_dim, device=dev),
                   terminated=torch.rand(E, device=dev) < 0.05, truncated=torch.zeros(E, dtype=torch.bool, device=dev))
        bare = BareSac(obs_dim, critic_dim, act_dim, s["actor_hidden_dims"], s["critic_hidden_dims"], s["num_atoms"], dev)
        fixed = {k: v[0] for k, v in rb.sample(per_env, g).items()}
        losses: dict[str, list] = {}

        def kfa_round() -> int:
            drawn = lr.normalize_batch(rb.sample(per_env, g, batches=s["num_updates"]))
            for i in range(s["num_updates"]):
                b = {k: v[i] for k, v in drawn.items()}
                for k, v in lr.update_critics(b).items():
                    losses.setdefault(k, []).append(v)
                if lr.critic_updates % 2 == 0:
                    for k, v in lr.update_actor(b).items():
                        losses.setdefault(k, []).append(v)
            if len(losses.get("critic_loss", [])) >= 25:  # the training loop's log rows
                {k: float(torch.stack(v).mean()) for k, v in losses.items()}
                losses.clear()
            return s["num_updates"]

        def bare_round() -> int:
            for _ in range(s["num_updates"]):
                bare.update(fixed)
            return s["num_updates"]

        def rate(fn) -> float:
            fn()  # warm-up
            n, t0 = 0, time.perf_counter()
            while n < 3 or time.perf_counter() - t0 < args.seconds / 2:
                n += fn()
            return n / (time.perf_counter() - t0)

        bare_r = [rate(bare_round)]
        kfa_r = [rate(kfa_round)]
        bare_r.append(rate(bare_round))
        kfa_r.append(rate(kfa_round))
        b_rate, k_rate = max(bare_r), max(kfa_r)
        print(f"  {size:>4}: batch {B}, {s['num_atoms']} atoms, actor {s['actor_hidden_dims']}, critic "
              f"{s['critic_hidden_dims']}, {s['num_updates']} updates/step: kfa {k_rate:7.2f} updates/s, bare torch "
              f"{b_rate:7.2f} updates/s, ratio {k_rate / b_rate:.2f} (target >= 0.8)")


if __name__ == "__main__":
    main()
