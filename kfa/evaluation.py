"""Evaluation protocol of method.md §9, in a fresh MuJoCo environment without randomisation.

Trials start at ``eval.start_frame``; trial 0 exactly on the reference, trial k > 0 with
``init_noise_scale`` × the init-state noise (seeded). A trial fails at the first frame where a
tracked body is farther than ``body_pos_threshold`` from its re-anchored reference or the anchor
orientation differs from the re-anchored reference by more than ``ori_threshold``. Metrics are
computed up to the failure:

* E_mpboe: mean over frames and tracked bodies (the root excluded) of the geodesic angle between
  the body's orientation relative to the root (pelvis) in the robot and in the reference, ×100
  (10⁻² rad).
* Smooth: mean over consecutive control steps of ‖a_t − a_{t−1}‖₂ (policy-action units).
* Success: the trial reaches the end of the clip without a failure.
* Drift: xy distance between the robot and reference anchors at the end (m), reported apart.
* With ``continue_after_failure``: bad frames (frames failing the test, all of the clip) and
  recovery_s, the time from the first failure to the first later frame that passes the test again.
* Contact phase (per foot and overall) and per-body position error quantiles: see
  :mod:`kfa.evaluation_contact`.
* Push trials (``eval.push``, off unless ``magnitudes`` is given): see :func:`evaluate_push`.

Evaluation environments are never randomised (``domain_rand``) unless ``eval.domain_rand`` is true.
"""

from __future__ import annotations

import warnings
from dataclasses import asdict, dataclass, field
from typing import Any, Callable

import numpy as np
from tqdm import tqdm

from kfa.evaluation_contact import DEFINITIONS as CONTACT_DEFINITIONS
from kfa.evaluation_contact import ContactBodyMeter
from kfa.errors import ParamError
from kfa.ranges import ranged
from kfa.geometry import quat_angle, quat_conj, quat_mul


def _numbers(name: str, value: Any, nonnegative: bool = True) -> list[float]:
    ok = isinstance(value, (list, tuple)) and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)
    if not ok:
        raise ParamError(name, f"expected a list of numbers, got {value!r}")
    if nonnegative and any(v < 0 for v in value):
        raise ParamError(name, f"expected numbers >= 0, got {list(value)}")
    return [float(v) for v in value]


@dataclass
class PushEvalConfig:
    """``eval.push``: push trials. Every (magnitude, direction) pair is one trial that starts
    exactly on the reference at ``eval.start_frame``; at each of ``times_s`` (s after the start)
    ``magnitude`` m/s is added to the root's horizontal velocity, in ``direction`` (deg) from the
    robot's heading (0 forward, 90 left). A trial succeeds as a tracking trial does (the end of the
    evaluated clip without a failure) and has recovered when it did not fail before the first push
    nor within ``window_s`` after any push."""

    # lists of numbers, checked in __post_init__ (so that a bad element is reported with its key)
    magnitudes: Any = ranged(factory=list, ge=0, unit="m/s")  # empty: no push trials
    times_s: Any = ranged(factory=lambda: [2.0], ge=0, unit="s")  # s after the trial start
    directions_deg: Any = ranged(factory=lambda: [0.0, 90.0, 180.0, 270.0], unit="deg")  # from the heading, 90 = left
    window_s: float = ranged(2.0, gt=0, unit="s")  # s after each push without a failure: recovered

    def __post_init__(self) -> None:
        self.magnitudes = _numbers("magnitudes", self.magnitudes)
        self.times_s = _numbers("times_s", self.times_s)
        self.directions_deg = _numbers("directions_deg", self.directions_deg, nonnegative=False)
        if self.magnitudes and not (self.times_s and self.directions_deg):
            raise ParamError("times_s", "times_s and directions_deg need at least one value each when magnitudes are given")
        if not self.window_s > 0:
            raise ParamError("window_s", f"must be > 0 (s), got {self.window_s}")


@dataclass
class EvalConfig:
    num_trials: int = ranged(6, ge=1)
    init_noise_scale: float = ranged(0.5, ge=0)
    body_pos_threshold: float = ranged(0.5, gt=0, unit="m")
    ori_threshold: float = ranged(0.8, gt=0, unit="rad")
    start_frame: int = ranged(0, ge=0)  # and <= the clip's frames - 2, checked with the clip
    max_frames: int | None = ranged(None, ge=1)
    continue_after_failure: bool = False
    plot: bool = True
    video: bool = True  # GIF of trial 0 beside its reference (MuJoCo offscreen rendering)
    recovery_trials: int = ranged(8, ge=0)  # held-out fallen (GRSI) starts; 0: no recovery trials
    recovery_seed: int = ranged(1_000_003, ge=0, lt=2**32)  # GRSI seed of the held-out states; training never uses it
    recovery_time_s: float = ranged(10.0, gt=0, unit="s")  # a trial must be back to tracking within this time
    recovery_hold_s: float = ranged(0.5, ge=0, unit="s")  # ... and stay there this long without a break
    contact_force_threshold: float = ranged(8.0, ge=0, unit="N")  # a robot foot with more vertical contact force is in contact
    contact_height_threshold: float = ranged(0.03, ge=0, unit="m")  # a reference foot this close to the floor is in contact
    domain_rand: bool = False  # true: evaluation environments get the run's domain_rand events too
    push: Any = field(default_factory=lambda: asdict(PushEvalConfig()))  # push trials (PushEvalConfig; off: no magnitudes)

    def __post_init__(self) -> None:
        if not isinstance(self.push, PushEvalConfig):  # a config node: checked with its own key
            from kfa.registry import validate_params

            self.push = validate_params(PushEvalConfig, self.push, "eval.push")


Policy = Callable[[Any], np.ndarray]  # env → actions (N, J)


def _root_relative_angle(state) -> np.ndarray:
    """(N, B−1) angle between robot and reference orientations relative to the root, for every
    tracked body but the root itself (whose relative orientation is the identity in both)."""
    r = state.root
    others = np.delete(np.arange(len(state.body_names)), r)
    rob = quat_mul(quat_conj(state.body_quat_w[:, r:r + 1]), state.body_quat_w[:, others])
    ref = quat_mul(quat_conj(state.ref_body_quat_w[:, r:r + 1]), state.ref_body_quat_w[:, others])
    return quat_angle(rob, ref)


def evaluate(make_env: Callable[..., Any], policy: Policy, cfg: EvalConfig, seed: int = 0,
             progress: bool = True, on_step: Callable[[Any, np.ndarray], None] | None = None) -> dict[str, Any]:
    """Run ``cfg.num_trials`` trials in one batched env; ``make_env(num_envs, init_scale)`` builds it.
    With ``cfg.push.magnitudes``, the push trials too (``result["push"]``, :func:`evaluate_push`).
    ``on_step(state, counted)`` sees every tracking step with the (N,) trials still tracking."""
    result = _evaluate_tracking(make_env, policy, cfg, progress, on_step)
    push = evaluate_push(make_env, policy, cfg, progress)
    if push is not None:
        result["push"] = push
    return result


class TrialMeter:
    """The failure test of method.md §9 and the metrics up to the failure, for a batch of trials
    stepped together: E_mpboe (``e_ori`` / ``e_count``), smoothness and the loop step of each
    trial's first failure (``failed_at``, −1 while it tracks)."""

    def __init__(self, n: int, cfg: EvalConfig) -> None:
        self.cfg = cfg
        self.failed_at = np.full(n, -1)
        self.e_ori = np.zeros(n)
        self.e_count = np.zeros(n)
        self.smooth = np.zeros(n)
        self.prev_a: np.ndarray | None = None

    def step(self, k: int, s: Any, diverged: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Test loop step ``k``'s state ``s`` (``diverged``: (N,) simulations reset as non-finite) and
        accumulate. Returns (alive before this step, bad, counted = alive and not bad, the largest
        tracked-body position error in m)."""
        cfg = self.cfg
        alive = self.failed_at < 0
        pos_err = np.linalg.norm(s.ref_body_pos_rel - s.body_pos_w, axis=-1).max(axis=-1)
        ori_err = quat_angle(s.ref_body_quat_rel[:, s.anchor], s.body_quat_w[:, s.anchor])
        bad = (pos_err > cfg.body_pos_threshold) | (ori_err > cfg.ori_threshold) | diverged
        count = alive & ~bad
        self.e_ori += np.where(count, _root_relative_angle(s).mean(axis=-1), 0.0)
        self.e_count += count
        if self.prev_a is not None:
            self.smooth += np.where(count, np.linalg.norm(s.action - self.prev_a, axis=-1), 0.0)
        self.prev_a = s.action.copy()
        self.failed_at = np.where(alive & bad, k, self.failed_at)
        return alive, bad, count, pos_err

    def all_failed(self) -> bool:
        return bool((self.failed_at >= 0).all())

    def e_mpboe(self, i: int) -> float:
        """Trial ``i``'s E_mpboe (1e-2 rad) up to its failure."""
        return float(100.0 * self.e_ori[i] / max(self.e_count[i], 1))

    def smoothness(self, i: int) -> float:
        """Trial ``i``'s mean ‖a_t − a_{t−1}‖₂ up to its failure."""
        return float(self.smooth[i] / max(self.e_count[i] - 1, 1))


TRACKING_DEFINITIONS = {
    "e_mpboe": "mean geodesic angle of tracked-body orientations relative to the pelvis (the pelvis itself excluded), robot vs reference, x100 (1e-2 rad), up to the failure",
    "smoothness": "mean ||a_t - a_{t-1}||_2 over consecutive control steps, policy-action units, up to the failure",
    "recovery_s": "with continue_after_failure: time from the first failure to the first later frame that passes the failure test again (null: no failure or no recovery)",
    "success": "fraction of trials that reach the end of the clip with every tracked body within body_pos_threshold of the re-anchored reference and the anchor orientation within ori_threshold",
    **CONTACT_DEFINITIONS,
}


def _evaluated_steps(cfg: EvalConfig, num_frames: int) -> int:
    """Control steps from ``start_frame`` to the last evaluated frame (the clip's end or ``max_frames``)."""
    last = num_frames - 1 if cfg.max_frames is None else min(num_frames - 1, cfg.start_frame + cfg.max_frames)
    return last - cfg.start_frame


def _start_tracking_trials(env: Any, cfg: EvalConfig) -> None:
    """Trial 0 exactly on the reference at ``start_frame``, the others with the env's init noise."""
    n = env.num_envs
    t0 = np.full(n, cfg.start_frame)
    env.reset(np.array([0]), t0[:1], noise_scale=0.0)
    if n > 1:
        env.reset(np.arange(1, n), t0[1:])


def _evaluate_tracking(make_env: Callable[..., Any], policy: Policy, cfg: EvalConfig,
                       progress: bool = True, on_step: Callable[[Any, np.ndarray], None] | None = None) -> dict[str, Any]:
    env = make_env(cfg.num_trials, cfg.init_noise_scale)
    try:
        contact = ContactBodyMeter(env.robot, env, cfg.contact_force_threshold, cfg.contact_height_threshold)
        n = env.num_envs
        steps = _evaluated_steps(cfg, env.ref.num_frames)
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
    ok = np.array([t["success"] for t in trials])
    rec = [t["recovery_s"] for t in trials if t["recovery_s"] is not None]
    phase, body_err = contact.summary()
    return {
        "success": float(ok.mean()),
        "successes": int(ok.sum()),
        "num_trials": len(trials),
        "e_mpboe": float(np.mean([t["e_mpboe"] for t in trials])),
        "smoothness": float(np.mean([t["smoothness"] for t in trials])),
        "mean_tracked_s": float(np.mean([t["tracked_s"] for t in trials])),
        "clip_frames": int(steps + 1),
        "clip_s": float(steps * dt),
        "recovered": len(rec) if cfg.continue_after_failure else None,
        "mean_recovery_s": float(np.mean(rec)) if rec else None,
        "contact_phase": phase,
        "body_pos_error_m": body_err,
        "trials": trials,
        "config": asdict(cfg),
        "definitions": dict(TRACKING_DEFINITIONS),
    }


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
        steps = _evaluated_steps(cfg, env.ref.num_frames)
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


def format_table(rows: list[tuple[str, dict[str, Any]]], budget: str) -> str:
    """Markdown table of evaluation results (one row per policy)."""
    lines = [f"Evaluation ({budget}; measured by kfa, not the paper's numbers)", "",
             "| policy | E_mpboe (1e-2 rad) | Succ. | Smooth | tracked (s) | clip (s) | Contact | Recov. | median / p95 time (s) |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for name, m in rows:
        rec = m.get("recovery")
        if rec:
            fmt = lambda v: "–" if v is None else f"{v:.2f}"  # noqa: E731
            rec_cols = f"{rec['recovered']}/{rec['num_trials']} | {fmt(rec['median_time_s'])} / {fmt(rec['p95_time_s'])}"
        else:
            rec_cols = "– | –"
        contact = m.get("contact_phase")
        contact_col = "–" if not contact else f"{contact['overall']:.2f}"
        lines.append(f"| {name} | {m['e_mpboe']:.2f} | {m['successes']}/{m['num_trials']} | {m['smoothness']:.3f} "
                     f"| {m['mean_tracked_s']:.2f} | {m['clip_s']:.2f} | {contact_col} | {rec_cols} |")
    for name, m in rows:
        contact, err = m.get("contact_phase"), m.get("body_pos_error_m")
        if contact:
            feet = ", ".join(f"{f} {v:.2f} (robot in contact {contact['robot_contact_share'][f]:.2f}, reference "
                             f"{contact['reference_contact_share'][f]:.2f})" for f, v in contact["per_foot"].items())
            lines += ["", f"Contact-phase agreement of {name}: {contact['overall']:.2f} overall; {feet}."]
        if err and err.get("frames"):
            qs = " / ".join(f"p{round(100 * q)}" for q in err["quantiles"])
            worst = sorted(err["bodies"].items(), key=lambda kv: -kv[1][-1])[:3]
            lines += ["", f"Body position error of {name} ({qs}, m): all bodies "
                          + " / ".join(f"{v:.3f}" for v in err["all_bodies"]) + "; worst: "
                          + "; ".join(f"{b} " + " / ".join(f"{v:.3f}" for v in q) for b, q in worst) + "."]
    recs = [(name, m["recovery"]) for name, m in rows if m.get("recovery")]
    for name, rec in recs:
        lines += ["", f"Recovery trials of {name} (held-out GRSI states; limit {rec['time_limit_s']:.0f} s, "
                      f"hold {rec['hold_s']:.2f} s):", "",
                  "| trial | source | start torso height (m) | recovered | time (s) | stood up | time (s) "
                  "| final shoulder gap (m) |",
                  "| --- | --- | --- | --- | --- | --- | --- | --- |"]
        for t in rec["trials"]:
            time = "–" if t["time_s"] is None else f"{t['time_s']:.2f}"
            stood = "–" if t["stood_s"] is None else f"{t['stood_s']:.2f}"
            lines.append(f"| {t['trial']} | {'recombined' if t['source'] else 'drop'} | {t['start_torso_height_m']:.2f} "
                         f"| {'yes' if t['recovered'] else 'no'} | {time} | {'yes' if t['stood'] else 'no'} | {stood} "
                         f"| {t['final_shoulder_gap_m']:.2f} |")
        lines.append(f"\nStood up: {rec['stood']}/{rec['num_trials']}; recovered (back to tracking): "
                     f"{rec['recovered']}/{rec['num_trials']}.")
    for name, m in rows:
        if m.get("push"):
            lines += format_push(name, m["push"])
    return "\n".join(lines) + "\n"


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
