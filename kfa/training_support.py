"""What every training algorithm plugin shares: finding checkpoints, the rsl-rl log writer that
``logger=`` selects, a wall-clock budget, and rsl-rl's ``learn`` loop with a stop hook."""

from __future__ import annotations

import os
import time
from pathlib import Path
from typing import Any, Callable

from kfa.errors import ConfigError

INIT_FROM = "algo.init_from"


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
    import hashlib

    file, kind = source
    return {"init_from": {"path": str(file), "sha256": hashlib.sha256(file.read_bytes()).hexdigest(), "kind": kind,
                          "given": str(given), **how}}


def runner_from_checkpoint(algo: Any, path: Path, **env_kwargs: Any) -> tuple[Path, Any]:
    """(checkpoint, rsl-rl runner with it loaded) for an rsl-rl algorithm plugin (``build_runner``,
    ``_load``), built on a one-env training env without writing anything; a checkpoint that does
    not fit raises the plugin's one-line ConfigError."""
    import contextlib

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
    import shutil

    target = Path(train_dir) / Path(ckpt).name
    if not (target.exists() and target.resolve() == Path(ckpt).resolve()):
        shutil.copy2(ckpt, target)


def log_writer_cfg(ctx: Any) -> dict[str, Any]:
    """rsl-rl ``logger`` entry (a ``kfa.log_writers`` class and its arguments) for ``ctx.cfg.logger``."""
    from omegaconf import OmegaConf

    lg = OmegaConf.to_container(ctx.cfg.logger, resolve=True)
    name = lg.pop("name")
    if name == "none":
        return {"class_name": "kfa.log_writers:JsonlLogWriter"}
    if name == "tensorboard":
        return {"class_name": "kfa.log_writers:TensorboardLogWriter"}
    if name == "wandb":
        resumed = find_checkpoint(Path(ctx.resume)).parent if ctx.resume is not None else None
        if resumed is not None and resumed.name == "train":
            resumed = resumed.parent
        return {"class_name": "kfa.log_writers:WandbLogWriter", "run_name": ctx.cfg.run_name,
                "run_dir": str(ctx.run_dir), "resume_from": str(resumed) if resumed else None,
                "config": OmegaConf.to_container(ctx.cfg, resolve=True), **lg}
    raise ConfigError(f"logger.name: unknown logger {name!r}; known: ['none', 'tensorboard', 'wandb']")


def make_log_writer(ctx: Any, log_dir: Path) -> Any:
    """The log writer instance itself (for kfa's own training loops)."""
    import importlib

    cfg = log_writer_cfg(ctx)
    module, cls = cfg.pop("class_name").split(":")
    return getattr(importlib.import_module(module), cls)(str(log_dir), **cfg)


class WallClock:
    """A wall-clock budget in seconds (``None``: unlimited), started at construction."""

    def __init__(self, limit_s: float | None) -> None:
        if limit_s is not None and limit_s <= 0:
            raise ConfigError(f"algo.max_time_s: must be > 0 s or null, got {limit_s}")
        self.limit_s = limit_s
        self.start = time.monotonic()

    @property
    def elapsed(self) -> float:
        return time.monotonic() - self.start

    @property
    def spent(self) -> bool:
        return self.limit_s is not None and self.elapsed >= self.limit_s


class _StopTraining(Exception):
    pass


def learn_within_budget(runner: Any, num_learning_iterations: int, init_at_random_ep_len: bool,
                        stop_after: Callable[[int], bool]) -> int | None:
    """rsl-rl's own ``runner.learn`` (on- or off-policy) with one hook: after iteration ``it`` is
    logged, its metrics.jsonl row is written and ``stop_after(it)`` is asked; when true (and ``it`` is not the last), ``model_<it>.pt``
    is saved and the loop ends as a normal end (the log writer is stopped, not aborted). Returns
    the iteration it stopped after, or None when it ran to the end."""
    logger = runner.logger
    log_fn, abort_fn = logger.log, logger.abort_logging_writer
    stopped: dict[str, int | None] = {"it": None}

    def log_then_maybe_stop(**kwargs: Any) -> None:
        log_fn(**kwargs)
        getattr(logger.writer, "flush_row", lambda: None)()  # the row is complete: on disk before a kill
        it = kwargs["it"]
        if it + 1 < kwargs["total_it"] and stop_after(it):
            if logger.writer is not None:
                runner.save(os.path.join(logger.log_dir, f"model_{it}.pt"))
            stopped["it"] = it
            raise _StopTraining

    def abort_or_stop() -> None:  # rsl-rl aborts the writer on any exception; a budget stop is a normal end
        (logger.stop_logging_writer if stopped["it"] is not None else abort_fn)()

    logger.log, logger.abort_logging_writer = log_then_maybe_stop, abort_or_stop
    try:
        runner.learn(num_learning_iterations=num_learning_iterations, init_at_random_ep_len=init_at_random_ep_len)
    except _StopTraining:
        pass
    finally:
        logger.log, logger.abort_logging_writer = log_fn, abort_fn
    return stopped["it"]
