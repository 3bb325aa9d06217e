"""Recovery trials of the evaluation (method.md §9, Q3): the policy starts from held-out fallen
states (GRSI, generated with ``eval.recovery_seed``, which training never uses) while the
reference starts at ``eval.start_frame``; a trial has recovered once, within
``eval.recovery_time_s``, the robot is back to tracking for ``eval.recovery_hold_s`` without a
break: shoulder height within τ_h of the reference (1_rc clear) and every bad-tracking flag of
method.md §6 clear (anchor position ≤ 0.5 m, |Δ gravity_z| ≤ 0.8, ankles and wrists ≤ 0.25 m
from the re-anchored reference). Its time is when that hold began.
"""

from __future__ import annotations

from typing import Any, Callable

import numpy as np
from tqdm import tqdm

from kfa.errors import ConfigError
from kfa.grsi import ensure_states, load_states, params_from_config
from kfa.registry import REGISTRY

DEFINITIONS = {
    "recovered": "the robot returns to tracking within recovery_time_s and stays there for recovery_hold_s: "
                 "|shoulder height gap| <= tau_h (recovery.shoulder_threshold) and the bad-tracking flags of method.md "
                 "section 6 clear (anchor position error <= 0.5 m, gravity-z difference <= 0.8, ankles and wrists within "
                 "0.25 m of the re-anchored reference)",
    "time_s": "seconds from the fallen start to the beginning of that hold",
    "stood": "the shoulders come within stand_epsilon (recovery.stand_epsilon) of the reference height and stay "
             "there for recovery_hold_s (standing up, wherever the robot is in the plane; HoST-style)",
    "stood_s": "seconds from the fallen start to the beginning of that hold",
    "min_shoulder_gap_m": "the smallest shoulder height gap of the trial (m, mean reference minus mean robot shoulder "
                          "height, from the fallen start on): how far up the robot got, whether or not it stood",
    "reached_tau_h": "trials whose shoulders came within tau_h of the reference height at some step (1_rc cleared "
                     "at least once: the robot sat or rose that far, for however short a time)",
}


def training_generation(recovery_cfg) -> tuple[dict, int | None]:
    """(GRSI generation overrides, seed) of the training fallen source of a checked ``recovery_cfg``
    (kfa.env.recovery.recovery_config), as the source declares them (``generation(params)`` on its
    plugin, e.g. ``grsi``); ({}, None) for a source that declares none (a state file of another kind)
    or a run without fallen starts."""
    if recovery_cfg.fallen is None:
        return {}, None
    plugin, params = recovery_cfg.fallen
    declared = getattr(plugin.obj, "generation", None)
    return declared(params) if declared is not None else ({}, None)


def heldout_states(robot, eval_cfg, recovery_cfg, progress: bool = True) -> tuple[np.ndarray, np.ndarray, str]:
    """(qpos (n, nq), source (n,), file) of ``eval.recovery_trials`` held-out GRSI states: the
    training source's generation parameters (:func:`training_generation`) with ``eval.recovery_seed``."""
    generate, _ = training_generation(recovery_cfg)
    params = params_from_config(generate, eval_cfg.recovery_trials, eval_cfg.recovery_seed, "recovery.fallen")
    path = ensure_states(robot, params, progress=progress)
    states = load_states(path, robot)
    n = int(eval_cfg.recovery_trials)
    return states.qpos[:n].copy(), np.asarray(states.source)[:n], str(path)


def check_recovery_seed(eval_cfg, recovery_cfg) -> None:
    """The held-out seed must differ from the training GRSI seed."""
    _, seed = training_generation(recovery_cfg)
    if eval_cfg.recovery_trials > 0 and seed is not None and int(seed) == int(eval_cfg.recovery_seed):
        raise ConfigError(f"eval.recovery_seed: {eval_cfg.recovery_seed} is the training GRSI seed "
                          "(recovery.fallen.seed); held-out states need a seed training never uses")


def evaluate_recovery(make_env: Callable[[int], Any], policy: Callable[[Any], np.ndarray], eval_cfg,
                      qpos: np.ndarray, source: np.ndarray, progress: bool = True,
                      on_step: Callable[[Any, np.ndarray], None] | None = None,
                      t0: np.ndarray | None = None) -> dict[str, Any]:
    """Run one recovery trial per fallen state ``qpos`` (n, nq; root xy placed on the reference)
    against the reference from ``eval.start_frame`` (``t0``: each trial's global start frame, e.g.
    on its clip of a motion library).
    ``on_step(state, counted)`` sees every step with the (N,) trials whose shoulders have not yet
    come within stand_epsilon of the reference height (the get-up window, that step included)."""
    n = len(qpos)
    env = make_env(n)
    try:
        dt = env.dt
        t0 = np.full(n, eval_cfg.start_frame) if t0 is None else np.asarray(t0, dtype=int)
        start = qpos.copy()
        start[:, 0:2] += env.ref.root_pos[t0, 0:2]
        env.reset(np.arange(n), t0, states=(start, np.zeros((n, env.robot.model.nv))))
        start_height = env.state.body_pos_w[:, env.state.anchor, 2].copy()
        back = REGISTRY.get("termination", eval_cfg.recovered_termination, key="eval.recovered_termination")
        back_params = back.make_params({}, "eval.recovered_termination")
        steps = int(round(eval_cfg.recovery_time_s / dt))
        hold = max(1, int(round(eval_cfg.recovery_hold_s / dt)))
        run, stand_run = np.zeros(n, dtype=int), np.zeros(n, dtype=int)
        began, stood = np.full(n, -1), np.full(n, -1)
        getting_up = np.ones(n, dtype=bool)
        min_gap = np.asarray(env.state.shoulder_gap, dtype=float).copy()
        qpos_trace = [env.sim.qpos.copy()]
        frames = [env.state.time_idx.copy()]
        for k in tqdm(range(steps), desc="evaluate recovery", disable=not progress, leave=False):
            diverged = env.advance(policy(env))
            s = env.state
            ok = ~s.recovering & ~np.asarray(back.obj(s, back_params), dtype=bool) & ~diverged
            run = np.where(ok, run + 1, 0)
            began = np.where((began < 0) & (run >= hold), k + 1 - hold + 1, began)
            stand_run = np.where(s.shoulder_gap <= s.stand_epsilon, stand_run + 1, 0)
            stood = np.where((stood < 0) & (stand_run >= hold), k + 1 - hold + 1, stood)
            if on_step is not None:
                on_step(s, getting_up)
            getting_up &= s.shoulder_gap > s.stand_epsilon
            min_gap = np.minimum(min_gap, s.shoulder_gap)
            qpos_trace.append(env.sim.qpos.copy())
            frames.append(s.time_idx.copy())
            env.observe()
        clip_names = env.ref.clip_names
        trials = [{"trial": i, "source": int(source[i]), "recovered": bool(began[i] >= 0),
                   **({"clip": clip_names[int(env.ref.clip_of(t0[i:i + 1])[0])]} if env.ref.num_clips > 1 else {}),
                   "time_s": float(began[i] * dt) if began[i] >= 0 else None,
                   "stood": bool(stood[i] >= 0), "stood_s": float(stood[i] * dt) if stood[i] >= 0 else None,
                   "final_shoulder_gap_m": float(env.state.shoulder_gap[i]),
                   "min_shoulder_gap_m": float(min_gap[i]),
                   "start_torso_height_m": float(start_height[i])} for i in range(n)]
        times = np.array([t["time_s"] for t in trials if t["recovered"]])
        qpos_trace, frames = np.array(qpos_trace), np.array(frames)
        by_time = np.flatnonzero(began >= 0)[np.argsort(began[began >= 0], kind="stable")]
        shown = int(by_time[len(by_time) // 2]) if len(by_time) else 0  # the median get-up, else trial 0
        ref_qpos = env.ref.qpos(env.robot)
        return {
            "num_trials": n,
            "recovered": int(len(times)),
            "share": float(len(times) / max(n, 1)),
            "median_time_s": float(np.median(times)) if len(times) else None,
            "p95_time_s": float(np.percentile(times, 95)) if len(times) else None,
            "stood": int((stood >= 0).sum()),
            "median_stood_s": float(np.median(stood[stood >= 0] * dt)) if (stood >= 0).any() else None,
            "reached_tau_h": int((min_gap <= env.state.shoulder_threshold).sum()),
            "median_min_shoulder_gap_m": float(np.median(min_gap)) if n else None,
            "time_limit_s": float(steps * dt),
            "hold_s": float(hold * dt),
            "trials": trials,
            "definitions": DEFINITIONS,
            "video_trial": shown,
            "_video_qpos": qpos_trace[:, shown],
            "_video_ref_qpos": ref_qpos[frames[:, shown]],
        }
    finally:
        env.close()
