# The recovery task (method.md §2): each episode starts from the reference with probability
# p_reference, otherwise from a gravity-settled fallen state (GRSI; `fallen` is the init_state/grsi
# config) while the reference starts at the sampled t0. The authors weighted tracking : recovery
# 1 : 1 (969) and 1 : 3 (0203, p_reference = 0.25).
defaults:
  - /init_state@fallen: grsi
  - _self_

p_reference: 0.5
shoulder_threshold: 0.5  # τ_h (m), 1_rc = |h_ref − h_robot| > τ_h. The paper states 1.0, which flags none of
  # kfa's fallen G1 states (standing shoulders are at 1.03 m, lying 0.05–0.2 m: gaps 0.55–0.99 m);
  # 0.5 flags lying and low sitting. shoulder_threshold=1.0 is the paper's literal value (docs/recovery.md)
stand_epsilon: 0.1  # ε (m): the authors' "before stand" threshold
# Keep a share of training steps in tracking: with tracking_step_share set, p_reference is only the
# start value and adapts every control step towards that share of env-steps in tracking episodes
# (tracking episodes end at the first bad step, so at a fixed p = 0.5 most steps are fallen ones;
# docs/recovery.md). null: the paper's fixed p_reference.
tracking_step_share: null
share_gain: 0.01  # p changes by share_gain × (target − this step's tracking share) per control step
p_reference_min: 0.05
p_reference_max: 0.95
# a curriculum from tracking to recovery in one run: the first N training control steps (an rsl-rl
# iteration is num_steps_per_env of them) start every episode from the reference, then p_reference
# applies; 0: from the start (the paper's). Evaluation ignores it (docs/recovery.md)
fallen_starts_after_steps: 0
