"""``python -m kfa.eval TARGET [key=value ...] [--out DIR]``: evaluate a trained policy again,
without training, with any ``eval.*`` or ``motion.*`` override (another clip, more trials, ...).

TARGET is a run folder (its newest checkpoint and its ``resolved_config.yaml``), a checkpoint file
inside a run folder (``<run>/train/model_<it>.pt``), or an ONNX policy (``algo=onnx_policy``:
kfa's own exports and holosoma's). The results go to a new folder, by default beside the run
(``<run>_eval_<time>``; for an ONNX file ``outputs/eval/<name>_<time>`` under the working
directory), laid out like a run folder's evaluation part plus ``evaluation_of`` in ``metrics.json``.
The training results are never touched; an existing ``--out`` is refused. Trackers are off.

``--reward-report kfa_authors_969,kfa_paper`` adds ``reward_report.md`` and ``.json``: each reward
term's mean contribution per second under those reward sets (``run``: the run's own), separately
for the tracking trials and the recovery trials' get-up (kfa.evaluation.rewards).

``--push-sweep 0,0.5,1,1.5,2`` runs the push trials (``eval.push``) at those magnitudes (m/s) and
writes ``push_sweep.png`` (success and recovery share per magnitude) and ``push_sweep.json`` beside
``metrics.json``.
"""

from __future__ import annotations

import argparse
import datetime
import json
import logging
import os
import sys
from dataclasses import asdict
from importlib.resources import files
from pathlib import Path
from typing import Any

import yaml
from hydra import compose, initialize_config_module
from hydra.errors import HydraException
from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import OmegaConfBaseException

from kfa.cli import run_cli
from kfa.errors import ConfigError, KfaError
from kfa.evaluation.config import PushEvalConfig, evaluated_steps
from kfa.evaluation.push import plot_push, push_steps
from kfa.files import atomic_write, write_json
from kfa.launch.compose_errors import explain
from kfa.launch.resolvers import register_resolvers
from kfa.launch.schema import register_schema, validate_config
from kfa.training.checkpoints import find_checkpoint

PROG = "kfa.eval"


def _stamp() -> str:
    return datetime.datetime.now().strftime("%Y%m%d-%H%M%S")


def run_folder_of(checkpoint: Path) -> Path:
    """The run folder that holds ``checkpoint`` (``<run>/train/model_<it>.pt`` or ``<run>/model_<it>.pt``)."""
    for d in (checkpoint.parent, checkpoint.parent.parent):
        if (d / "resolved_config.yaml").is_file():
            return d
    raise ConfigError(f"{checkpoint}: no resolved_config.yaml in its run folder ({checkpoint.parent} or "
                      f"{checkpoint.parent.parent}); pass the run folder of a kfa.run training")


def apply_overrides(cfg: DictConfig, overrides: list[str]) -> DictConfig:
    """``key=value`` (an existing key) or ``+key=value`` (a new one), values parsed as YAML."""
    for item in overrides:
        key, sep, text = item.partition("=")
        add = key.startswith("+")
        key = key.lstrip("+")
        if not sep or not key:
            raise ConfigError(f"{item}: expected key=value (e.g. eval.num_trials=20 or motion.path=clip.npz)")
        try:
            value = yaml.safe_load(text) if text else None
        except yaml.YAMLError:
            value = text
        parent, _, leaf = key.rpartition(".")
        node = OmegaConf.select(cfg, parent) if parent else cfg
        if not isinstance(node, DictConfig) or (leaf not in node and not add):
            raise ConfigError(f"{key}: no such key in the run's resolved_config.yaml (to add one, write +{key}=...); "
                              f"config groups such as eval=NAME are not re-composed, set the keys themselves")
        OmegaConf.update(cfg, key, value, merge=True, force_add=add)
    return cfg


def compose_onnx(policy: Path, overrides: list[str]) -> DictConfig:
    """kfa's config with ``+experiment=eval_onnx_policy algo.path=<policy>`` (run name
    ``eval_onnx_policy``, the reference baked into the policy unless ``motion.path`` is given) and
    Hydra ``overrides``."""
    register_schema()
    register_resolvers()
    try:
        with initialize_config_module(version_base="1.3", config_module="kfa.conf"):
            cfg = compose("config", overrides=["+experiment=eval_onnx_policy", f"algo.path={policy}", *overrides])
    except (HydraException, OmegaConfBaseException) as exc:
        raise ConfigError(explain(exc, list(overrides), lambda node: [])) from None
    return cfg


def parse_push_sweep(text: str) -> list[float]:
    """``0,0.5,1`` → [0.0, 0.5, 1.0] (m/s, each >= 0)."""
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        values = []
    if not values or any(v < 0 or v != v for v in values):
        raise ConfigError(f"--push-sweep: expected comma-separated push magnitudes >= 0 (m/s), e.g. 0,0.5,1, got {text!r}")
    return values


def reward_sets(names: list[str], run_reward: DictConfig) -> dict[str, dict]:
    """{name: reward config} for ``names`` (``run``: the run's own ``reward``; others composed from
    ``conf/reward/``); one line for an unknown set, naming the known ones."""
    known = sorted(p.name[:-5] for p in files("kfa.conf").joinpath("reward").iterdir() if p.name.endswith(".yaml"))
    unknown = [n for n in names if n != "run" and n not in known]
    if unknown:
        raise ConfigError(f"--reward-report: unknown reward set {unknown[0]!r}; known: {['run', *known]}")
    out = {}
    register_schema()
    with initialize_config_module(version_base="1.3", config_module="kfa.conf"):
        for name in names:
            cfg = run_reward if name == "run" else compose("config", overrides=[f"reward={name}"]).reward
            out[name] = OmegaConf.to_container(cfg, resolve=True)
    return out


def parse_reward_sets(text: str) -> list[str]:
    """``kfa_paper,run`` → ['kfa_paper', 'run'] (distinct, non-empty)."""
    names = [v.strip() for v in text.split(",") if v.strip()]
    if not names or len(set(names)) != len(names):
        raise ConfigError(f"--reward-report: expected distinct comma-separated reward set names, e.g. "
                          f"kfa_authors_969,kfa_paper, got {text!r}")
    return names


def _with_push_defaults(cfg: DictConfig) -> DictConfig:
    """Run folders written before ``eval.push``, ``eval.domain_rand``, ``eval.clips`` and
    ``motion.tags``/``skip_bad`` existed get their defaults, so that overrides apply to them too."""

    if "eval" in cfg and isinstance(cfg.eval, DictConfig) and "clips" not in cfg.eval:
        OmegaConf.update(cfg, "eval.clips", "all", force_add=True)  # run folders from before motion libraries
    if "motion" in cfg and isinstance(cfg.motion, DictConfig):
        for key, value in (("tags", []), ("skip_bad", False)):
            if key not in cfg.motion:
                OmegaConf.update(cfg, f"motion.{key}", value, force_add=True)
    if "eval" in cfg and isinstance(cfg.eval, DictConfig):
        if "push" not in cfg.eval:
            OmegaConf.update(cfg, "eval.push", asdict(PushEvalConfig()), force_add=True)
        if "domain_rand" not in cfg.eval:
            OmegaConf.update(cfg, "eval.domain_rand", False, force_add=True)
    return cfg


def resolve_target(target: Path, overrides: list[str]) -> tuple[DictConfig, Path | None, Path | None, Path]:
    """(config, checkpoint or None, training run folder or None, default output folder)."""
    if not target.exists():
        raise ConfigError(f"{target}: no such run folder, checkpoint or ONNX policy")
    if target.is_file() and target.suffix == ".onnx":
        cfg = compose_onnx(target.resolve(), overrides)
        return cfg, None, None, Path("outputs") / "eval" / f"{target.stem}_{_stamp()}"
    if target.is_dir():
        run = target
        if not (run / "resolved_config.yaml").is_file():
            raise ConfigError(f"{target}: not a kfa run folder (no resolved_config.yaml); expected the folder of a "
                              f"python -m kfa.run training, a checkpoint in it, or an .onnx policy")
        checkpoint = None
    elif target.suffix == ".pt":
        run, checkpoint = run_folder_of(target), target
    else:
        raise ConfigError(f"{target}: expected a run folder, a checkpoint (.pt) or an ONNX policy (.onnx)")
    cfg = apply_overrides(_with_push_defaults(OmegaConf.load(run / "resolved_config.yaml")), overrides)
    if checkpoint is None:  # the newest one, if the run trained at all
        try:
            checkpoint = find_checkpoint(run)
        except ConfigError:
            checkpoint = None
    return cfg, checkpoint, run, run.parent / f"{run.name}_eval_{_stamp()}"


def evaluate_target(target: Path, overrides: list[str], out: Path | None = None,
                    progress: bool = False, push_sweep: list[float] | None = None,
                    reward_report: list[str] | None = None) -> tuple[dict[str, Any], Path]:
    """Evaluate ``target`` with ``overrides`` into ``out`` (default: see the module doc); returns
    the metrics and the output folder. ``push_sweep``: push magnitudes (m/s) for ``eval.push``,
    with ``push_sweep.png`` and ``push_sweep.json`` written. ``reward_report``: reward set names
    for ``reward_report.md``/``.json``."""
    import torch

    from kfa.launch.app import evaluate_and_write, prepare_run, write_run_header  # torch, rsl-rl: not for --help

    cfg, checkpoint, run, default_out = resolve_target(Path(target), overrides)
    if push_sweep is not None:
        OmegaConf.update(cfg, "eval.push.magnitudes", list(push_sweep), force_add=True)
    out = Path(out) if out is not None else default_out
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        raise ConfigError(f"--out {out}: exists; choose a new folder (kfa.eval never overwrites results)")
    OmegaConf.update(cfg, "resume", None, force_add=True)
    OmegaConf.update(cfg, "logger", {"name": "none"}, merge=False, force_add=True)
    budget = _budget_label(run)
    sets = None
    if reward_report is not None:
        sets = reward_sets(reward_report, cfg.reward)
    ctx, algo, heldout = prepare_run(validate_config(cfg), out, progress, budget)
    if push_sweep is not None:
        _check_push_times(ctx)
    if getattr(algo, "trains", True):
        if checkpoint is None:
            raise ConfigError(f"{target}: the run folder has no checkpoint (train/model_*.pt) to evaluate")
        loaded = algo.load_checkpoint(checkpoint)
    else:
        loaded = algo.train()  # evaluation-only algorithms: their summary (policy file, gains, reference)
    write_run_header(cfg, out)
    source = {"target": str(Path(target).resolve()), "training_run": str(run.resolve()) if run else None,
              "checkpoint": str(Path(checkpoint).resolve()) if checkpoint else None, "overrides": list(overrides)}
    torch.set_num_threads(int(cfg.compute.torch_threads))
    metrics = evaluate_and_write(ctx, algo, heldout, out, budget, loaded, extra={"evaluation_of": source},
                                 reward_sets=sets)
    if push_sweep is not None:
        write_push_sweep(metrics, out, f"{cfg.run_name}: {cfg.algo.name}")
    return metrics, out


def _check_push_times(ctx) -> None:
    """Every ``eval.push.times_s`` within the evaluated clip (one line before anything is written)."""
    eval_cfg = ctx.spec.eval
    env = ctx.make_env(num_envs=1, training=False)
    try:
        steps = evaluated_steps(eval_cfg, int(env.ref.clip_frames.min()))  # a library: its shortest clip
        _, skipped = push_steps(eval_cfg, env.dt, steps)
        if skipped:
            raise ConfigError(f"eval.push.times_s: {skipped} s not before the end of the evaluated clip "
                              f"({steps * env.dt:.2f} s from eval.start_frame)")
    finally:
        env.close()


def write_push_sweep(metrics: dict[str, Any], out: Path, title: str) -> None:
    """``push_sweep.json`` (per magnitude: success and recovery k/n, shares) and ``push_sweep.png``."""
    push = metrics["push"]
    summary = {k: push[k] for k in ("times_s", "directions_deg", "window_s", "clip_s", "per_magnitude", "definitions")}
    write_json(out / "push_sweep.json", summary)
    atomic_write(out / "push_sweep.png", lambda tmp: plot_push(push, tmp, title))


def _budget_label(run: Path | None) -> str:
    if run is None:
        return "evaluation only"
    try:
        label = json.loads((run / "metrics.json").read_text())["budget"]["label"]
    except (OSError, ValueError, KeyError, TypeError):
        label = "training budget unknown"
    return f"{label}, re-evaluated"


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n\n")[0].replace("``", ""),
                                epilog="Example: python -m kfa.eval outputs/kfa/2026-12-15_10-00-00 "
                                       "eval.num_trials=20 motion.path=clip.npz")
    p.add_argument("target", metavar="TARGET", help="run folder, checkpoint (.pt) or ONNX policy (.onnx)")
    p.add_argument("overrides", nargs="*", metavar="key=value", help="config overrides (eval.*, motion.*, ...)")
    p.add_argument("--out", type=Path, help="output folder (new); default beside the run")
    p.add_argument("--push-sweep", metavar="M1,M2,...",
                   help="push trials at these magnitudes (m/s, eval.push); writes push_sweep.png and push_sweep.json")
    p.add_argument("--reward-report", metavar="SET1,SET2,...",
                   help="per-term reward per second under these reward sets (conf/reward names, or 'run'); "
                        "writes reward_report.md and reward_report.json")
    p.set_defaults(func=_cmd)
    return p


def _cmd(a: argparse.Namespace) -> int:
    progress = sys.stderr.isatty() or os.environ.get("KFA_PROGRESS") == "1"
    sweep = parse_push_sweep(a.push_sweep) if a.push_sweep is not None else None
    sets = parse_reward_sets(a.reward_report) if a.reward_report is not None else None
    metrics, out = evaluate_target(a.target, a.overrides, a.out, progress, push_sweep=sweep, reward_report=sets)
    print(f"{PROG}: success {metrics['successes']}/{metrics['num_trials']}, E_mpboe {metrics['e_mpboe']:.2f}, "
          f"contact phase {metrics['contact_phase']['overall']:.2f}; results in {out}")
    if sets is not None:
        print(f"{PROG}: reward report under {', '.join(sets)}: {out / 'reward_report.md'}")
    if sweep is not None:
        curve = ", ".join(f"{r['magnitude_mps']:g} m/s {r['successes']}/{r['num_trials']} "
                          f"(recovered {r['recovered']}/{r['num_trials']})" for r in metrics["push"]["per_magnitude"])
        print(f"{PROG}: push sweep: {curve}; push_sweep.png in {out}")
    return 0


def main(argv: list[str] | None = None) -> int:
    return run_cli(build_parser, argv, PROG)


def cli() -> None:
    """``python -m kfa.eval``: kfa's records on stderr, one line and exit 2 for bad input."""
    handler = logging.StreamHandler()
    handler.setFormatter(logging.Formatter("[%(name)s] %(message)s"))
    logging.getLogger("kfa").addHandler(handler)  # kfa's own records only (not every library's INFO)
    logging.getLogger("kfa").setLevel(logging.INFO)
    try:
        sys.exit(main())
    except KfaError as exc:  # raised outside a command (argument parsing is argparse's)
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        sys.exit(2)
