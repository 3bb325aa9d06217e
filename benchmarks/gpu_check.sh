#!/usr/bin/env bash
# GPU check of the MuJoCo Warp backend, for a machine with one NVIDIA GPU (about 8 minutes):
#   1. the CPU-vs-warp parity tests with the warp side on CUDA,
#   2. benchmarks/env_throughput.py --backend mujoco_warp at 1024, 4096 and 8192 envs,
#   3. a 5-minute compute=gpu training of ablation_beyondmimic on the default motion, then its
#      evaluation (on CPU MuJoCo, as always).
# Run from the repository root after `pip install -e ".[dev,gpu]"` with a CUDA build of torch.
# Writes everything under ${OUT:-outputs/gpu_check}: parity.txt, throughput.txt, train/ (the run folder).
set -euo pipefail
cd "$(dirname "$0")/.."
out="${OUT:-outputs/gpu_check}"
mkdir -p "$out"
python - <<'PY'
import sys
import torch
if not torch.cuda.is_available():
    sys.exit("gpu_check: no CUDA device visible to torch; this script measures the GPU path only")
print("GPU:", torch.cuda.get_device_name(0), "| torch", torch.__version__)
PY
echo "== 1/3 parity on CUDA" | tee "$out/parity.txt"
KFA_WARP_DEVICE=cuda timeout 150 python -m pytest -q -p no:cacheprovider tests/test_warp_backend.py 2>&1 | tee -a "$out/parity.txt"
echo "== 2/3 throughput" | tee "$out/throughput.txt"
timeout 180 python benchmarks/env_throughput.py --backend mujoco_warp --device cuda --envs 1024 4096 8192 \
    --steps 100 --repeats 2 2>&1 | tee -a "$out/throughput.txt"
echo "== 3/3 5-minute compute=gpu training + evaluation"
rm -rf "$out/train"
timeout 420 python -m kfa.run +experiment=ablation_beyondmimic compute=gpu algo.max_time_s=300 \
    eval.video=false "hydra.run.dir=$out/train" 2>&1 | tail -30
python - "$out/train/metrics.json" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
keys = ("success", "successes", "num_trials", "e_mpboe", "mean_tracked_s")
print({k: m.get(k) for k in keys}, "| budget:", m.get("budget"))
PY
