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
  :mod:`kfa.evaluation.contact`.
* Push trials (``eval.push``, off unless ``magnitudes`` is given): see :func:`kfa.evaluation.push.evaluate_push`.

Evaluation environments are never randomised (``domain_rand``) unless ``eval.domain_rand`` is true.
"""

from __future__ import annotations

from typing import Any, Callable

import numpy as np

from kfa.evaluation.config import EvalConfig, Policy
from kfa.evaluation.push import evaluate_push, format_push
from kfa.evaluation.tracking import evaluate_tracking


def evaluate(make_env: Callable[..., Any], policy: Policy, cfg: EvalConfig, seed: int = 0,
             progress: bool = True, on_step: Callable[[Any, np.ndarray], None] | None = None) -> dict[str, Any]:
    """Run ``cfg.num_trials`` trials in one batched env; ``make_env(num_envs, init_scale)`` builds it.
    With ``cfg.push.magnitudes``, the push trials too (``result["push"]``, :func:`evaluate_push`).
    ``on_step(state, counted)`` sees every tracking step with the (N,) trials still tracking."""
    result = evaluate_tracking(make_env, policy, cfg, progress, on_step)
    push = evaluate_push(make_env, policy, cfg, progress)
    if push is not None:
        result["push"] = push
    return result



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
        if m.get("per_clip"):
            lines += ["", f"Per clip of {name} ({len(m['per_clip'])} clips of the motion library; the row above pools "
                          "every trial):", "",
                      "| clip | E_mpboe (1e-2 rad) | Succ. | tracked (s) | clip (s) | Contact |",
                      "| --- | --- | --- | --- | --- | --- |"]
            for clip, c in m["per_clip"].items():
                contact = "–" if c["contact_phase"] is None else f"{c['contact_phase']:.2f}"
                lines.append(f"| {clip} | {c['e_mpboe']:.2f} | {c['successes']}/{c['num_trials']} "
                             f"| {c['mean_tracked_s']:.2f} | {c['clip_s']:.2f} | {contact} |")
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
                  "| smallest shoulder gap (m) | final shoulder gap (m) |",
                  "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
        for t in rec["trials"]:
            time = "–" if t["time_s"] is None else f"{t['time_s']:.2f}"
            stood = "–" if t["stood_s"] is None else f"{t['stood_s']:.2f}"
            lines.append(f"| {t['trial']} | {'recombined' if t['source'] else 'drop'} | {t['start_torso_height_m']:.2f} "
                         f"| {'yes' if t['recovered'] else 'no'} | {time} | {'yes' if t['stood'] else 'no'} | {stood} "
                         f"| {t['min_shoulder_gap_m']:.2f} | {t['final_shoulder_gap_m']:.2f} |")
        lines.append(f"\nStood up: {rec['stood']}/{rec['num_trials']}; recovered (back to tracking): "
                     f"{rec['recovered']}/{rec['num_trials']}.")
        lines.append(f"Shoulders within tau_h of the reference at some step: {rec['reached_tau_h']}/{rec['num_trials']}; "
                     f"median smallest shoulder gap {rec['median_min_shoulder_gap_m']:.2f} m.")
    for name, m in rows:
        if m.get("push"):
            lines += format_push(name, m["push"])
    return "\n".join(lines) + "\n"
