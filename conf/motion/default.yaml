# The reference motion. path: null = kfa's shipped default (horse stance, punches, single-leg
# balance; kfa/assets/motions/). Any supported file: GMR qpos .npz, BeyondMimic/holosoma .npz,
# LAFAN1 G1 .csv (format: auto detects by suffix and keys). A folder of such files or a manifest
# (.yaml) is a motion library: one policy over all its clips (docs/motion_library.md).
path: null
format: auto
# default-pose padding (holosoma's motion command; the authors use 2.0 s each): seconds that move
# from the robot's default standing pose to the clip's first frame, and from its last frame back
prepend_default_pose_s: 0.0
append_default_pose_s: 0.0
# libraries only: keep the clips carrying any of these tags (a manifest's tags, e.g. [Ground]),
# and skip unreadable clips with a warning instead of refusing the run
tags: []
skip_bad: false
