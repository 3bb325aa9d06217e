"""Tables of the motion-library study from its run folders (run.sh): per clip, the library
policy against the single-clip policies of the same total budget, and where the failure-adaptive
clip sampler moved. Writes ``results.md`` and ``results.json`` beside this file.

    python experiments/library/collect.py [OUTPUTS_DIR]   (default: <repo>/outputs/library)
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent


def load(folder: Path) -> dict | None:
    f = folder / "metrics.json"
    return json.loads(f.read_text()) if f.is_file() else None


def main() -> None:
    root = Path(sys.argv[1]) if len(sys.argv) > 1 else HERE.parents[1] / "outputs" / "library"
    runs = {p.name.rsplit("_s", 1)[0]: p for p in sorted(root.glob("*_s0")) if (p / "metrics.json").is_file()}
    lib = load(runs["library_baseline"]) if "library_baseline" in runs else None
    if lib is None:
        raise SystemExit(f"{root}: no library_baseline_s0/metrics.json yet")
    extra = [n for n in ("library_baseline_duration", "library_baseline_ceiling", "library_recover") if n in runs]
    ms = {n: load(runs[n]) for n in extra}
    budget = {k: lib["budget"].get(k) for k in ("label", "iterations", "total_env_steps")}
    lines = [f"# Motion-library study ({budget['label']}, seed 0; measured by kfa)", "",
             f"Library policies: {budget.get('iterations')} PPO iterations, {budget.get('total_env_steps')} env-steps over "
             f"{len(lib['clips'])} clips; each single-clip policy: the same total budget split evenly "
             f"({budget.get('iterations', 0) // max(len(lib['clips']), 1)} iterations). Tracked seconds are the mean over "
             f"{lib['per_clip'][lib['clips'][0]]['num_trials']} trials per clip; E_mpboe of rows that fail early covers "
             "their first second only.", "",
             "| clip | clip (s) | library_baseline: tracked (s) | Succ. | single-clip: tracked (s) | Succ. | "
             + " | ".join(f"{n}: tracked (s) | Succ." for n in extra) + " |",
             "| --- | ---: | ---: | --- | ---: | --- | " + " | ".join("---: | ---" for _ in extra) + " |"]
    table = {}
    for clip in lib["clips"]:
        c = lib["per_clip"][clip]
        single = load(runs[f"single_{clip}"]) if f"single_{clip}" in runs else None
        row = {"clip_s": c["clip_s"], "library_baseline": c,
               "single": None if single is None else {k: single[k] for k in ("mean_tracked_s", "successes", "num_trials",
                                                                              "e_mpboe")}}
        cells = [clip, f"{c['clip_s']:.2f}", f"{c['mean_tracked_s']:.2f}", f"{c['successes']}/{c['num_trials']}"]
        cells += ["–", "–"] if single is None else [f"{single['mean_tracked_s']:.2f}",
                                                    f"{single['successes']}/{single['num_trials']}"]
        for n in extra:
            r = ms[n]["per_clip"][clip]
            row[n] = r
            cells += [f"{r['mean_tracked_s']:.2f}", f"{r['successes']}/{r['num_trials']}"]
        table[clip] = row
        lines.append("| " + " | ".join(cells) + " |")
    totals = [("library_baseline", lib)] + [(n, ms[n]) for n in extra]
    lines += ["", "All clips pooled: " + "; ".join(f"{n} {m['mean_tracked_s']:.2f} s, {m['successes']}/{m['num_trials']}"
                                               for n, m in totals) + "."]
    for name, m in totals:
        if m.get("recovery"):
            r = m["recovery"]
            lines += ["", f"{name}: stood up {r['stood']}/{r['num_trials']}, back to tracking {r['recovered']}/"
                          f"{r['num_trials']} of the held-out fallen states (trial i on clip i mod {len(m['clips'])})."]
    sampler = {}
    for name, _ in totals:
        f = runs.get(name)
        if f is not None and (f / "sampler.json").is_file():
            snap = json.loads((f / "sampler.json").read_text())
            sampler[name] = {c: {"probability": p, "failure_rate": r, "episodes": e}
                             for c, p, r, e in zip(snap["clips"], snap["probabilities"], snap["failure_rate"],
                                                   snap["episodes"])}
            ranked = sorted(sampler[name].items(), key=lambda kv: -kv[1]["probability"])
            lines += ["", f"Clip sampler of {name} at the end ({snap['clip_sampler']}; uniform would be "
                          f"{1 / len(ranked):.3f}): " + "; ".join(
                              f"{c} {v['probability']:.3f} (failure rate {v['failure_rate']:.2f}, {v['episodes']} episodes)"
                              if v["failure_rate"] is not None else f"{c} {v['probability']:.3f}" for c, v in ranked) + "."]
    text = "\n".join(lines) + "\n"
    (HERE / "results.md").write_text(text)
    (HERE / "results.json").write_text(json.dumps({"clips": table, "clip_sampler": sampler,
                                                   "budget": budget}, indent=1) + "\n")
    sys.stdout.write(text)


if __name__ == "__main__":
    main()
