#!/usr/bin/env bash
# compute=cpu_long's sizes by measurement (issue: a laptop that learns to get up, §2): each size gets
# the same wall-clock training budget on the same task, through benchmarks/learning.py, and is then
# evaluated by kfa. The task is the one on which compute=cpu learns tracking within its budget (the
# default motion, ablation_beyondmimic with the paper's first-bad-step termination: 11.50 s tracked,
# 6/6 at 1.84 M env-steps, experiments/recovery/README.md), so that the learning per wall-clock
# second shows; on the 969 clip nothing tracks at these budgets.
#   bash experiments/cpu_long/sizes.sh [SEED] [SIZE ...]        (BUDGET_S=900 by default; alone on the machine)
# Writes outputs/cpu_long_sizes/<size>/ (benchmarks/learning.py's summary.json, curves, run folder)
# and the table of every finished size: python experiments/cpu_long/sizes_table.py
set -euo pipefail
repo=$(cd "$(dirname "$0")/../.." && pwd)
seed=${1:-0}
shift $(( $# < 1 ? $# : 1 ))
budget=${BUDGET_S:-900}
compute=${COMPUTE:-cpu}
declare -A S=(
  [ppo_cpu]="rsl_ppo|"
  [ppo_envs128]="rsl_ppo|compute.num_envs=128"
  [ppo_envs512]="rsl_ppo|compute.num_envs=512"
  [ppo_steps48]="rsl_ppo|compute.num_steps_per_env=48"
  [ppo_net512]="rsl_ppo|compute.actor_hidden_dims=[512,256,128] compute.critic_hidden_dims=[512,256,128]"
  [sac_cpu]="fast_sac|"
  [sac_batch4096]="fast_sac|compute.fast_sac.batch_size=4096"
  [sac_updates2]="fast_sac|compute.fast_sac.num_updates=2"
  [sac_envs512]="fast_sac|compute.num_envs=512"
)
sizes=("$@")
[ ${#sizes[@]} -eq 0 ] && sizes=(ppo_cpu ppo_envs128 ppo_envs512 ppo_steps48 ppo_net512 sac_cpu sac_batch4096 sac_updates2 sac_envs512)
for s in "${sizes[@]}"; do
  [ -n "${S[$s]:-}" ] || { echo "unknown size $s; known: ${!S[*]}" >&2; exit 2; }
  algo=${S[$s]%%|*}
  extra=${S[$s]#*|}
  out="$repo/outputs/cpu_long_sizes/$s"
  if [ -f "$out/summary.json" ]; then echo "skip $out (done)"; continue; fi
  echo "== $s ($algo $extra), ${budget} s -> $out"
  # shellcheck disable=SC2086
  python "$repo/benchmarks/learning.py" --budget-s "$budget" --algos "$algo" --compute "$compute" --seed "$seed" \
    --experiment ablation_beyondmimic --out "$out" --set termination=kfa_paper $extra
done
python "$repo/experiments/cpu_long/sizes_table.py"
