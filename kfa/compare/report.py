"""``compare.md`` / ``compare.csv`` / ``compare.png`` from a :class:`~kfa.compare.summary.Summary`,
written together: each into a temporary file beside its target, then renamed; when any step fails,
the files this call wrote (and a folder it created) are removed again."""

from __future__ import annotations

import csv
import io
import math
import os
import tempfile
from pathlib import Path
from typing import Callable

from kfa.compare.collect import CompareError
from kfa.compare.summary import Row, Stat, Summary

OUTPUTS = ("compare.md", "compare.csv", "compare.png")
DASH = "—"


def failure_reason(folder: Path) -> str | None:
    """The one-line reason a sweep job recorded in ``error.txt`` (kfa.launch.sweep_job), if it failed."""
    err = Path(folder) / "error.txt"
    if not err.is_file():
        return None
    first = err.read_text(errors="replace").strip().splitlines()
    return first[0] if first else "failed (empty error.txt)"


def definitions(s: Summary) -> str:
    """The legend under the table, naming only the columns it has."""
    pooled = "E_mpboe, Smooth, tracked (s)" + (" and contact phase" if s.has_contact else "")
    text = (f"{pooled}: mean ± standard deviation over the seeds (population std, ddof = 0; one seed: its value). "
            f"Succ.{', Recov. and stood up' if s.has_recovery else ''}: successes / trials summed over the seeds.")
    if s.has_recovery:
        text += (" Recov.: the held-out fallen trials back to tracking; stood up: those whose shoulders came within"
                 " stand_epsilon of the reference height and stayed (— for runs that predate it). Recovery time: median over the"
                 " recovered trials of all seeds. Smallest gap: median over the trials of all seeds of each trial's smallest"
                 " shoulder height gap to the reference (m; how far up the robot got; — for runs that predate it).")
    if s.baseline is not None:
        text += f" Δ: row − baseline ({s.baseline}); shares in percentage points."
    return text + " Measured by kfa under each run's budget."


# -- markdown ----------------------------------------------------------------------------------
def _stat(s: Stat | None, digits: int) -> str:
    if s is None:
        return DASH
    return f"{s.mean:.{digits}f}" if s.n == 1 else f"{s.mean:.{digits}f} ± {s.std:.{digits}f}"


def _ratio(k: int | None, n: int | None) -> str:
    return DASH if not n or k is None else f"{k}/{n}"


def _signed(v: float | None, digits: int, scale: float = 1.0, unit: str = "") -> str:
    return DASH if v is None or not math.isfinite(v) else f"{v * scale:+.{digits}f}{unit}"


def _columns(s: Summary) -> list[tuple[str, Callable[[Row], str]]]:
    cols: list[tuple[str, Callable[[Row], str]]] = [
        ("group", lambda r: f"**{r.label}** (baseline)" if r.baseline else r.label),
        ("seeds", lambda r: f"{len(r.seeds)}" + (f" (+{len(r.missing)} missing)" if r.missing else "")),
        ("E_mpboe (1e-2 rad)", lambda r: _stat(r.stats.get("e_mpboe"), 2)),
        ("Succ.", lambda r: _ratio(r.successes, r.trials)),
        ("Smooth", lambda r: _stat(r.stats.get("smoothness"), 3)),
        ("tracked (s)", lambda r: _stat(r.stats.get("tracked_s"), 2)),
    ]
    if s.has_recovery:
        cols += [("Recov.", lambda r: _ratio(r.recovered, r.recovery_trials)),
                 ("stood up", lambda r: _ratio(r.stood, r.recovery_trials)),
                 ("recovery time (s)", lambda r: DASH if r.recovery_time_s is None else f"{r.recovery_time_s:.2f}"),
                 ("smallest gap (m)", lambda r: DASH if r.min_gap_m is None else f"{r.min_gap_m:.2f}")]
    if s.has_contact:
        cols.append(("contact phase", lambda r: _stat(r.stats.get("contact_phase"), 3)))
    if s.baseline is not None:
        cols += [("Δ E_mpboe", lambda r: _signed(r.deltas.get("e_mpboe"), 2)),
                 ("Δ Succ.", lambda r: _signed(r.deltas.get("success"), 1, 100, " pp")),
                 ("Δ Smooth", lambda r: _signed(r.deltas.get("smoothness"), 3)),
                 ("Δ tracked (s)", lambda r: _signed(r.deltas.get("tracked_s"), 2))]
        if s.has_recovery:
            cols.append(("Δ Recov.", lambda r: _signed(r.deltas.get("recovery"), 1, 100, " pp")))
        if s.has_contact:
            cols.append(("Δ contact phase", lambda r: _signed(r.deltas.get("contact_phase"), 3)))
    cols.append(("flags", lambda r: ", ".join(r.flags)))
    return cols


def per_clip_lines(s: Summary) -> list[str]:
    """``## Per clip``: one table per group over a motion library (its clips' pooled results)."""
    lines: list[str] = []
    for r in (r for r in s.rows if r.per_clip):
        lines += ["", f"### {r.label} ({len(r.per_clip)} clips)", "",
                  "| clip | E_mpboe (1e-2 rad) | Succ. | tracked (s) | clip (s) | Contact |", "|" + " --- |" * 6]
        for clip, c in r.per_clip.items():
            lines.append(f"| {clip.replace('|', '/')} | {_stat(c['e_mpboe'], 2)} | {_ratio(c['successes'], c['trials'])} "
                         f"| {_stat(c['tracked_s'], 2)} | {c['clip_s']:.2f} | {_stat(c['contact_phase'], 2)} |")
    return ["", "## Per clip", *lines] if lines else []


def markdown(s: Summary, ignored: list[Path] = (), per_clip: bool = False) -> str:
    cols = _columns(s)
    done = sum(len(r.seeds) for r in s.rows)
    missing = sum(len(r.missing) for r in s.rows)
    lines = [f"# kfa.compare: {len(s.rows)} groups, {done} runs" + (f" (+{missing} without metrics.json)" if missing else ""),
             "", "| " + " | ".join(c for c, _ in cols) + " |", "|" + " --- |" * len(cols)]
    lines += ["| " + " | ".join(fn(r).replace("|", "\\|") for _, fn in cols) + " |" for r in s.rows]
    lines += ["", definitions(s)]
    if per_clip:
        lines += per_clip_lines(s) or ["", "## Per clip", "", "No run of these groups was evaluated on a motion library."]
    if s.notes:
        lines += ["", "## Notes", "", *s.notes]
    if missing:
        lines += ["", "## Missing results", ""]
        for r in (r for r in s.rows if r.missing):
            failed = {p: failure_reason(p) for p in r.missing}
            pending = [p for p, why in failed.items() if why is None]
            for p, why in failed.items():
                if why is not None:
                    lines.append(f"failed: {r.label}: {p}: {why}")
            if pending:
                lines.append(f"missing: {r.label}: {len(pending)} run folder(s) without metrics.json (crashed or "
                             f"still running): {', '.join(map(str, pending))}")
    if ignored:
        lines += ["", "## Ignored", "", *(f"ignored: {p} (no resolved_config.yaml beside it: not a run folder)"
                                         for p in ignored)]
    lines += ["", "## Groups", ""]
    for r in s.rows:
        lines.append(f"- {r.label}: seeds {', '.join(map(str, r.seeds)) or DASH}; budget {r.budget or DASH}; "
                     f"motion {r.motion or DASH}; kfa commit {r.commit or DASH}; runs: "
                     f"{', '.join(map(str, r.paths + r.missing))}")
    return "\n".join(lines) + "\n"


# -- csv ---------------------------------------------------------------------------------------
def _num(v: float | int | None) -> str:
    return "" if v is None else repr(v)


def to_csv(s: Summary) -> str:
    header = ["group", "run_name", "seeds", "seed_list", "missing_runs"]
    for col in ("e_mpboe", "smoothness", "tracked_s", "contact_phase"):
        header += [f"{col}_mean", f"{col}_std"]
    header += ["successes", "trials", "success_share", "success_std", "recovered", "recovery_trials",
               "recovery_share", "recovery_std", "recovery_median_time_s", "stood",
               "median_min_shoulder_gap_m", "delta_e_mpboe", "delta_smoothness", "delta_tracked_s", "delta_contact_phase",
               "delta_success_share", "delta_recovery_share", "baseline", "flags", "budget", "motion", "commit", "folders"]
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    for r in s.rows:
        cells: list[str] = [r.label, r.run_name, str(len(r.seeds)), " ".join(map(str, r.seeds)), str(len(r.missing))]
        for col in ("e_mpboe", "smoothness", "tracked_s", "contact_phase"):
            st = r.stats.get(col)
            cells += [_num(st.mean if st else None), _num(st.std if st else None)]
        cells += [str(r.successes), str(r.trials), _num(r.success_share), _num(r.success_std), _num(r.recovered),
                  _num(r.recovery_trials), _num(r.recovery_share), _num(r.recovery_std), _num(r.recovery_time_s),
                  _num(r.stood), _num(r.min_gap_m)]
        cells += [_num(r.deltas.get(k)) for k in ("e_mpboe", "smoothness", "tracked_s", "contact_phase", "success", "recovery")]
        cells += [str(int(r.baseline)), "; ".join(r.flags), r.budget, r.motion, r.commit,
                  "; ".join(map(str, r.paths + r.missing))]
        w.writerow(cells)
    return buf.getvalue()


# -- png ---------------------------------------------------------------------------------------
Value = Callable[[Row], tuple[float | None, float | None]]


def _panels(s: Summary) -> list[tuple[str, Value, Callable[[Row], str]]]:
    """(title, (mean, std) of a row, the row's value as text) per panel; shares read as counts."""
    def stat(col: str) -> Value:
        return lambda r: (r.stats[col].mean, r.stats[col].std) if r.stats.get(col) else (None, None)

    def text(col: str) -> Callable[[Row], str]:
        return lambda r: f"{r.stats[col].mean:.3g}" if r.stats.get(col) else DASH

    panels = [("E_mpboe (1e-2 rad)", stat("e_mpboe"), text("e_mpboe")),
              ("success share", lambda r: (r.success_share, r.success_std), lambda r: _ratio(r.successes, r.trials)),
              ("Smooth", stat("smoothness"), text("smoothness")), ("tracked (s)", stat("tracked_s"), text("tracked_s"))]
    if s.has_recovery:
        panels.append(("recovery share", lambda r: (r.recovery_share, r.recovery_std),
                       lambda r: _ratio(r.recovered, r.recovery_trials)))
    if s.has_contact:
        panels.append(("contact phase", stat("contact_phase"), text("contact_phase")))
    return panels


def figure(s: Summary):
    """Bars per group with std error bars, one panel per metric (baseline orange, flagged hatched);
    group names under the lowest panel of each column. A bar of height zero, or a group without
    the value, is written out on the axis ("0/18", "0", "—"), so a panel of zeros is not blank.
    A matplotlib Figure, without pyplot's state."""
    from matplotlib.figure import Figure

    rows = [r for r in s.rows if r.complete]
    panels = _panels(s)
    ncols = min(3 if len(rows) <= 12 else 1, len(panels))
    nrows = -(-len(panels) // ncols)
    width = min(30.0, max(3.5, 0.3 * len(rows) + 1.5))  # inches per panel
    fig = Figure(figsize=(width * ncols, 3.0 * nrows + 1.2))
    axes = list(fig.subplots(nrows, ncols, squeeze=False).flat)
    names = [r.label if len(r.label) <= 32 else r.label[:29] + "..." for r in rows]
    for k, (ax, (title, fn, text)) in enumerate(zip(axes, panels)):
        vals = [fn(r) for r in rows]
        x = [i for i, (m, _) in enumerate(vals) if m is not None]
        bars = ax.bar(x, [vals[i][0] for i in x], yerr=[vals[i][1] or 0.0 for i in x], capsize=3,
                      color=["C1" if rows[i].baseline else "C0" for i in x])
        for i, bar in zip(x, bars):
            if any(f in ("budget", "motion", "commit") or f.startswith("mixed") for f in rows[i].flags):
                bar.set_hatch("//")
        for i, (mean, _) in enumerate(vals):
            if mean is None or mean == 0:  # nothing to see: say what it is
                ax.annotate(text(rows[i]) if mean is not None else DASH, (i, 0), xytext=(0, 3),
                            textcoords="offset points", ha="center", va="bottom", fontsize=8,
                            rotation=90 if len(rows) > 12 else 0, color="0.15" if mean is not None else "0.5")
        ax.set_title(title, fontsize=10)
        ax.set_ylim(0, max(1.0, ax.get_ylim()[1]) if "share" in title else None)  # every metric is >= 0
        ax.set_xlim(-0.6, max(len(rows), 1) - 0.4)
        ax.set_xticks(range(len(rows)))
        if k + ncols >= len(panels):
            ax.set_xticklabels(names, rotation=35, ha="right", fontsize=8)
        else:
            ax.tick_params(labelbottom=False)
        if not rows:
            ax.text(0.5, 0.5, "no run has metrics.json", ha="center", va="center", transform=ax.transAxes)
    for ax in axes[len(panels):]:
        ax.set_axis_off()
    fig.suptitle("kfa.compare: mean ± std over seeds (success, recovery: pooled share, std of per-seed shares; "
                 "orange: baseline, hatched: flagged)", fontsize=9)
    fig.tight_layout()
    return fig


def plot(s: Summary, path: Path) -> None:
    """:func:`figure` as a PNG at ``path`` (rendered by Agg)."""
    figure(s).savefig(path, format="png", dpi=100)


# -- writing -----------------------------------------------------------------------------------
def write_outputs(out: Path, writers: dict[str, Callable[[Path], None]]) -> list[Path]:
    """Write every file of ``writers`` ({name: write(tmp_path)}) into ``out``, or none of them."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise CompareError(f"--out {out}: a file; expected a folder (created when absent)")
    made = [p for p in (out, *out.parents) if not p.exists()]
    temps: list[Path] = []
    written: list[Path] = []
    target = out
    try:
        out.mkdir(parents=True, exist_ok=True)
        for name, write in writers.items():
            target = out / name
            fd, tmp = tempfile.mkstemp(prefix=f".{target.stem}.", suffix=target.suffix, dir=out)
            os.close(fd)
            temps.append(Path(tmp))
            write(Path(tmp))
            os.chmod(tmp, 0o644)
        for tmp, name in zip(temps, writers):
            target = out / name
            os.replace(tmp, target)
            written.append(target)
    except BaseException as exc:
        for p in (*temps, *written):
            if p.is_file():
                p.unlink()
        for d in made:  # deepest first; only folders this call created, only when empty
            if d.is_dir() and not any(d.iterdir()):
                d.rmdir()
        if isinstance(exc, OSError):
            raise CompareError(f"{target}: cannot write ({type(exc).__name__}: {exc.strerror or exc}); "
                               f"nothing written") from None
        raise
    return written


def write_report(s: Summary, out: Path, ignored: list[Path] = (), per_clip: bool = False) -> list[Path]:
    md, table = markdown(s, ignored, per_clip), to_csv(s)
    return write_outputs(out, {
        "compare.md": lambda p: p.write_text(md, encoding="utf-8"),
        "compare.csv": lambda p: p.write_text(table, encoding="utf-8"),
        "compare.png": lambda p: plot(s, p),
    })
