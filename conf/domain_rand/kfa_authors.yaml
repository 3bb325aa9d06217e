# Domain randomisation of the KungFuAthlete authors (method.md §8), as event plugins (kfa/plugins/event/).
# Training environments only; evaluation never randomises unless eval.domain_rand=true.
# Model events (friction, restitution, torso_com, pd_gains) run at startup on a pool of num_variants
# model variants; every environment draws a variant at each episode reset. See docs/config.md#domain-randomisation.
num_variants: 16  # K model variants (each one joint draw of all model events); K = num_envs: one per env
events:
  friction:  # MuJoCo has one sliding coefficient: mu = the static draw (coefficient: static | dynamic | mean)
    static_range: [0.3, 1.6]
    dynamic_range: [0.3, 1.2]
    coefficient: static
  restitution:  # contact damping at the nominal stiffness, from a rebound curve measured in MuJoCo; realised max(e, nominal rebound ~0.15-0.23)
    range: [0.0, 0.5]
  torso_com:  # m, body frame, U[-offset, offset] per axis
    body: torso_link
    offset: [0.025, 0.05, 0.05]
  pd_gains:  # kp, kd x U[0.9, 1.1], per joint
    kp_range: [0.9, 1.1]
    kd_range: [0.9, 1.1]
  joint_pos_bias:  # rad, PD-target zero offset U[-bias, bias] per joint, drawn at each reset
    bias: 0.025
  action_delay:  # control steps, U{0, 1} per environment, drawn at each reset
    steps: [0, 1]
  push:  # every U[1, 3] s per environment; world-frame root velocity += U[-v, v] per axis
    mode: interval
    interval_range_s: [1.0, 3.0]
    lin_vel: [0.5, 0.5, 0.2]  # m/s
    ang_vel: [0.52, 0.52, 0.78]  # rad/s
