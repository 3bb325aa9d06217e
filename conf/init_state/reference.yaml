# Start at the reference state of t0 plus the authors' uniform noise (method.md §4)
name: reference
joint_pos: 0.1
root_pos: [0.05, 0.05, 0.01]
root_rpy: [0.1, 0.1, 0.2]
root_lin_vel: [0.1, 0.1, 0.05]
root_ang_vel: 0.1
scale: 1.0
