# p(c) proportional to the manifest weight of each clip (kfa/plugins/clip_sampler/weights.py).
name: weights
