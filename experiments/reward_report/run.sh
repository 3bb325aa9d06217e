#!/usr/bin/env bash
# The reward report of the released 969 policy, reference replay and the zero action (issue 22 §3):
# what kfa_authors_969 and kfa_paper pay each of them, per term and second, in tracking trials and
# during the get-up from the 16 held-out fallen states. Then: python experiments/reward_report/collect.py
# Usage, from anywhere:  bash experiments/reward_report/run.sh   (POLICY=..., CLIP=... override the files)
set -euo pipefail
repo=$(cd "$(dirname "$0")/../.." && pwd)
policy=${POLICY:-$repo/../shared/policies/kfa969_single_leg_stance.onnx}
clip=${CLIP:-$repo/../shared/motions/kfa969_single_leg_stance_qpos.npz}
for f in "$policy" "$clip"; do [ -f "$f" ] || { echo "missing $f (set POLICY= / CLIP=)" >&2; exit 2; }; done
root=$repo/outputs/reward_report
sets=kfa_authors_969,kfa_paper
mkdir -p "$root"
[ -f "$root/released/reward_report.json" ] || { rm -rf "$root/released"; python -m kfa.eval "$policy" eval.video=false --reward-report "$sets" --out "$root/released"; }
for algo in reference_replay zero_action; do
  if [ ! -f "$root/${algo}_run/metrics.json" ]; then
    rm -rf "$root/${algo}_run"
    # no training: a run folder to evaluate; the clip already carries the authors' 2 s default-pose padding
    python -m kfa.run +experiment=kfa_authors_969 "algo=$algo" "motion.path=$clip" motion.prepend_default_pose_s=0 \
      motion.append_default_pose_s=0 eval.video=false "hydra.run.dir=$root/${algo}_run"
  fi
  [ -f "$root/$algo/reward_report.json" ] || { rm -rf "$root/$algo"; python -m kfa.eval "$root/${algo}_run" --reward-report "$sets" --out "$root/$algo"; }
done
