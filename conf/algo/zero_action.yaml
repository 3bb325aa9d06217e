# No training: the action 0 at every step (PD targets at the default pose). The floor every
# trained policy must beat (tracked time, what a motionless robot earns: kfa.eval --reward-report).
name: zero_action
