#!/usr/bin/env bash
# The motion-library study (docs/motion_library.md), compute=cpu, one run after another (2 cores).
#   bash experiments/library/run.sh [SEED] [VARIANT ...]
# Builds the library (build_library.py: the repository's and ../shared/motions' clips plus three
# synthetic ones) in outputs/library/clips/, then trains:
#   library_baseline  one policy over every clip (BeyondMimic's row, failure-adaptive clip sampler),
#                     300 PPO iterations = 1.84 M env-steps;
#   single_<clip>     one policy per clip at the same total budget: 300 / K iterations each;
#   library_recover   kfa's recovery row that tracks (recover_tracking_first) over the library;
#   library_baseline_duration  the library row with the duration-adaptive clip sampler.
# Each run lands in outputs/library/<variant>_s<seed>/; collect.py builds the tables.
set -euo pipefail
repo=$(cd "$(dirname "$0")/../.." && pwd)
seed=${1:-0}
shift $(( $# < 1 ? $# : 1 ))
lib="$repo/outputs/library/clips"
[ -f "$lib/manifest.yaml" ] || python "$repo/experiments/library/build_library.py" "$lib"
mapfile -t names < <(python -c "import yaml,sys; print('\n'.join(c['name'] for c in yaml.safe_load(open(sys.argv[1]))['clips']))" "$lib/manifest.yaml")
mapfile -t paths < <(python -c "import yaml,sys; print('\n'.join(c['path'] for c in yaml.safe_load(open(sys.argv[1]))['clips']))" "$lib/manifest.yaml")
k=${#names[@]}
per_clip=$(( 300 / k ))
declare -A V=(
  [library_baseline]="+experiment=ablation_beyondmimic motion.path=$lib clip_sampler=failure_adaptive"
  [library_recover]="+experiment=recover_tracking_first motion.path=$lib clip_sampler=failure_adaptive"
  [library_baseline_duration]="+experiment=ablation_beyondmimic motion.path=$lib clip_sampler=duration_adaptive"
)
order=(library_baseline)
for i in "${!names[@]}"; do
  p=${paths[$i]}; [[ "$p" = /* ]] || p="$lib/$p"
  V[single_${names[$i]}]="+experiment=ablation_beyondmimic motion.path=$p compute.iterations=$per_clip"
  order+=("single_${names[$i]}")
done
order+=(library_recover library_baseline_duration)
variants=("$@")
[ ${#variants[@]} -eq 0 ] && variants=("${order[@]}")
for v in "${variants[@]}"; do
  [ -n "${V[$v]:-}" ] || { echo "unknown variant $v; known: ${!V[*]}" >&2; exit 2; }
  out="$repo/outputs/library/${v}_s${seed}"
  if [ -f "$out/metrics.json" ]; then echo "skip $out (done)"; continue; fi
  rm -rf "$out"
  echo "== $v seed $seed -> $out"
  start=$(date +%s)
  # shellcheck disable=SC2086
  python -m kfa.run ${V[$v]} "seed=$seed" "hydra.run.dir=$out"
  echo "$v seed $seed: $(( $(date +%s) - start )) s"
done
