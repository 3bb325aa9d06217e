# Tracking only: every episode starts from the reference init-state source (init_state).
p_reference: 1.0
fallen: null
shoulder_threshold: 0.5  # τ_h (m): 1_rc = |h_ref − h_robot| > τ_h (h = mean shoulder height; the paper states 1.0, see grsi.yaml)
stand_epsilon: 0.1  # ε (m): reward gate below_reference = shoulders more than ε below the reference
