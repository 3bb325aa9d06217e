"""rsl-rl's PPO with advantages standardised per episode kind (``algo.advantage_normalization=per_episode_kind``).

rsl-rl standardises the advantages of a rollout over all its transitions. With the recovery task a
rollout mixes tracking episodes (rewards of a few units per second) and fallen starts, whose
before-stand penalties can be ten times larger: one standardisation then scales the tracking
advantages down to noise next to the recovery ones. Here each kind (tracking, recovery) is
standardised over its own transitions, so both kinds weigh alike in the policy loss; the returns,
the value targets and everything else are rsl-rl's. kfa's extension, not the paper's (docs/recovery.md).
"""

from __future__ import annotations

import torch
from rsl_rl.algorithms import PPO

KIND_KEY = "episode_kind"  # extras key (RslVecEnv): 1 where the transition belongs to a recovery episode


class PerKindPPO(PPO):
    """PPO whose rollout advantages are standardised within each episode kind (see the module docstring)."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        if self.normalize_advantage_per_mini_batch:
            raise ValueError("advantage_normalization=per_episode_kind standardises whole rollouts: "
                             "set algorithm.normalize_advantage_per_mini_batch=false")
        st = self.storage
        self.kinds = torch.zeros(st.num_transitions_per_env, st.num_envs, 1, dtype=torch.bool, device=self.device)

    def process_env_step(self, obs, rewards, dones, extras):
        if KIND_KEY not in extras:
            raise KeyError(f"advantage_normalization=per_episode_kind needs extras[{KIND_KEY!r}] from the env")
        self.kinds[self.storage.step] = extras[KIND_KEY].to(self.device).view(-1, 1).bool()
        return super().process_env_step(obs, rewards, dones, extras)

    def compute_returns(self, obs) -> None:
        super().compute_returns(obs)  # rsl-rl's returns and its standardisation over the whole rollout
        adv = self.storage.advantages
        for mask in (self.kinds, ~self.kinds):  # a second standardisation per kind: invariant to the first
            n = int(mask.sum())
            if n > 1:
                a = adv[mask]
                adv[mask] = (a - a.mean()) / (a.std() + 1e-8)
