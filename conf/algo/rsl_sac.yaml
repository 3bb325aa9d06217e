# SAC through rsl-rl-lib's own OffPolicyRunner (rsl-rl 6.x: categorical critics, reward
# normalisation, held exploration noise, 3-step returns), a second off-policy baseline.
# Everything below `runner:` is handed to rsl-rl unchanged, except runner.algorithm's
# replay_buffer_capacity and num_warmup_transitions, which kfa sets from the per-env counts here.
#
# Sizes. rsl-rl's defaults are GPU scale (100k uniform warm-up transitions, a 10M replay buffer,
# batch 2048, 16 updates per iteration). The compute groups cannot carry SAC keys, so the choices
# are here, sized for 2 CPU cores and scaling with ${compute.num_envs} (docs/config.md, algo=rsl_sac):
#   - env steps per iteration, iterations, networks, device: the compute budget, as for rsl_ppo
#     (cpu: 256 envs x 24 steps = 6144 transitions per iteration, 300 iterations = PPO's 1.84 M env
#     steps; smoke: 8 x 24, 2 iterations; gpu: 4096 x 24, 30k iterations, CUDA);
#   - no uniform warm-up (rsl-rl: 100k transitions = 16 cpu iterations of uniform actions, which
#     over the joint-limit bounds are falls and limit violations); updates from the first iteration;
#   - replay: 1000 steps per env (2 episodes of 500): 256k transitions on cpu (~0.9 GB: policy 160
#     + critic 286 floats, twice per transition), 4.1 M on gpu (~15 GB of GPU memory);
#   - 64 updates of batch 256 per iteration: on 2 cores about what collecting the 6144 steps costs;
#     each transition is sampled ~2.7 times while it is in the buffer. More, smaller steps than
#     16 x 1024 (the same compute), which did no better in a short comparison; not a tuned optimum.
#     For compute=gpu raise them (e.g. algo.runner.algorithm.batch_size=4096 num_updates=64).
name: rsl_sac
max_iterations: ${compute.iterations}
device: ${compute.device}
max_time_s: null  # wall-clock budget in s: training stops after the iteration that crosses it
save_every_s: ${oc.select:compute.save_every_s,null}  # wall-clock checkpoints: one at least this often, s (compute=cpu_long: 600; null: by interval only)
replay_steps_per_env: 1000  # replay capacity = this x env.num_envs transitions (last ~40 iterations)
warmup_steps_per_env: 0  # steps per env of uniform random actions before the first update (0: none)
# Squashed action bounds (actions are PD-target offsets from the default pose, x env.action_scale):
# null = per joint +-(largest distance from the default pose to a joint limit): 0.26 rad ankle roll
# ... 3.29 rad shoulder pitch, the deterministic start is the default pose (one +-2 rad for every
# joint drove ankle and waist targets far past their limits: dof_position_limits dominated the
# reward); a number b: +-b for every joint.
action_bound: null
runner:
  num_steps_per_env: ${compute.num_steps_per_env}
  save_interval: ${compute.save_interval}
  obs_groups: {actor: [policy], critic: [critic]}
  check_for_nan: true
  algorithm:
    class_name: SAC
    num_updates: 64
    batch_size: 256
    num_critics: 2
    num_return_steps: 3
    gamma: 0.99  # rsl-rl's default is 0.98; 0.99 as rsl_ppo (10 s episodes at 50 Hz)
    tau: 0.01
    actor_update_interval: 2
    actor_learning_rate: 3.0e-4
    critic_learning_rate: 3.0e-4
    alpha_learning_rate: 3.0e-4
    init_alpha: 0.001  # rsl-rl: 0.01. Lower, so that the entropy bonus does not push the std up before the
                       # critic is informative (log alpha moves ~lr per update: slowly in a CPU run)
    target_entropy_std: 0.15
    critic_loss_type: categorical
    num_bins: 101
    value_range: [-5.0, 5.0]  # normalised returns (reward_normalization_max_return 5)
    reward_normalization: true
    exploration_type: held
  actor:
    class_name: MLPModel
    hidden_dims: ${compute.actor_hidden_dims}
    activation: elu
    obs_normalization: true
    distribution_cfg:
      class_name: SquashedGaussianDistribution
      # action_range: set by kfa from algo.action_bound
      init_std: 0.05  # pre-squash sigma at the start: 0.05 x bound in action units (0.01 rad ankle roll, 0.16 rad hip pitch)
      std_range: [0.0067, 0.135]  # pre-squash sigma in [e^-5, e^-2] (rsl-rl: up to e^2, which SAC drove the
                                  # policy to on cpu: random targets, falls within 0.1 s)
  critic:
    class_name: QMLPModel
    hidden_dims: ${compute.critic_hidden_dims}
    activation: elu
    obs_normalization: true
