# No training: the reference joint angles are sent as PD targets. Shows how hard a motion is
# for the bare robot.
name: reference_replay
