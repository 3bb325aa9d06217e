# The cpu_long study's rows and helpers, sourced by run.sh and binding.sh (needs $repo, $compute, $seed).
preset() {  # a top-level value of the compute preset, or of the preset it extends (cpu)
  grep -h "^$1:" "$repo/conf/compute/$compute.yaml" "$repo/conf/compute/cpu.yaml" | head -1 | awk '{print $2}'
}
iterations=$(preset iterations)
steps=$(preset num_steps_per_env)
half=$((iterations / 2))
# recover_tracking_first's recovery.fallen_starts_after_steps (reference starts only before it)
delay=$(grep -h "fallen_starts_after_steps:" "$repo/conf/experiment/recover_tracking_first.yaml" | awk '{print $2}')
# the assist anneals over half of each row's fallen-start phase (control steps), then the policy trains without it
anneal_one=$(((iterations * steps - delay) / 2))
anneal_two=$((half * steps / 2))
declare -A V=(
  [baseline]="+experiment=ablation_beyondmimic"
  [recover_tracking_first]="+experiment=recover_tracking_first"
  # the probe that separates what holds the recovery row's tracking back: the same row with BeyondMimic's
  # z-only terminations in its tracking episodes (the baseline's), the 3 s bad-tracking patience kept for fallen starts
  [recover_tracking_first_zonly]="+experiment=recover_tracking_first termination=beyondmimic_recovery"
  # the probe of what lying still earns: the same row with its tracking terms paid only while 1_rc is
  # clear (reward=beyondmimic_recovery_upright), so a fallen robot that keeps still under a still
  # reference no longer matches its zero body velocities for reward
  [recover_tracking_first_upright]="+experiment=recover_tracking_first reward=beyondmimic_recovery_upright"
  [recover_tracking_first_hoist]="+experiment=recover_tracking_first assist=hoist assist.anneal_steps=$anneal_one"
  # two stages at the same total budget: the baseline's checkpoint at half the iterations (a tracking run
  # of the same seed), then the other half with fallen starts from the first step and the assist
  [two_stage_hoist]="+experiment=recover_tracking_first recovery.fallen_starts_after_steps=0 assist=hoist assist.anneal_steps=$anneal_two algo.init_from=@stage1@ algo.init_from_learning_rate=preset compute.iterations=$half"
  # recovery from a policy that tracks the clip: the baseline's final checkpoint (6/6 on 969), then a third of
  # the iterations with fallen starts from the first step (stand_value.py: a stand is worth little to a
  # policy that cannot track after it); a longer total budget than the other rows, reported as such
  [recover_from_tracking]="+experiment=recover_tracking_first recovery.fallen_starts_after_steps=0 algo.init_from=@tracking@ compute.iterations=$((iterations / 3))"
  [recover_fastsac_share]="+experiment=ablation_recover algo=fast_sac algo.support_from_reward=true observation=holosoma_wbt recovery.tracking_step_share=0.5"
)
checkpoint() {  # checkpoint() RUN N: train/model_N.pt of the run or of any part it was resumed into
  for part in "$1" "$1"_part*; do [ -f "$part/train/model_$2.pt" ] && { echo "$part/train/model_$2.pt"; return 0; }; done
  return 0  # none: an empty answer
}
known_row() {  # known_row VARIANT: exit 2 with one line for a name that is not a row
  [ -n "${V[$1]:-}" ] || { echo "unknown variant $1; known: ${!V[*]}" >&2; exit 2; }
}
