"""Checkpoints every training algorithm shares: finding them, warm starts (``algo.init_from``), resuming."""

from __future__ import annotations

import contextlib
import os
import shutil
from pathlib import Path
from typing import Any

from kfa.errors import ConfigError
from kfa.files import file_sha256
from kfa.motion.library import motion_digest

INIT_FROM = "algo.init_from"
# the config sections that shape the training envs: a resume restores the envs' state only where they match
ENV_SECTIONS = ("seed", "robot", "motion", "env", "reward", "termination", "observation", "sampler", "init_state",
                "recovery", "domain_rand", "assist", "clip_sampler")
MOTION_DIGEST = "motion.sha256"  # the record's content digest of motion.path: a moved file is the same motion



def find_checkpoint(path: Path) -> Path:
    """A checkpoint file, or the newest ``model_<it>.pt`` of a run folder (or its ``train/``)."""
    path = Path(path)
    if path.is_file():
        return path
    for d in (path / "train", path):
        ckpts = sorted(d.glob("model_*.pt"), key=lambda p: int(p.stem.split("_")[1])) if d.is_dir() else []
        if ckpts:
            return ckpts[-1]
    raise ConfigError(f"resume: no checkpoint file or run folder with model_*.pt at {path}")



def env_config_record(cfg: Any) -> dict[str, Any]:
    """The resolved :data:`ENV_SECTIONS` of a run config, ``compute.num_envs`` and the content digest
    of the motion (:data:`MOTION_DIGEST`), as plain values."""
    from omegaconf import OmegaConf

    out = {k: OmegaConf.to_container(cfg[k], resolve=True) if OmegaConf.is_config(cfg.get(k)) else cfg.get(k)
           for k in ENV_SECTIONS}
    out["compute.num_envs"] = cfg.compute.num_envs
    out[MOTION_DIGEST] = motion_digest((out.get("motion") or {}).get("path"))
    return out


def _by_content(record: dict[str, Any]) -> dict[str, Any]:
    """``record`` with ``motion.path`` replaced by the motion's content digest where it is known (a
    record written before kfa kept the digest: that of the file its path names now, if any)."""
    out = dict(record)
    motion = dict(out.get("motion") or {})
    digest = out.pop(MOTION_DIGEST, None) or motion_digest(motion.get("path"))
    if digest is not None:
        motion["path"] = f"sha256:{digest}"
    out["motion"] = motion
    return out


def env_config_changes(saved: dict[str, Any] | None, cfg: Any) -> list[str]:
    """The sections of :func:`env_config_record` in which ``cfg`` differs from a checkpoint's record
    (all of them when it has none). The motion compares by content: the same file under another path
    (a moved run folder or checkout) is no change."""
    now = _by_content(env_config_record(cfg))
    if saved is None:
        return sorted(now)
    saved = _by_content(saved)
    return sorted(k for k in set(now) | set(saved) if now.get(k) != saved.get(k))


def resolve_init_from(path: str | Path) -> tuple[Path, str]:
    """(file, kind) for ``algo.init_from``: kind ``onnx`` for a ``.onnx`` file, ``checkpoint`` for a
    ``.pt`` file or the newest ``model_<step>.pt`` of a run folder."""
    p = Path(str(path)).expanduser()
    if not p.exists():
        raise ConfigError(f"{INIT_FROM}: {p}: no such file or run folder (expected a kfa run folder, a checkpoint .pt "
                          f"or a holosoma FastSAC .onnx)")
    if p.is_dir():
        try:
            return find_checkpoint(p).resolve(), "checkpoint"
        except ConfigError:
            raise ConfigError(f"{INIT_FROM}: {p}: a folder without model_*.pt checkpoints (in it or in train/)") from None
    if p.suffix.lower() == ".onnx":
        return p.resolve(), "onnx"
    if p.suffix.lower() == ".pt":
        return p.resolve(), "checkpoint"
    raise ConfigError(f"{INIT_FROM}: {p}: expected a run folder, a checkpoint (.pt) or an ONNX policy (.onnx)")



def init_from_record(source: tuple[Path, str] | None, given: Any, **how: Any) -> dict[str, Any]:
    """``{"init_from": {path, sha256, kind, given, **how}}`` for provenance (empty without a warm start)."""
    if source is None:
        return {}
    file, kind = source
    return {"init_from": {"path": str(file), "sha256": file_sha256(file), "kind": kind,
                          "given": str(given), **how}}



def runner_from_checkpoint(algo: Any, path: Path, **env_kwargs: Any) -> tuple[Path, Any]:
    """(checkpoint, rsl-rl runner with it loaded) for an rsl-rl algorithm plugin (``build_runner``,
    ``_load``), built on a one-env training env without writing anything; a checkpoint that does
    not fit raises the plugin's one-line ConfigError."""
    ckpt = find_checkpoint(Path(path))
    env = algo.ctx.make_env(num_envs=1, training=True, **env_kwargs)
    try:
        with open(os.devnull, "w") as null, contextlib.redirect_stdout(null):
            runner = algo.build_runner(env, log_dir=None)
            algo._load(runner, ckpt)
    finally:
        env.close()
    return ckpt, runner



def keep_checkpoint(ckpt: Path, train_dir: Path) -> None:
    """Copy a resumed checkpoint into ``train_dir`` (a run with nothing left to train evaluates it)
    unless it is already there (resuming from the run's own folder)."""
    target = Path(train_dir) / Path(ckpt).name
    if not (target.exists() and target.resolve() == Path(ckpt).resolve()):
        shutil.copy2(ckpt, target)
