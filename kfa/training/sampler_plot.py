"""Plot of a reference sampler's final state: its weights over the clip's frames and, where the
sampler records them, E(t) and the weight history (``sampler_weights.png`` in the run folder)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np


def plot_sampler(snapshot: dict[str, Any], path: Path, dt: float, title: str) -> None:
    """``snapshot`` from a sampler's ``snapshot()``: ``frames`` and ``weights``, optionally
    ``energy`` (per frame) and ``history`` ([{step, weights}]). Time axis in seconds. A motion
    library's snapshot (``sampler: library``) is drawn by :func:`plot_clip_sampler`."""
    if snapshot.get("sampler") == "library":
        return plot_clip_sampler(snapshot, path, title)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    frames = np.asarray(snapshot["frames"]) * dt
    weights = np.asarray(snapshot["weights"])
    history = snapshot.get("history") or []
    rows = 1 + ("energy" in snapshot) + (len(history) > 1)
    fig, axes = plt.subplots(rows, 1, figsize=(8, 2.6 * rows), sharex=True, squeeze=False)
    axes = axes[:, 0]
    k = 0
    if "energy" in snapshot:
        e = np.asarray(snapshot["energy"])
        axes[0].plot(np.arange(len(e)) * dt, e, lw=1, color="0.3", label="E(t) = Σ|q̇_ref| (rad/s)")
        axes[0].plot(frames, e[np.asarray(snapshot["frames"])], "v", color="tab:red", ms=4, label="anchors")
        axes[0].legend(fontsize=7)
        k = 1
    axes[k].vlines(frames, 0, weights, color="tab:blue", lw=2)
    axes[k].set_ylabel("final weight" if "energy" in snapshot else "probability")
    if len(history) > 1:
        h = np.array([x["weights"] for x in history])
        steps = [x["step"] for x in history]
        im = axes[k + 1].imshow(h, aspect="auto", origin="lower", interpolation="nearest", cmap="viridis",
                                extent=(frames.min() if len(frames) else 0, frames.max() + dt if len(frames) else 1,
                                        steps[0], steps[-1]))
        axes[k + 1].set_ylabel("control step")
        fig.colorbar(im, ax=axes[k + 1], label="weight")
    axes[-1].set_xlabel("reference time (s)")
    axes[0].set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_clip_sampler(snapshot: dict[str, Any], path: Path, title: str, top: int = 40) -> None:
    """The library's clips ranked by their final sampling probability (the ``top`` most likely),
    with each clip's failure rate over its training episodes."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    prob = np.asarray(snapshot["probabilities"], dtype=float)
    rate = np.array([np.nan if r is None else r for r in snapshot["failure_rate"]], dtype=float)
    order = np.argsort(-prob, kind="stable")[:top]
    names = [snapshot["clips"][i] for i in order]
    fig, ax = plt.subplots(figsize=(max(6.0, 0.28 * len(order) + 2), 4))
    x = np.arange(len(order))
    ax.bar(x, prob[order], color="tab:blue", label="sampling probability")
    ax.axhline(1.0 / len(prob), color="0.4", ls="--", lw=1, label="uniform")
    ax.set_ylabel("probability")
    ax.set_xticks(x, names, rotation=70, ha="right", fontsize=7)
    ax2 = ax.twinx()
    ax2.plot(x, rate[order], "o", color="tab:red", ms=4, label="failure rate")
    ax2.set_ylim(0, 1.05)
    ax2.set_ylabel("failure rate of its episodes")
    lines = ax.get_legend_handles_labels()[0] + ax2.get_legend_handles_labels()[0]
    ax.legend(lines, [h.get_label() for h in lines], fontsize=7, loc="upper right")
    shown = f" (top {len(order)} of {len(prob)})" if len(prob) > len(order) else ""
    ax.set_title(f"{title}{shown}: {snapshot['clip_sampler']}")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
