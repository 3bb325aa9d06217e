"""Split FastSAC's logged entropy (−log π of the scaled action) into its three parts on a checkpoint:
the Gaussian part, the tanh Jacobian and the constant action-scale part (SquashedGaussianActor.squash).

    python experiments/learning/entropy_parts.py RUN_FOLDER [model_N.pt] [--envs 64] [--steps 50]

Policy observations come from a fresh evaluation env of the run (zero actions, no noise).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np
import torch
from omegaconf import OmegaConf

from kfa.launch.app import setup
from kfa.launch.schema import validate_config


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", type=Path)
    ap.add_argument("checkpoint", nargs="?", default=None, help="train/model_N.pt (default: the newest)")
    ap.add_argument("--envs", type=int, default=64)
    ap.add_argument("--steps", type=int, default=50)
    args = ap.parse_args()
    ckpts = sorted((args.run / "train").glob("model_*.pt"), key=lambda p: int(p.stem.split("_")[1]))
    if not (args.run / "resolved_config.yaml").is_file() or not ckpts:
        ap.error(f"{args.run}: not a run folder with train/model_<N>.pt checkpoints")
    ckpt = args.run / "train" / args.checkpoint if args.checkpoint else ckpts[-1]
    if not ckpt.is_file():
        ap.error(f"{ckpt}: no such checkpoint; there are {[p.name for p in ckpts]}")
    ctx, algo = setup(validate_config(OmegaConf.load(args.run / "resolved_config.yaml")), args.run, progress=False)
    algo.load_checkpoint(ckpt)
    learner = algo.learner
    env = ctx.make_env(num_envs=args.envs, training=False)
    obs = []
    for _ in range(args.steps):
        obs.append(torch.as_tensor(env.obs["policy"]))
        env.step(np.zeros((args.envs, env.num_actions)))
    env.close()
    with torch.no_grad():
        mean, log_std = learner.actor.distribution(learner.obs_norm(torch.cat(obs)))
        u = mean + log_std.exp() * torch.randn(mean.shape, generator=torch.Generator().manual_seed(0))
        t = torch.tanh(u)
        gauss = (-0.5 * ((u - mean) / log_std.exp()) ** 2 - log_std - 0.5 * math.log(2 * math.pi)).sum(-1).mean()
        tanh = (-torch.log(1 - t.pow(2) + 1e-6)).sum(-1).mean()
        scale = (-torch.log(learner.actor.action_scale + 1e-6)).sum()
    total = -(gauss + tanh + scale)
    print(f"{ckpt}: -log pi = {total:.2f} = Gaussian {-gauss:.2f} + tanh {-tanh:.2f} + action scale {-scale:.2f}; "
          f"mean log sigma {log_std.mean():.2f}; dims with |tanh u| > 0.99: {(t.abs() > 0.99).float().mean():.2f}; "
          f"alpha {float(learner.alpha):.2e}")


if __name__ == "__main__":
    main()
