"""Tables and plots of the fine-tuning study (run.sh): outputs/finetune/ → experiments/finetune/.

    python experiments/finetune/collect.py [--root outputs/finetune] [--out experiments/finetune]

Writes results.md (tracking and stand-up at the start, the middle and the end of each run; push
sweeps), results.json, finetune.png (training return, episode length, success and stand-up over
fine-tuning time) and runs/<run>_{metrics.json,train_curves.png} copies.
"""

from __future__ import annotations

import argparse
import json
import shutil
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def point(metrics: dict, wall_s: float, step: int | None) -> dict:
    rec = metrics.get("recovery") or {}
    return {"wall_s": wall_s, "env_step": step, "successes": metrics["successes"], "num_trials": metrics["num_trials"],
            "mean_tracked_s": metrics["mean_tracked_s"], "clip_s": metrics["clip_s"], "e_mpboe": metrics["e_mpboe"],
            "stood": rec.get("stood"), "recovered": rec.get("recovered"), "recovery_trials": rec.get("num_trials")}


def rows_of(run: Path) -> list[dict]:
    path = run / "train" / "metrics.jsonl"
    return [json.loads(x) for x in path.read_text().splitlines() if x.strip()] if path.is_file() else []


def wall_at(rows: list[dict], step: int) -> float:
    best = min(rows, key=lambda r: abs(r.get("iteration", 0) - step)) if rows else {}
    return float(best.get("Perf/wall_time_s", float("nan")))


def evals_of(run: Path) -> dict[int, dict]:
    """Checkpoint evaluations ``eval_<step>/metrics.json`` of a run, by env step."""
    return {int(ev.name.split("_")[1]): json.loads((ev / "metrics.json").read_text())
            for ev in run.glob("eval_[0-9]*") if (ev / "metrics.json").is_file()}


def budget_from_log(rows: list[dict]) -> dict:
    """A run's budget from its training log (a run whose own final evaluation did not complete)."""
    last = rows[-1]
    return {"env_steps": int(last["iteration"]), "total_env_steps": int(last["Perf/total_env_steps"]),
            "gradient_updates": int(last["Perf/gradient_updates"]), "actor_updates": None,
            "train_time_s": float(last["Perf/wall_time_s"]), "c51_support": None}


def complete(run: Path) -> bool:
    """The run's own evaluation finished, or its final checkpoint was evaluated (``eval_<last step>``)."""
    rows = rows_of(run)
    return (run / "metrics.json").is_file() or bool(rows and int(rows[-1]["iteration"]) in evals_of(run))


def collect_run(run: Path, start: dict) -> dict:
    rows = rows_of(run)
    evals = evals_of(run)
    if (run / "metrics.json").is_file():
        end = json.loads((run / "metrics.json").read_text())
        b = end["budget"]
    else:  # the final checkpoint re-evaluated with kfa.eval
        b = budget_from_log(rows)
        end = evals.pop(b["env_steps"])
        end["budget"] = b
    points = [start]
    for step in sorted(evals):
        points.append(point(evals[step], wall_at(rows, step), step))
    points.append(point(end, float(b.get("train_time_s", float("nan"))), int(b.get("env_steps", 0))))
    push = run / "eval_push" / "push_sweep.json"
    return {"run": run.name, "points": points, "budget": {k: b.get(k) for k in (
        "env_steps", "total_env_steps", "gradient_updates", "actor_updates", "train_time_s", "c51_support")},
        "init_from": b.get("init_from"), "curves": [{k: r.get(k) for k in (
            "iteration", "Perf/wall_time_s", "Training/mean_reward", "Training/mean_episode_length",
            "Policy/actor_frozen", "Loss/critic", "Policy/alpha")} for r in rows],
        "push": json.loads(push.read_text())["per_magnitude"] if push.is_file() else None}


def fmt(p: dict) -> str:
    stood = f"{p['stood']}/{p['recovery_trials']}" if p["stood"] is not None else "–"
    back = f"{p['recovered']}/{p['recovery_trials']}" if p["recovered"] is not None else "–"
    where = "released" if p["env_step"] is None else f"{p['env_step']} steps, {p['wall_s'] / 60:.1f} min"
    return (f"| {where} | {p['successes']}/{p['num_trials']} | {p['mean_tracked_s']:.2f} of {p['clip_s']:.1f} | "
            f"{p['e_mpboe']:.1f} | {stood} | {back} |")


def plot(results: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(2, 2, figsize=(11, 7))
    for res in results:
        c = [r for r in res["curves"] if r["Perf/wall_time_s"] is not None]
        t = [r["Perf/wall_time_s"] / 60 for r in c]
        ax[0, 0].plot(t, [r["Training/mean_reward"] for r in c], label=res["run"])
        ax[0, 1].plot(t, [r["Training/mean_episode_length"] for r in c], label=res["run"])
        pts = res["points"]
        tt = [0.0 if p["env_step"] is None else p["wall_s"] / 60 for p in pts]
        ax[1, 0].plot(tt, [p["successes"] / p["num_trials"] for p in pts], "o-", label=res["run"])
        ax[1, 1].plot(tt, [(p["stood"] or 0) / max(p["recovery_trials"] or 1, 1) for p in pts], "o-", label=res["run"])
    for a, title in zip(ax.flat, ("training return (last 100 episodes)", "training episode length (steps)",
                                  "tracking success (share of trials)", "stood up (share of held-out states)")):
        a.set_title(title)
        a.set_xlabel("fine-tuning wall-clock (min, 2 cores)")
        a.grid(alpha=0.3)
    ax[1, 0].set_ylim(-0.05, 1.05)
    ax[1, 1].set_ylim(-0.05, 1.05)
    ax[0, 0].legend(fontsize=8)
    fig.suptitle("released 969 policy fine-tuned by kfa's FastSAC (compute=cpu; kfa-measured)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


PROBES = {"warmup500_lr3e-4": "warm-up 500, actor lr 3e-4, C51 101 atoms on the reward-derived support",
          "actor_lr_3e-5": "warm-up 500, actor lr 3e-5",
          "atoms501_pm20": "warm-up 500, actor lr 3e-4, the authors' C51 support (501 atoms on [-20, 20])",
          "warmup3000_lr3e-5": "warm-up 3000, actor lr 3e-5",
          "gamma099_warmup1500_lr3e-5": "warm-up 1500, actor lr 3e-5, the authors' critic (gamma 0.99, tau 0.05, 501 atoms on [-20, 20])",
          "anchor10_warmup500_lr3e-4": "warm-up 500, actor lr 3e-4, anchor_weight 10"}


def probes(root: Path, out: Path) -> list[str]:
    """The short diagnosis runs (outputs/finetune_probe/): return, episode length and the joint-limit
    penalty over time; a table of where each stood when the actor started moving and at its end."""
    found = {n: rows_of(root / n) for n in PROBES if rows_of(root / n)}
    if not found:
        return []
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 3, figsize=(14, 5))
    lines = ["| probe | return / episode length when the actor starts | at the end | joint-limit penalty (per s) at the end | "
             "minutes |", "| --- | --- | --- | --- | --- |"]
    for name, rows in found.items():
        t = [r["Perf/wall_time_s"] / 60 for r in rows]
        ax[0].plot(t, [r.get("Training/mean_reward") for r in rows], label=PROBES[name])
        ax[1].plot(t, [r.get("Training/mean_episode_length") for r in rows])
        ax[2].plot(t, [r.get("Episode_Reward/dof_position_limits") for r in rows])
        first = next((r for r in rows if r.get("Policy/actor_frozen") == 0.0), rows[-1])
        last = rows[-1]
        lines.append(f"| {PROBES[name]} | {first.get('Training/mean_reward', float('nan')):.1f} / "
                     f"{first.get('Training/mean_episode_length', float('nan')):.0f} | "
                     f"{last.get('Training/mean_reward', float('nan')):.1f} / {last.get('Training/mean_episode_length', float('nan')):.0f}"
                     f" | {last.get('Episode_Reward/dof_position_limits', float('nan')):.1f} | {t[-1]:.1f} |")
    for a, title in zip(ax, ("training return", "training episode length (steps)", "dof_position_limits (per s)")):
        a.set_title(title)
        a.set_xlabel("wall-clock (min, 2 cores)")
        a.grid(alpha=0.3)
    fig.legend(*ax[0].get_legend_handles_labels(), loc="lower center", ncol=2, fontsize=8)
    fig.suptitle("fine-tuning diagnosis: the released 969 policy's actor moves after the critic warm-up "
                 "(kfa-measured, compute=cpu, seed 0)")
    fig.tight_layout(rect=(0, 0.14, 1, 1))
    fig.savefig(out / "probes.png", dpi=110)
    plt.close(fig)
    evals = ["| probe | checkpoint (env step) | tracking | tracked s | E_mpboe | stood | back to tracking |",
             "| --- | --- | --- | --- | --- | --- | --- |"]
    for name in found:
        for ev in sorted((root / name).glob("eval_[0-9]*"), key=lambda p: int(p.name.split("_")[1])):
            if (ev / "metrics.json").is_file():
                p = point(json.loads((ev / "metrics.json").read_text()), 0.0, int(ev.name.split("_")[1]))
                evals.append(f"| {PROBES[name]} | {p['env_step']} | {p['successes']}/{p['num_trials']} | "
                             f"{p['mean_tracked_s']:.2f} | {p['e_mpboe']:.1f} | {p['stood']}/{p['recovery_trials']} | "
                             f"{p['recovered']}/{p['recovery_trials']} |")
    return ["## Diagnosis runs (outputs/finetune_probe/, seed 0)", "", *lines, "", "Full evaluations of their checkpoints "
            "(`python -m kfa.eval CHECKPOINT eval.num_trials=6 eval.recovery_trials=16`):", "", *evals, ""]


def training_windows(res: dict) -> tuple[dict, dict]:
    """Mean training return and episode length (last-100-episode values of the log) over two windows:
    the second half of the critic warm-up (actor frozen: the released policy with exploration noise)
    and the last third of the run."""
    rows = [r for r in res["curves"] if r.get("Training/mean_reward") is not None]
    frozen = [r for r in rows if r.get("Policy/actor_frozen") == 1.0]
    frozen = frozen[len(frozen) // 2:]
    late = rows[-max(1, len(rows) // 3):]

    def mean(sel: list[dict]) -> dict:
        if not sel:
            return {}
        return {k: sum(r[k] for r in sel) / len(sel) for k in ("Training/mean_reward", "Training/mean_episode_length")}

    return mean(frozen), mean(late)


def summary(results: list[dict]) -> list[str]:
    """One row per run: the target's numbers (tracking, stood, back at every evaluated point) and
    whether training return and episode length held (:func:`training_windows`)."""
    lines = ["## Summary", "",
             "| run | minutes | env steps | tracking (start / mid / end) | stood (start / mid / end) | "
             "back to tracking (start / mid / end) | training return: warm-up → last third | episode length: warm-up → last third |",
             "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for res in results:
        pts, b = res["points"], res["budget"]
        first, last = training_windows(res)
        track = " / ".join(f"{p['successes']}/{p['num_trials']}" for p in pts)
        stood = " / ".join(f"{p['stood']}/{p['recovery_trials']}" for p in pts)
        back = " / ".join(f"{p['recovered']}/{p['recovery_trials']}" for p in pts)
        ret = (f"{first['Training/mean_reward']:.1f} → {last['Training/mean_reward']:.1f}" if first and last else "–")
        eplen = (f"{first['Training/mean_episode_length']:.0f} → {last['Training/mean_episode_length']:.0f}"
                 if first and last else "–")
        lines.append(f"| {res['run']} | {b['train_time_s'] / 60:.1f} | {b['env_steps']} | {track} | {stood} | {back} | "
                     f"{ret} | {eplen} |")
    return lines + [""]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--root", default=str(REPO / "outputs" / "finetune"))
    ap.add_argument("--out", default=str(REPO / "experiments" / "finetune"))
    args = ap.parse_args()
    root, out = Path(args.root), Path(args.out)
    (out / "runs").mkdir(parents=True, exist_ok=True)
    released = json.loads((root / "released" / "metrics.json").read_text())
    start = point(released, 0.0, None)
    results = [collect_run(run, start) for run in sorted(root.glob("*_s[0-9]*")) if complete(run)]
    lines = ["# Fine-tuning the released 969 policy: results", "",
             "Measured by kfa on 2 CPU cores (compute=cpu, `bash experiments/finetune/run.sh`). Tracking: 6 trials on "
             "the reference baked into the policy; stand-up and return to tracking: the 16 held-out GRSI states. "
             "'released' is the file itself (`+experiment=eval_onnx_policy`).", "", *summary(results)]
    for res in results:
        b = res["budget"]
        actor = f" and {b['actor_updates']} actor" if b.get("actor_updates") is not None else ""
        support = (f"; C51 support {[round(v, 1) for v in b['c51_support']]}" if b.get("c51_support") else
                   "; its own final evaluation did not complete, the final checkpoint was evaluated with kfa.eval")
        lines += [f"## {res['run']}", "",
                  f"{b['env_steps']} env steps ({b['total_env_steps']} transitions), {b['gradient_updates']} critic"
                  f"{actor} updates in {b['train_time_s'] / 60:.1f} min{support}", "",
                  "| checkpoint | tracking | tracked s | E_mpboe | stood | back to tracking |",
                  "| --- | --- | --- | --- | --- | --- |", *map(fmt, res["points"]), ""]
        if res["push"]:
            rel = root / "released_push" / "push_sweep.json"
            before = {r["magnitude_mps"]: r for r in json.loads(rel.read_text())["per_magnitude"]} if rel.is_file() else {}
            lines += ["| push (m/s) | released: success / recovered | fine-tuned: success / recovered |",
                      "| --- | --- | --- |"]
            for r in res["push"]:
                b0 = before.get(r["magnitude_mps"])
                was = f"{b0['successes']}/{b0['num_trials']} / {b0['recovered']}/{b0['num_trials']}" if b0 else "–"
                lines.append(f"| {r['magnitude_mps']:g} | {was} | {r['successes']}/{r['num_trials']} / "
                             f"{r['recovered']}/{r['num_trials']} |")
            lines.append("")
        for name in ("metrics.json", "train_curves.png"):
            src = root / res["run"] / name
            if src.is_file():
                shutil.copy2(src, out / "runs" / f"{res['run']}_{name}")
    lines += probes(root.parent / "finetune_probe", out)
    (out / "results.md").write_text("\n".join(lines))
    (out / "results.json").write_text(json.dumps({"released": start, "runs": results}, indent=2) + "\n")
    if results:
        plot(results, out / "finetune.png")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
