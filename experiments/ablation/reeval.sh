#!/usr/bin/env bash
# Re-evaluate every finished ablation run with python -m kfa.eval (no training; the same seed and
# config give the training run's own numbers again, plus the metrics added since: contact-phase
# agreement and per-body error quantiles), then build the Table-3 tables with python -m kfa.compare.
# Usage, from anywhere:  bash experiments/ablation/reeval.sh [RELEASED_0203.onnx]
# Results: outputs/ablation_eval/<motion tag>/<row>_s<seed>/ and experiments/ablation/compare_<motion tag>/.
set -euo pipefail
repo=$(cd "$(dirname "$0")/../.." && pwd)
for run in "$repo"/outputs/ablation/*/*_s[0-9]; do
  [ -f "$run/metrics.json" ] || { echo "skip $run (no metrics.json)"; continue; }
  tag=$(basename "$(dirname "$run")")
  out="$repo/outputs/ablation_eval/$tag/$(basename "$run")"
  if [ -f "$out/metrics.json" ]; then echo "skip $out (done)"; continue; fi
  rm -rf "$out"
  python -m kfa.eval "$run" eval.video=false --out "$out"
done
released="$repo/outputs/ablation_eval/released"
mkdir -p "$released"
[ -f "$released/kfa969_onnx/metrics.json" ] || \
  python -m kfa.eval "$repo/../shared/policies/kfa969_single_leg_stance.onnx" eval.video=false --out "$released/kfa969_onnx"
if [ -n "${1:-}" ] && [ ! -f "$released/kfa0203_onnx/metrics.json" ]; then
  python -m kfa.eval "$1" eval.video=false --out "$released/kfa0203_onnx"
fi
for tag in default kfa969_single_leg_stance_qpos; do
  python -m kfa.compare "$repo/outputs/ablation_eval/$tag" --baseline ablation_beyondmimic \
    --out "$repo/experiments/ablation/compare_$tag"
done
python -m kfa.compare "$released" --out "$repo/experiments/ablation/compare_released"
