"""One experiment, top to bottom: validate → seed → robot and motion → train → evaluate → write.

Run folder contents: ``.hydra/`` (Hydra: config, overrides), ``resolved_config.yaml``,
``provenance.json`` (git commit, package versions), ``train/`` (checkpoints ``model_<it>.pt``,
``metrics.jsonl``, rsl-rl's ``console.log`` and git diffs), ``policy.onnx`` (algorithms with
``onnx_module``; kfa.training.export), ``metrics.json``, ``eval_table.md``, ``eval_tracking.png`` and Hydra's job log.
"""

from __future__ import annotations

import hashlib
import logging
import random
import warnings
from dataclasses import asdict, replace
from pathlib import Path
from typing import Any

import numpy as np
import torch
from omegaconf import DictConfig, OmegaConf

from kfa.errors import ConfigError, KfaError
from kfa.evaluation.library import evaluate_library, recovery_start_frames
from kfa.evaluation.protocol import evaluate, format_table
from kfa.evaluation.recovery import check_recovery_seed, evaluate_recovery, heldout_states
from kfa.evaluation.render import render_side_by_side
from kfa.evaluation.rewards import RewardMeter, format_report
from kfa.evaluation.tracking import plot_tracking
from kfa.files import atomic_output, file_sha256, write_json
from kfa.grsi.store import states_sha256
from kfa.launch.context import RunContext
from kfa.launch.spec import RunSpec
from kfa.motion.default_motion import SHIPPED as DEFAULT_MOTION
from kfa.motion.io import resolve_motion_path
from kfa.motion.library import MotionLibrary, is_library_path, load_library
from kfa.motion.padding import pad_default_pose
from kfa.provenance import provenance
from kfa.robot import robot_from_config
from kfa.training.curves import plot_training
from kfa.training.export import export_policy
from kfa.training.sampler_plot import plot_sampler

log = logging.getLogger("kfa")


def seed_everything(seed: int) -> None:
    random.seed(seed)
    np.random.seed(seed)
    torch.manual_seed(seed)


def write_video(ctx: RunContext, path: Path, robot_qpos: np.ndarray, ref_qpos: np.ndarray) -> None:
    """GIF of evaluation trial 0 beside its reference; a machine without OpenGL only warns."""
    try:
        fps = 1.0 / (ctx.spec.env.physics_dt * ctx.spec.env.decimation)
        with atomic_output(path) as tmp:
            render_side_by_side(ctx.robot.model, robot_qpos, ref_qpos, tmp, fps=fps, max_frames=ctx.spec.eval.video_frames)
    except Exception as exc:  # rendering is a convenience: never lose the numbers over it
        warnings.warn(f"{path.name} not written: offscreen rendering failed ({type(exc).__name__}: {exc}); "
                      "set MUJOCO_GL=egl or osmesa, or eval.video=false", stacklevel=2)


def _file_record(path: str | Path) -> dict[str, Any]:
    p = Path(str(path)).expanduser().resolve()
    digest = file_sha256(p) if p.is_file() else None
    return {"path": str(p), "sha256": digest}


def motion_record(motion) -> dict[str, Any]:
    """The motion a run used: its file (path, SHA-256) when it came from one, else its source text
    (e.g. a reference recorded in a policy file) and the SHA-256 of its qpos array. A library: its
    folder or manifest, and each clip's name, weight, tags and record."""
    if isinstance(motion, MotionLibrary):
        return {"path": str(Path(motion.source).resolve()), "library": True, "skipped": list(motion.skipped),
                "clips": [{"name": n, "weight": w, "tags": t, **motion_record(m)}
                          for n, w, t, m in zip(motion.names, motion.weights, motion.tags, motion.clips)]}
    src = Path(str(motion.source))
    if src.is_file():
        return _file_record(src)
    return {"path": None, "source": str(motion.source),
            "sha256": hashlib.sha256(np.ascontiguousarray(motion.qpos(), dtype=np.float64).tobytes()).hexdigest()}


def input_files(spec: RunSpec, heldout_file: str | None, motion=None) -> dict[str, Any]:
    """Absolute paths and SHA-256 of the files a run read: motion (``motion``: the one it used,
    else ``motion.path``), policy, fallen states (training and held-out, each also by content)."""
    out: dict[str, Any] = {"motion": motion_record(motion) if motion is not None
                           else _file_record(resolve_motion_path(spec.motion.path or DEFAULT_MOTION))}
    if spec.cfg.algo.get("path"):
        out["policy"] = _file_record(spec.cfg.algo.path)
    fallen = spec.recovery.fallen
    path = getattr(fallen.params, "path", None) if fallen is not None else None
    if spec.recovery.p_reference < 1.0 and path:
        out["fallen_states"] = _states_record(path)
    if heldout_file is not None:
        out["heldout_states"] = _states_record(heldout_file)
    return out


def _states_record(path: str | Path) -> dict[str, Any]:
    """A GRSI state file's record, with ``arrays_sha256``: the digest of its states without the
    provenance it embeds: equal for two files holding the same states, whose ``sha256`` may differ."""
    record = _file_record(path)
    record["arrays_sha256"] = states_sha256(record["path"]) if record["sha256"] else None
    return record


def effective_budget(spec: RunSpec, algo: Any) -> dict[str, Any]:
    """The budget values that ran (an ``env.num_envs=4`` override wins over ``compute.num_envs``), with
    the algorithm's own (its ``budget_record()``: iterations, steps, batch and network sizes, ...)."""
    record = getattr(algo, "budget_record", None)
    return {"num_envs": spec.env.num_envs, "sim_threads": spec.env.num_threads,
            "torch_threads": spec.compute.torch_threads, "device": spec.compute.device,
            "eval_trials": spec.eval.num_trials, "eval_recovery_trials": spec.eval.recovery_trials,
            **(record() if record is not None else {})}


def write_reward_report(run_dir: Path, meters: dict[str, Any], title: str) -> None:
    """``reward_report.json`` and ``reward_report.md`` from the evaluation's reward meters."""
    report = {"sets": list(next(iter(meters.values())).managers), "windows": {w: m.result() for w, m in meters.items()}}
    write_json(run_dir / "reward_report.json", report)
    with atomic_output(run_dir / "reward_report.md") as tmp:
        tmp.write_text(format_report(report, title))


def write_training_curves(ctx: RunContext, run_dir: Path) -> None:
    """``train_curves.png`` from ``train/metrics.jsonl`` when the algorithm logged one."""
    jsonl = run_dir / "train" / "metrics.jsonl"
    if jsonl.is_file():
        with atomic_output(run_dir / "train_curves.png") as tmp:
            plot_training(jsonl, tmp, f"{ctx.cfg.run_name}: {ctx.cfg.algo.name} training")


def write_sampler_state(ctx: RunContext, run_dir: Path) -> None:
    """``sampler.json`` and ``sampler_weights.png``: the training sampler's final weights."""
    sampler = getattr(ctx.training_env, "sampler", None)
    if sampler is None or not sampler.has_snapshot:
        return
    snap = sampler.snapshot()
    write_json(run_dir / "sampler.json", snap)
    dt = ctx.spec.env.physics_dt * ctx.spec.env.decimation
    with atomic_output(run_dir / "sampler_weights.png") as tmp:
        plot_sampler(snap, tmp, dt, f"{ctx.cfg.run_name}: {snap['sampler']} sampler after training")


def write_policy_onnx(ctx: RunContext, algo: Any, run_dir: Path) -> Path | None:
    """``policy.onnx`` (kfa.training.export) when the algorithm offers ``onnx_module()``; a failed export
    only warns (never lose the trained run's evaluation over it)."""
    make = getattr(algo, "onnx_module", None)
    if make is None:
        return None
    env = ctx.make_env(num_envs=1, training=False)
    try:
        return export_policy(run_dir / "policy.onnx", make(), env, ctx.cfg, str(ctx.cfg.algo.name),
                             extra_metadata=algo_provenance(algo))
    except Exception as exc:
        why = str(exc) if isinstance(exc, KfaError) else f"{type(exc).__name__}: {' '.join(str(exc).split())[:300]}"
        warnings.warn(f"policy.onnx not written: {why}", stacklevel=2)
        return None
    finally:
        env.close()


def setup(spec: RunSpec, run_dir: Path, progress: bool = True) -> tuple[RunContext, Any]:
    """Everything of a checked run (``validate_config``) that can still fail on bad input, before
    any file is written: the robot, the motion, the algorithm, the terms' names, the seeds."""
    robot = robot_from_config(spec.robot)
    ctx = RunContext(spec=spec, robot=robot, motion=run_motion(spec, robot), run_dir=run_dir, progress=progress)
    algo = spec.algo.plugin.obj(spec.algo.params, ctx)  # may adjust ctx (e.g. a released policy's gains and motion)
    frames = probe_terms(ctx)
    if not 0 <= spec.eval.start_frame <= frames - 2:
        shortest = " (its shortest clip)" if ctx.library is not None else ""
        raise ConfigError(f"eval.start_frame: must be in [0, {frames - 2}] for {ctx.motion.source}{shortest} ({frames} "
                          f"frames), got {spec.eval.start_frame}")
    if ctx.library is not None:
        eval_clips(ctx)  # names and counts checked before anything runs
    check_recovery_seed(spec.eval, spec.recovery)
    check_resume = getattr(algo, "check_resume", None)
    if spec.resume is not None and check_resume is not None:
        check_resume(spec.resume)
    check_init_from = getattr(algo, "check_init_from", None)  # algorithms with algo.init_from (warm starts)
    if check_init_from is not None:
        check_init_from()
    return ctx, algo


def run_motion(spec: RunSpec, robot) -> Any:
    """The run's motion: one clip (a Motion), or a MotionLibrary of a folder or manifest
    (kfa.motion.library), each clip with the default-pose padding of ``motion.*_default_pose_s``."""
    library = load_library(spec.motion.path or DEFAULT_MOTION, robot, fmt=spec.motion.format,
                           tags=spec.motion.tags, skip_bad=spec.motion.skip_bad)
    before, after = spec.motion.prepend_default_pose_s, spec.motion.append_default_pose_s
    if before > 0 or after > 0:
        library.clips = [pad_default_pose(m, robot, before, after) for m in library.clips]
    return library if is_library_path(spec.motion.path or DEFAULT_MOTION) else library.clips[0]


def eval_clips(ctx: RunContext) -> list[int]:
    """The library clips evaluation scores (``eval.clips``: all, a number N of them drawn with the
    run's seed, or a list of names), in library order."""
    lib, chosen = ctx.library, ctx.spec.eval.clips
    if chosen == "all":
        return list(range(lib.num_clips))
    if isinstance(chosen, int):
        if chosen > lib.num_clips:
            raise ConfigError(f"eval.clips: {chosen} clips asked, {lib.source} has {lib.num_clips}")
        return sorted(np.random.default_rng(ctx.spec.seed).choice(lib.num_clips, size=chosen, replace=False).tolist())
    return sorted({lib.index(str(n), "eval.clips") for n in chosen})


def probe_terms(ctx: RunContext) -> int:
    """Build a one-environment env and take one step, so that every body and joint name in the
    reward, termination and observation terms is resolved (errors name the term) before any
    file is written. Returns the number of reference frames at the control rate (of the shortest
    clip of a library)."""
    env = ctx.make_env(num_envs=1, training=True, backend="mujoco")  # names resolve alike on every backend
    try:
        env.step(np.zeros((1, env.num_actions)))
        return int(env.ref.clip_frames.min())
    finally:
        env.close()


def prepare_run(spec: RunSpec, run_dir: Path, progress: bool, budget: str) -> tuple[RunContext, Any, Any]:
    """Build the context and algorithm of a checked run and load the held-out fallen states:
    nothing is written before all checks pass."""
    torch.set_num_threads(spec.compute.torch_threads)
    seed_everything(spec.seed)
    ctx, algo = setup(spec, run_dir, progress)
    heldout = heldout_states(ctx.robot, spec.eval, spec.recovery, progress) if spec.eval.recovery_trials > 0 else None
    if ctx.library is not None:
        ref = ctx.reference()
        log.info("motion library %s: %d clips, %d frames at %g fps (reference store %.1f MB%s); algorithm %s; %s",
                 ctx.library.source, ref.num_clips, ref.num_frames, 1.0 / (spec.env.physics_dt * spec.env.decimation),
                 ref.nbytes() / 2**20, f", {len(ctx.library.skipped)} skipped" if ctx.library.skipped else "",
                 spec.algo.plugin.name, budget)
    else:
        log.info("motion %s: %d frames at %g fps; algorithm %s; %s", ctx.motion.source, ctx.motion.num_frames,
                 ctx.motion.fps, spec.algo.plugin.name, budget)
    return ctx, algo, heldout


def write_run_header(cfg: DictConfig, run_dir: Path, algo: Any = None) -> None:
    """``resolved_config.yaml`` and ``provenance.json`` (with the algorithm's ``provenance_record()``,
    e.g. the file a warm start read)."""
    run_dir.mkdir(parents=True, exist_ok=True)
    with atomic_output(run_dir / "resolved_config.yaml") as tmp:
        OmegaConf.save(cfg, tmp, resolve=True)
    write_json(run_dir / "provenance.json", {**provenance(), **algo_provenance(algo)})


def assist_record(ctx: RunContext) -> dict[str, Any] | None:
    """What ``metrics.json`` keeps of the training assist (kfa.env.assist; None: trained without).
    Evaluation never applies it."""
    if ctx.spec.assist is None:
        return None
    env = ctx.training_env
    if env is not None and env.assist is not None:
        return {"name": ctx.spec.assist.plugin.name, **env.assist.record()}
    return {"name": ctx.spec.assist.plugin.name, **asdict(ctx.spec.assist.params), "in_evaluation": False}


def algo_provenance(algo: Any) -> dict[str, Any]:
    record = getattr(algo, "provenance_record", None)
    return record() if record is not None else {}


def run_experiment(spec: RunSpec, run_dir: Path, progress: bool = True, budget: str = "custom") -> dict[str, Any]:
    """Train and evaluate a checked run (``kfa.launch.schema.validate_config`` of a composed config);
    returns the metrics written to ``metrics.json``. ``budget`` labels the compute budget in the
    printed table (e.g. ``compute=cpu``)."""
    ctx, algo, heldout = prepare_run(spec, run_dir, progress, budget)
    write_run_header(ctx.cfg, run_dir, algo)
    train_summary = algo.train()
    ctx.finish_reward_scale()
    write_policy_onnx(ctx, algo, run_dir)
    write_sampler_state(ctx, run_dir)
    write_training_curves(ctx, run_dir)
    return evaluate_and_write(ctx, algo, heldout, run_dir, budget, train_summary)


def evaluate_and_write(ctx: RunContext, algo: Any, heldout: Any, run_dir: Path, budget: str,
                       summary: dict[str, Any], extra: dict[str, Any] | None = None,
                       reward_sets: dict[str, dict] | None = None) -> dict[str, Any]:
    """Tracking and recovery evaluation of ``algo.policy()``; writes ``metrics.json`` (with
    ``extra`` merged in), ``eval_table.md``, the plots and GIFs into ``run_dir``. ``reward_sets``
    ({name: reward config}) adds ``reward_report.md``/``.json`` (kfa.evaluation.rewards)."""
    cfg, spec, progress = ctx.cfg, ctx.spec, ctx.progress
    eval_cfg = spec.eval
    tracking_only = replace(spec.recovery, p_reference=1.0, fallen=None)
    dt = spec.env.physics_dt * spec.env.decimation
    meters = {}
    if reward_sets:
        meters["tracking"] = RewardMeter(reward_sets, eval_cfg.num_trials, dt)
        if heldout is not None:
            meters["recovery"] = RewardMeter(reward_sets, len(heldout[0]), dt)
    def tracking(clip: int | None) -> dict[str, Any]:
        return evaluate(lambda n, s: ctx.make_env(num_envs=n, training=False, init_scale=s, seed_offset=10_000,
                                                  recovery=tracking_only, clip=clip),
                        algo.policy(), eval_cfg, seed=int(cfg.seed), progress=progress,
                        on_step=meters["tracking"].add if meters else None)

    clips = eval_clips(ctx) if ctx.library is not None else None
    result = tracking(None) if clips is None else evaluate_library(tracking, clips, ctx.library.names)
    trace = result.pop("_pos_err_trace")
    trial0 = result.pop("_trial0_qpos"), result.pop("_trial0_ref_qpos")
    recovery_video = None
    if heldout is not None:
        qpos, source, states_file = heldout
        starts = None if clips is None else recovery_start_frames(ctx.reference().clip_start, clips, len(qpos),
                                                                   eval_cfg.start_frame)
        rec = evaluate_recovery(ctx.recovery_trial_env, algo.policy(), eval_cfg, qpos, source, progress=progress,
                                on_step=meters["recovery"].add if "recovery" in meters else None, t0=starts)
        recovery_video = rec.pop("_video_qpos"), rec.pop("_video_ref_qpos")
        rec["states_file"] = states_file
        result["recovery"] = rec
    metrics = {
        "run_name": str(cfg.run_name),
        "algorithm": str(cfg.algo.name),
        "motion": str(ctx.motion.source),
        "inputs": input_files(spec, heldout[2] if heldout is not None else None, ctx.motion),
        "seed": int(cfg.seed),
        "budget": {"label": budget, "ran": effective_budget(spec, algo), **summary},
        "assist": assist_record(ctx),
        **(extra or {}),
        **result,
    }
    write_json(run_dir / "metrics.json", metrics)
    table = format_table([(str(cfg.algo.name), metrics)], budget=budget)
    with atomic_output(run_dir / "eval_table.md") as tmp:
        tmp.write_text(table)
    if eval_cfg.plot:
        with atomic_output(run_dir / "eval_tracking.png") as tmp:
            plot_tracking({**result, "_pos_err_trace": trace}, tmp, dt, f"{cfg.run_name}: {cfg.algo.name}")
    if meters:
        write_reward_report(run_dir, meters, f"{cfg.run_name}: {cfg.algo.name} ({ctx.motion.source})")
    if eval_cfg.video:
        write_video(ctx, run_dir / "eval_trial0.gif", *trial0)
        if recovery_video is not None:
            write_video(ctx, run_dir / "eval_recovery.gif", *recovery_video)
    if spec.logger == "wandb":
        from kfa.training.log_writers import finish_wandb  # wandb and rsl-rl's writer base: seconds to import

        finish_wandb(metrics, {"tracking": run_dir / "eval_tracking.png", "training": run_dir / "train_curves.png",
                               "sampler": run_dir / "sampler_weights.png"})
    log.info("evaluation:\n%s", table)
    log.info("run folder: %s", run_dir)
    return metrics
