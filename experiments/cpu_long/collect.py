"""Curves and tables of the cpu_long study (run.sh): per run, training curves against env-steps and
wall-clock (tracking and recovery episode lengths, the 1_rc step share, throughput) and the
evaluation of its intermediate checkpoints (tracked time, successes, stand-up, return to
tracking, and how far up the fallen trials got: the median of each trial's smallest shoulder gap).
Writes ``<variant>_curves.png``, ``results.md`` and ``results.json`` beside this file (``--out
DIR``: there instead; the preset's first version is in ``first_version/``).

    python experiments/cpu_long/collect.py [--out DIR] RUN_DIR [RUN_DIR ...]
"""

from __future__ import annotations

import gzip
import json
import sys
from pathlib import Path

import numpy as np
import yaml

from kfa.errors import ConfigError
from kfa.files import atomic_write
from kfa.training.checkpoints import find_checkpoint

HERE = Path(__file__).resolve().parent
CURVES = ((("Episode/length_s/tracking", "Episode/length_s"), "tracking episode length (s)"),  # no recovery task: every episode tracks
          (("Episode/length_s/recovery",), "recovery episode length (s)"),
          (("Recovery/rc_step_share",), "share of env-steps with 1_rc (fallen)"),
          (("Performance/steps_per_second",), "env-steps per second"))


def parts_of(run: Path) -> list[Path]:
    """The run folder and the folders run.sh resumed it into after kills (<run>_part2, _part3, ...)."""
    parts, k = [run], 2
    while (run.parent / f"{run.name}_part{k}").is_dir():
        parts.append(run.parent / f"{run.name}_part{k}")
        k += 1
    return parts


def log_text(part: Path) -> str:
    """A run folder's training log: ``train/metrics.jsonl``, or the ``metrics.jsonl.gz`` kept in the
    repository's copies of run folders; empty without either."""
    if (part / "train" / "metrics.jsonl").is_file():
        return (part / "train" / "metrics.jsonl").read_text()
    if (part / "metrics.jsonl.gz").is_file():
        return gzip.decompress((part / "metrics.jsonl.gz").read_bytes()).decode()
    return ""


def rows_of(run: Path) -> list[dict]:
    """metrics.jsonl rows of the run and its parts as one log: a part's rows replace those from its
    first iteration on, and its wall-clock continues the previous part's."""
    rows: list[dict] = []
    for part in parts_of(run):
        new = [json.loads(line) for line in log_text(part).splitlines() if line.strip()]
        if not new:
            continue
        rows = [r for r in rows if r["iteration"] < new[0]["iteration"]]
        offset = rows[-1].get("wall_time_s", 0.0) if rows else 0.0
        rows += [{**r, "wall_time_s": r["wall_time_s"] + offset} if "wall_time_s" in r else r for r in new]
    return rows


def final_of(run: Path) -> Path:
    """The part that finished the run (the newest with metrics.json; the run folder if none did)."""
    done = [p for p in parts_of(run) if (p / "metrics.json").is_file()]
    return done[-1] if done else run


def last_iteration(budget: dict) -> int | None:
    """The final checkpoint's number: rsl-rl iterations, or FastSAC's vectorised steps."""
    return budget.get("iterations", budget.get("env_steps"))


def run_config(run: Path) -> dict:
    """The run's resolved_config.yaml as plain values ({} without one)."""
    path = run / "resolved_config.yaml"
    return (yaml.safe_load(path.read_text()) or {}) if path.is_file() else {}


def is_fast_sac(run: Path) -> bool:
    """Whether the run trained with FastSAC (its checkpoints count vectorised steps, not PPO iterations)."""
    return (run_config(run).get("algo") or {}).get("name") == "fast_sac"


def configured_steps(run: Path) -> int:
    """Env-steps per checkpoint count from the run's resolved config, for a run that has not finished
    (no metrics.json budget yet): env.num_envs x compute.num_steps_per_env per PPO iteration, or
    env.num_envs per FastSAC vectorised step."""
    cfg = run_config(run)
    if not cfg:
        raise SystemExit(f"{run}: no metrics.json and no resolved_config.yaml; expected a kfa run folder")
    per_env = 1 if is_fast_sac(run) else int(cfg["compute"]["num_steps_per_env"])
    return int(cfg["env"]["num_envs"]) * per_env


def stand_epsilon(run: Path) -> float:
    """The run's recovery.stand_epsilon (m): the shoulder gap at which an evaluation trial stands."""
    return float((run_config(run).get("recovery") or {}).get("stand_epsilon", 0.1))


def env_steps_of(rows: list[dict], steps_per_it: int) -> np.ndarray:
    """(n,) env-steps (transitions, all envs) at each logged row."""
    return np.array([r.get("Perf/total_env_steps", (r["iteration"] + 1) * steps_per_it) for r in rows], dtype=float)


def throughput_of(rows: list[dict], steps: np.ndarray) -> np.ndarray:
    """(n,) env-steps per second: rsl-rl's own number, or (FastSAC) from env-steps over wall-clock."""
    if any("Performance/steps_per_second" in r for r in rows):
        return np.array([r.get("Performance/steps_per_second", np.nan) for r in rows], dtype=float)
    wall = np.array([r.get("wall_time_s", np.nan) for r in rows], dtype=float)
    rate = np.full(len(rows), np.nan)
    rate[1:] = np.diff(steps) / np.maximum(np.diff(wall), 1e-9)
    return rate


def growth(evals: list[dict], key: str, target: float, falling: bool = False) -> str:
    """How fast ``key`` grew (``falling``: fell) per M env-steps between the first and last evaluation,
    and the env-steps a linear extrapolation of that slope needs for ``target`` (an extrapolation, not
    a measurement)."""
    pts = [(e["env_steps"] / 1e6, e[key]) for e in evals if e.get(key) is not None]
    if len(pts) < 2:
        return "–"
    (s0, v0), (s1, v1) = pts[0], pts[-1]
    slope = (v1 - v0) / max(s1 - s0, 1e-9)
    sign = -1 if falling else 1
    if sign * (v1 - target) >= 0:
        return f"{slope:+.3f} per M env-steps; target {target:g} reached"
    if sign * slope <= 0:
        return f"{slope:+.3f} per M env-steps; not {'falling' if falling else 'growing'}, so no extrapolation to {target:g}"
    return f"{slope:+.3f} per M env-steps; {target:g} at about {s1 + (target - v1) / slope:.0f} M env-steps if linear"


def newest_checkpoint(part: Path) -> int | None:
    """N of the part's newest train/model_N.pt (None without one)."""
    try:
        return int(find_checkpoint(part).stem.split("_")[1])
    except ConfigError:
        return None


def evaluations(run: Path, steps_per_it: int) -> list[dict]:
    """The run's own evaluation and those of its intermediate checkpoints (<run>_eval_<it>). A
    re-evaluation of the final checkpoint (<run>_eval_<N> for the final part's newest model_N.pt, e.g.
    by a newer kfa.eval that records more) stands in for the run's own; for a run stopped before its
    own evaluation, it is the last row."""
    found, again = [], None
    checkpoints = [d for d in run.parent.glob(f"{run.name}_eval_*") if d.name.rsplit("_", 1)[1].isdigit()]
    final = final_of(run)
    last_ckpt = newest_checkpoint(final)
    for d in sorted(checkpoints) + [final]:  # other evaluations (e.g. _eval_from100) are not checkpoints of the curve
        m = json.loads((d / "metrics.json").read_text()) if (d / "metrics.json").is_file() else None
        if m is None:
            continue
        if d != final and int(d.name.rsplit("_", 1)[1]) == last_ckpt and (final / "metrics.json").is_file():
            again = m
            continue
        it = int(d.name.rsplit("_", 1)[1]) if d != final else last_iteration(m["budget"])
        m = again if d == final and again is not None else m
        rec = m.get("recovery") or {}
        found.append({"iteration": it, "env_steps": it * steps_per_it, "tracked_s": m["mean_tracked_s"],
                      "successes": m["successes"], "trials": m["num_trials"], "e_mpboe": m["e_mpboe"],
                      "stood": rec.get("stood"), "recovered": rec.get("recovered"), "recovery_trials": rec.get("num_trials"),
                      "reached_tau_h": rec.get("reached_tau_h"), "min_gap_m": rec.get("median_min_shoulder_gap_m")})
    return sorted(found, key=lambda r: r["iteration"])


def plot(run: Path, rows: list[dict], evals: list[dict], steps_per_it: int, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import MaxNLocator

    steps = env_steps_of(rows, steps_per_it) / 1e6
    wall = np.array([r.get("wall_time_s", np.nan) for r in rows]) / 3600
    hour_ticks = MaxNLocator(7).tick_values(0.0, np.nanmax(wall))
    hour_ticks = hour_ticks[(hour_ticks >= 0) & (hour_ticks <= np.nanmax(wall))]
    fig, axes = plt.subplots(2, 3, figsize=(13, 6.5))
    for ax, (keys, label) in zip(axes.flat, CURVES):
        key = next((k for k in keys if any(k in r for r in rows) or k == "Performance/steps_per_second"), None)
        ax.set_title(label, fontsize=9)
        if key is None:  # e.g. the recovery curves of a row without the recovery task
            ax.text(0.5, 0.5, "not logged by this row", ha="center", va="center", transform=ax.transAxes, fontsize=9)
            ax.set_xticks([])
            ax.set_yticks([])
            continue
        y = throughput_of(rows, steps * 1e6) if key == "Performance/steps_per_second" else \
            np.array([r.get(key, np.nan) for r in rows], dtype=float)
        ax.plot(steps, y, lw=0.6, alpha=0.4)
        k = 25
        if len(y) > k:
            ax.plot(steps[k - 1:], np.convolve(np.nan_to_num(y), np.ones(k) / k, mode="valid"), lw=1.5)
        ax.set_xlabel("env-steps (M)")
        top = ax.secondary_xaxis("top", functions=(lambda s: np.interp(s, steps, wall), lambda h: np.interp(h, wall, steps)))
        top.set_xlabel("wall-clock (h)", fontsize=8)
        top.set_xticks(hour_ticks)  # within the run's hours: beyond them the interpolation clamps and ticks pile up
    e_steps = [e["env_steps"] / 1e6 for e in evals]
    axes[1, 1].plot(e_steps, [e["tracked_s"] for e in evals], "o-")
    axes[1, 1].set_title("evaluation: mean tracked time (s)", fontsize=9)
    axes[1, 1].set_xlabel("env-steps (M)")
    axes[1, 2].plot(e_steps, [e["stood"] or 0 for e in evals], "o-", label="stood up")
    axes[1, 2].plot(e_steps, [e["recovered"] or 0 for e in evals], "s-", label="back to tracking")
    axes[1, 2].set_title(f"evaluation: of {evals[-1]['recovery_trials'] if evals else '?'} held-out fallen states", fontsize=9)
    axes[1, 2].set_xlabel("env-steps (M)")
    trials = evals[-1].get("recovery_trials") if evals else None
    if trials:
        axes[1, 2].set_ylim(-0.5, trials + 0.5)  # counts of the held-out trials, 0 at the bottom
    handles, labels = axes[1, 2].get_legend_handles_labels()
    gaps = [(x, e["min_gap_m"]) for x, e in zip(e_steps, evals) if e.get("min_gap_m") is not None]
    if gaps:  # evaluations since the evaluation records it
        right = axes[1, 2].twinx()
        line, = right.plot(*zip(*gaps), "^--", color="tab:green")
        right.set_ylabel("smallest shoulder gap (m)", fontsize=8)
        g = [v for _, v in gaps]  # lying is about 0.9 m, standing 0: a flat curve reads flat
        right.set_ylim(min(-0.1, min(g) - 0.05), max(1.0, max(g) + 0.05))
        handles, labels = handles + [line], labels + ["median smallest shoulder gap (m, right)"]
    # one legend under the panel, where no line of either axis can run through it
    axes[1, 2].legend(handles, labels, fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.3), ncol=2)
    fig.suptitle(f"{run.name} (measured by kfa; compute=cpu_long)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)


def warm_start_note(budget: dict) -> list[str]:
    """A line naming a warm-started run's first stage (``algo.init_from``), whose env-steps and hours
    the run's own numbers leave out; none for a run from scratch."""
    src = budget.get("init_from")
    if not src:
        return []
    p = Path(src["path"])
    at = f"{p.parent.parent.name}'s {p.name}" if p.parent.name == "train" else p.name
    return [f"Warm-started from {at} (`algo.init_from`): the env-steps, hours and extrapolations here are "
            "this stage's alone; add the first stage's for the total budget.", ""]


def main() -> None:
    args = sys.argv[1:]
    dest = HERE
    if any(a in ("-h", "--help") for a in args):
        print(__doc__)
        return
    if args[:1] == ["--out"]:
        if len(args) < 2:
            raise SystemExit("--out: expected a folder")
        dest, args = Path(args[1]), args[2:]
        dest.mkdir(parents=True, exist_ok=True)
    unknown = [a for a in args if a.startswith("-")]
    if unknown:
        raise SystemExit(f"unknown option {unknown[0]} (options come before the run folders); see --help")
    runs = [Path(a) for a in args]
    if not runs:
        raise SystemExit(__doc__)
    missing = [str(r) for r in runs if not r.is_dir()]
    if missing:
        raise SystemExit(f"not a run folder: {', '.join(missing)}")
    out, lines = {}, ["# cpu_long study: measured by kfa on 2 cores", ""]
    for run in runs:
        rows = rows_of(run)
        final = final_of(run) / "metrics.json"
        cfg_budget = json.loads(final.read_text())["budget"] if final.is_file() else {}
        steps_per_it = int(cfg_budget.get("total_env_steps", 0) / max(last_iteration(cfg_budget) or 1, 1)) or configured_steps(run)
        evals = evaluations(run, steps_per_it)
        png = dest / f"{run.name}_curves.png"
        plot(run, rows, evals, steps_per_it, png)
        hours = rows[-1].get("wall_time_s", float("nan")) / 3600
        steps = env_steps_of(rows, steps_per_it)
        sps = np.nanmedian(throughput_of(rows, steps))
        fast = is_fast_sac(run)  # FastSAC logs the steps done; rsl-rl the 0-based iteration
        unit, counted = ("vectorised steps", "vectorised step") if fast else ("iterations", "iteration")
        lines += [f"## {run.name}", "", f"{rows[-1]['iteration'] + (0 if fast else 1)} {unit}, {steps[-1] / 1e6:.1f} M "
                  f"env-steps in {hours:.2f} h of training (median {sps:.0f} env-steps/s); curves: {png.name}", "",
                  *warm_start_note(cfg_budget),
                  f"| checkpoint ({counted}) | env-steps (M) | tracked (s) | Succ. | E_mpboe | stood up | back to tracking "
                  "| shoulders within τ_h | median smallest shoulder gap (m) |",
                  "| ---: | ---: | ---: | --- | ---: | --- | --- | --- | ---: |"]
        for e in evals:
            rec = "–" if e["stood"] is None else f"{e['stood']}/{e['recovery_trials']}"
            back = "–" if e["recovered"] is None else f"{e['recovered']}/{e['recovery_trials']}"
            rose = "–" if e["reached_tau_h"] is None else f"{e['reached_tau_h']}/{e['recovery_trials']}"
            gap = "–" if e["min_gap_m"] is None else f"{e['min_gap_m']:.2f}"
            lines.append(f"| {e['iteration']} | {e['env_steps'] / 1e6:.1f} | {e['tracked_s']:.2f} | {e['successes']}/{e['trials']} "
                         f"| {e['e_mpboe']:.1f} | {rec} | {back} | {rose} | {gap} |")
        eps = stand_epsilon(run)
        rates = {"tracked_s": growth(evals, "tracked_s", 5.4), "stood": growth(evals, "stood", 8),
                 "recovered": growth(evals, "recovered", 4), "min_gap_m": growth(evals, "min_gap_m", eps, falling=True)}
        lines += ["", f"- tracked time: {rates['tracked_s']}", f"- stood up: {rates['stood']}",
                  f"- back to tracking: {rates['recovered']}",
                  f"- median smallest shoulder gap (m; ε = {eps:g} m is standing): {rates['min_gap_m']}", ""]
        out[run.name] = {"evaluations": evals, "hours": hours, "median_env_steps_per_s": sps, "growth": rates}
    atomic_write(dest / "results.md", lambda tmp: tmp.write_text("\n".join(lines)))
    atomic_write(dest / "results.json", lambda tmp: tmp.write_text(json.dumps(out, indent=1) + "\n"))
    sys.stdout.write("\n".join(lines))


if __name__ == "__main__":
    main()
