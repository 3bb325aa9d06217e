#!/usr/bin/env bash
# Paper Table 3 rows under compute=cpu, one after the other (2 cores: parallel runs only slow each
# other down). Usage, from anywhere:  bash experiments/ablation/run.sh [SEEDS] [MOTION]
#   SEEDS: space-separated seeds (default "0 1 2"); MOTION: a motion file (default: kfa's default motion)
# ROWS="kfa ablation_beyondmimic" limits the rows. Each run lands in outputs/ablation/<motion tag>/<row>_s<seed>/;
# its metrics.json and plots are copied to experiments/ablation/<motion tag>/, and kfa.compare builds the
# table of every finished run in experiments/ablation/compare_<motion tag>/.
set -euo pipefail
repo=$(cd "$(dirname "$0")/../.." && pwd)
seeds=${1:-"0 1 2"}
motion=${2:-}
tag=default
extra=()
if [ -n "$motion" ]; then
  motion=$(cd "$(dirname "$motion")" && pwd)/$(basename "$motion")
  tag=$(basename "$motion" .npz)
  extra=("motion.path=$motion")
fi
rows=${ROWS:-"ablation_beyondmimic ablation_recover ablation_feet_slip_w3 ablation_feet_slip_w5 kfa"}
for seed in $seeds; do
  for row in $rows; do
    out="$repo/outputs/ablation/$tag/${row}_s${seed}"
    if [ -f "$out/metrics.json" ]; then echo "skip $out (done)"; continue; fi
    rm -rf "$out"
    echo "== $row seed $seed ($tag) -> $out"
    start=$(date +%s)
    python -m kfa.run "+experiment=$row" "seed=$seed" "${extra[@]}" "hydra.run.dir=$out"
    echo "$row seed $seed: $(( $(date +%s) - start )) s"
  done
done
dest="$repo/experiments/ablation/$tag"
mkdir -p "$dest"
for out in "$repo/outputs/ablation/$tag"/*_s*/; do
  [ -f "$out/metrics.json" ] || continue
  name=$(basename "$out")
  for pair in metrics.json:metrics.json eval_tracking.png:tracking.png sampler_weights.png:sampler.png \
              train_curves.png:training.png; do
    [ -f "$out/${pair%%:*}" ] && cp "$out/${pair%%:*}" "$dest/${name}_${pair#*:}"
  done
done
base=()
compgen -G "$repo/outputs/ablation/$tag/ablation_beyondmimic_s*/metrics.json" > /dev/null && base=(--baseline ablation_beyondmimic)
python -m kfa.compare "$repo/outputs/ablation/$tag" "${base[@]}" --out "$repo/experiments/ablation/compare_$tag"
