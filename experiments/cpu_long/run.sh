#!/usr/bin/env bash
# The cpu_long study (issue: a laptop that learns to get up): compute=cpu_long (3000 PPO iterations,
# 18.4 M env-steps, checkpoints every 250 iterations and every 10 min) on the real 969 clip, alone on
# the machine, then the intermediate checkpoints evaluated (tracked time and stand-up as they grow).
#   bash experiments/cpu_long/run.sh [SEED] [VARIANT ...]      (in the background: docs/long_runs.md)
# A killed run: the same command again resumes it from its newest checkpoint, into <run>_part2 (then
# _part3, ...); collect.py joins the parts into one curve.
set -euo pipefail
repo=$(cd "$(dirname "$0")/../.." && pwd)
seed=${1:-0}
shift $(( $# < 1 ? $# : 1 ))
clip=${KFA_969:-$repo/../shared/motions/kfa969_single_leg_stance_qpos.npz}
compute=${COMPUTE:-cpu_long}          # COMPUTE=smoke EVAL_AT="1" tries the script in a minute
EVAL_AT=${EVAL_AT:-"750 1500 2250"}
declare -A V=(
  [baseline]="+experiment=ablation_beyondmimic"
  [recover_tracking_first]="+experiment=recover_tracking_first"
  [recover_tracking_first_hoist]="+experiment=recover_tracking_first assist=hoist"
)
variants=("$@")
[ ${#variants[@]} -eq 0 ] && variants=(recover_tracking_first)
for v in "${variants[@]}"; do
  [ -n "${V[$v]:-}" ] || { echo "unknown variant $v; known: ${!V[*]}" >&2; exit 2; }
  base="$repo/outputs/cpu_long/$(basename "$clip" .npz)/${v}_s${seed}"
  # A killed run continues in <base>_part2, _part3, ...: from the newest part that has a checkpoint.
  out=$base k=1
  while ls "${base}_part$((k + 1))"/train/model_*.pt > /dev/null 2>&1; do k=$((k + 1)); out="${base}_part$k"; done
  if [ -f "$out/metrics.json" ]; then echo "skip $out (done)"; continue; fi
  resume=()
  if ls "$out"/train/model_*.pt > /dev/null 2>&1; then
    resume=("resume=$out"); out="${base}_part$((k + 1))"
  fi
  rm -rf "$out"  # a part killed before its first checkpoint starts again
  echo "== $v seed $seed -> $out ${resume[*]}"
  # shellcheck disable=SC2086
  python -m kfa.run ${V[$v]} "compute=$compute" "seed=$seed" "motion.path=$clip" "${resume[@]}" "hydra.run.dir=$out"
  for it in $EVAL_AT; do  # how tracking and stand-up grow (the final checkpoint is the run's own evaluation)
    [ -d "${base}_eval_$it" ] && continue
    for part in "$base" "${base}"_part*; do
      ckpt="$part/train/model_$it.pt"
      if [ -f "$ckpt" ]; then python -m kfa.eval "$ckpt" eval.video=false --out "${base}_eval_$it"; break; fi
    done
  done
done
