# ProtoMotions-style re-weighting by failure (kfa/plugins/clip_sampler/failure_adaptive.py).
name: failure_adaptive
decay: 0.82
floor: 1.0
ceiling: 20.0
use_manifest_weights: false
