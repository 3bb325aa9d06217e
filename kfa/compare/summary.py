"""One row per group: seeds pooled, deltas against a baseline group, flags for unlike comparisons.

E_mpboe, Smooth, tracked seconds and the contact phase are mean ± standard deviation over the
group's seeds (population std, ddof = 0); success and
recovery are k/n summed over seeds; the recovery time is the median over every recovered trial of
every seed. A group is flagged when its budget, motion or kfa commit differs from the reference
group's (the baseline, else the value most groups share), and marked ``mixed`` when its own runs
differ in one of them.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

from kfa.compare.collect import CompareError, Group, Run, schema_gaps

# (column, metrics key): the per-seed values pooled as mean ± std
STATS = (("e_mpboe", "e_mpboe"), ("smoothness", "smoothness"), ("tracked_s", "mean_tracked_s"))


@dataclass
class Stat:
    mean: float
    std: float
    n: int

    @classmethod
    def of(cls, values: list[float]) -> Stat | None:
        return cls(float(np.mean(values)), float(np.std(values)), len(values)) if values else None


@dataclass
class Row:
    label: str
    run_name: str
    seeds: list[int]
    paths: list[Path]
    missing: list[Path]
    stats: dict[str, Stat | None] = field(default_factory=dict)  # e_mpboe, smoothness, tracked_s, contact_phase
    successes: int = 0
    trials: int = 0
    success_std: float | None = None  # std over seeds of the per-seed success share
    recovered: int | None = None
    stood: int | None = None  # recovery trials that stood up (run metrics that record it)
    min_gap_m: float | None = None  # median over the recovery trials of their smallest shoulder gap (m; metrics that record it)
    recovery_trials: int | None = None
    recovery_std: float | None = None
    recovery_time_s: float | None = None
    budget: str = ""
    motion: str = ""
    commit: str = ""
    flags: list[str] = field(default_factory=list)
    deltas: dict[str, float | None] = field(default_factory=dict)
    baseline: bool = False
    per_clip: dict[str, dict[str, Any]] = field(default_factory=dict)  # motion-library runs: {clip: pooled values}

    @property
    def complete(self) -> bool:
        return bool(self.seeds)

    @property
    def success_share(self) -> float | None:
        return self.successes / self.trials if self.trials else None

    @property
    def recovery_share(self) -> float | None:
        return self.recovered / self.recovery_trials if self.recovery_trials else None


@dataclass
class Summary:
    rows: list[Row]
    notes: list[str]
    baseline: str | None
    has_recovery: bool
    has_contact: bool


# -- what a run ran with -----------------------------------------------------------------------
def budget_of(r: Run) -> str:
    b = r.metrics["budget"]
    parts = [str(b.get("label", "?"))]
    if b.get("iterations") is not None:
        parts.append(f"{b['iterations']} iterations")
    if b.get("env_steps") is not None:
        parts.append(f"{b['env_steps']} vectorised env steps")
    if b.get("total_env_steps") is not None:
        parts.append(f"{b['total_env_steps']} env steps")
    return ", ".join(parts)


def _motion_record(r: Run) -> tuple[str, str | None]:
    rec = (r.metrics.get("inputs") or {}).get("motion") or {}
    return str(rec.get("path") or r.metrics.get("motion") or "?"), rec.get("sha256")


def motion_of(r: Run, shas: dict[str, str] | None = None) -> str:
    """The motion file's name and SHA-256 (older metrics.json without one: the SHA-256 another run
    recorded for the same path, else the path)."""
    path, sha = _motion_record(r)
    sha = sha or (shas or {}).get(path)
    return f"{path.rstrip('/').rsplit('/', 1)[-1]} (sha256 {sha[:12]})" if sha else path


def commit_of(r: Run) -> str:
    git = (r.provenance or {}).get("kfa_git") or {}
    if not git.get("commit"):
        return "unknown (no provenance.json)" if r.provenance is None else "unknown (no git checkout)"
    return git["commit"][:10] + (" (dirty)" if git.get("dirty") else "")


def properties(groups: list[Group]) -> dict[str, Callable[[Run], str]]:
    """What each run ran with, as comparable strings: budget, motion, commit."""
    shas = {}
    for g in groups:
        for r in g.runs:
            path, sha = _motion_record(r)
            if sha:
                shas.setdefault(path, sha)
    return {"budget": budget_of, "motion": lambda r: motion_of(r, shas), "commit": commit_of}


# -- rows --------------------------------------------------------------------------------------
def _recovery_time(recs: list[dict[str, Any]]) -> float | None:
    """Median time to recover over the recovered trials of all runs (a run without per-trial
    records counts with its own median)."""
    times = [t["time_s"] for r in recs for t in (r.get("trials") or []) if t.get("recovered") and t.get("time_s") is not None]
    times += [r["median_time_s"] for r in recs if not r.get("trials") and r.get("median_time_s") is not None]
    return float(np.median(times)) if times else None


def group_row(g: Group, props: dict[str, Callable[[Run], str]]) -> Row:
    ms = [r.metrics for r in g.runs]
    row = Row(g.label, g.run_name, [r.seed for r in g.runs], [r.path for r in g.runs], [r.path for r in g.missing])
    for col, key in STATS:
        row.stats[col] = Stat.of([float(m[key]) for m in ms])
    row.stats["contact_phase"] = Stat.of([float(m["contact_phase"]["overall"]) for m in ms
                                          if (m.get("contact_phase") or {}).get("overall") is not None])
    row.successes = sum(m["successes"] for m in ms)
    row.trials = sum(m["num_trials"] for m in ms)
    if ms:
        row.success_std = float(np.std([m["successes"] / max(m["num_trials"], 1) for m in ms]))
    recs = [m["recovery"] for m in ms if m.get("recovery")]
    if recs:
        row.recovered = int(sum(r["recovered"] for r in recs))
        if all("stood" in r for r in recs):
            row.stood = int(sum(r["stood"] for r in recs))
        gaps = [t.get("min_shoulder_gap_m") for r in recs for t in (r.get("trials") or [])]
        if gaps and None not in gaps:
            row.min_gap_m = float(np.median(gaps))
        row.recovery_trials = int(sum(r["num_trials"] for r in recs))
        row.recovery_std = float(np.std([r["recovered"] / max(r["num_trials"], 1) for r in recs]))
        row.recovery_time_s = _recovery_time(recs)
    row.per_clip = pool_clips(ms)
    for name, fn in props.items():
        setattr(row, name, "; ".join(sorted({fn(r) for r in g.runs})))
    if g.missing:
        row.flags.append(f"{len(g.missing)} missing")
    return row


def pool_clips(ms: list[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """Per clip of a motion library, over the runs that evaluated it: E_mpboe, tracked seconds and
    contact phase as mean ± std over seeds, successes k/n summed ({} for single-clip runs)."""
    clips: dict[str, list[dict[str, Any]]] = {}
    for m in ms:
        for name, c in (m.get("per_clip") or {}).items():
            clips.setdefault(name, []).append(c)
    return {name: {"e_mpboe": Stat.of([c["e_mpboe"] for c in cs]), "tracked_s": Stat.of([c["mean_tracked_s"] for c in cs]),
                   "contact_phase": Stat.of([c["contact_phase"] for c in cs if c.get("contact_phase") is not None]),
                   "successes": sum(c["successes"] for c in cs), "trials": sum(c["num_trials"] for c in cs),
                   "clip_s": float(cs[0]["clip_s"])}
            for name, cs in clips.items()}


def _delta(a: float | None, b: float | None) -> float | None:
    return None if a is None or b is None else a - b


def add_deltas(rows: list[Row], base: Row) -> None:
    """Per-row differences of the pooled values: row − baseline (shares as fractions)."""
    for row in rows:
        if not row.complete:
            continue
        for col in ("e_mpboe", "smoothness", "tracked_s", "contact_phase"):
            a, b = row.stats.get(col), base.stats.get(col)
            row.deltas[col] = _delta(a.mean if a else None, b.mean if b else None)
        row.deltas["success"] = _delta(row.success_share, base.success_share)
        row.deltas["recovery"] = _delta(row.recovery_share, base.recovery_share)


def find_baseline(rows: list[Row], name: str) -> Row:
    """The row labelled ``name``, or the only row of run ``name``; else a one-line error."""
    known = [r.label for r in rows]
    hits = [r for r in rows if r.label == name] or [r for r in rows if r.run_name == name]
    if not hits:
        raise CompareError(f"--baseline {name}: no such group; expected one of {known}")
    if len(hits) > 1:
        raise CompareError(f"--baseline {name}: {len(hits)} groups run {name!r}; expected the full label, one of "
                           f"{[r.label for r in hits]}")
    if not hits[0].complete:
        raise CompareError(f"--baseline {name}: the group has no metrics.json (its runs: "
                           f"{', '.join(map(str, hits[0].missing))}); expected a group with results")
    return hits[0]


# -- flags -------------------------------------------------------------------------------------
def _names(runs: list[Run]) -> str:
    return ", ".join(f"{r.path.name} (seed {r.seed})" for r in runs)


def _collapse(keys: list[str], shown: int = 6) -> str:
    """``a.b.x, a.b.y`` → ``a.b.*``; at most ``shown`` entries."""
    parents = Counter(k.rsplit(".", 1)[0] for k in keys if "." in k)
    items = list(dict.fromkeys(k.rsplit(".", 1)[0] + ".*" if parents.get(k.rsplit(".", 1)[0], 0) > 1 else k for k in keys))
    return ", ".join(items[:shown]) + (f" (+{len(items) - shown} more)" if len(items) > shown else "")


def flag_rows(groups: list[Group], rows: list[Row], base: Row | None,
              props: dict[str, Callable[[Run], str]]) -> list[str]:
    """Mark rows whose budget, motion or commit differs between or inside groups; the notes."""
    notes: list[str] = []
    done = [(g, row) for g, row in zip(groups, rows) if row.complete]
    for prop, fn in props.items():
        for g, row in done:
            values: dict[str, list[Run]] = {}
            for r in g.runs:
                values.setdefault(fn(r), []).append(r)
            if len(values) > 1:
                row.flags.append(f"mixed {prop}")
                notes.append(f"note: the runs of {row.label} differ in {prop}: "
                             + "; ".join(f"{v}: {_names(rs)}" for v, rs in values.items()))
        signature = {row.label: getattr(row, prop) for _, row in done}
        if len(set(signature.values())) < 2:
            continue
        ref = signature[base.label] if base is not None else Counter(signature.values()).most_common(1)[0][0]
        lines = []
        for value in dict.fromkeys(signature.values()):
            labels = [k for k, v in signature.items() if v == value]
            lines.append(f"  {value}: {', '.join(labels)}" + ("" if value == ref else "  <- flagged"))
        for _, row in done:
            if getattr(row, prop) != ref:
                row.flags.append(prop)
        whose = "the baseline's" if base is not None else "the one most groups share (on a tie, the first group's)"
        notes.append(f"note: the groups differ in {prop}; rows flagged '{prop}' differ from the reference, "
                     f"{whose}:\n" + "\n".join(lines))
    for g, row in zip(groups, rows):
        gaps = schema_gaps(g)
        if gaps:
            notes.append(f"note: the runs of {row.label} record different config keys (kfa's config grew between "
                         f"their commits), compared on the keys they share; only some have: {_collapse(gaps)}")
    for g, row in done:
        contact = row.stats.get("contact_phase")
        if contact is not None and contact.n < len(g.runs):
            notes.append(f"note: {row.label}: only {contact.n} of {len(g.runs)} runs have a contact_phase value; "
                         f"its contact phase is over those")
        seeds = Counter(row.seeds)
        for seed, n in seeds.items():
            if n > 1:
                row.flags.append("repeated seed")
                notes.append(f"note: {row.label} has seed {seed} in {n} runs: "
                             + ", ".join(str(r.path) for r in g.runs if r.seed == seed))
    return notes


def summarize(groups: list[Group], baseline: str | None = None) -> Summary:
    props = properties(groups)
    rows = [group_row(g, props) for g in groups]
    base = find_baseline(rows, baseline) if baseline is not None else None
    if base is not None:
        base.baseline = True
        add_deltas(rows, base)
    notes = flag_rows(groups, rows, base, props)
    return Summary(rows, notes, base.label if base else None,
                   has_recovery=any(r.recovery_trials for r in rows),
                   has_contact=any(r.stats.get("contact_phase") for r in rows))
