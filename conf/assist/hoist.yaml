# kfa's get-up assist (not in the paper): an upward force on the pelvis and torso of recovery
# episodes while 1_rc, annealed to zero (kfa/env/assist.py, docs/recovery.md#assist-force-for-getting-up).
# Training only: evaluation never applies it, and metrics.json records that training used it.
name: hoist
bodies: [pelvis, torso_link]
weight_fraction: 0.6  # of the robot's weight m·g, in all (0.3 each); HoST pulls with about 60 %
schedule: linear  # linear: 1 → 0 over anneal_steps; adaptive: × decay whenever the stand-up rate passes stand_rate
anneal_steps: 4800  # training control steps (200 rsl-rl iterations of 24 steps) from the first fallen start
stand_rate: 0.5
decay: 0.8
window_episodes: 64
min_scale: 0.05
