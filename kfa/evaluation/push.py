"""Push trials (``eval.push``): velocity pushes on the root from the reference start, with the push-robustness curve."""

from __future__ import annotations

import warnings
from dataclasses import asdict
from typing import Any, Callable

import numpy as np
from tqdm import tqdm

from kfa.evaluation.config import EvalConfig, Policy, evaluated_steps
from kfa.evaluation.meter import TrialMeter


def _heading(quat_wxyz: np.ndarray) -> np.ndarray:
    """(n,) yaw (rad) of wxyz quaternions."""
    w, x, y, z = (quat_wxyz[:, i] for i in range(4))
    return np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))



def push_steps(cfg: EvalConfig, dt: float, steps: int) -> tuple[list[int], list[float]]:
    """Control steps (after the trial start) of the pushes within the evaluated ``steps``, and the
    times of ``cfg.push.times_s`` that fall outside it (skipped)."""
    kept, skipped = [], []
    for t in cfg.push.times_s:
        k = int(round(t / dt))
        (kept if k < steps else skipped).append(k if k < steps else t)
    return sorted(set(kept)), skipped


PUSH_DEFINITIONS = {
    "push": "magnitude m/s added to the root (pelvis) horizontal velocity, world frame, in direction_deg from the robot's heading (0 forward, 90 left), before the control step at each push time; every trial starts exactly on the reference at eval.start_frame",
    "success": "the trial reaches the end of the evaluated clip without a failure (the tracking failure test)",
    "recovered": "no failure before the first push and none within window_s after a push (a window cut by the end of the clip counts up to the end)",
    "peak_pos_error_m": "largest tracked-body position error (m, vs the re-anchored reference) inside the push windows, up to a failure",
}



def evaluate_push(make_env: Callable[..., Any], policy: Policy, cfg: EvalConfig,
                  progress: bool = True) -> dict[str, Any] | None:
    """Push trials (``cfg.push``; None without magnitudes): one batched env of magnitudes ×
    directions trials, each exactly on the reference at ``start_frame``. Before the control step
    at each push time, the push's velocity is added to the root (``BatchedSim.add_root_velocity``,
    world frame, horizontal, ``direction`` from the robot's heading at that moment). Failure test,
    E_mpboe and tracked time as in :func:`evaluate`. Per trial: ``success`` (end of the evaluated
    clip without a failure), ``recovered`` (no failure before the first push nor within
    ``window_s`` after a push; a window cut by the clip's end counts up to the end),
    ``failed_after_push_s`` and ``peak_pos_error_m`` (largest body position error from the first
    push to the end of the last window, up to a failure). A magnitude of 0 reproduces evaluation
    trial 0 (the same start, no push)."""
    pc = cfg.push
    if not pc.magnitudes:
        return None
    mags = np.asarray(pc.magnitudes, dtype=float)
    dirs = np.asarray(pc.directions_deg, dtype=float)
    n = len(mags) * len(dirs)
    env = make_env(n, 0.0)
    try:
        dt = env.dt
        steps = evaluated_steps(cfg, env.ref.num_frames)
        pushes, skipped = push_steps(cfg, dt, steps)
        if skipped:
            warnings.warn(f"eval.push.times_s: {skipped} s not within the evaluated clip ({steps * dt:.2f} s); "
                          "those pushes are skipped", stacklevel=2)
        if not pushes:
            return {"skipped": f"no eval.push.times_s within the evaluated clip ({steps * dt:.2f} s)",
                    "config": asdict(pc)}
        env.reset(np.arange(n), np.full(n, cfg.start_frame), noise_scale=0.0)  # every trial exactly on the reference
        mag = np.repeat(mags, len(dirs))
        direction = np.deg2rad(np.tile(dirs, len(mags)))
        window = max(1, int(round(pc.window_s / dt)))
        meter, peak = _run_push_trials(env, policy, cfg, steps, pushes, window, mag, direction, progress)
        trials = _push_trials(meter, peak, steps, dt, pushes, window, mag, direction)
        return {
            "times_s": [float(k * dt) for k in pushes],
            "directions_deg": [float(d) for d in dirs],
            "window_s": float(window * dt),
            "clip_s": float(steps * dt),
            "per_magnitude": _per_magnitude(trials, mags),
            "trials": trials,
            "config": asdict(pc),
            "definitions": dict(PUSH_DEFINITIONS),
        }
    finally:
        env.close()



def _run_push_trials(env: Any, policy: Policy, cfg: EvalConfig, steps: int, pushes: list[int], window: int,
                     mag: np.ndarray, direction: np.ndarray, progress: bool) -> tuple[TrialMeter, np.ndarray]:
    """Step the push trials to the end (or until all failed): the trial meter and each trial's peak
    body position error inside the push windows (inf: diverged there)."""
    n = env.num_envs
    rows = np.arange(n)
    meter = TrialMeter(n, cfg)
    peak = np.zeros(n)
    in_window = np.zeros(steps, dtype=bool)
    for k in pushes:
        in_window[k:k + window] = True
    adr = env.sim.root_qpos_adr + 3
    for k in tqdm(range(steps), desc="push trials", disable=not progress, leave=False):
        if k in pushes:
            h = _heading(env.sim.qpos[:, adr:adr + 4]) + direction
            dv = mag[:, None] * np.stack([np.cos(h), np.sin(h), np.zeros(n)], axis=-1)
            env.sim.add_root_velocity(rows, dv)
        diverged = env.advance(policy(env))
        alive, _, _, pos_err = meter.step(k, env.state, diverged)
        if in_window[k]:
            peak = np.where(alive, np.maximum(peak, np.where(diverged, np.inf, pos_err)), peak)
        if meter.all_failed():
            break
        env.observe()
    return meter, peak



def _push_trials(meter: TrialMeter, peak: np.ndarray, steps: int, dt: float, pushes: list[int], window: int,
                 mag: np.ndarray, direction: np.ndarray) -> list[dict[str, Any]]:
    """One record per push trial (see ``PUSH_DEFINITIONS``)."""
    failed_at = meter.failed_at
    first, end = pushes[0], pushes[-1] + window
    ok = failed_at < 0
    recovered = ok | (failed_at >= end)
    trials = []
    for i in range(len(failed_at)):
        f = int(failed_at[i])
        trials.append({
            "trial": i,
            "magnitude_mps": float(mag[i]),
            "direction_deg": float(np.rad2deg(direction[i])),
            "success": bool(ok[i]),
            "recovered": bool(recovered[i]),
            "failed_before_push": bool(0 <= f < first),
            "failed_at_s": float((f + 1) * dt) if f >= 0 else None,
            "failed_after_push_s": float((f + 1 - first) * dt) if f >= first else None,
            "tracked_s": float((f if f >= 0 else steps) * dt),
            "e_mpboe": meter.e_mpboe(i),
            "smoothness": meter.smoothness(i),
            "peak_pos_error_m": float(peak[i]) if np.isfinite(peak[i]) else None,
        })
    return trials



def _per_magnitude(trials: list[dict[str, Any]], mags: np.ndarray) -> list[dict[str, Any]]:
    """Success and recovery k/n, mean tracked time and peak error of each push magnitude."""
    per_mag = []
    for m in mags:
        sel = [t for t in trials if t["magnitude_mps"] == float(m)]
        peaks = [t["peak_pos_error_m"] for t in sel if t["peak_pos_error_m"] is not None]
        k_ok, k_rec = sum(t["success"] for t in sel), sum(t["recovered"] for t in sel)
        per_mag.append({"magnitude_mps": float(m), "successes": int(k_ok), "recovered": int(k_rec),
                        "num_trials": len(sel), "success": k_ok / len(sel), "recovery": k_rec / len(sel),
                        "mean_tracked_s": float(np.mean([t["tracked_s"] for t in sel])),
                        "mean_peak_pos_error_m": float(np.mean(peaks)) if peaks else None})
    return per_mag



def plot_push(push: dict[str, Any], path, title: str) -> None:
    """Success and recovery share per push magnitude (the push-robustness curve)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = push["per_magnitude"]
    m = [r["magnitude_mps"] for r in rows]
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.plot(m, [r["success"] for r in rows], "o-", label="success (end of clip)")
    ax.plot(m, [r["recovery"] for r in rows], "s--", label=f"recovered (no failure within {push['window_s']:.1f} s)")
    ax.set_xlabel("push (m/s added to the root velocity)")
    ax.set_ylabel(f"share of trials (n = {rows[0]['num_trials']} per push)")
    ax.set_ylim(-0.05, 1.05)
    ax.set_title(title)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)



def format_push(name: str, push: dict[str, Any]) -> list[str]:
    """Markdown lines of the push trials of ``name``."""
    if "per_magnitude" not in push:
        return ["", f"Push trials of {name}: {push.get('skipped', 'none')}."]
    times = ", ".join(f"{t:.2f}" for t in push["times_s"])
    dirs = "/".join(f"{d:g}" for d in push["directions_deg"])
    lines = ["", f"Push trials of {name} (pushes at {times} s, directions {dirs} deg from the heading, from the "
                 f"reference at the start; recovered = no failure within {push['window_s']:.2f} s of a push):", "",
             "| push (m/s) | success | recovered | tracked (s) | peak error (m) |",
             "| --- | --- | --- | --- | --- |"]
    for r in push["per_magnitude"]:
        peak = "–" if r["mean_peak_pos_error_m"] is None else f"{r['mean_peak_pos_error_m']:.3f}"
        lines.append(f"| {r['magnitude_mps']:g} | {r['successes']}/{r['num_trials']} | {r['recovered']}/{r['num_trials']} "
                     f"| {r['mean_tracked_s']:.2f} | {peak} |")
    return lines
