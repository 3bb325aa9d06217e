"""FastSAC's networks: a tanh-squashed Gaussian actor and distributional (C51) Q-critics, each an
MLP of Linear → LayerNorm → SiLU blocks."""

from __future__ import annotations

import math
from collections.abc import Sequence

import torch
from torch import nn


def mlp(inputs: int, hidden: Sequence[int], layer_norm: bool = True) -> tuple[nn.Sequential, int]:
    """Linear → LayerNorm → SiLU per hidden width; returns the trunk and its output width."""
    layers: list[nn.Module] = []
    width = inputs
    for h in hidden:
        layers += [nn.Linear(width, h), nn.LayerNorm(h) if layer_norm else nn.Identity(), nn.SiLU()]
        width = h
    return nn.Sequential(*layers), width


class SquashedGaussianActor(nn.Module):
    """π(a|s): u ~ N(μ(s), σ(s)), a = tanh(u)·scale + bias (per joint, env action units).

    log σ is squashed into [log_std_min, log_std_max] with tanh. The heads start at zero, so the
    first policy is the default pose with σ = exp(midpoint).
    """

    def __init__(self, obs_dim: int, num_actions: int, hidden: Sequence[int], action_scale: torch.Tensor,
                 action_bias: torch.Tensor, log_std_min: float = -5.0, log_std_max: float = 0.0,
                 layer_norm: bool = True) -> None:
        super().__init__()
        self.trunk, width = mlp(obs_dim, hidden, layer_norm)
        self.mean = nn.Linear(width, num_actions)
        self.log_std = nn.Linear(width, num_actions)
        for head in (self.mean, self.log_std):
            nn.init.zeros_(head.weight)
            nn.init.zeros_(head.bias)
        self.register_buffer("action_scale", action_scale.clone().float())
        self.register_buffer("action_bias", action_bias.clone().float())
        self.log_std_min, self.log_std_max = float(log_std_min), float(log_std_max)

    def distribution(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """(μ, log σ) of the pre-squash Gaussian for normalised observations (B, D)."""
        x = self.trunk(obs)
        squashed = torch.tanh(self.log_std(x))
        log_std = self.log_std_min + 0.5 * (self.log_std_max - self.log_std_min) * (squashed + 1.0)
        return self.mean(x), log_std

    def deterministic(self, obs: torch.Tensor) -> torch.Tensor:
        """tanh(μ)·scale + bias: the evaluation and deployment action."""
        mean, _ = self.distribution(obs)
        return torch.tanh(mean) * self.action_scale + self.action_bias

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return self.deterministic(obs)

    def sample(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """A reparameterised action (B, A) and its log-probability (B,) under the squashed policy."""
        mean, log_std = self.distribution(obs)
        std = log_std.exp()
        u = mean + std * torch.randn_like(mean)
        return self.squash(u, mean, log_std)

    def squash(self, u: torch.Tensor, mean: torch.Tensor, log_std: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """a = tanh(u)·scale + bias and log π(a) = log N(u; μ, σ) − Σ log(1 − tanh²u) − Σ log scale."""
        t = torch.tanh(u)
        gauss = -0.5 * ((u - mean) / log_std.exp()) ** 2 - log_std - 0.5 * math.log(2 * math.pi)
        log_prob = gauss - torch.log(1.0 - t.pow(2) + 1e-6) - torch.log(self.action_scale + 1e-6)
        return t * self.action_scale + self.action_bias, log_prob.sum(-1)

    @torch.no_grad()
    def explore(self, obs: torch.Tensor) -> torch.Tensor:
        """A sampled action for collecting experience."""
        return self.sample(obs)[0]


class DistributionalCritic(nn.Module):
    """Q(s, a) as logits over ``num_atoms`` fixed returns evenly spaced on [v_min, v_max]."""

    def __init__(self, obs_dim: int, num_actions: int, hidden: Sequence[int], num_atoms: int, v_min: float,
                 v_max: float, layer_norm: bool = True) -> None:
        super().__init__()
        trunk, width = mlp(obs_dim + num_actions, hidden, layer_norm)
        self.net = nn.Sequential(*trunk, nn.Linear(width, num_atoms))
        self.register_buffer("support", torch.linspace(v_min, v_max, num_atoms))

    def forward(self, obs: torch.Tensor, actions: torch.Tensor) -> torch.Tensor:
        return self.net(torch.cat([obs, actions], dim=-1))

    def value(self, obs: torch.Tensor, actions: torch.Tensor) -> torch.Tensor:
        """E[Z(s, a)] (B,)."""
        return (torch.softmax(self(obs, actions), dim=-1) * self.support).sum(-1)


class CriticEnsemble(nn.Module):
    """Independent distributional critics (FastSAC: two), each with its own parameters."""

    def __init__(self, count: int, *args, **kwargs) -> None:
        super().__init__()
        self.members = nn.ModuleList(DistributionalCritic(*args, **kwargs) for _ in range(count))

    def __len__(self) -> int:
        return len(self.members)

    def __iter__(self):
        return iter(self.members)

    def logits(self, obs: torch.Tensor, actions: torch.Tensor) -> torch.Tensor:
        """(C, B, K) logits of every member."""
        return torch.stack([m(obs, actions) for m in self.members])

    def mean_value(self, obs: torch.Tensor, actions: torch.Tensor) -> torch.Tensor:
        """Mean over members of E[Z_i(s, a)] (B,): what the actor maximises (no min)."""
        return torch.stack([m.value(obs, actions) for m in self.members]).mean(0)
