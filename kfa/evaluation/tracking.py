"""Tracking trials (method.md §9): from ``eval.start_frame``, trial 0 exactly on the reference, the others with init noise."""

from __future__ import annotations

from dataclasses import asdict
from typing import Any, Callable

import numpy as np
from tqdm import tqdm

from kfa.evaluation.config import EvalConfig, Policy, evaluated_steps
from kfa.evaluation.contact import DEFINITIONS as CONTACT_DEFINITIONS
from kfa.evaluation.contact import ContactBodyMeter
from kfa.evaluation.meter import TrialMeter

TRACKING_DEFINITIONS = {
    "e_mpboe": "mean geodesic angle of tracked-body orientations relative to the pelvis (the pelvis itself excluded), robot vs reference, x100 (1e-2 rad), up to the failure",
    "smoothness": "mean ||a_t - a_{t-1}||_2 over consecutive control steps, policy-action units, up to the failure",
    "recovery_s": "with continue_after_failure: time from the first failure to the first later frame that passes the failure test again (null: no failure or no recovery)",
    "success": "fraction of trials that reach the end of the clip with every tracked body within body_pos_threshold of the re-anchored reference and the anchor orientation within ori_threshold",
    **CONTACT_DEFINITIONS,
}



def _start_tracking_trials(env: Any, cfg: EvalConfig) -> None:
    """Trial 0 exactly on the reference at ``start_frame``, the others with the env's init noise."""
    n = env.num_envs
    t0 = np.full(n, cfg.start_frame)
    env.reset(np.array([0]), t0[:1], noise_scale=0.0)
    if n > 1:
        env.reset(np.arange(1, n), t0[1:])



def evaluate_tracking(make_env: Callable[..., Any], policy: Policy, cfg: EvalConfig,
                       progress: bool = True, on_step: Callable[[Any, np.ndarray], None] | None = None) -> dict[str, Any]:
    env = make_env(cfg.num_trials, cfg.init_noise_scale)
    try:
        contact = ContactBodyMeter(env.robot, env, cfg.contact_force_threshold, cfg.contact_height_threshold)
        n = env.num_envs
        steps = evaluated_steps(cfg, env.ref.num_frames)
        _start_tracking_trials(env, cfg)
        meter = TrialMeter(n, cfg)
        recovered_at = np.full(n, -1)
        bad_frames = np.zeros(n)
        pos_err_trace = np.zeros((steps, n))
        trial0_qpos = [env.sim.qpos[0].copy()]
        trial0_frames = [int(env.state.time_idx[0])]
        for k in tqdm(range(steps), desc="evaluate", disable=not progress, leave=False):
            diverged = env.advance(policy(env))
            s = env.state
            trial0_qpos.append(env.sim.qpos[0].copy())
            trial0_frames.append(int(s.time_idx[0]))
            alive, bad, count, pos_err = meter.step(k, s, diverged)
            pos_err_trace[k] = np.where(diverged, np.nan, pos_err)
            bad_frames += bad
            contact.add(s, count)
            if on_step is not None:
                on_step(s, count)
            recovered_at = np.where(~alive & (recovered_at < 0) & ~bad, k, recovered_at)
            if not cfg.continue_after_failure and meter.all_failed():
                pos_err_trace = pos_err_trace[: k + 1]
                break
            env.observe()
        s = env.state
        drift = np.linalg.norm(s.ref_body_pos_w[:, s.anchor, :2] - s.body_pos_w[:, s.anchor, :2], axis=-1)
        trials = _tracking_trials(meter, contact, cfg, steps, env.dt, recovered_at, bad_frames, drift)
        result = _tracking_summary(trials, contact, cfg, steps, env.dt)
        result.update({"_pos_err_trace": pos_err_trace, "_trial0_qpos": np.array(trial0_qpos),
                       "_trial0_ref_qpos": env.ref.qpos(env.robot)[np.array(trial0_frames)]})
        return result
    finally:
        env.close()



def _tracking_trials(meter: TrialMeter, contact: ContactBodyMeter, cfg: EvalConfig, steps: int, dt: float,
                     recovered_at: np.ndarray, bad_frames: np.ndarray, drift: np.ndarray) -> list[dict[str, Any]]:
    """One record per tracking trial (see ``TRACKING_DEFINITIONS``)."""
    failed_at = meter.failed_at
    frames_ok = np.where(failed_at < 0, steps, failed_at)
    cont = cfg.continue_after_failure
    trials = []
    for i in range(len(failed_at)):
        trials.append({
            "trial": i,
            "success": bool(failed_at[i] < 0),
            # loop step k tests the state at reference frame start_frame + k + 1
            "failed_at_frame": int(cfg.start_frame + failed_at[i] + 1) if failed_at[i] >= 0 else None,
            "tracked_s": float(frames_ok[i] * dt),
            "e_mpboe": meter.e_mpboe(i),
            "smoothness": meter.smoothness(i),
            "bad_frames": int(bad_frames[i]) if cont else None,
            "recovery_s": float((recovered_at[i] - failed_at[i]) * dt)
            if cont and failed_at[i] >= 0 and recovered_at[i] >= 0 else None,
            "final_xy_drift_m": float(drift[i]),
            "contact_phase": contact.trial(i),
        })
    return trials



def _tracking_summary(trials: list[dict[str, Any]], contact: ContactBodyMeter, cfg: EvalConfig, steps: int,
                      dt: float) -> dict[str, Any]:
    """The tracking result: the trials pooled, the trials themselves, the config and the definitions."""
    phase, body_err = contact.summary()
    return {
        **pooled_trials(trials, cfg.continue_after_failure),
        "clip_frames": int(steps + 1),
        "clip_s": float(steps * dt),
        "contact_phase": phase,
        "body_pos_error_m": body_err,
        "trials": trials,
        "config": asdict(cfg),
        "definitions": dict(TRACKING_DEFINITIONS),
    }



def pooled_trials(trials: list[dict[str, Any]], continue_after_failure: bool) -> dict[str, Any]:
    """Success share and count, mean E_mpboe, smoothness and tracked seconds over ``trials``, and
    (with ``continue_after_failure``) how many recovered after a failure and in what mean time."""
    ok = np.array([t["success"] for t in trials])
    rec = [t["recovery_s"] for t in trials if t["recovery_s"] is not None]
    return {
        "success": float(ok.mean()),
        "successes": int(ok.sum()),
        "num_trials": len(trials),
        "e_mpboe": float(np.mean([t["e_mpboe"] for t in trials])),
        "smoothness": float(np.mean([t["smoothness"] for t in trials])),
        "mean_tracked_s": float(np.mean([t["tracked_s"] for t in trials])),
        "recovered": len(rec) if continue_after_failure else None,
        "mean_recovery_s": float(np.mean(rec)) if rec else None,
    }


def plot_tracking(metrics: dict[str, Any], path, dt: float, title: str) -> None:
    """Max body-position error per trial over time, with the failure threshold."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    trace = metrics["_pos_err_trace"]
    t = np.arange(trace.shape[0]) * dt
    fig, ax = plt.subplots(figsize=(7, 3.5))
    for i in range(trace.shape[1]):
        ax.plot(t, trace[:, i], lw=1, label=f"trial {i}")
    ax.axhline(metrics["config"]["body_pos_threshold"], color="k", ls="--", lw=1, label="failure threshold")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("max body position error (m)")
    ax.set_title(title)
    ax.legend(fontsize=7, ncol=3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
