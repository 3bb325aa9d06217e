"""One table per window and reward set from run.sh's three reward reports:
outputs/reward_report/{released,reference_replay,zero_action}/ → experiments/reward_report/README tables.

    python experiments/reward_report/collect.py [--root outputs/reward_report] [--out experiments/reward_report]

Writes tables.md and reward_report.json (the three reports with each policy's tracking and
stand-up numbers).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
POLICIES = {"released": "released 969", "reference_replay": "reference replay", "zero_action": "zero action"}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--root", default=str(REPO / "outputs" / "reward_report"))
    ap.add_argument("--out", default=str(REPO / "experiments" / "reward_report"))
    args = ap.parse_args()
    root, out = Path(args.root), Path(args.out)
    reports, evals = {}, {}
    for name in POLICIES:
        reports[name] = json.loads((root / name / "reward_report.json").read_text())
        m = json.loads((root / name / "metrics.json").read_text())
        rec = m.get("recovery") or {}
        evals[name] = {"successes": m["successes"], "num_trials": m["num_trials"], "mean_tracked_s": m["mean_tracked_s"],
                       "clip_s": m["clip_s"], "stood": rec.get("stood"), "recovered": rec.get("recovered"),
                       "recovery_trials": rec.get("num_trials")}
    lines = ["| policy | tracking | tracked s | stood | back to tracking |", "| --- | --- | --- | --- | --- |"]
    for name, e in evals.items():
        lines.append(f"| {POLICIES[name]} | {e['successes']}/{e['num_trials']} | {e['mean_tracked_s']:.2f} of "
                     f"{e['clip_s']:.1f} | {e['stood']}/{e['recovery_trials']} | {e['recovered']}/{e['recovery_trials']} |")
    lines.append("")
    sets = reports["released"]["sets"]
    for window in ("tracking", "recovery"):
        for s in sets:
            per = {n: r["windows"][window]["per_second"][s] for n, r in reports.items()}
            counted = {n: r["windows"][window]["counted_s"] for n, r in reports.items()}
            lines += [f"### {window}, reward set {s}", "",
                      "| term | " + " | ".join(f"{POLICIES[n]} ({counted[n]:.0f} s)" for n in POLICIES) + " |",
                      "| --- |" + " ---: |" * len(POLICIES)]
            for t in sorted(per["released"]):
                lines.append(f"| {t} | " + " | ".join(_cell(per[n].get(t)) for n in POLICIES) + " |")
            totals = [_cell(reports[n]["windows"][window]["total_per_second"][s]) for n in POLICIES]
            lines += ["| **sum** | " + " | ".join(totals) + " |", ""]
    (out / "tables.md").write_text("\n".join(lines))
    (out / "reward_report.json").write_text(json.dumps({"evaluation": evals, "reports": reports}, indent=2) + "\n")
    print("\n".join(lines))


def _cell(v: float | None) -> str:
    return "–" if v is None else f"{v:+.3f}"


if __name__ == "__main__":
    main()
