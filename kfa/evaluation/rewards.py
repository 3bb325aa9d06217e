"""The reward report (``python -m kfa.eval TARGET --reward-report SET,...``): what named reward sets
pay a policy during the evaluation's own trials.

For each set, each term's mean contribution per second, weight · gate · r (exactly the training
reward's parts, ``kfa.env.terms.RewardManager`` without ramps), averaged over the counted steps of
all trials:

* tracking trials: from the trial start up to each trial's first failure (the steps E_mpboe counts);
* recovery trials: from the held-out fallen start until the shoulders first come within
  ``recovery.stand_epsilon`` of the reference height (the get-up), or ``eval.recovery_time_s``.

``run`` names the run's own reward set; any other name is a ``conf/reward/`` set.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from omegaconf import OmegaConf

from kfa.env.terms import RewardManager

WINDOWS = {
    "tracking": "tracking trials, from the start up to each trial's first failure",
    "recovery": "recovery trials, from the fallen start until the shoulders first come within stand_epsilon of the "
                "reference height, at most eval.recovery_time_s",
}


class RewardMeter:
    """Accumulates every set's per-term contributions on the counted trials of each step."""

    def __init__(self, sets: dict[str, dict], num_envs: int, dt: float) -> None:
        self.dt = dt
        self.managers = {name: RewardManager.from_config(OmegaConf.create(cfg), num_envs, dt, training=False)
                         for name, cfg in sets.items()}
        self.sums = {name: {t.name: 0.0 for t in m.terms} for name, m in self.managers.items()}
        self.steps = 0

    def add(self, state: Any, counted: np.ndarray) -> None:
        """Compute every set on ``state`` and add the parts of the ``counted`` (N,) trials."""
        counted = np.asarray(counted, dtype=bool)
        for name, m in self.managers.items():
            before = {t: np.array(v, copy=True) for t, v in m.episode_sums.items()}
            m.compute(state)
            for t in self.sums[name]:
                self.sums[name][t] += float((np.asarray(m.episode_sums[t]) - before[t])[counted].sum())
        self.steps += int(counted.sum())

    def result(self) -> dict[str, Any]:
        seconds = self.steps * self.dt
        per_s = {name: {t: v / seconds if seconds > 0 else None for t, v in terms.items()}
                 for name, terms in self.sums.items()}
        return {"counted_s": seconds, "per_second": per_s,
                "total_per_second": {n: (sum(v for v in p.values()) if seconds > 0 else None) for n, p in per_s.items()}}


def format_report(report: dict[str, Any], title: str) -> str:
    """Markdown: one table per window, a column per reward set, a row per term."""
    lines = [f"# Reward report: {title}", "",
             "Mean contribution per second (weight · gate · r, the training reward's parts without ramps) over "
             "the counted steps of the evaluation's trials. Command: `python -m kfa.eval TARGET --reward-report "
             f"{','.join(report['sets'])}`.", ""]
    for window, res in report["windows"].items():
        sets = list(res["per_second"])
        lines += [f"## {window} ({WINDOWS[window]}; {res['counted_s']:.1f} s counted)", "",
                  "| term | " + " | ".join(sets) + " |", "| --- |" + " ---: |" * len(sets)]
        terms = sorted({t for per in res["per_second"].values() for t in per})
        for t in terms:
            cells = [_cell(res["per_second"][s].get(t), t in res["per_second"][s]) for s in sets]
            lines.append(f"| {t} | " + " | ".join(cells) + " |")
        lines += ["| **sum** | " + " | ".join(_cell(res["total_per_second"][s], True) for s in sets) + " |", ""]
    return "\n".join(lines)


def _cell(value: float | None, present: bool) -> str:
    if not present:
        return ""
    return "–" if value is None else f"{value:+.3f}"
