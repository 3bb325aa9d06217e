"""Table-3-shaped summary of the ablation runs that ``run.sh`` left under ``outputs/ablation/``.

    python experiments/ablation/collect.py [OUTPUTS_DIR] [--copy DEST]

Per row and motion: E_mpboe and Smooth as mean ± standard deviation over seeds, success k/n summed
over seeds and trials, recovery share (recovered / held-out trials) and median time to recover.
``--copy DEST`` also copies each run's metrics.json, tracking plot and sampler plot into DEST.
"""

from __future__ import annotations

import argparse
import json
import shutil
from pathlib import Path

import numpy as np

from kfa.training_plot import plot_training

ROWS = ["ablation_beyondmimic", "ablation_recover", "ablation_feet_slip_w3", "ablation_feet_slip_w5", "kfa"]
LABELS = {"ablation_beyondmimic": "BeyondMimic", "ablation_recover": "+ recovery task",
          "ablation_feet_slip_w3": "+ recovery + feet slip (w = 3)", "ablation_feet_slip_w5": "+ recovery + feet slip (w = 5)",
          "kfa": "kfa (full method)"}


def mean_std(values: list[float]) -> str:
    if not values:
        return "–"
    return f"{np.mean(values):.2f} ± {np.std(values):.2f}" if len(values) > 1 else f"{values[0]:.2f}"


def table(outputs: Path, copy: Path | None) -> str:
    lines = []
    for motion_dir in sorted(p for p in outputs.iterdir() if p.is_dir()):
        lines += [f"### motion: {motion_dir.name}", "",
                  "| row | seeds | E_mpboe (1e-2 rad) | Succ. | Smooth | tracked (s) | recovered | stood up "
                  "| median time to recover (s) |",
                  "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
        for row in ROWS:
            runs = sorted(motion_dir.glob(f"{row}_s*/metrics.json"))
            if not runs:
                continue
            ms = [json.loads(p.read_text()) for p in runs]
            succ = sum(m["successes"] for m in ms)
            trials = sum(m["num_trials"] for m in ms)
            recs = [m["recovery"] for m in ms if m.get("recovery")]
            rec = sum(r["recovered"] for r in recs)
            rec_n = sum(r["num_trials"] for r in recs)
            times = [t["time_s"] for r in recs for t in r["trials"] if t["recovered"]]
            seeds = ",".join(str(m["seed"]) for m in ms)
            med = f"{np.median(times):.2f}" if times else "–"
            stood = sum(r.get("stood", 0) for r in recs)
            lines.append(f"| {LABELS[row]} | {seeds} | {mean_std([m['e_mpboe'] for m in ms])} | {succ}/{trials} "
                         f"| {mean_std([m['smoothness'] for m in ms])} | {mean_std([m['mean_tracked_s'] for m in ms])} "
                         f"| {rec}/{rec_n} | {stood}/{rec_n} | {med} |")
            if copy is not None:
                for p in runs:
                    dest = copy / motion_dir.name
                    dest.mkdir(parents=True, exist_ok=True)
                    name = p.parent.name
                    for src, suffix in (("metrics.json", "metrics.json"), ("eval_tracking.png", "tracking.png"),
                                        ("sampler_weights.png", "sampler.png")):
                        if (p.parent / src).is_file():
                            shutil.copy(p.parent / src, dest / f"{name}_{suffix}")
                    if (p.parent / "train" / "metrics.jsonl").is_file():
                        plot_training(p.parent / "train" / "metrics.jsonl", dest / f"{name}_training.png",
                                      f"{name} ({motion_dir.name}): rsl_ppo training")
        lines.append("")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("outputs", nargs="?", type=Path, default=Path(__file__).resolve().parents[2] / "outputs" / "ablation")
    ap.add_argument("--copy", type=Path, default=None)
    args = ap.parse_args()
    print(table(args.outputs, args.copy))


if __name__ == "__main__":
    main()
