#!/usr/bin/env bash
# The cpu_long study (issue: a laptop that learns to get up): compute=cpu_long (PPO 3000 iterations x
# 512 envs = 36.9 M env-steps; FastSAC 36 000 steps x 256 envs; checkpoints at least every 10 min) on
# the real 969 clip, alone on the machine, then the checkpoints at the run's quarters evaluated
# (tracked time and stand-up as they grow). Finished rows are skipped.
#   bash experiments/cpu_long/run.sh [SEED] [VARIANT ...]      (in the background: docs/long_runs.md)
# A killed run: the same command again resumes it from its newest checkpoint, into <run>_part2 (then
# _part3, ...); collect.py joins the parts into one curve.
set -euo pipefail
repo=$(cd "$(dirname "$0")/../.." && pwd)
seed=${1:-0}
shift $(( $# < 1 ? $# : 1 ))
clip=${KFA_969:-$repo/../shared/motions/kfa969_single_leg_stance_qpos.npz}
compute=${COMPUTE:-cpu_long}          # COMPUTE=smoke EVAL_AT="1" tries the script in a minute
source "$repo/experiments/cpu_long/rows.sh"
quarters() {  # the saved checkpoints closest to 1/4, 1/2 and 3/4 of the run's last one (PPO iterations or FastSAC steps), but not it
  local all last q best
  all=$(ls "$1"/train/model_*.pt "$1"_part*/train/model_*.pt 2> /dev/null | sed 's/.*model_\([0-9]*\)\.pt/\1/' | sort -n -u)
  last=$(echo "$all" | tail -1)
  for q in 1 2 3; do
    best=$(echo "$all" | awk -v t=$(((last + 1) * q / 4)) '{d = $1 - t; d = d < 0 ? -d : d; if (NR == 1 || d < m) {m = d; b = $1}} END {print b}')
    if [ "$best" != "$last" ]; then echo "$best"; fi  # the last one is the run's own evaluation
  done | sort -n -u
}
variants=("$@")
[ ${#variants[@]} -eq 0 ] && variants=(recover_tracking_first)
for v in "${variants[@]}"; do
  known_row "$v"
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
  args=${V[$v]}
  if [[ $args == *@stage1@* ]]; then  # the first stage: the baseline run of this seed, at half the iterations
    first=$(checkpoint "$(dirname "$base")/baseline_s$seed" "$half")
    [ -n "$first" ] || { echo "$v needs the baseline's model_$half.pt: run 'bash $0 $seed baseline' first" >&2; exit 2; }
    args=${args//@stage1@/$first}
  fi
  if [[ $args == *@tracking@* ]]; then  # the first stage: the baseline run of this seed, finished
    first=$(checkpoint "$(dirname "$base")/baseline_s$seed" "$((iterations - 1))")
    [ -n "$first" ] || { echo "$v needs the baseline's model_$((iterations - 1)).pt: run 'bash $0 $seed baseline' first" >&2; exit 2; }
    args=${args//@tracking@/$first}
  fi
  echo "== $v seed $seed -> $out ${resume[*]}"
  # shellcheck disable=SC2086
  python -m kfa.run $args "compute=$compute" "seed=$seed" "motion.path=$clip" "${resume[@]}" "hydra.run.dir=$out"
  for it in ${EVAL_AT:-$(quarters "$base")}; do  # how tracking and stand-up grow (the final checkpoint is the run's own evaluation)
    [ -d "${base}_eval_$it" ] && continue
    ckpt=$(checkpoint "$base" "$it")
    if [ -n "$ckpt" ]; then python -m kfa.eval "$ckpt" eval.video=false --out "${base}_eval_$it"; fi
  done
done
