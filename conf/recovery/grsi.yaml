# The recovery task (method.md §2): each episode starts from the reference with probability
# p_reference, otherwise from a gravity-settled fallen state (GRSI) while the reference starts
# at the sampled t0. The authors weighted tracking : recovery 1 : 1 (969) and 1 : 3 (0203,
# p_reference = 0.25).
p_reference: 0.5
fallen:
  name: grsi
shoulder_threshold: 1.0  # τ_h (m): the paper's value; 1_rc = |h_ref − h_robot| > τ_h
stand_epsilon: 0.1  # ε (m): the authors' "before stand" threshold
