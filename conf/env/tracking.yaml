# Batched MuJoCo tracking environment (kfa/env/tracking_env.py: EnvConfig)
num_envs: ${compute.num_envs}
physics_dt: 0.005
decimation: 4
episode_length_s: 10.0
action_scale: 1.0
num_threads: ${compute.sim_threads}
observation_noise: true
nonfinite_qvel: 1000.0
