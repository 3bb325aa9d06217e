# FastSAC, holosoma's semantics (method.md §7; kfa/plugins/algorithm/fast_sac.py, kfa/fastsac/).
# Budget and sizes come from compute.fast_sac (cpu: 2 cores, about 8 min; gpu: the authors' sizes).
name: fast_sac
device: ${compute.device}
max_steps: ${compute.fast_sac.max_steps}  # vectorised env steps (each adds env.num_envs transitions)
num_envs: ${oc.select:compute.fast_sac.num_envs,${compute.num_envs}}  # training envs (env.num_envs reads it): compute.num_envs unless the preset measured another for FastSAC (cpu_long: 256, PPO there 512)
max_time_s: null  # wall-clock budget in s: stop after the step that crosses it
save_every_s: ${oc.select:compute.save_every_s,null}  # wall-clock checkpoints: one at least this often, s (compute=cpu_long: 600; null: by interval only)
learning_starts: 10  # env steps before the first update
batch_size: ${compute.fast_sac.batch_size}  # transitions per update, batch_size // num_envs from each env
num_updates: ${compute.fast_sac.num_updates}  # critic updates per env step
policy_frequency: 2  # one actor update after every 2nd critic update
buffer_size_per_env: 1024  # replay capacity per env; one-step returns
actor_hidden_dims: ${compute.fast_sac.actor_hidden_dims}  # Linear-LayerNorm-SiLU blocks
critic_hidden_dims: ${compute.fast_sac.critic_hidden_dims}
num_critics: 2  # independent C51 critics, each trained toward its own target; the actor uses their mean
num_atoms: ${compute.fast_sac.num_atoms}
v_min: -20.0  # C51 support [v_min, v_max]: the authors' [-20, 20]; kfa_paper's returns need wider (docs/config.md#fastsac)
v_max: 20.0
support_from_reward: false  # true: support = support_margin * (min r, max r) / (1 - gamma) from the rewards before the first update
support_margin: 1.5
log_std_min: -5.0
log_std_max: 0.0
layer_norm: true
gamma: ${compute.fast_sac.gamma}  # gpu: 0.99 (the authors' tracking value); cpu: 0.97 (docs/config.md#fastsac)
tau: ${compute.fast_sac.tau}  # Polyak rate of the target critics; gpu 0.05, cpu 0.125
alpha_init: 0.001
autotune_alpha: true
target_entropy_ratio: 0.5  # target entropy = -0.5 * num_actions
actor_lr: 3.0e-4
critic_lr: 3.0e-4
alpha_lr: 3.0e-4
betas: [0.9, 0.95]
weight_decay: 0.001  # AdamW, actor and critics
alpha_weight_decay: 0.0  # holosoma's alpha AdamW keeps the default 0.01, which drifts log(alpha) toward 0
max_grad_norm: 0.0  # 0: no clipping
obs_normalization: true  # empirical, separate for actor and critic, updated on sampled batches
amp: ${compute.fast_sac.amp}  # bf16 autocast on CUDA (no-op on CPU)
compile: ${compute.fast_sac.compile}
log_interval: ${compute.fast_sac.log_interval}
save_interval: ${compute.fast_sac.save_interval}
init_from: null  # warm start: a kfa fast_sac run folder or checkpoint, or a holosoma FastSAC .onnx (docs/config.md#warm-start)
init_log_std: null  # an ONNX start's log sigma for every joint (its log-sigma head is not exported); null: midpoint of [log_std_min, log_std_max] (-2.5)
init_normalizer_update: false  # false: the imported actor-observation statistics stay frozen; true: they keep updating
anchor_weight: 0.0  # warm starts: + anchor_weight * sum_j ((a - a_start) / scale_j)^2 in the actor loss (0: none; kfa's addition)
critic_warmup_updates: 0  # the first N critic updates leave the actor and alpha frozen (critics of an ONNX start begin from nothing)
save_replay: false  # write the replay buffer with each checkpoint (large; resume then repeats the same updates)
