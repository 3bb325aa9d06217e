"""``plot``: root height before/after the height correction, with the extrema it used, the skipped
ones and the airborne segments (matplotlib, no display needed)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from kfa.data.classify import airborne_runs
from kfa.data.height import HeightResult
from kfa.files import atomic_write

if TYPE_CHECKING:
    from matplotlib.figure import Figure

MIN_SPAN = 0.02  # m: smallest y range of the lowest-point panel (a clean clip's lowest point is ≈ 0)


def height_figure(result: HeightResult, fps: float, after: np.ndarray | None = None,
                  after_fps: float | None = None, title: str = "", after_label: str | None = None) -> Figure:
    """A matplotlib Figure of the root height (m) against time (s): input P, corrected P̂,
    optionally ``after`` (e.g. a processed file's root height, labelled ``after_label``), maxima,
    minima, skipped extrema, airborne segments and parabolas; below, the lowest point before/after
    on a y range of at least MIN_SPAN m."""
    from matplotlib.figure import Figure

    t = np.arange(result.P.size) / fps
    fig = Figure(figsize=(11, 6.5))
    ax, ax2 = fig.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": [3, 1]})
    for a, b in airborne_runs(result.airborne):
        ax.axvspan(t[a], t[b], color="tab:orange", alpha=0.15, lw=0)
    ax.plot(t, result.P, color="0.55", lw=1.0, label="root height, input")
    ax.plot(t, result.P_hat, color="tab:blue", lw=1.3, label="root height, corrected")
    if after is not None:
        t_after = np.arange(after.size) / (after_fps or fps)
        ax.plot(t_after, after, color="tab:purple", lw=1.1, ls="--", label=f"root height, {after_label or 'compared'}")
    for ts, te in result.jumps:
        ax.plot(t[ts:te + 1], result.P_hat[ts:te + 1], color="tab:red", lw=2.0,
                label="parabola" if ts == result.jumps[0, 0] else None)
    ax.plot(t[result.maxima], result.P[result.maxima], "v", color="tab:red", ms=5, label="maxima")
    ax.plot(t[result.minima], result.P[result.minima], "^", color="tab:green", ms=5, label="minima")
    if result.skipped.size:
        ax.plot(t[result.skipped], result.P[result.skipped], "x", color="k", ms=8, label="skipped")
    ax.set_ylabel("root z (m)")
    ax.legend(loc="best", fontsize=8, ncol=3)
    ax.set_title(title)
    ax2.plot(t, result.heights.shifted(result.P - result.P_hat).lowest, color="0.55", lw=1.0, label="input")
    ax2.plot(t, result.heights.lowest, color="tab:blue", lw=1.2, label="corrected")
    ax2.axhline(0.0, color="k", lw=0.6)
    lo, hi = ax2.get_ylim()
    half = max(0.5 * (hi - lo), 0.5 * MIN_SPAN)
    ax2.set_ylim(0.5 * (lo + hi) - half, 0.5 * (lo + hi) + half)
    ax2.set_ylabel("lowest point (m)")
    ax2.set_xlabel("time (s)")
    ax2.legend(loc="best", fontsize=8)
    fig.tight_layout()
    return fig


def plot_height(result: HeightResult, fps: float, path: str | Path, after: np.ndarray | None = None,
                after_fps: float | None = None, title: str = "", after_label: str | None = None) -> None:
    """Write :func:`height_figure` as a PNG to ``path`` (atomically)."""
    fig = height_figure(result, fps, after, after_fps, title, after_label)
    atomic_write(Path(path), lambda tmp: fig.savefig(tmp, dpi=110, format="png"))


__all__ = ["MIN_SPAN", "height_figure", "plot_height"]
