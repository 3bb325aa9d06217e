"""Control steps per second of kfa's TrackingEnv with an experiment's rewards, terminations,
observations and episode starts on, against raw ``mujoco.rollout`` stepping of the same model
measured in the same run.

    python benchmarks/env_throughput.py [--experiment ablation_beyondmimic|kfa|...] [--envs 64 256]
        [--steps 200] [--threads 2] [--domain-rand kfa_authors]

``--experiment kfa`` has every paper term plus the recovery task on (GRSI starts, gates).
Both sides step the same states with the same thread pool; the ratio is what kfa's per-step work
(observations, rewards, terminations, resets, reference lookups) costs. Target ratio ≥ 0.6.

``--domain-rand NAME`` measures each size twice in the same run, without (``domain_rand=none``) and
with ``domain_rand=NAME`` (events, model variants, pushes); the raw baseline always steps the
nominal model (one MjModel for every environment), so the ratio includes what stepping the
variants costs. Target with ``kfa_authors``: ratio ≥ 0.55 at 256 envs.
"""

from __future__ import annotations

import argparse
import time

import numpy as np


def build(num_envs: int, threads: int, experiment: str, domain_rand: str = "none"):
    from hydra import compose, initialize_config_module

    from kfa.context import RunContext
    from kfa.motion import load_motion
    from kfa.motion.default_motion import SHIPPED
    from kfa.robot import robot_from_config
    from kfa.schema import register_schema

    register_schema()
    with initialize_config_module(version_base="1.3", config_module="kfa.conf"):
        cfg = compose("config", overrides=[f"+experiment={experiment}", f"compute.num_envs={num_envs}",
                                           f"compute.sim_threads={threads}", f"domain_rand={domain_rand}"])
    robot = robot_from_config(cfg.robot)
    ctx = RunContext(cfg=cfg, robot=robot, motion=load_motion(SHIPPED, robot), run_dir=None, seed=0)
    return ctx.make_env(training=True)


def measure(num_envs: int, steps: int, threads: int, repeats: int, experiment: str,
            domain_rand: str = "none") -> tuple[float, float, int]:
    env = build(num_envs, threads, experiment, domain_rand)
    rng = np.random.default_rng(0)
    actions = rng.uniform(-0.2, 0.2, size=(steps, num_envs, env.num_actions))
    for k in range(20):
        env.step(actions[k])
    best_env, best_raw = np.inf, np.inf
    resets = 0
    for _ in range(repeats):
        start_state = env.sim.state.copy()
        t = time.perf_counter()
        for k in range(steps):
            res = env.step(actions[k])
            resets += int((res.terminated | res.truncated).sum())
        best_env = min(best_env, time.perf_counter() - t)
        env.sim.state[:] = start_state  # raw physics from the same states, same PD targets
        targets = env.robot.default_joint_pos + env.action_scale * actions
        variants, env.sim.models = env.sim.models, [env.sim.model] * num_envs  # raw: the nominal model
        t = time.perf_counter()
        for k in range(steps):
            env.sim.step(targets[k])
        best_raw = min(best_raw, time.perf_counter() - t)
        env.sim.models = variants
    env.close()
    return steps * num_envs / best_env, steps * num_envs / best_raw, resets


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--experiment", default="ablation_beyondmimic")
    ap.add_argument("--envs", type=int, nargs="+", default=[64, 256])
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--domain-rand", default=None, metavar="NAME",
                    help="also measure with domain_rand=NAME (conf/domain_rand/NAME.yaml), beside domain_rand=none")
    args = ap.parse_args()
    sets = ["none"] if args.domain_rand in (None, "none") else ["none", args.domain_rand]
    print(f"experiment={args.experiment}")
    print(f"{'envs':>6} {'domain_rand':>12} {'kfa env steps/s':>16} {'raw rollout steps/s':>20} {'ratio':>7} {'resets':>7}")
    for n in args.envs:
        for dr in sets:
            env_sps, raw_sps, resets = measure(n, args.steps, args.threads, args.repeats, args.experiment, dr)
            print(f"{n:>6} {dr:>12} {env_sps:>16.0f} {raw_sps:>20.0f} {env_sps / raw_sps:>7.2f} {resets:>7}", flush=True)


if __name__ == "__main__":
    main()
