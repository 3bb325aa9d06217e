"""Record tracking states and every shipped reward set's per-term rewards on them:
tests/data/reward_states.npz, read by tests/test_reward_sets_recorded.py.

    python tests/data/record_reward_states.py

The states come from a seeded rollout of ``+experiment=kfa_authors_969`` (recovery 1 : 1, so
fallen, rising and standing robots; random actions, so every action term is non-zero). Rerun it
only when a reward is meant to change, and say so in the commit.
"""

from __future__ import annotations

import dataclasses
import json
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
OUT = HERE / "reward_states.npz"
REWARD_SETS = ("beyondmimic", "beyondmimic_recovery", "kfa_paper", "kfa_authors_969", "kfa_authors_0203")
NUM_ENVS, STEPS, EVERY = 12, 80, 4


def state_fields(state) -> dict[str, object]:
    """The state's dataclass fields, arrays copied (the cache left out)."""
    return {f.name: (np.array(getattr(state, f.name)) if isinstance(getattr(state, f.name), np.ndarray)
                     else getattr(state, f.name)) for f in dataclasses.fields(state) if f.name != "_index_cache"}


def term_rewards(reward_cfg, state) -> dict[str, np.ndarray]:
    """Each term's weighted, gated reward of one step (N,) under a reward set (no ramps)."""
    from kfa.env.terms import RewardManager

    manager = RewardManager.from_config(reward_cfg, state.num_envs, state.dt, training=False)
    manager.compute(state)
    return {name: np.array(v) for name, v in manager.episode_sums.items()}


def main() -> None:
    from conftest import compose
    from kfa.env.tracking_env import TrackingEnv, env_config
    from kfa.motion import load_motion
    from kfa.motion.default_motion import SHIPPED
    from kfa.robot import default_robot

    robot = default_robot()
    cfg = compose(["compute=smoke", "+experiment=kfa_authors_969"])
    env = TrackingEnv.from_config(robot, load_motion(SHIPPED, robot), env_config(cfg.env, num_envs=NUM_ENVS, num_threads=1),
                                  cfg.reward, cfg.termination, cfg.observation, cfg.sampler, cfg.init_state, seed=3,
                                  training=True, recovery=cfg.recovery)
    rng = np.random.default_rng(7)
    env.reset()
    states = []
    for k in range(STEPS):
        env.step(rng.normal(0.0, 0.4, (NUM_ENVS, env.num_actions)))
        if k % EVERY == EVERY - 1:
            states.append(state_fields(env.state))
    env.close()
    arrays: dict[str, np.ndarray] = {}
    constants = {}
    for name, value in states[0].items():
        if isinstance(value, np.ndarray) and name not in ("default_joint_pos", "joint_limits"):
            arrays[f"state/{name}"] = np.stack([s[name] for s in states])
        elif isinstance(value, np.ndarray):
            arrays[f"const/{name}"] = value
        else:
            constants[name] = list(value) if isinstance(value, tuple) else value
    from kfa.env.state import TrackingState

    for rs in REWARD_SETS:
        reward_cfg = compose(["compute=smoke", f"reward={rs}"]).reward
        per_step = [term_rewards(reward_cfg, TrackingState(**s)) for s in states]
        for term in per_step[0]:
            arrays[f"reward/{rs}/{term}"] = np.stack([p[term] for p in per_step])
    arrays["constants"] = np.array(json.dumps(constants))
    tmp = OUT.with_suffix(".tmp.npz")
    np.savez_compressed(tmp, **arrays)
    tmp.replace(OUT)
    gates = np.stack([s["recovering"] for s in states])
    print(f"{OUT}: {len(states)} states x {NUM_ENVS} envs, recovering share {gates.mean():.2f}, "
          f"{sum(k.startswith('reward/') for k in arrays)} reward arrays, {OUT.stat().st_size / 1e6:.2f} MB")


if __name__ == "__main__":
    main()
