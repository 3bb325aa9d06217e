"""The reward-scale report of a run (``reward_scale.md``, and ``RewardScale/*`` in metrics.jsonl).

Over the first control steps of training (one iteration: ``compute.num_steps_per_env`` steps of
every training environment) each reward term's weighted contribution (weight · gate · r · dt) is
summed separately over the env-steps of tracking and of recovery episodes. Its mean contribution
per second is that sum over (env-steps of the kind × dt). A term whose negative contribution
outweighs all positive terms together is flagged: under the initial policy, the learner sees mostly
that penalty, which is how a newly added penalty that will dominate shows itself at once.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

from kfa.files import atomic_write
from kfa.xp import to_numpy

log = logging.getLogger("kfa")
KINDS = ("tracking", "recovery")


@dataclass
class ScaleReport:
    """Mean contribution per second (reward units / s) of each term, per episode kind, over
    ``steps`` control steps; ``env_steps`` counts the env-steps of each kind."""

    steps: int
    dt: float
    weights: dict[str, float]
    per_second: dict[str, dict[str, float]]  # kind -> term -> mean contribution per second
    env_steps: dict[str, int]

    def positive_total(self, kind: str) -> float:
        return float(sum(v for v in self.per_second[kind].values() if v > 0))

    def dominant(self, kind: str) -> list[str]:
        """Terms whose negative contribution outweighs all positive terms together in ``kind``."""
        pos = self.positive_total(kind)
        return [t for t, v in self.per_second[kind].items() if v < 0 and -v > pos]

    def kinds(self) -> list[str]:
        return [k for k in KINDS if self.env_steps[k] > 0]

    def metrics(self) -> dict[str, float]:
        """``RewardScale/<kind>/<term>`` (per second), ``.../positive_total`` and ``.../num_dominant``."""
        out: dict[str, float] = {}
        for kind in self.kinds():
            for term, v in self.per_second[kind].items():
                out[f"RewardScale/{kind}/{term}"] = v
            out[f"RewardScale/{kind}/positive_total"] = self.positive_total(kind)
            out[f"RewardScale/{kind}/num_dominant"] = float(len(self.dominant(kind)))
        return out

    def markdown(self, title: str) -> str:
        kinds = self.kinds()
        lines = [f"# Reward scale: {title}", "",
                 f"Mean contribution per second (weight · gate · r, reward units / s) of each reward term under the "
                 f"initial policy, over the first {self.steps} control steps of training (dt = {self.dt:g} s): "
                 + ", ".join(f"{self.env_steps[k]} env-steps in {k} episodes" for k in KINDS) + ". "
                 "**dominates**: the term's penalty outweighs all positive terms together in that kind of episode.",
                 "", "| term | weight | " + " | ".join(f"{k} (/s)" for k in kinds) + " |",
                 "| --- | ---: | " + " | ".join("---:" for _ in kinds) + " |"]
        for term, w in self.weights.items():
            cells = [f"{self.per_second[k][term]:+.3f}" + (" **dominates**" if term in self.dominant(k) else "")
                     for k in kinds]
            lines.append(f"| {term} | {w:g} | " + " | ".join(cells) + " |")
        lines.append("| all positive terms | | " + " | ".join(f"{self.positive_total(k):+.3f}" for k in kinds) + " |")
        lines.append("| sum of all terms | | "
                     + " | ".join(f"{sum(self.per_second[k].values()):+.3f}" for k in kinds) + " |")
        if not kinds:
            lines += ["", "No control step was measured."]
        return "\n".join(lines) + "\n"


@dataclass
class RewardScaleProbe:
    """Sums each term's weighted reward per episode kind over the first ``steps`` calls of
    :meth:`add_step`, then calls ``on_done`` once with the :class:`ScaleReport`."""

    snapshot = False  # each run measures its own first iteration (a resumed one too): not resumed state

    steps: int
    dt: float
    weights: dict[str, float]
    on_done: Callable[[ScaleReport], None] | None = None
    _sums: dict[str, dict[str, float]] = field(default_factory=dict)
    _env_steps: dict[str, int] = field(default_factory=lambda: dict.fromkeys(KINDS, 0))
    _seen: int = 0
    report: ScaleReport | None = None

    def __post_init__(self) -> None:
        self._sums = {k: dict.fromkeys(self.weights, 0.0) for k in KINDS}

    @property
    def active(self) -> bool:
        return self.report is None

    def add_step(self, contributions: dict[str, Any], recovery: Any) -> dict[str, float] | None:
        """Add one control step: ``contributions`` term -> (N,) weighted reward of this step,
        ``recovery`` (N,) bool, the episodes that started fallen. Returns the report's metrics
        on the step that completes it, else None."""
        rec = np.asarray(to_numpy(recovery), dtype=bool)
        masks = {"tracking": ~rec, "recovery": rec}
        for kind, m in masks.items():
            self._env_steps[kind] += int(m.sum())
        for term, r in contributions.items():
            r = np.asarray(to_numpy(r), dtype=float)
            for kind, m in masks.items():
                self._sums[kind][term] += float(r[m].sum())
        self._seen += 1
        return self.finish().metrics() if self._seen >= self.steps else None

    def finish(self) -> ScaleReport:
        """The report over the steps added so far (calls ``on_done`` the first time)."""
        if self.report is None:
            per_second = {k: {t: s / max(self._env_steps[k] * self.dt, 1e-12) for t, s in self._sums[k].items()}
                          for k in KINDS}
            self.report = ScaleReport(self._seen, self.dt, dict(self.weights), per_second, dict(self._env_steps))
            if self.on_done is not None:
                self.on_done(self.report)
        return self.report


def report_writer(run_dir: Path, title: str) -> Callable[[ScaleReport], None]:
    """``on_done`` that writes ``run_dir/reward_scale.md`` atomically and warns, one line per
    kind, about terms that dominate."""

    def write(report: ScaleReport) -> None:
        Path(run_dir).mkdir(parents=True, exist_ok=True)
        atomic_write(Path(run_dir) / "reward_scale.md", lambda tmp: tmp.write_text(report.markdown(title)))
        for kind in report.kinds():
            dom = report.dominant(kind)
            if dom:
                worst = ", ".join(f"{t} {report.per_second[kind][t]:+.2f}/s" for t in dom)
                log.warning("reward scale: %s outweigh%s all positive terms together (%+.2f/s) in %s episodes "
                            "under the initial policy; see %s", worst, "s" if len(dom) == 1 else "",
                            report.positive_total(kind), kind, Path(run_dir) / "reward_scale.md")

    return write


__all__ = ["KINDS", "RewardScaleProbe", "ScaleReport", "report_writer"]
