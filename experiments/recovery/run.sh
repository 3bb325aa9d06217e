#!/usr/bin/env bash
# The recovery-learnability study (docs/recovery.md): variants of the recovery rows under
# compute=cpu, one after the other (2 cores: parallel runs only slow each other down).
# Usage, from anywhere:  bash experiments/recovery/run.sh [SEEDS] [MOTION] [VARIANT ...]
#   SEEDS: space-separated seeds (default "0"); MOTION: a motion file or "default";
#   VARIANT: names from the table below (default: all of them).
# recover_delay_pk: the same in one run (recovery.fallen_starts_after_steps=6000: 250 iterations of reference starts).
# curriculum_*: two stages at the same total budget of 300 PPO iterations: the first N iterations of
#   beyondmimic_kfa_term (tracking only, run it first), then 300 - N iterations of the recovery row.
# Each run lands in outputs/recovery/<motion tag>/<variant>_s<seed>/; collect.py builds the tables.
set -euo pipefail
repo=$(cd "$(dirname "$0")/../.." && pwd)
seeds=${1:-"0"}
motion=${2:-default}
shift $(( $# < 2 ? $# : 2 ))
declare -A V=(
  [recover]="+experiment=ablation_recover"
  [recover_std]="+experiment=ablation_recover algo.init_std_joint_reach=0.082"
  [recover_share]="+experiment=ablation_recover recovery.tracking_step_share=0.5"
  [recover_ramp]="+experiment=ablation_recover +reward.terms.action_rate.ramp_steps=3600 +reward.terms.penalty_action_rate_before_stand.ramp_steps=3600"
  [recover_std_patience]="+experiment=ablation_recover algo.init_std_joint_reach=0.082 termination.terms.bad_tracking.patience_episodes=all"
  [recover_std_share]="+experiment=ablation_recover algo.init_std_joint_reach=0.082 recovery.tracking_step_share=0.5"
  [beyondmimic_kfa_term]="+experiment=ablation_beyondmimic termination=kfa_paper"
  [recover_bm_term]="+experiment=ablation_recover termination=beyondmimic_recovery"
  [beyondmimic_kfa_term_grsi]="+experiment=ablation_beyondmimic termination=kfa_paper recovery=grsi"
  [beyondmimic_kfa_term_grsi_share]="+experiment=ablation_beyondmimic termination=kfa_paper recovery=grsi recovery.tracking_step_share=0.5"
  [recover_share_restart]="+experiment=ablation_recover recovery.tracking_step_share=0.5 env.end_of_motion=restart"
  [recover_std_share07]="+experiment=ablation_recover algo.init_std_joint_reach=0.082 recovery.tracking_step_share=0.7"
  [recover_std_share_hoist]="+experiment=ablation_recover algo.init_std_joint_reach=0.082 recovery.tracking_step_share=0.5 assist=hoist"
  [curriculum_150]="+experiment=ablation_recover recovery.tracking_step_share=0.5 algo.init_from=@stage1@/model_150.pt compute.iterations=150"
  [curriculum_250]="+experiment=ablation_recover recovery.tracking_step_share=0.5 algo.init_from=@stage1@/model_250.pt compute.iterations=50"
  [recover_std_share_pk]="+experiment=ablation_recover algo.init_std_joint_reach=0.082 recovery.tracking_step_share=0.5 algo.advantage_normalization=per_episode_kind"
  [curriculum_250_pk]="+experiment=ablation_recover recovery.tracking_step_share=0.5 algo.init_from=@stage1@/model_250.pt compute.iterations=50 algo.advantage_normalization=per_episode_kind"
  [curriculum_150_pk]="+experiment=ablation_recover recovery.tracking_step_share=0.5 algo.init_from=@stage1@/model_150.pt compute.iterations=150 algo.advantage_normalization=per_episode_kind"
  [recover_pk]="+experiment=ablation_recover algo.advantage_normalization=per_episode_kind"
  [recover_share_pk]="+experiment=ablation_recover recovery.tracking_step_share=0.5 algo.advantage_normalization=per_episode_kind"
  [beyondmimic_kfa_term_grsi_share_std]="+experiment=ablation_beyondmimic termination=kfa_paper recovery=grsi recovery.tracking_step_share=0.5 algo.init_std_joint_reach=0.082"
  [recover_delay_pk]="+experiment=ablation_recover recovery.tracking_step_share=0.5 recovery.fallen_starts_after_steps=6000 algo.advantage_normalization=per_episode_kind"
  [curriculum_250_tn]="+experiment=ablation_recover recovery.tracking_step_share=0.5 algo.init_from=@stage1@/model_250.pt compute.iterations=50 algo.actor_normalizer_episodes=tracking"
  [curriculum_250_pk_tn]="+experiment=ablation_recover recovery.tracking_step_share=0.5 algo.init_from=@stage1@/model_250.pt compute.iterations=50 algo.advantage_normalization=per_episode_kind algo.actor_normalizer_episodes=tracking"
  [recover_delay_pk_tn]="+experiment=ablation_recover recovery.tracking_step_share=0.5 recovery.fallen_starts_after_steps=6000 algo.advantage_normalization=per_episode_kind algo.actor_normalizer_episodes=tracking"
  [kfa]="+experiment=kfa"
  [kfa_delay_pk_tn]="+experiment=kfa recovery.tracking_step_share=0.5 recovery.fallen_starts_after_steps=6000 algo.advantage_normalization=per_episode_kind algo.actor_normalizer_episodes=tracking"
  [kfa_curriculum_250_pk]="+experiment=kfa recovery.tracking_step_share=0.5 algo.init_from=@stage1@/model_250.pt compute.iterations=50 algo.advantage_normalization=per_episode_kind"
  [kfa_std_share]="+experiment=kfa algo.init_std_joint_reach=0.082 recovery.tracking_step_share=0.5"
  [kfa_std_share_pk]="+experiment=kfa algo.init_std_joint_reach=0.082 recovery.tracking_step_share=0.5 algo.advantage_normalization=per_episode_kind"
  [authors_969]="+experiment=kfa_authors_969"
  [authors_969_std_share]="+experiment=kfa_authors_969 algo.init_std_joint_reach=0.082 recovery.tracking_step_share=0.5"
  [recover_fastsac]="+experiment=ablation_recover algo=fast_sac algo.support_from_reward=true observation=holosoma_wbt"
  [recover_fastsac_share]="+experiment=ablation_recover algo=fast_sac algo.support_from_reward=true observation=holosoma_wbt recovery.tracking_step_share=0.5"
  [kfa_fastsac]="+experiment=kfa_fastsac observation=holosoma_wbt"
)
variants=("$@")
[ ${#variants[@]} -eq 0 ] && variants=(recover recover_std recover_share recover_ramp recover_std_patience recover_std_share beyondmimic_kfa_term beyondmimic_kfa_term_grsi beyondmimic_kfa_term_grsi_share recover_share_restart recover_std_share07 recover_std_share_hoist recover_bm_term curriculum_150 curriculum_250 recover_std_share_pk curriculum_250_pk curriculum_150_pk recover_pk recover_share_pk beyondmimic_kfa_term_grsi_share_std recover_delay_pk curriculum_250_tn curriculum_250_pk_tn recover_delay_pk_tn kfa kfa_std_share kfa_std_share_pk kfa_delay_pk_tn kfa_curriculum_250_pk authors_969 authors_969_std_share recover_fastsac recover_fastsac_share kfa_fastsac)
tag=default
extra=()
if [ "$motion" != default ]; then
  motion=$(cd "$(dirname "$motion")" && pwd)/$(basename "$motion")
  tag=$(basename "$motion" .npz)
  extra=("motion.path=$motion")
fi
for seed in $seeds; do
  for v in "${variants[@]}"; do
    [ -n "${V[$v]:-}" ] || { echo "unknown variant $v; known: ${!V[*]}" >&2; exit 2; }
    out="$repo/outputs/recovery/$tag/${v}_s${seed}"
    if [ -f "$out/metrics.json" ]; then echo "skip $out (done)"; continue; fi
    rm -rf "$out"
    echo "== $v seed $seed ($tag) -> $out"
    start=$(date +%s)
    # the two-stage variants start from the first stage's checkpoints (beyondmimic_kfa_term, same seed), at
    # the preset's learning rate, as their committed results ran
    args=${V[$v]//@stage1@/$repo/outputs/recovery/$tag/beyondmimic_kfa_term_s$seed/train}
    [[ ${V[$v]} != *@stage1@* ]] || args="$args algo.init_from_learning_rate=preset"
    # shellcheck disable=SC2086
    python -m kfa.run $args "seed=$seed" "${extra[@]}" "hydra.run.dir=$out"
    echo "$v seed $seed: $(( $(date +%s) - start )) s"
  done
done
