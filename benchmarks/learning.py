"""Learning benchmark: rsl-rl PPO, kfa's FastSAC and rsl-rl SAC with the same wall-clock budget on
the same task, each through ``python -m kfa.run`` (training, then kfa's MuJoCo evaluation).

    python benchmarks/learning.py [--budget-s 600] [--algos rsl_ppo fast_sac rsl_sac]
                                  [--experiment ablation_beyondmimic] [--motion FILE] [--seed 0]
                                  [--out outputs/learning/<motion tag>] [--set KEY=VALUE ...]
                                  [--reuse ALGO ...]

Per algorithm it prints env steps, gradient updates, mean episode length and return over
wall-clock time, and the final evaluation (success k/n, E_mpboe, mean tracked seconds); it writes
``learning_curves.png`` (return against wall-clock, all algorithms), ``summary.json`` and
``summary.md`` into ``--out``, and each run's folder below it. There is no pass threshold: which
algorithm learns fastest under a CPU budget is a measurement, not a test. ``--reuse ALGO`` reads that
algorithm's finished run folder in ``--out`` instead of training it again (to rerun one algorithm
and re-draw the comparison); the summary then says which rows were reused.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
# each algorithm's own budget key, set far beyond what the wall-clock budget allows
UNBOUNDED = {"rsl_ppo": "algo.max_iterations=1000000", "fast_sac": "algo.max_steps=100000000",
             "rsl_sac": "algo.max_iterations=1000000"}
# the comparison is on tracking: no recovery trials or GIFs unless --set asks for them
EVAL_DEFAULTS = ("eval.recovery_trials=0", "eval.video=false")


def gradient_updates(metrics: dict, cfg: dict) -> int | None:
    budget = metrics["budget"]
    if "gradient_updates" in budget:
        return int(budget["gradient_updates"])
    runner = cfg["algo"].get("runner") or {}
    alg = runner.get("algorithm") or {}
    if cfg["algo"]["name"] == "rsl_ppo":
        return int(budget["iterations"]) * int(alg["num_learning_epochs"]) * int(alg["num_mini_batches"])
    if "num_updates" in alg and "iterations" in budget:
        return int(budget["iterations"]) * int(alg["num_updates"])
    return None


def read_rows(run: Path) -> list[dict]:
    path = run / "train" / "metrics.jsonl"
    return [json.loads(x) for x in path.read_text().splitlines()] if path.is_file() else []


def load_run(run: Path) -> dict:
    """A finished run folder's metrics rows, final metrics and resolved config."""
    import yaml

    return {"rows": read_rows(run), "metrics": json.loads((run / "metrics.json").read_text()),
            "cfg": yaml.safe_load((run / "resolved_config.yaml").read_text())}


def curve(rows: list[dict], key: str) -> tuple[list[float], list[float]]:
    pts = [(r["wall_time_s"], r[key]) for r in rows if key in r and "wall_time_s" in r]
    return [p[0] for p in pts], [p[1] for p in pts]


def at_times(rows: list[dict], key: str, times: list[float]) -> list[float | None]:
    """The last logged value of ``key`` at or before each wall-clock time."""
    t, v = curve(rows, key)
    out = []
    for x in times:
        before = [val for tt, val in zip(t, v) if tt <= x]
        out.append(before[-1] if before else None)
    return out


def plot(results: dict, path: Path, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    for algo, r in results.items():
        for ax, key in zip(axes, ("Training/mean_reward", "Training/mean_episode_length")):
            t, v = curve(r["rows"], key)
            ax.plot([x / 60 for x in t], v, lw=1.4, label=algo)
    axes[0].set_ylabel("mean training return (last 100 episodes)")
    axes[1].set_ylabel("mean training episode length (steps)")
    for ax in axes:
        ax.set_xlabel("wall-clock (min)")
        ax.legend()
        ax.grid(alpha=0.3)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def fmt(x, spec: str = ".2f") -> str:
    return "–" if x is None else format(x, spec)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--budget-s", type=float, default=600.0, help="wall-clock training budget per algorithm (s)")
    ap.add_argument("--algos", nargs="+", default=["rsl_ppo", "fast_sac", "rsl_sac"])
    ap.add_argument("--experiment", default="ablation_beyondmimic")
    ap.add_argument("--motion", default=None, help="motion file (default: kfa's default motion)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--compute", default="cpu")
    ap.add_argument("--out", default=None, help="output folder (default outputs/learning/<motion tag>)")
    ap.add_argument("--set", nargs="*", default=[], help="extra overrides for every run, e.g. env.num_envs=128 "
                    "(defaults: eval.recovery_trials=0 eval.video=false)")
    ap.add_argument("--reuse", nargs="*", default=[], metavar="ALGO",
                    help="summarise ALGO's existing run folder in --out instead of training it again")
    args = ap.parse_args()
    unknown = sorted(set(args.reuse) - set(args.algos))
    if unknown:
        ap.error(f"--reuse {' '.join(unknown)}: not among --algos {' '.join(args.algos)}")
    tag = Path(args.motion).stem if args.motion else "default"
    out = Path(args.out or REPO / "outputs" / "learning" / tag).resolve()
    for algo in args.reuse:
        if not (out / algo / "metrics.json").is_file():
            sys.exit(f"--reuse {algo}: {out / algo} holds no finished run (no metrics.json)")
    out.mkdir(parents=True, exist_ok=True)
    motion = [f"motion.path={Path(args.motion).resolve()}"] if args.motion else []
    given = {o.split("=", 1)[0] for o in args.set}
    extra = [o for o in EVAL_DEFAULTS if o.split("=", 1)[0] not in given] + list(args.set)
    results = {}
    for algo in args.algos:
        run = out / algo
        if algo in args.reuse:
            results[algo] = {**load_run(run), "total_s": None, "reused": True}
            print(f"== {algo}: reusing {run}", flush=True)
            continue
        cmd = [sys.executable, "-m", "kfa.run", f"+experiment={args.experiment}", f"algo={algo}",
               f"compute={args.compute}", f"seed={args.seed}", f"algo.max_time_s={args.budget_s}", UNBOUNDED[algo],
               *motion, *extra, f"hydra.run.dir={run}"]
        print(f"== {algo}: {' '.join(cmd[2:])}", flush=True)
        t0 = time.monotonic()
        proc = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True)
        if proc.returncode != 0:
            print(f"{algo} failed (exit {proc.returncode}):\n{proc.stderr[-2000:]}")
            continue
        results[algo] = {**load_run(run), "total_s": time.monotonic() - t0}
    if not results:
        sys.exit("no algorithm finished")
    checkpoints = [args.budget_s * f for f in (0.25, 0.5, 0.75, 1.0)]
    lines = [f"# Learning benchmark: {args.experiment}, motion {tag}, compute={args.compute}, seed {args.seed}",
             "", f"Measured by kfa on this machine: {args.budget_s:.0f} s wall-clock training per algorithm, then "
             "kfa's MuJoCo evaluation. Not the paper's numbers.", "",
             "| algorithm | env steps (transitions) | gradient updates | train s | eval success | E_mpboe (1e-2 rad) "
             "| tracked (s) | return at " + " / ".join(f"{c / 60:.1f}" for c in checkpoints) + " min "
             "| episode length at the same times (steps) |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    summary = {}
    for algo, r in results.items():
        m, b = r["metrics"], r["metrics"]["budget"]
        updates = gradient_updates(m, r["cfg"])
        rets = at_times(r["rows"], "Training/mean_reward", checkpoints)
        lens = at_times(r["rows"], "Training/mean_episode_length", checkpoints)
        row = {"env_steps": b.get("total_env_steps"), "gradient_updates": updates, "train_time_s": b.get("train_time_s"),
               "success": f"{m['successes']}/{m['num_trials']}", "e_mpboe": m.get("e_mpboe"),
               "tracked_s": m.get("mean_tracked_s"), "return_at": dict(zip(checkpoints, rets)),
               "episode_length_at": dict(zip(checkpoints, lens)), "run": str(out / algo)}
        summary[algo] = row
        lines.append(f"| {algo} | {row['env_steps']} | {fmt(updates, 'd') if updates is not None else '–'} | "
                     f"{fmt(row['train_time_s'], '.0f')} | {row['success'] or '–'} | {fmt(row['e_mpboe'])} | "
                     f"{fmt(row['tracked_s'])} | {' / '.join(fmt(x) for x in rets)} | "
                     f"{' / '.join(fmt(x, '.0f') for x in lens)} |")
    reused = [a for a, r in results.items() if r.get("reused")]
    if reused:
        lines += ["", f"Reused from an earlier run of this script (not retrained now): {', '.join(reused)}."]
    table = "\n".join(lines) + "\n"
    print(table)
    (out / "summary.md").write_text(table)
    (out / "summary.json").write_text(json.dumps({"budget_s": args.budget_s, "experiment": args.experiment,
                                                  "motion": tag, "seed": args.seed, "reused": reused,
                                                  "results": summary}, indent=2) + "\n")
    plot(results, out / "learning_curves.png",
         f"{args.experiment}, motion {tag}: {args.budget_s / 60:.0f} min per algorithm (compute={args.compute})")
    print(f"wrote {out / 'summary.md'}, {out / 'learning_curves.png'}")


if __name__ == "__main__":
    main()
