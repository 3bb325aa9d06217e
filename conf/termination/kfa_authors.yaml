# The authors' released configuration (method.md §5/§6): bad tracking tolerated for 3.0 s in every
# episode, tracking or recovery, with elbows and knees checked besides ankles and wrists.
defaults:
  - kfa_paper
  - _self_
terms:
  bad_tracking:
    patience_episodes: all
    bodies: [left_ankle_roll_link, right_ankle_roll_link, left_wrist_yaw_link, right_wrist_yaw_link,
             left_elbow_link, right_elbow_link, left_knee_link, right_knee_link]
