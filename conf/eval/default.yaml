# Evaluation in a fresh MuJoCo environment without randomisation (method.md §9).
num_trials: ${compute.eval_trials}
init_noise_scale: 0.5  # trial 0 starts exactly on the reference; trials k>0 with this fraction of the init_state noise
body_pos_threshold: 0.5  # m, vs the re-anchored reference
ori_threshold: 0.8  # rad, anchor orientation vs the re-anchored reference
start_frame: 0
max_frames: null  # null: the whole clip
continue_after_failure: false  # keep running after a failure to measure recovery
plot: true  # eval_tracking.png: body-position error per trial over time
video: ${compute.eval_video}  # eval_trial0.gif: trial 0 beside its reference (MuJoCo offscreen rendering, EGL on headless Linux)
video_frames: ${compute.eval_video_frames}  # most frames per GIF: the trial is thinned to fit (every 2nd frame or sparser)
# Recovery trials (method.md §9 Q3): held-out fallen GRSI states, the reference at start_frame
recovery_trials: ${compute.eval_recovery_trials}  # 0: none
recovery_seed: 1000003  # GRSI seed of the held-out states; must differ from recovery.fallen.seed
recovery_time_s: ${compute.eval_recovery_time_s}  # 10 s except under compute=smoke; back to tracking within this time (shoulder gap within tau_h, bad-tracking flags clear) ...
recovery_hold_s: 0.5  # ... and staying there this long; eval_recovery.gif shows the median get-up
recovered_termination: bad_tracking  # back to tracking = this termination (default parameters) does not fire, and the shoulder gap is within tau_h
# Contact-phase agreement (kfa.evaluation.contact): per foot, robot contact (vertical force) vs reference contact (height)
contact_force_threshold: 8.0  # N: a robot foot with more vertical contact force is in contact (feet_slip's threshold)
contact_height_threshold: 0.03  # m: a reference foot whose lowest collision point is this close to the floor is in contact
