#!/usr/bin/env bash
# The fine-tuning study (experiments/finetune/README.md): the released 969 policy fine-tuned by kfa's
# FastSAC for 30 minutes, one run after the other (2 cores: parallel runs slow each other down).
# Usage, from anywhere:  bash experiments/finetune/run.sh [SEEDS] [VARIANT ...]
#   SEEDS: space-separated seeds (default "0"); VARIANT: finetune, adapt_dr (default: both)
#   POLICY=path/to/file.onnx overrides the released policy (default ../shared/policies/kfa969_single_leg_stance.onnx)
# Runs land in outputs/finetune/<variant>_s<seed>/ with eval_<step>/ (the middle checkpoint re-evaluated);
# outputs/finetune/released/ holds the released policy's own evaluation; collect.py builds the tables and plots.
set -euo pipefail
repo=$(cd "$(dirname "$0")/../.." && pwd)
policy=${POLICY:-$repo/../shared/policies/kfa969_single_leg_stance.onnx}
[ -f "$policy" ] || { echo "no policy at $policy (set POLICY=...)" >&2; exit 2; }
policy=$(cd "$(dirname "$policy")" && pwd)/$(basename "$policy")
seeds=${1:-"0"}
shift $(( $# < 1 ? $# : 1 ))
declare -A V=(
  [finetune]="+experiment=finetune_969"
  [adapt_dr]="+experiment=finetune_969 domain_rand=kfa_authors"
)
variants=("$@")
[ ${#variants[@]} -eq 0 ] && variants=(finetune adapt_dr)
root=$repo/outputs/finetune
push="0,1,2,3"
if [ ! -f "$root/released/metrics.json" ]; then
  rm -rf "$root/released"
  python -m kfa.run +experiment=eval_onnx_policy "algo.path=$policy" "hydra.run.dir=$root/released"
fi
if [ ! -f "$root/released_push/push_sweep.json" ]; then
  rm -rf "$root/released_push"
  python -m kfa.eval "$policy" eval.video=false --push-sweep "$push" --out "$root/released_push"
fi
for seed in $seeds; do
  for v in "${variants[@]}"; do
    [ -n "${V[$v]:-}" ] || { echo "unknown variant $v; known: ${!V[*]}" >&2; exit 2; }
    out="$root/${v}_s${seed}"
    if [ ! -f "$out/metrics.json" ]; then
      rm -rf "$out"
      echo "== $v seed $seed -> $out"
      # shellcheck disable=SC2086
      python -m kfa.run ${V[$v]} "algo.init_from=$policy" "seed=$seed" algo.save_interval=500 "hydra.run.dir=$out"
    fi
    ckpts=($(ls "$out"/train/model_*.pt | sort -V))
    mid=${ckpts[$(( ${#ckpts[@]} / 2 ))]}
    step=$(basename "$mid" .pt); step=${step#model_}
    [ -f "$out/eval_$step/metrics.json" ] || { rm -rf "$out/eval_$step"; python -m kfa.eval "$mid" eval.video=false --out "$out/eval_$step"; }
    if [ "$v" = adapt_dr ] && [ ! -f "$out/eval_push/push_sweep.json" ]; then
      rm -rf "$out/eval_push"
      python -m kfa.eval "$out" eval.video=false --push-sweep "$push" --out "$out/eval_push"
    fi
  done
done
