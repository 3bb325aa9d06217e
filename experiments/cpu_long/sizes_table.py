"""The table of ``sizes.sh``: per size, env steps, gradient updates, the evaluation reached in the
same wall-clock budget, and how fast training got there: rsl-rl's mean training episode length
(control steps, the last 100 episodes) at half the budget and at its end
(``outputs/cpu_long_sizes/<size>/summary.json``).

    python experiments/cpu_long/sizes_table.py [OUTPUTS_DIR] [--out FILE]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def _at(curve: dict | None, fraction: float) -> str:
    """The curve's value at the recorded time closest to ``fraction`` of its last one ('–' if none)."""
    if not curve:
        return "–"
    t = {float(k): v for k, v in curve.items()}
    last = max(t)
    return f"{t[min(t, key=lambda k: abs(k - fraction * last))]:.0f}"


def rows(root: Path) -> list[str]:
    out = []
    for summary in sorted(root.glob("*/summary.json")):
        s = json.loads(summary.read_text())
        for algo, r in s["results"].items():
            steps = r.get("env_steps")
            rate = steps / r["train_time_s"] if steps and r.get("train_time_s") else None
            half, end = (_at(r.get("episode_length_at"), f) for f in (0.5, 1.0))
            out.append(f"| {summary.parent.name} | {algo} | {s['budget_s']:.0f} | {steps or '–'} | "
                       f"{'–' if rate is None else f'{rate:.0f}'} | {r.get('gradient_updates') or '–'} | "
                       f"{r['success']} | {r['tracked_s']:.2f} | {r['e_mpboe']:.2f} | {half} | {end} |")
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("root", nargs="?", default=str(REPO / "outputs" / "cpu_long_sizes"))
    ap.add_argument("--out", default=None, help="also write the table here (markdown)")
    args = ap.parse_args()
    body = rows(Path(args.root))
    if not body:
        raise SystemExit(f"{args.root}: no finished size (no */summary.json)")
    table = "\n".join(["| size | algorithm | budget (s) | env steps | env steps/s | gradient updates | Succ. | "
                       "tracked (s) | E_mpboe (1e-2 rad) | training episode (steps) at ½ budget | at the end |",
                       "| --- | --- | ---: | ---: | ---: | ---: | --- | ---: | ---: | ---: | ---: |",
                       *body]) + "\n"
    print(table)
    if args.out:
        Path(args.out).write_text(table)


if __name__ == "__main__":
    main()
