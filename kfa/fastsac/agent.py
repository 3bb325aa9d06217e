"""FastSAC's learner: networks, targets, optimisers, temperature, normalisers and one update.

Semantics (holosoma's FastSAC, method.md §7):

* critic i is trained toward the C51 projection of its *own* target network's distribution at
  (s', a' ~ π(s')), with the soft reward r − γ·bootstrap·α·log π(a'|s'); no min over critics;
  bootstrap = 0 only on failures (time-outs bootstrap from the true final observation);
* the critic loss is the cross-entropy Σ_i E_batch[−Σ_k p_target,k log p_i,k];
* the actor minimises E[α·log π(a|s) − mean_i Q_i(s, a)] with a reparameterised a; after a warm
  start with ``anchor_weight`` λ > 0 it adds λ·E[Σ_j ((μ_a − μ_a,start) / scale_j)²], the squared
  distance (tanh units) of its deterministic action from the starting actor's (kfa's addition);
* the temperature loss is −α·(log π(a'|s') + H_target) (α = exp(log α)); H_target = −ratio·|A|;
* every target follows its critic by Polyak averaging with rate τ after each critic update.

Each critic update also reports the share of target mass the projection clipped onto the first
and the last atom (``C51/target_mass_v_min``, ``C51/target_mass_v_max``): a support too narrow
for the returns shows there.
"""

from __future__ import annotations

import contextlib
import copy
import math

import torch
import torch.nn.functional as F

from kfa.fastsac.c51 import clipped_mass, project
from kfa.fastsac.config import LearnerConfig
from kfa.fastsac.networks import CriticEnsemble, SquashedGaussianActor
from kfa.fastsac.normalizer import EmpiricalNormalizer


class FastSacLearner:
    """Everything that gradient updates change, with ``state_dict``/``load_state_dict`` for
    checkpoints. Observations passed to the update methods are already normalised."""

    def __init__(self, cfg: LearnerConfig, obs_dim: int, critic_dim: int, num_actions: int,
                 action_scale: torch.Tensor, action_bias: torch.Tensor, device: str = "cpu") -> None:
        self.cfg = cfg
        self.device = torch.device(device)
        self.actor = SquashedGaussianActor(obs_dim, num_actions, cfg.actor_hidden_dims, action_scale, action_bias,
                                           cfg.log_std_min, cfg.log_std_max, cfg.layer_norm).to(self.device)
        self.critics = CriticEnsemble(cfg.num_critics, critic_dim, num_actions, cfg.critic_hidden_dims, cfg.num_atoms,
                                      cfg.v_min, cfg.v_max, cfg.layer_norm).to(self.device)
        self.targets = copy.deepcopy(self.critics).requires_grad_(False)
        self.log_alpha = torch.tensor([math.log(cfg.alpha_init)], device=self.device, requires_grad=True)
        self.target_entropy = -cfg.target_entropy_ratio * num_actions
        adamw = lambda params, lr, wd: torch.optim.AdamW(params, lr=lr, betas=tuple(cfg.betas), weight_decay=wd)  # noqa: E731
        self.actor_opt = adamw(self.actor.parameters(), cfg.actor_lr, cfg.weight_decay)
        self.critic_opt = adamw(self.critics.parameters(), cfg.critic_lr, cfg.weight_decay)
        self.alpha_opt = adamw([self.log_alpha], cfg.alpha_lr, cfg.alpha_weight_decay)
        norm = lambda d: (EmpiricalNormalizer(d) if cfg.obs_normalization else torch.nn.Identity()).to(self.device)  # noqa: E731
        self.obs_norm, self.critic_norm = norm(obs_dim), norm(critic_dim)
        self.critic_updates = 0
        self.actor_updates = 0
        self.freeze_obs_norm = False  # a warm start's imported statistics stay as they are
        self.freeze_policy = False  # critic warm-up: critic updates only (no actor or α step)
        self.anchor: SquashedGaussianActor | None = None  # the starting actor of a warm start (set_anchor)

    @property
    def alpha(self) -> torch.Tensor:
        return self.log_alpha.exp()

    @property
    def support_range(self) -> tuple[float, float]:
        """The critics' [v_min, v_max] (a checkpoint restores it with the networks)."""
        support = self.critics.members[0].support
        return float(support[0]), float(support[-1])

    @torch.no_grad()
    def set_support(self, v_min: float, v_max: float) -> None:
        """Move every critic's and target's atoms onto [v_min, v_max] (before the first update: the
        logits keep their meaning only as a distribution over atom indices)."""
        if not v_min < v_max:
            raise ValueError(f"C51 support: v_min must be < v_max, got [{v_min}, {v_max}]")
        for net in (*self.critics, *self.targets):
            net.support.copy_(torch.linspace(v_min, v_max, net.support.numel(), device=net.support.device))

    def autocast(self):
        if self.cfg.amp and self.device.type == "cuda":
            return torch.autocast("cuda", dtype=torch.bfloat16)
        return contextlib.nullcontext()

    # -- normalisation --------------------------------------------------------------------------
    def normalize_batch(self, batch: dict[str, torch.Tensor]) -> dict[str, torch.Tensor]:
        """Update both normalisers on a sampled batch's observations (any leading dimensions; the
        actor's not while ``freeze_obs_norm``), then normalise its observations and next observations."""
        out = dict(batch)
        for norm, key in ((self.obs_norm, "obs"), (self.critic_norm, "critic_obs")):
            if isinstance(norm, EmpiricalNormalizer) and not (key == "obs" and self.freeze_obs_norm):
                norm.update(batch[key].reshape(-1, batch[key].shape[-1]))
            out[key] = norm(batch[key])
            out[f"next_{key}"] = norm(batch[f"next_{key}"])
        return out

    # -- losses ---------------------------------------------------------------------------------
    def critic_targets(self, batch: dict[str, torch.Tensor]) -> tuple[torch.Tensor, torch.Tensor]:
        """(C, B, K) projected target distributions, one per critic from its own target net, and
        the next actions' log-probabilities (B,)."""
        targets, next_log_prob, _ = self._targets(batch)
        return targets, next_log_prob

    def _targets(self, batch: dict[str, torch.Tensor]) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """:meth:`critic_targets` and (2,) the share of target mass clipped at v_min and at v_max,
        averaged over critics and batch."""
        with torch.no_grad():
            next_actions, next_log_prob = self.actor.sample(batch["next_obs"])
            bootstrap = (~batch["terminated"]).float()
            gamma = self.cfg.gamma
            soft_reward = batch["rewards"] - gamma * bootstrap * self.alpha.detach() * next_log_prob
            targets, clipped = [], []
            for target in self.targets:
                probs = torch.softmax(target(batch["next_critic_obs"], next_actions).float(), dim=-1)
                targets.append(project(probs, soft_reward, bootstrap, gamma, target.support))
                clipped.append(clipped_mass(probs, soft_reward, bootstrap, gamma, target.support))
        return torch.stack(targets), next_log_prob, torch.stack(clipped).mean(0)

    def critic_loss(self, batch: dict[str, torch.Tensor], targets: torch.Tensor) -> torch.Tensor:
        log_p = F.log_softmax(self.critics.logits(batch["critic_obs"], batch["actions"]).float(), dim=-1)
        return -(targets * log_p).sum(-1).mean(-1).sum()

    def actor_loss(self, batch: dict[str, torch.Tensor]) -> tuple[torch.Tensor, torch.Tensor]:
        actions, log_prob = self.actor.sample(batch["obs"])
        q = self.critics.mean_value(batch["critic_obs"], actions)
        loss = (self.alpha.detach() * log_prob - q).mean()
        if self.anchor is not None and self.cfg.anchor_weight > 0:
            loss = loss + self.cfg.anchor_weight * self.anchor_distance(batch["obs"])
        return loss, log_prob

    def anchor_distance(self, obs: torch.Tensor) -> torch.Tensor:
        """E_batch Σ_j ((a_j − a_start,j) / scale_j)² of the deterministic actions (tanh units)."""
        with torch.no_grad():
            start = self.anchor.deterministic(obs)
        return (((self.actor.deterministic(obs) - start) / self.actor.action_scale) ** 2).sum(-1).mean()

    def set_anchor(self) -> None:
        """Keep a frozen copy of the current actor as the anchor of ``anchor_weight``."""
        self.anchor = copy.deepcopy(self.actor).requires_grad_(False)

    def alpha_loss(self, log_prob: torch.Tensor) -> torch.Tensor:
        """Raises α when the policy's entropy (−log π) is below the target, lowers it above."""
        return (-self.alpha * (log_prob.detach() + self.target_entropy)).mean()

    # -- steps ----------------------------------------------------------------------------------
    def _step(self, opt: torch.optim.Optimizer, loss: torch.Tensor, params) -> torch.Tensor:
        opt.zero_grad(set_to_none=True)
        loss.backward()
        norm = torch.zeros((), device=self.device)
        if self.cfg.max_grad_norm > 0:
            norm = torch.nn.utils.clip_grad_norm_(params, self.cfg.max_grad_norm)
        opt.step()
        return norm

    def update_critics(self, batch: dict[str, torch.Tensor]) -> dict[str, torch.Tensor]:
        """One critic step, the temperature step, then the Polyak target update."""
        with self.autocast():
            targets, next_log_prob, clipped = self._targets(batch)
            loss = self.critic_loss(batch, targets)
        self._step(self.critic_opt, loss, self.critics.parameters())
        stats = {"critic_loss": loss.detach(), "C51/target_mass_v_min": clipped[0], "C51/target_mass_v_max": clipped[1]}
        if self.cfg.autotune_alpha and not self.freeze_policy:
            a_loss = self.alpha_loss(next_log_prob)
            self._step(self.alpha_opt, a_loss, [self.log_alpha])
            stats["alpha_loss"] = a_loss.detach()
        self.soft_update()
        self.critic_updates += 1
        stats["alpha"] = self.alpha.detach()[0]
        return stats

    def update_actor(self, batch: dict[str, torch.Tensor]) -> dict[str, torch.Tensor]:
        with self.autocast():
            loss, log_prob = self.actor_loss(batch)
        self._step(self.actor_opt, loss, self.actor.parameters())
        self.actor_updates += 1
        stats = {"actor_loss": loss.detach(), "entropy": -log_prob.detach().mean()}
        if self.anchor is not None:
            with torch.no_grad():
                stats["Policy/anchor_distance"] = self.anchor_distance(batch["obs"])
        return stats

    def update_batches(self, drawn: dict[str, torch.Tensor], policy_frequency: int, critic_step=None,
                       actor_step=None) -> list[dict[str, torch.Tensor]]:
        """One critic update per leading index of the normalised batches ``drawn`` (each field
        (U, B, ...)), and an actor update after every ``policy_frequency``-th critic update overall;
        ``critic_step``/``actor_step`` replace the methods (e.g. compiled). Returns their stats."""
        critic_step, actor_step = critic_step or self.update_critics, actor_step or self.update_actor
        stats = []
        for i in range(next(iter(drawn.values())).shape[0]):
            batch = {k: v[i] for k, v in drawn.items()}
            stats.append(critic_step(batch))
            if self.critic_updates % policy_frequency == 0 and not self.freeze_policy:
                stats.append(actor_step(batch))
        return stats

    @torch.no_grad()
    def soft_update(self) -> None:
        src = [p.data for p in self.critics.parameters()]
        dst = [p.data for p in self.targets.parameters()]
        torch._foreach_mul_(dst, 1.0 - self.cfg.tau)
        torch._foreach_add_(dst, src, alpha=self.cfg.tau)

    # -- acting ---------------------------------------------------------------------------------
    @torch.no_grad()
    def act(self, obs: torch.Tensor, deterministic: bool = False) -> torch.Tensor:
        """Actions for raw (un-normalised) policy observations (B, D)."""
        x = self.obs_norm(obs)
        with self.autocast():
            a = self.actor.deterministic(x) if deterministic else self.actor.explore(x)
        return a.float()

    # -- checkpoints ----------------------------------------------------------------------------
    def state_dict(self) -> dict:
        return {"actor": self.actor.state_dict(), "critics": self.critics.state_dict(),
                "targets": self.targets.state_dict(), "log_alpha": self.log_alpha.detach().clone(),
                "actor_optimizer": self.actor_opt.state_dict(), "critic_optimizer": self.critic_opt.state_dict(),
                "alpha_optimizer": self.alpha_opt.state_dict(), "obs_normalizer": self.obs_norm.state_dict(),
                "critic_obs_normalizer": self.critic_norm.state_dict(),
                "updates": {"critic": self.critic_updates, "actor": self.actor_updates},
                "anchor": self.anchor.state_dict() if self.anchor is not None else None}

    def load_state_dict(self, state: dict) -> None:
        self.load_networks(state)
        self.actor_opt.load_state_dict(state["actor_optimizer"])
        self.critic_opt.load_state_dict(state["critic_optimizer"])
        self.alpha_opt.load_state_dict(state["alpha_optimizer"])
        if state.get("anchor") is not None:
            self.set_anchor()
            self.anchor.load_state_dict(state["anchor"])
        self.critic_updates = int(state["updates"]["critic"])
        self.actor_updates = int(state["updates"]["actor"])


    def load_networks(self, state: dict) -> None:
        """The actor, critics, targets, log α and both normalisers of a :meth:`state_dict` (a warm
        start: optimisers and counters stay as they are)."""
        self.actor.load_state_dict(state["actor"])
        self.critics.load_state_dict(state["critics"])
        self.targets.load_state_dict(state["targets"])
        with torch.no_grad():
            self.log_alpha.copy_(state["log_alpha"].to(self.device))
        self.obs_norm.load_state_dict(state["obs_normalizer"])
        self.critic_norm.load_state_dict(state["critic_obs_normalizer"])


class PolicyModule(torch.nn.Module):
    """Raw policy observation (B, D) → deterministic action (B, A): normaliser + actor, for export."""

    def __init__(self, learner: FastSacLearner) -> None:
        super().__init__()
        self.norm = copy.deepcopy(learner.obs_norm).cpu().eval()
        self.actor = copy.deepcopy(learner.actor).cpu().eval()

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return self.actor.deterministic(self.norm(obs))
