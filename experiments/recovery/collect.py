"""Tables of the recovery-learnability study that ``run.sh`` left under ``outputs/recovery/``.

    python experiments/recovery/collect.py [OUTPUTS_DIR] [--copy DEST]

Per motion and variant: the evaluation (tracking trials: success, mean tracked seconds, E_mpboe;
recovery trials from the 16 held-out fallen states: stood up, recovered) and what training
showed: tracking-episode length over the first and the last 10 % of the logged iterations, the
final share of env-steps in tracking episodes, and the reward terms that dominated under the
initial policy (reward_scale.md). ``--copy DEST`` copies each run's metrics.json, reward_scale.md
and training curves into DEST/<motion>/.
"""

from __future__ import annotations

import argparse
import json
import shutil
from pathlib import Path

import numpy as np

from kfa.training.curves import plot_training, read_metrics

REPO = Path(__file__).resolve().parents[2]


def _mean(rows: list[dict], key: str) -> float | None:
    vals = [r[key] for r in rows if key in r]
    return float(np.mean(vals)) if vals else None


def training_summary(run: Path) -> dict:
    """Tracking-episode length (s) early and late in training, the final tracking step share and
    the dominant terms of the reward-scale report. A run without the recovery task logs no episode
    kinds: every episode tracks, and its episode length is used (``all_episodes_track``)."""
    rows = read_metrics(run / "train" / "metrics.jsonl") if (run / "train" / "metrics.jsonl").is_file() else []
    tenth = max(1, len(rows) // 10)
    first = rows[0] if rows else {}
    dominant = sorted({k.split("/")[1] for k, v in first.items() if k.endswith("/num_dominant") and v > 0})
    kinds = any("Episode/length_s/tracking" in r for r in rows)
    key = "Episode/length_s/tracking" if kinds or not rows else "Episode/length_s"
    return {"tracking_len_early": _mean(rows[:tenth], key),
            "tracking_len_late": _mean(rows[-tenth:], key),
            "all_episodes_track": bool(rows) and not kinds,
            "tracking_share_late": _mean(rows[-tenth:], "Episode/step_share/tracking"),
            "dominated_kinds": dominant}


def _steps(m: dict) -> float | None:
    steps = (m.get("budget") or {}).get("total_env_steps")
    return steps / 1e6 if steps else None


def fmt(x: float | None, digits: int = 2) -> str:
    return "–" if x is None else f"{x:.{digits}f}"


def table(outputs: Path, copy: Path | None) -> str:
    lines = []
    for motion_dir in sorted(p for p in outputs.iterdir() if p.is_dir()):
        lines += [f"### motion: {motion_dir.name}", "",
                  "| variant | seed | tracked (s) | Succ. | E_mpboe (1e-2 rad) | stood up | recovered "
                  "| tracking episode (s), first → last 10 % | tracking step share (last 10 %) | env steps (M) |",
                  "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
        for run in sorted(p.parent for p in motion_dir.glob("*_s*/metrics.json")):
            m = json.loads((run / "metrics.json").read_text())
            rec = m.get("recovery") or {}
            t = training_summary(run)
            variant, seed = run.name.rsplit("_s", 1)
            lines.append(f"| {variant} | {seed} | {m['mean_tracked_s']:.2f} | {m['successes']}/{m['num_trials']} "
                         f"| {m['e_mpboe']:.2f} | {rec.get('stood', 0)}/{rec.get('num_trials', 0)} "
                         f"| {rec.get('recovered', 0)}/{rec.get('num_trials', 0)} "
                         f"| {fmt(t['tracking_len_early'])} → {fmt(t['tracking_len_late'])}"
                         f"{' (all episodes)' if t['all_episodes_track'] else ''} "
                         f"| {'1' if t['all_episodes_track'] else fmt(t['tracking_share_late'])} | {fmt(_steps(m), 2)} |")
            if copy is not None:
                dest = copy / motion_dir.name
                dest.mkdir(parents=True, exist_ok=True)
                shutil.copy(run / "metrics.json", dest / f"{run.name}_metrics.json")
                if (run / "reward_scale.md").is_file():
                    shutil.copy(run / "reward_scale.md", dest / f"{run.name}_reward_scale.md")
                if (run / "train" / "metrics.jsonl").is_file():
                    plot_training(run / "train" / "metrics.jsonl", dest / f"{run.name}_training.png",
                                  f"{run.name} ({motion_dir.name})")
        lines.append("")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("outputs", nargs="?", default=str(REPO / "outputs" / "recovery"))
    ap.add_argument("--copy", default=None, help="copy per-run files into this folder")
    args = ap.parse_args()
    if not Path(args.outputs).is_dir():
        raise SystemExit(f"{args.outputs}: no such folder (expected run.sh's outputs, e.g. outputs/recovery)")
    print(table(Path(args.outputs), Path(args.copy) if args.copy else None))


if __name__ == "__main__":
    main()
