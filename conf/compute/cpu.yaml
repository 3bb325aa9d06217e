# Laptop / 2-core budget: the default experiment trains for about 8 minutes. A demonstration,
# not the paper's numbers.
device: cpu
num_envs: 256
sim_threads: 2
torch_threads: 2
iterations: 300
num_steps_per_env: 24
save_interval: 50
actor_hidden_dims: [256, 128, 64]
critic_hidden_dims: [256, 128, 64]
init_std: 0.5
eval_trials: 6
eval_recovery_trials: 16
eval_recovery_time_s: 10.0
