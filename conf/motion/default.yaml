# The reference motion. path: null = kfa's shipped default (horse stance, punches, single-leg
# balance; kfa/assets/motions/). Any supported file: GMR qpos .npz, BeyondMimic/holosoma .npz,
# LAFAN1 G1 .csv (format: auto detects by suffix and keys).
path: null
format: auto
