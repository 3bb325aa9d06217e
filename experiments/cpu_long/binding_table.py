"""The table of binding.sh: per arm, what it spent (env-steps, gradient updates, wall-clock) and what
it reached (evaluation tracked time, successes, stand-up, return to tracking, the median smallest
shoulder gap of the fallen trials; at the end of training the tracking-episode length and the share
of env-steps with 1_rc), against the row's own checkpoint where the arms started. Reads run folders
as run.sh writes them or as the repository keeps them (``metrics.jsonl.gz``). Writes
``binding_<row>_s<seed>.md`` beside this file.

    python experiments/cpu_long/binding_table.py outputs/cpu_long/<clip>/binding_<row>_s<seed>
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import yaml
from collect import log_text

from kfa.files import atomic_write

HERE = Path(__file__).resolve().parent
ARMS = ("same", "updates_x2", "samples_x2", "entropy_x4", "kl_x4", "action_rate_tenth", "patience_10s", "normalizer_all", "gamma_0995", "lam_099", "getup_starts")  # binding.sh's, in its order
LENGTH_KEYS = ("Episode/length_s/tracking", "Episode/length_s")  # no recovery task: every episode tracks
LAST = 25  # training rows averaged for the values at the end of training


def log_rows(run: Path) -> list[dict]:
    return [json.loads(line) for line in log_text(run).splitlines() if line.strip()]


def last_mean(rows: list[dict], keys: tuple[str, ...]) -> float:
    """Mean of the first of ``keys`` that the log has, over its last LAST logged iterations (nan without)."""
    key = next((k for k in keys if any(k in r for r in rows)), None)
    vals = [r[key] for r in rows[-LAST:] if key in r] if key else []
    return float(np.mean(vals)) if vals else float("nan")


def end_of_training(rows: list[dict]) -> dict:
    """The tracking-episode length (s), the 1_rc share of env-steps and PPO's (adaptive) learning rate
    at the end of training."""
    return {"length_s": last_mean(rows, LENGTH_KEYS), "rc_share": last_mean(rows, ("Recovery/rc_step_share",)),
            "lr": last_mean(rows, ("Optimizer/learning_rate",))}


def evaluation(metrics: dict) -> dict:
    rec = metrics.get("recovery") or {}
    n = rec.get("num_trials")
    gap = rec.get("median_min_shoulder_gap_m")  # recorded by evaluations since 2026-12-22
    return {"tracked_s": metrics["mean_tracked_s"], "succ": f"{metrics['successes']}/{metrics['num_trials']}",
            "stood": f"{rec['stood']}/{n}" if n else "–", "back": f"{rec['recovered']}/{n}" if n else "–",
            "gap": "–" if gap is None else f"{gap:.2f}"}


def arm_row(arm: Path) -> dict | None:
    """One arm's spending and results (None while it has not finished)."""
    if not (arm / "metrics.json").is_file():
        return None
    m = json.loads((arm / "metrics.json").read_text())
    algo = yaml.safe_load((arm / "resolved_config.yaml").read_text())["algo"]["runner"]["algorithm"]
    its = m["budget"]["iterations"]
    rows = log_rows(arm)
    return {"arm": arm.name, "env_steps": m["budget"]["total_env_steps"],
            "updates": its * algo["num_learning_epochs"] * algo["num_mini_batches"],
            "hours": rows[-1]["wall_time_s"] / 3600 if rows else float("nan"),
            **end_of_training(rows), **evaluation(m), "start": m["budget"]["init_from"]["path"]}


def start_row(start: str, data: Path) -> dict | None:
    """The row's checkpoint the arms started from: its evaluation (run.sh's <run>_eval_<it>) and the
    row's training over the iterations before it, found in ``data``, the folder that holds the row's
    run folders beside the arms' (the checkpoint's recorded path may be another machine's)."""
    ckpt = Path(start)
    it = int(ckpt.stem.split("_")[1])
    base = data / ckpt.parent.parent.name.split("_part")[0]
    ev = base.parent / f"{base.name}_eval_{it}" / "metrics.json"
    if not ev.is_file():
        return None
    rows = [r for p in [base, *sorted(base.parent.glob(f"{base.name}_part*"))] for r in log_rows(p) if r["iteration"] < it]
    return {"arm": f"start ({base.name}, iteration {it})", "env_steps": 0, "updates": 0, "hours": 0.0,
            **end_of_training(rows), **evaluation(json.loads(ev.read_text()))}


def main() -> None:
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    folder = Path(sys.argv[1])
    arms = [r for r in (arm_row(folder / a) for a in ARMS) if r]
    if not arms:
        raise SystemExit(f"{folder}: no finished arm (binding.sh writes <arm>/metrics.json)")
    start = start_row(arms[0]["start"], folder.resolve().parent)
    lines = [f"# {folder.name}: which part of the budget binds (measured by kfa, 2 cores)", "",
             "Every arm starts from the same checkpoint with a fresh optimiser and runs the same number of "
             "PPO iterations; one part of the budget differs per arm, or one setting of the row in a probe "
             "arm (binding.sh). Training columns: means over the last 25 logged iterations.", "",
             "| arm | env-steps (M) | gradient updates | wall-clock (h) | training episode (s) | 1_rc share "
             "| learning rate | tracked (s) | Succ. | stood up | back to tracking | median smallest gap (m) |",
             "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- | --- | --- | ---: |"]
    for r in ([start] if start else []) + arms:
        lines.append(f"| {r['arm']} | {r['env_steps'] / 1e6:.1f} | {r['updates']} | {r['hours']:.2f} | {r['length_s']:.2f} "
                     f"| {r['rc_share']:.3f} | {r['lr']:.1e} | {r['tracked_s']:.2f} | {r['succ']} | {r['stood']} | {r['back']} "
                     f"| {r['gap']} |")
    atomic_write(HERE / f"{folder.name}.md", lambda tmp: tmp.write_text("\n".join(lines) + "\n"))
    sys.stdout.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
