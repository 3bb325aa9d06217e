"""rsl-rl's PPO, aware of the episode kind of each transition (tracking or recovery): kfa's extension
for the recovery task, not the paper's (docs/recovery.md).

- ``algo.advantage_normalization=per_episode_kind``: rsl-rl standardises the advantages of a rollout
  over all its transitions. A recovery rollout mixes tracking episodes (rewards of a few units per
  second) and fallen starts, whose before-stand penalties can be ten times larger, and one
  standardisation scales the tracking advantages down to noise next to the recovery ones. Here
  each kind is standardised over its own transitions, so both weigh alike in the policy loss.
- ``algo.actor_normalizer_episodes=tracking``: rsl-rl's actor normalises its observations with
  running statistics of every observation it was updated with. Fallen states move some of them
  by up to 1.7 standard deviations and widen others up to 7-fold (projected gravity, heights), so
  a tracking policy's inputs change meaning under it. Here the actor's statistics are updated
  from tracking transitions only; the critic's from all.

The returns, value targets, losses and everything else are rsl-rl's.
"""

from __future__ import annotations

import torch
from rsl_rl.algorithms import PPO

KIND_KEY = "episode_kind"  # extras key (RslVecEnv): True where the transition belongs to a recovery episode


class PerKindPPO(PPO):
    """PPO with per-kind advantage standardisation and/or tracking-only actor statistics (see above)."""

    def __init__(self, *args, per_kind_advantages: bool = True, actor_normalizer_episodes: str = "all",
                 **kwargs) -> None:
        super().__init__(*args, **kwargs)
        if per_kind_advantages and self.normalize_advantage_per_mini_batch:
            raise ValueError("advantage_normalization=per_episode_kind standardises whole rollouts: "
                             "set algorithm.normalize_advantage_per_mini_batch=false")
        self.per_kind_advantages = per_kind_advantages
        st = self.storage
        self.kinds = torch.zeros(st.num_transitions_per_env, st.num_envs, 1, dtype=torch.bool, device=self.device)
        if actor_normalizer_episodes == "tracking":
            self._tracking_only_actor_statistics()

    def _tracking_only_actor_statistics(self) -> None:
        """rsl-rl's update() hands the actor every observation of the rollout; pass it the tracking ones."""
        update = self.actor.update_normalization

        def tracking_only(obs) -> None:
            keep = ~self.kinds.flatten(0, 1).squeeze(-1)
            if int(keep.sum()) > 1:
                update(obs[keep])

        self.actor.update_normalization = tracking_only

    def process_env_step(self, obs, rewards, dones, extras):
        if KIND_KEY not in extras:
            raise KeyError(f"PerKindPPO needs extras[{KIND_KEY!r}] from the env (kfa's RslVecEnv gives it)")
        self.kinds[self.storage.step] = extras[KIND_KEY].to(self.device).view(-1, 1).bool()
        return super().process_env_step(obs, rewards, dones, extras)

    def compute_returns(self, obs) -> None:
        super().compute_returns(obs)  # rsl-rl's returns and its standardisation over the whole rollout
        if not self.per_kind_advantages:
            return
        adv = self.storage.advantages
        for mask in (self.kinds, ~self.kinds):  # a second standardisation per kind: invariant to the first
            if int(mask.sum()) > 1:
                a = adv[mask]
                adv[mask] = (a - a.mean()) / (a.std() + 1e-8)
