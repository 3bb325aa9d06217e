# Batched MuJoCo tracking environment (kfa/env/tracking_env.py: EnvConfig)
num_envs: ${oc.select:algo.num_envs,${compute.num_envs}}  # an algorithm may set its own (FastSAC under compute=cpu_long)
physics_dt: 0.005
decimation: 4
episode_length_s: 10.0
action_scale: 1.0
num_threads: ${compute.sim_threads}
observation_noise: true
nonfinite_qvel: 1000.0
backend: ${compute.backend}  # mujoco (CPU) | mujoco_warp | auto; evaluation always runs on CPU MuJoCo
device: ${compute.device}  # mujoco_warp: where the worlds live (cpu | cuda | cuda:<n>)
nconmax: 96  # mujoco_warp: contacts per world (a fallen G1 has up to ~40)
njmax: 384  # mujoco_warp: constraint rows per world (a fallen G1 has up to ~190)
