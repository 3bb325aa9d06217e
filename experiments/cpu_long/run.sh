#!/usr/bin/env bash
# The cpu_long study (issue: a laptop that learns to get up): compute=cpu_long (3000 PPO iterations,
# 18.4 M env-steps, checkpoints every 250 iterations and every 10 min) on the real 969 clip, alone on
# the machine, then the intermediate checkpoints evaluated (tracked time and stand-up as they grow).
#   bash experiments/cpu_long/run.sh [SEED] [VARIANT ...]      (in the background: docs/long_runs.md)
# A killed run: the same command again resumes it from its newest checkpoint.
set -euo pipefail
repo=$(cd "$(dirname "$0")/../.." && pwd)
seed=${1:-0}
shift $(( $# < 1 ? $# : 1 ))
clip=${KFA_969:-$repo/../shared/motions/kfa969_single_leg_stance_qpos.npz}
declare -A V=(
  [baseline]="+experiment=ablation_beyondmimic"
  [recover_tracking_first]="+experiment=recover_tracking_first"
  [recover_tracking_first_hoist]="+experiment=recover_tracking_first assist=hoist"
)
variants=("$@")
[ ${#variants[@]} -eq 0 ] && variants=(recover_tracking_first)
for v in "${variants[@]}"; do
  [ -n "${V[$v]:-}" ] || { echo "unknown variant $v; known: ${!V[*]}" >&2; exit 2; }
  out="$repo/outputs/cpu_long/$(basename "$clip" .npz)/${v}_s${seed}"
  if [ -f "$out/metrics.json" ]; then echo "skip $out (done)"; continue; fi
  resume=()
  if ls "$out"/train/model_*.pt > /dev/null 2>&1; then  # continue a killed run in a new folder
    resume=("resume=$out"); out="${out}_resumed"
  fi
  echo "== $v seed $seed -> $out"
  # shellcheck disable=SC2086
  python -m kfa.run ${V[$v]} compute=cpu_long "seed=$seed" "motion.path=$clip" "${resume[@]}" "hydra.run.dir=$out"
  for it in 750 1500 2250; do  # how tracking and stand-up grow (the final checkpoint is the run's own evaluation)
    ckpt="$out/train/model_$it.pt"
    [ -f "$ckpt" ] && [ ! -d "$out/../$(basename "$out")_eval_$it" ] && \
      python -m kfa.eval "$ckpt" eval.video=false --out "$out/../$(basename "$out")_eval_$it"
  done
done
