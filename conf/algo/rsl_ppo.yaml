# PPO through rsl-rl-lib's own OnPolicyRunner (BeyondMimic's PPO settings). Everything below
# `runner:` is handed to rsl-rl unchanged (see rsl-rl-lib 6.1's train_cfg).
name: rsl_ppo
max_iterations: ${compute.iterations}
device: ${compute.device}
max_time_s: null  # wall-clock budget in s: training stops after the iteration that crosses it (benchmarks/learning.py)
save_every_s: ${oc.select:compute.save_every_s,null}  # wall-clock checkpoints: one at least this often, s (compute=cpu_long: 600; null: by interval only)
# initial std per joint = this × the joint's reach (rad, default pose to its farthest limit) / env.action_scale,
# in place of runner.actor.distribution_cfg.init_std; 0.082 (e^-2.5) matches FastSAC's initial exploration
# (E[ΣΔa²] ≈ 1.9 rad² instead of 14.5 at init_std 0.5; docs/recovery.md). null: init_std for every joint
init_std_joint_reach: null
# batch: rsl-rl's advantage standardisation over the rollout; per_episode_kind: tracking and recovery
# transitions standardised apart (kfa's, for the recovery task: docs/recovery.md)
advantage_normalization: batch
# all: rsl-rl's actor observation statistics from every transition; tracking: from tracking-episode
# transitions only (kfa's, for the recovery task: docs/recovery.md)
actor_normalizer_episodes: all
init_from: null  # warm start: a kfa rsl_ppo run folder or checkpoint (actor, critic and normalisers; a fresh optimiser and iteration count)
init_from_learning_rate: source  # a warm start's first learning rate: source (where the source run's adaptive schedule ended) or preset (runner.algorithm.learning_rate)
runner:
  num_steps_per_env: ${compute.num_steps_per_env}
  save_interval: ${compute.save_interval}
  obs_groups: {actor: [policy], critic: [critic]}
  check_for_nan: true
  algorithm:
    class_name: PPO
    num_learning_epochs: 5
    num_mini_batches: 4
    learning_rate: 1.0e-3
    schedule: adaptive
    desired_kl: 0.01
    gamma: 0.99
    lam: 0.95
    entropy_coef: 0.005
    clip_param: 0.2
    value_loss_coef: 1.0
    use_clipped_value_loss: true
    max_grad_norm: 1.0
  actor:
    class_name: MLPModel
    hidden_dims: ${compute.actor_hidden_dims}
    activation: elu
    obs_normalization: true
    distribution_cfg:
      class_name: GaussianDistribution
      init_std: ${compute.init_std}
  critic:
    class_name: MLPModel
    hidden_dims: ${compute.critic_hidden_dims}
    activation: elu
    obs_normalization: true
