"""Evaluation over a motion library: the tracking protocol on each evaluated clip alone, then one
aggregate over every trial of every clip (the same keys as a single clip's result) with
``per_clip`` results beside it. Push trials, where configured, stay in each clip's result."""

from __future__ import annotations

from typing import Any, Callable

import numpy as np

from kfa.evaluation.tracking import pooled_trials

PER_CLIP_KEYS = ("success", "successes", "num_trials", "e_mpboe", "smoothness", "mean_tracked_s", "clip_s")


def per_clip_record(result: dict[str, Any]) -> dict[str, Any]:
    """What ``metrics.json`` keeps of one clip's tracking result."""
    out = {k: result[k] for k in PER_CLIP_KEYS}
    contact = result.get("contact_phase")
    out["contact_phase"] = None if not contact else float(contact["overall"])
    if result.get("push") is not None:
        out["push"] = result["push"]
    return out


def aggregate(results: dict[str, dict[str, Any]]) -> dict[str, Any]:
    """One tracking result over the clips' results ({clip name: result}): trials pooled (each
    with its clip), means over all trials, contact-phase shares averaged over the clips; the first
    clip's traces (plot, video) and config. ``clip_s`` is the mean evaluated clip length."""
    names = list(results)
    first = results[names[0]]
    trials = [{**t, "clip": name} for name, r in results.items() for t in r["trials"]]
    contacts = [r["contact_phase"] for r in results.values() if r.get("contact_phase")]
    out = {
        **pooled_trials(trials, first["recovered"] is not None),
        "clip_frames": int(sum(r["clip_frames"] for r in results.values())),
        "clip_s": float(np.mean([r["clip_s"] for r in results.values()])),
        "contact_phase": _mean_contact(contacts) if contacts else None,
        "body_pos_error_m": None,  # per body and clip: see each clip's run with eval.clips=[name]
        "clips": names,
        "per_clip": {name: per_clip_record(r) for name, r in results.items()},
        "trials": trials,
        "config": first["config"],
        "definitions": first["definitions"],
    }
    for k in ("_pos_err_trace", "_trial0_qpos", "_trial0_ref_qpos"):
        out[k] = first[k]
    return out


def _mean_contact(contacts: list[dict[str, Any]]) -> dict[str, Any]:
    """Contact-phase agreement averaged over clips (overall, per foot, and both contact shares)."""
    mean = lambda key: {f: float(np.mean([c[key][f] for c in contacts])) for f in contacts[0][key]}  # noqa: E731
    return {"overall": float(np.mean([c["overall"] for c in contacts])), "per_foot": mean("per_foot"),
            "robot_contact_share": mean("robot_contact_share"),
            "reference_contact_share": mean("reference_contact_share"), "averaged_over_clips": len(contacts)}


def evaluate_library(evaluate_clip: Callable[[int], dict[str, Any]], clips: list[int],
                     names: list[str]) -> dict[str, Any]:
    """``evaluate_clip(c)``: the tracking result of clip ``c``; the aggregate of ``clips``."""
    return aggregate({names[c]: evaluate_clip(c) for c in clips})


def recovery_start_frames(clip_start: np.ndarray, clips: list[int], n: int, start_frame: int) -> np.ndarray:
    """Global start frames of ``n`` recovery trials: trial i on clip ``clips[i mod len(clips)]``
    at its ``start_frame``."""
    chosen = np.asarray(clips, dtype=int)[np.arange(n) % len(clips)]
    return np.asarray(clip_start, dtype=int)[chosen] + int(start_frame)
