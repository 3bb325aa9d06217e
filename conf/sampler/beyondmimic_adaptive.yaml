# BeyondMimic adaptive sampling (method.md §3)
name: beyondmimic_adaptive
bin_s: 1.0
alpha: 0.001
epsilon: 0.001
uniform_ratio: 0.1
kernel_size: 1  # BeyondMimic's default: no smoothing; > 1 raises the bins before a failure
kernel_lambda: 0.8
