"""Plot of a reference sampler's final state: its weights over the clip's frames and, where the
sampler records them, E(t) and the weight history (``sampler_weights.png`` in the run folder)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np


def plot_sampler(snapshot: dict[str, Any], path: Path, dt: float, title: str) -> None:
    """``snapshot`` from a sampler's ``snapshot()``: ``frames`` and ``weights``, optionally
    ``energy`` (per frame) and ``history`` ([{step, weights}]). Time axis in seconds."""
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
