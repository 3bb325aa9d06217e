"""Declared ranges of the numbers in ``algo.runner``, the rsl-rl train_cfg that ``rsl_ppo`` and
``rsl_sac`` pass to rsl-rl (kfa.ranges; a key that a run does not set is not checked)."""

from __future__ import annotations

from kfa.ranges import FINITE, Range

POSITIVE_INT = Range(ge=1)
UNIT = Range(ge=0, le=1)

RUNNER_RANGES = {
    "num_steps_per_env": POSITIVE_INT,
    "save_interval": POSITIVE_INT,
    "algorithm.num_learning_epochs": POSITIVE_INT,
    "algorithm.num_mini_batches": POSITIVE_INT,
    "algorithm.learning_rate": Range(gt=0),
    "algorithm.desired_kl": Range(gt=0),
    "algorithm.gamma": UNIT,
    "algorithm.lam": UNIT,
    "algorithm.entropy_coef": Range(ge=0),
    "algorithm.clip_param": Range(gt=0),
    "algorithm.value_loss_coef": Range(ge=0),
    "algorithm.max_grad_norm": Range(ge=0),
    "algorithm.num_updates": POSITIVE_INT,
    "algorithm.batch_size": POSITIVE_INT,
    "algorithm.num_critics": POSITIVE_INT,
    "algorithm.num_return_steps": POSITIVE_INT,
    "algorithm.tau": Range(gt=0, le=1),
    "algorithm.actor_update_interval": POSITIVE_INT,
    "algorithm.actor_learning_rate": Range(gt=0),
    "algorithm.critic_learning_rate": Range(gt=0),
    "algorithm.alpha_learning_rate": Range(gt=0),
    "algorithm.init_alpha": Range(gt=0),
    "algorithm.target_entropy_std": Range(gt=0),
    "algorithm.num_bins": Range(ge=2),
    "algorithm.value_range": FINITE,
    "actor.hidden_dims": POSITIVE_INT,
    "critic.hidden_dims": POSITIVE_INT,
    "actor.distribution_cfg.init_std": Range(gt=0),
    "actor.distribution_cfg.std_range": Range(gt=0),
}
