"""Progress of the rsl-rl runners (``rsl_ppo``, ``rsl_sac``) from the iteration just logged.

rsl-rl calls its ``iteration_callbacks`` before the logger has logged the iteration, when the
log writer's latest row is still the previous iteration's; a progress line made there names
iteration ``i`` and shows the values of ``i - 1``. This hook runs after the logger instead."""

from __future__ import annotations

from typing import Any, Callable

Report = Callable[[int, dict[str, float], dict[str, float]], None]


def after_each_logged_iteration(runner: Any, report: Report) -> Callable[[], None]:
    """Call ``report(it, row, losses)`` once ``runner``'s logger has logged iteration ``it``:
    ``row`` is that iteration's ``train/metrics.jsonl`` row (empty without a log writer),
    ``losses`` its loss dict. Returns the function that removes the hook."""
    logger = runner.logger
    log_fn = logger.log

    def log_then_report(**kwargs: Any) -> None:
        log_fn(**kwargs)
        writer = logger.writer
        getattr(writer, "flush_row", lambda: None)()  # the row is complete: it becomes ``latest``
        report(int(kwargs["it"]), dict(getattr(writer, "latest", None) or {}), dict(kwargs.get("loss_dict") or {}))

    logger.log = log_then_report
    return lambda: setattr(logger, "log", log_fn)
