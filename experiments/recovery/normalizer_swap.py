"""How much of a tracking policy's decline after fallen starts join is its observation statistics?

A two-stage run starts a recovery row from a tracking checkpoint (``algo.init_from``). Afterwards
the actor differs from the tracking one in two ways: its weights, and its observation normaliser's
running statistics, which now include fallen states. This script evaluates (tracking trials only,
``kfa.eval``) the two mixtures, each as a copy of the second run's folder:

- ``tracking weights + later statistics``: the tracking actor's weights with the second run's normaliser;
- ``later weights + tracking statistics``: the second run's weights with the tracking actor's normaliser.

The critic stays the second run's (evaluation uses the actor only).

    python experiments/recovery/normalizer_swap.py TRACKING.pt LATER.pt [--out DIR]

e.g. ``outputs/recovery/default/beyondmimic_kfa_term_s0/train/model_250.pt`` and
``outputs/recovery/default/curriculum_250_s0/train/model_49.pt``. Prints each row's tracking
result and how far the statistics moved; writes ``normalizer_swap.md`` into ``--out``.
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
from pathlib import Path

import torch

NORM = "obs_normalizer."


def statistics_shift(tracking: dict, later: dict) -> dict:
    """Mean shift (in the tracking std) and std ratio of the non-constant inputs (std > 1e-3)."""
    std = tracking[NORM + "_std"][0]
    ok = std > 1e-3
    shift = ((later[NORM + "_mean"][0] - tracking[NORM + "_mean"][0]) / std)[ok].abs()
    ratio = (later[NORM + "_std"][0] / std)[ok]
    return {"inputs": int(ok.sum()), "shift_median": float(shift.median()), "shift_max": float(shift.max()),
            "std_ratio_median": float(ratio.median()), "std_ratio_max": float(ratio.max())}


def mixed(weights: dict, statistics: dict) -> dict:
    return {k: (statistics[k] if k.startswith(NORM) else weights[k]) for k in weights}


def evaluate(run: Path, ckpt_name: str) -> dict:
    """``kfa.eval`` of ``run/train/<ckpt_name>`` (tracking trials only); its metrics.json."""
    out = run.parent / f"{run.name}_eval"
    if out.exists():
        shutil.rmtree(out)
    cmd = [sys.executable, "-m", "kfa.eval", str(run / "train" / ckpt_name), "eval.recovery_trials=0",
           "eval.video=false", "eval.plot=false", "--out", str(out)]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return json.loads((out / "metrics.json").read_text())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("tracking", type=Path, help="the tracking run's checkpoint (the warm start's source)")
    ap.add_argument("later", type=Path, help="a checkpoint of the run that started from it")
    ap.add_argument("--out", type=Path, default=Path("outputs/recovery/normalizer_swap"))
    a = ap.parse_args()
    for p in (a.tracking, a.later):
        if not p.is_file():
            ap.error(f"{p}: no such checkpoint")
    if not (a.later.resolve().parents[1] / "resolved_config.yaml").is_file():
        ap.error(f"{a.later}: not in a run folder's train/ (no resolved_config.yaml two levels up)")
    first, second = (torch.load(p, weights_only=False, map_location="cpu") for p in (a.tracking, a.later))
    t, s = first["actor_state_dict"], second["actor_state_dict"]
    later_run = a.later.resolve().parents[1]
    rows = []
    for name, actor in (("tracking weights + later statistics", mixed(t, s)),
                        ("later weights + tracking statistics", mixed(s, t))):
        run = a.out / name.replace(" ", "_").replace("+", "and")
        if run.exists():
            shutil.rmtree(run)
        run.mkdir(parents=True)
        for item in (".hydra", "resolved_config.yaml"):
            src = later_run / item
            (shutil.copytree if src.is_dir() else shutil.copy)(src, run / item)
        (run / "train").mkdir()
        torch.save({**second, "actor_state_dict": actor}, run / "train" / a.later.name)
        m = evaluate(run, a.later.name)
        rows.append((name, m["mean_tracked_s"], m["successes"], m["num_trials"], m["e_mpboe"]))
    shift = statistics_shift(t, s)
    lines = [f"# Normaliser swap: {a.tracking} and {a.later}", "",
             f"Statistics of {shift['inputs']} non-constant actor inputs after the second run: mean shift "
             f"median {shift['shift_median']:.3f}, max {shift['shift_max']:.2f} (tracking std units); std ratio "
             f"median {shift['std_ratio_median']:.2f}, max {shift['std_ratio_max']:.2f}.", "",
             "| actor | tracked (s) | Succ. | E_mpboe (1e-2 rad) |", "| --- | --- | --- | --- |"]
    lines += [f"| {n} | {tr:.2f} | {k}/{n_t} | {e:.2f} |" for n, tr, k, n_t, e in rows]
    text = "\n".join(lines) + "\n"
    (a.out / "normalizer_swap.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
