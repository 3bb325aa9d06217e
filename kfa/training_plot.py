"""Training curves from ``train/metrics.jsonl`` (``train_curves.png`` in the run folder): mean
return and episode length, every reward term (per second of episode) and the share of ended
episodes each termination ended, against the training iteration."""

from __future__ import annotations

import json
from pathlib import Path


def read_metrics(path: Path) -> list[dict]:
    """One dict per logged iteration (lines that do not parse are skipped)."""
    rows = []
    for line in Path(path).read_text().splitlines():
        try:
            rows.append(json.loads(line))
        except json.JSONDecodeError:
            continue
    return rows


def _series(rows: list[dict], key: str) -> tuple[list[int], list[float]]:
    pts = [(r["iteration"], r[key]) for r in rows if key in r and "iteration" in r]
    return [p[0] for p in pts], [p[1] for p in pts]


def plot_training(metrics_jsonl: Path, path: Path, title: str) -> bool:
    """Write the curves to ``path``; False (nothing written) when nothing was logged."""
    rows = read_metrics(metrics_jsonl)
    if not rows:
        return False
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    keys = sorted({k for r in rows for k in r})
    rewards = [k for k in keys if k.startswith("Episode_Reward/")]
    terms = [k for k in keys if k.startswith("Episode_Termination/") and k.count("/") == 1]
    fig, axes = plt.subplots(2, 2, figsize=(12, 7), sharex=True)
    for ax, key, label in ((axes[0, 0], "Training/mean_reward", "mean return"),
                           (axes[0, 1], "Training/mean_episode_length", "mean episode length (steps)")):
        ax.plot(*_series(rows, key), lw=1.2)
        ax.set_ylabel(label)
    for k in rewards:
        axes[1, 0].plot(*_series(rows, k), lw=1, label=k.split("/", 1)[1])
    axes[1, 0].set_ylabel("reward term (per second of episode)")
    for k in terms:
        axes[1, 1].plot(*_series(rows, k), lw=1, label=k.split("/", 1)[1])
    axes[1, 1].set_ylabel("share of ended episodes")
    for ax in axes[1]:
        ax.set_xlabel("iteration")
        if ax.lines:
            ax.legend(fontsize=6, ncol=2)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return True
