"""The wall-clock side of a training run: its budget (``algo.max_time_s``), checkpoints every so many
seconds (``algo.save_every_s``), the ETA of progress lines, and rsl-rl's ``learn`` loop with a stop hook."""

from __future__ import annotations

import os
import time
from typing import Any, Callable

from kfa.errors import ConfigError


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


class CheckpointClock:
    """Checkpoints by wall-clock (``algo.save_every_s``; ``None``: only the algorithm's step or
    iteration interval): :meth:`due` once ``every_s`` have passed since the start or the last
    :meth:`saved`, so a killed run loses at most that much training."""

    def __init__(self, every_s: float | None) -> None:
        if every_s is not None and every_s <= 0:
            raise ConfigError(f"algo.save_every_s: must be > 0 s or null, got {every_s}")
        self.every_s = every_s
        self.last = time.monotonic()

    def due(self) -> bool:
        return self.every_s is not None and time.monotonic() - self.last >= self.every_s

    def saved(self) -> None:
        self.last = time.monotonic()


def eta(done: int, todo: int, elapsed_s: float) -> str:
    """``"ETA 12 min"``: the time ``todo`` more units take at the mean rate of the ``done`` ones so far."""
    if done <= 0:
        return "ETA –"
    left = elapsed_s / done * max(0, todo)
    return f"ETA {left:.0f} s" if left < 120 else f"ETA {left / 60:.0f} min" if left < 7200 else f"ETA {left / 3600:.1f} h"


class _StopTraining(Exception):
    pass



def learn_within_budget(runner: Any, num_learning_iterations: int, init_at_random_ep_len: bool,
                        stop_after: Callable[[int], bool], checkpoints: CheckpointClock | None = None) -> int | None:
    """rsl-rl's own ``runner.learn`` (on- or off-policy) with one hook: after iteration ``it`` is
    logged, its metrics.jsonl row is written and ``stop_after(it)`` is asked; when true (and ``it`` is not the last), ``model_<it>.pt``
    is saved and the loop ends as a normal end (the log writer is stopped, not aborted). Returns
    the iteration it stopped after, or None when it ran to the end. With ``checkpoints``, a logged
    iteration also saves ``model_<it>.pt`` when the clock says one is due."""
    logger = runner.logger
    log_fn, abort_fn = logger.log, logger.abort_logging_writer
    stopped: dict[str, int | None] = {"it": None}

    def log_then_maybe_stop(**kwargs: Any) -> None:
        log_fn(**kwargs)
        getattr(logger.writer, "flush_row", lambda: None)()  # the row is complete: on disk before a kill
        it = kwargs["it"]
        stop = it + 1 < kwargs["total_it"] and stop_after(it)
        if checkpoints is not None and logger.writer is not None and not stop:  # a stop saves below
            if it % runner.cfg["save_interval"] == 0:  # rsl-rl saves this one right after the log
                checkpoints.saved()
            elif checkpoints.due():
                runner.save(os.path.join(logger.log_dir, f"model_{it}.pt"))
                checkpoints.saved()
        if stop:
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
