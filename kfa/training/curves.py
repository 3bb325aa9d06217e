"""Training curves from ``train/metrics.jsonl`` (``train_curves.png`` in the run folder): mean
return, episode length (all episodes, and tracking and recovery episodes apart) and each kind's
share of env-steps, every reward term (per second of episode) and the share of ended
episodes each termination ended, against the training iteration (integer ticks). The term panels
span the figure's width with their legends beside them; no two terms share a colour."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

LEGEND_FONTSIZE = 8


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


def term_styles(n: int) -> list[tuple[Any, str, float]]:
    """``n`` (colour, line style, width) triples, no colour twice: tab20's ten dark colours
    solid, then its ten light ones dashed and wider; beyond 20, evenly spaced hues of ``turbo``,
    dashed every other."""
    import matplotlib

    if n <= 20:
        tab = matplotlib.colormaps["tab20"].colors
        order = [*range(0, 20, 2), *range(1, 20, 2)]
        return [(tab[order[i]], "-", 1.4) if i < 10 else (tab[order[i]], "--", 2.0) for i in range(n)]
    cmap = matplotlib.colormaps["turbo"]
    return [(cmap(i / (n - 1)), "-" if i % 2 == 0 else "--", 1.6) for i in range(n)]


def _term_panel(ax, legend_ax, rows: list[dict], keys: list[str], ylabel: str) -> None:
    """One line per key in ``ax``, their legend in ``legend_ax`` (an empty axes beside it)."""
    for k, (colour, style, width) in zip(keys, term_styles(len(keys))):
        ax.plot(*_series(rows, k), lw=width, color=colour, linestyle=style, label=k.split("/", 1)[1])
    ax.set_ylabel(ylabel)
    legend_ax.set_axis_off()
    if keys:
        legend_ax.legend(*ax.get_legend_handles_labels(), loc="center left", fontsize=LEGEND_FONTSIZE,
                         ncol=1 if len(keys) <= 24 else 2, frameon=False, borderaxespad=0.0, handlelength=3.0)


KIND_STYLES = {"": ("0.25", "all"), "/tracking": ("tab:blue", "tracking episodes"),
               "/recovery": ("tab:red", "recovery episodes")}


def _kind_panel(ax, rows: list[dict], key: str, ylabel: str, total: bool = True) -> None:
    """``key`` for all episodes (``total``) and split by episode kind (``key/tracking``,
    ``key/recovery``), one line each, with a legend when there is more than one."""
    for suffix, (colour, label) in KIND_STYLES.items():
        if suffix or total:
            x, y = _series(rows, key + suffix)
            if x:
                ax.plot(x, y, lw=1.4, color=colour, label=label)
    ax.set_ylabel(ylabel)
    if len(ax.lines) > 1:
        ax.legend(fontsize=LEGEND_FONTSIZE, frameon=False)


def training_figure(rows: list[dict], title: str):
    """The curves of ``rows`` (:func:`read_metrics`) as a matplotlib Figure (Agg, no pyplot):
    mean return, episode length and step share per episode kind on top, then the reward terms and the terminations across
    the width, each with its legend in the column to its right."""
    from matplotlib.figure import Figure
    from matplotlib.ticker import MaxNLocator

    keys = sorted({k for r in rows for k in r})
    rewards = [k for k in keys if k.startswith("Episode_Reward/")]
    terms = [k for k in keys if k.startswith("Episode_Termination/") and k.count("/") == 1]
    fig = Figure(figsize=(14, 11), layout="constrained")
    grid = fig.add_gridspec(3, 3, height_ratios=(1.0, 1.4, 1.0), width_ratios=(1.0, 1.0, 0.55))
    reward_ax = fig.add_subplot(grid[1, :2])
    top = [fig.add_subplot(grid[0, 0], sharex=reward_ax), fig.add_subplot(grid[0, 1], sharex=reward_ax)]
    term_ax = fig.add_subplot(grid[2, :2], sharex=reward_ax)
    top[0].plot(*_series(rows, "Training/mean_reward"), lw=1.4)
    top[0].set_ylabel("mean return")
    _kind_panel(top[1], rows, "Episode/length_s", "episode length (s)")
    share_ax = fig.add_subplot(grid[0, 2], sharex=reward_ax)
    _kind_panel(share_ax, rows, "Episode/step_share", "share of env-steps", total=False)
    if not share_ax.lines:
        share_ax.set_axis_off()
    else:
        share_ax.set_ylim(0.0, 1.0)
        top.append(share_ax)
    _term_panel(reward_ax, fig.add_subplot(grid[1, 2]), rows, rewards, "reward term (per second of episode)")
    _term_panel(term_ax, fig.add_subplot(grid[2, 2]), rows, terms, "share of ended episodes")
    its = [int(r["iteration"]) for r in rows if "iteration" in r]
    if its:  # the logged iterations, also where no episode has ended yet (no autoscale around 0)
        reward_ax.set_xlim(min(its), max(its) if max(its) > min(its) else min(its) + 1)
    for ax in (*top, reward_ax, term_ax):
        ax.xaxis.set_major_locator(MaxNLocator(integer=True, nbins=4 if ax is share_ax else "auto"))
        ax.set_xlabel("iteration")
        ax.grid(alpha=0.25)
        if not any(len(line.get_xdata()) for line in ax.lines):
            ax.text(0.5, 0.5, "no episode has ended yet", transform=ax.transAxes, ha="center", va="center",
                    color="0.4")
    fig.suptitle(title)
    return fig


def plot_training(metrics_jsonl: Path, path: Path, title: str) -> bool:
    """Write the curves to ``path``; False (nothing written) when nothing was logged."""
    rows = read_metrics(metrics_jsonl)
    if not rows:
        return False
    training_figure(rows, title).savefig(path, format="png", dpi=100)
    return True
