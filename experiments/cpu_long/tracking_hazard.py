"""How often tracking episodes fail in training, per second of tracking, for runs whose terminations
differ (the cpu_long study's termination probe): the share of tracking episodes that ended by a
termination rather than a time-out, divided by their mean length (failures per tracking-second; a
clip's end or the episode limit censors an episode, it does not fail it), against iterations and
against env-steps spent in tracking episodes. Averages over the LAST logged iterations up to each
point. Writes ``tracking_hazard.md`` and ``tracking_hazard.png`` beside this file (``--out DIR``: there).

    python experiments/cpu_long/tracking_hazard.py [--out DIR] [--at IT ...] RUN_DIR [RUN_DIR ...]
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import yaml
from collect import HERE, configured_steps, rows_of

LAST = 25
AT = (250, 500, 750, 1000, 1250, 1500, 2250, 2999)


def tracking_terms(run: Path) -> str:
    """The terminations that end a tracking episode in this run (from its resolved config)."""
    terms = yaml.safe_load((run / "resolved_config.yaml").read_text())["termination"]["terms"]
    return ", ".join(k for k, v in terms.items() if (v or {}).get("episodes", "all") in ("all", "tracking"))


def series(rows: list[dict], steps_per_it: int) -> dict[str, np.ndarray]:
    """Per logged iteration: tracking episode length (s), its failed share, and env-steps in tracking
    episodes so far (M); rows of a run without the recovery task count every episode as tracking."""
    kind = "/tracking" if any("Episode/length_s/tracking" in r for r in rows) else ""
    length = np.array([r.get(f"Episode/length_s{kind}", np.nan) for r in rows], dtype=float)
    failed = 1.0 - np.array([r.get(f"Episode_Termination/time_out{kind}", 0.0) for r in rows], dtype=float)
    share = np.array([r.get("Episode/step_share/tracking", 1.0) for r in rows], dtype=float)
    return {"iteration": np.array([r["iteration"] for r in rows]), "length_s": length, "failed": failed,
            "tracking_msteps": np.cumsum(share * steps_per_it) / 1e6}


def at(s: dict[str, np.ndarray], it: int) -> dict[str, float] | None:
    """The LAST iterations up to ``it`` averaged (None where the run has not reached it)."""
    sel = (s["iteration"] <= it) & (s["iteration"] > it - LAST)
    if not sel.any() or s["iteration"].max() < it:
        return None
    length, failed = np.nanmean(s["length_s"][sel]), np.nanmean(s["failed"][sel])
    return {"length_s": float(length), "failed": float(failed), "hazard": float(failed / max(length, 1e-9)),
            "tracking_msteps": float(s["tracking_msteps"][sel][-1])}


def running_mean(y: np.ndarray, k: int) -> np.ndarray:
    """Means of each k consecutive values (len(y) - k + 1 of them)."""
    return np.convolve(np.nan_to_num(y), np.ones(k) / k, mode="valid")


def plot(curves: dict[str, tuple[dict, str]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.8))
    for name, (s, terms) in curves.items():
        k = min(LAST, len(s["iteration"]))
        smooth = running_mean(s["failed"], k) / np.maximum(running_mean(s["length_s"], k), 1e-9)  # as in the table
        label = f"{name} ({terms})"
        axes[0].plot(s["iteration"][k - 1:], smooth, lw=1.2, label=label)
        axes[1].plot(s["tracking_msteps"][k - 1:], smooth, lw=1.2, label=label)
    for ax, xlabel in zip(axes, ("PPO iteration", "env-steps in tracking episodes (M)")):
        ax.set_yscale("log")
        ax.set_xlabel(xlabel)
        ax.set_ylabel("failed tracking episodes per tracking-second")
    handles, labels = axes[0].get_legend_handles_labels()
    fig.suptitle("tracking failures in training (measured by kfa; compute=cpu_long)", fontsize=10)
    fig.tight_layout(rect=(0, 0.06 + 0.04 * len(labels), 1, 1))
    fig.legend(handles, labels, loc="lower center", fontsize=8, frameon=False)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> None:
    args, dest, points = sys.argv[1:], HERE, list(AT)
    if any(a in ("-h", "--help") for a in args):
        print(__doc__)
        return
    if args[:1] == ["--out"]:
        if len(args) < 2:
            raise SystemExit("--out: expected a folder")
        dest, args = Path(args[1]), args[2:]
        dest.mkdir(parents=True, exist_ok=True)
    if args[:1] == ["--at"]:
        args = args[1:]
        points = []
        while args and args[0].isdigit():
            points.append(int(args.pop(0)))
        if not points:
            raise SystemExit("--at: expected one or more iteration numbers")
    unknown = [a for a in args if a.startswith("-")]
    if unknown:
        raise SystemExit(f"unknown option {unknown[0]} (options come before the run folders); see --help")
    runs = [Path(a) for a in args]
    if not runs:
        raise SystemExit(__doc__)
    bad = [str(r) for r in runs if not (r / "resolved_config.yaml").is_file()]
    if bad:
        raise SystemExit(f"not a kfa run folder (no resolved_config.yaml): {', '.join(bad)}")
    lines = ["# Tracking failures per tracking-second in training (measured by kfa, compute=cpu_long)", "",
             f"Mean of the {LAST} logged iterations up to each point. A run's terminations of tracking episodes "
             "are named in brackets.", "",
             "| run | iteration | tracking env-steps (M) | tracking episode (s) | failed share | failures per tracking-s |",
             "| --- | ---: | ---: | ---: | ---: | ---: |"]
    curves = {}
    for run in runs:
        rows = rows_of(run)
        if not rows:
            raise SystemExit(f"{run}: no training log (train/metrics.jsonl or metrics.jsonl.gz)")
        s = series(rows, configured_steps(run))
        curves[run.name] = (s, tracking_terms(run))
        for it in sorted(set(points) | {int(s["iteration"].max())}):  # and the run's last iteration
            p = at(s, it)
            if p is not None:
                lines.append(f"| {run.name} ({curves[run.name][1]}) | {it} | {p['tracking_msteps']:.1f} | "
                             f"{p['length_s']:.2f} | {p['failed']:.2f} | {p['hazard']:.3f} |")
    plot(curves, dest / "tracking_hazard.png")
    (dest / "tracking_hazard.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
