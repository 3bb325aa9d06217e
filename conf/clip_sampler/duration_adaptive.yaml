# More starts on clips whose episodes end early (kfa/plugins/clip_sampler/duration_adaptive.py).
name: duration_adaptive
alpha: 0.05
epsilon: 0.01
uniform_ratio: 0.1
