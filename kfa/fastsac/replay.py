"""A replay buffer of the last ``capacity`` transitions of every environment (one-step returns)."""

from __future__ import annotations

import torch

FIELDS = ("obs", "critic_obs", "actions", "rewards", "next_obs", "next_critic_obs", "terminated", "truncated")


class ReplayBuffer:
    """Per-environment ring buffers, (num_envs, capacity, ...) tensors on ``device``.

    ``next_obs`` of a time-out is the true final observation (not the reset one); ``terminated``
    marks failures (no bootstrap), ``truncated`` time-outs (bootstrapped).
    """

    def __init__(self, num_envs: int, capacity: int, obs_dim: int, critic_dim: int, num_actions: int,
                 device: str | torch.device = "cpu") -> None:
        self.num_envs, self.capacity = num_envs, capacity
        shape = lambda *d: (num_envs, capacity, *d)  # noqa: E731
        self.data = {
            "obs": torch.zeros(shape(obs_dim), device=device), "critic_obs": torch.zeros(shape(critic_dim), device=device),
            "actions": torch.zeros(shape(num_actions), device=device), "rewards": torch.zeros(shape(), device=device),
            "next_obs": torch.zeros(shape(obs_dim), device=device),
            "next_critic_obs": torch.zeros(shape(critic_dim), device=device),
            "terminated": torch.zeros(shape(), dtype=torch.bool, device=device),
            "truncated": torch.zeros(shape(), dtype=torch.bool, device=device),
        }
        self.added = 0  # transitions added per environment

    def __len__(self) -> int:
        return min(self.added, self.capacity)

    def add(self, **transition: torch.Tensor) -> None:
        """One transition of every environment; each field (num_envs, ...)."""
        slot = self.added % self.capacity
        for k in FIELDS:
            self.data[k][:, slot] = transition[k]
        self.added += 1

    def sample(self, per_env: int, generator: torch.Generator | None = None, batches: int = 1) -> dict[str, torch.Tensor]:
        """``batches`` batches of ``per_env`` uniformly drawn stored transitions from every
        environment, in one draw: each field (batches, num_envs·per_env, ...)."""
        if self.added == 0:
            raise RuntimeError("replay buffer is empty")
        dev = self.data["rewards"].device
        idx = torch.randint(0, len(self), (self.num_envs, batches, per_env), device=dev, generator=generator)
        rows = torch.arange(self.num_envs, device=dev)[:, None, None]
        return {k: v[rows, idx].transpose(0, 1).reshape(batches, self.num_envs * per_env, *v.shape[2:])
                for k, v in self.data.items()}

    def state_dict(self) -> dict:
        return {"added": self.added, "data": {k: v.cpu() for k, v in self.data.items()}}

    def load_state_dict(self, state: dict) -> None:
        for k, v in state["data"].items():
            if v.shape != self.data[k].shape:
                raise ValueError(f"replay field {k}: stored shape {tuple(v.shape)}, this config needs {tuple(self.data[k].shape)}")
            self.data[k].copy_(v)
        self.added = int(state["added"])
