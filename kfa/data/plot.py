"""``plot``: root height before/after the height correction, with the extrema it used, the skipped
ones and the airborne segments (matplotlib, Agg backend)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from kfa.data.classify import airborne_runs
from kfa.data.height import HeightResult
from kfa.motion.io import atomic_write


def plot_height(result: HeightResult, fps: float, path: str | Path, after: np.ndarray | None = None,
                after_fps: float | None = None, title: str = "") -> None:
    """Write a PNG of the root height (m) against time (s): input P, corrected P̂ (or ``after``,
    e.g. a processed file's root height), maxima, minima, skipped extrema, airborne segments
    and parabolas."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = np.arange(result.P.size) / fps
    after = result.P_hat if after is None else after
    t_after = np.arange(after.size) / (after_fps or fps)
    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(11, 6.5), sharex=True, gridspec_kw={"height_ratios": [3, 1]})
    for a, b in airborne_runs(result.airborne):
        ax.axvspan(t[a], t[b], color="tab:orange", alpha=0.15, lw=0)
    ax.plot(t, result.P, color="0.55", lw=1.0, label="root height, input")
    ax.plot(t_after, after, color="tab:blue", lw=1.3, label="root height, corrected")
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
    ax2.set_ylabel("lowest point (m)")
    ax2.set_xlabel("time (s)")
    ax2.legend(loc="best", fontsize=8)
    fig.tight_layout()
    atomic_write(Path(path), lambda tmp: fig.savefig(tmp, dpi=110, format="png"))
    plt.close(fig)


__all__ = ["plot_height"]
