"""rsl-rl ``LogWriter`` backends: a JSON-lines file (always) and Weights & Biases (``logger=wandb``), and the
writer that ``logger=`` selects."""

from __future__ import annotations

import importlib
import json
import os
import sys
import time
from pathlib import Path
from typing import Any

from omegaconf import OmegaConf
from rsl_rl.utils.log_writer import LogWriter

from kfa.errors import ConfigError
from kfa.training.checkpoints import find_checkpoint


class JsonlLogWriter(LogWriter):
    """Scalars to ``<log_dir>/metrics.jsonl``, one line per training iteration (or logged env
    step), with ``wall_time_s``: seconds since the writer was made. A row is written when the
    training loop says the iteration is logged (:meth:`flush_row`; kfa's loops call it), or at the
    latest when the next iteration's first scalar arrives, so a killed run keeps its last row."""

    def __init__(self, log_dir: str, **_: Any) -> None:
        self.path = Path(log_dir) / "metrics.jsonl"
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._row: dict[str, Any] = {}
        self._it: int | None = None
        self.latest: dict[str, float] = {}
        self._t0 = time.monotonic()

    def add_scalar(self, tag: str, scalar_value: float, global_step: int) -> None:
        if self._it is not None and global_step != self._it:
            self._flush()
        self._it = global_step
        self._row[tag] = float(scalar_value)

    def flush_row(self) -> None:
        """Write the current iteration's row now (every scalar of it has been added)."""
        self._flush()

    def _flush(self) -> None:
        if self._row:
            with open(self.path, "a") as f:
                f.write(json.dumps({"iteration": self._it, "wall_time_s": round(time.monotonic() - self._t0, 3),
                                    **self._row}) + "\n")
            self.latest = dict(self._row)
            self._row = {}

    def stop(self) -> None:
        self._flush()


class TensorboardLogWriter(JsonlLogWriter):
    """JSON lines plus TensorBoard event files in the same folder (``tensorboard --logdir <run>/train``)."""

    def __init__(self, log_dir: str, **_: Any) -> None:
        super().__init__(log_dir)
        from torch.utils.tensorboard import SummaryWriter

        self.tb = SummaryWriter(log_dir=log_dir, flush_secs=10)

    def add_scalar(self, tag: str, scalar_value: float, global_step: int) -> None:
        super().add_scalar(tag, scalar_value, global_step)
        self.tb.add_scalar(tag, float(scalar_value), int(global_step))

    def stop(self) -> None:
        super().stop()
        self.tb.close()


class WandbLogWriter(JsonlLogWriter):
    """JSON lines plus wandb. ``mode`` online | offline | disabled (default: ``WANDB_MODE``);
    the wandb folder goes inside the run folder; the run id is kept in ``wandb_id.txt`` so that a
    run resumed from that folder (``resume_from``) continues the same wandb run."""

    def __init__(self, log_dir: str, project: str = "kfa", entity: str | None = None, mode: str | None = None,
                 group: str | None = None, tags: list[str] | None = None, run_name: str | None = None,
                 config: dict | None = None, run_dir: str | None = None, resume_from: str | None = None,
                 **_: Any) -> None:
        super().__init__(log_dir)
        import wandb

        run_dir = Path(run_dir or log_dir)
        id_file = run_dir / "wandb_id.txt"
        old = Path(resume_from) / "wandb_id.txt" if resume_from else None
        run_id = old.read_text().strip() if old is not None and old.is_file() else None
        self.run = wandb.init(project=project, entity=entity, mode=mode or os.environ.get("WANDB_MODE", "offline"),
                              group=group, tags=list(tags or []), name=run_name, config=config, dir=str(run_dir),
                              id=run_id, resume="allow" if run_id else None)
        if getattr(self.run, "id", None):
            id_file.write_text(str(self.run.id))

    def add_scalar(self, tag: str, scalar_value: float, global_step: int) -> None:
        super().add_scalar(tag, scalar_value, global_step)
        self.run.log({tag: float(scalar_value)}, step=int(global_step))

    def save_model(self, model_path: str, it: int) -> None:
        """Checkpoints stay in the run folder; wandb only records their paths."""
        self.run.summary["last_checkpoint"] = model_path

    def stop(self) -> None:
        """The end of training: the run stays open for the evaluation (see :func:`finish_wandb`)."""
        super().stop()

    def abort(self) -> None:
        super().stop()
        self.run.finish(exit_code=1)


def finish_wandb(metrics: dict[str, Any], images: dict[str, Path]) -> None:
    """Log the evaluation (scalars under ``eval/`` in the summary, plots as images) to the wandb
    run training opened, then finish it. Nothing happens without an open run."""
    wandb = sys.modules.get("wandb")
    run = getattr(wandb, "run", None) if wandb is not None else None
    if run is None:
        return
    flat = {f"eval/{k}": v for k, v in metrics.items() if isinstance(v, (int, float)) and not isinstance(v, bool)}
    rec = metrics.get("recovery") or {}
    flat.update({f"eval/recovery_{k}": v for k, v in rec.items()
                 if isinstance(v, (int, float)) and not isinstance(v, bool)})
    run.summary.update(flat)
    logged = {f"eval/{name}": wandb.Image(str(p)) for name, p in images.items() if Path(p).is_file()}
    if logged:
        run.log(logged)
    run.finish()


def log_writer_cfg(ctx: Any) -> dict[str, Any]:
    """rsl-rl ``logger`` entry (a ``kfa.training.log_writers`` class and its arguments) for ``ctx.cfg.logger``."""
    lg = OmegaConf.to_container(ctx.cfg.logger, resolve=True)
    name = lg.pop("name")
    if name == "none":
        return {"class_name": "kfa.training.log_writers:JsonlLogWriter"}
    if name == "tensorboard":
        return {"class_name": "kfa.training.log_writers:TensorboardLogWriter"}
    if name == "wandb":
        resumed = find_checkpoint(Path(ctx.resume)).parent if ctx.resume is not None else None
        if resumed is not None and resumed.name == "train":
            resumed = resumed.parent
        return {"class_name": "kfa.training.log_writers:WandbLogWriter", "run_name": ctx.cfg.run_name,
                "run_dir": str(ctx.run_dir), "resume_from": str(resumed) if resumed else None,
                "config": OmegaConf.to_container(ctx.cfg, resolve=True), **lg}
    raise ConfigError(f"logger.name: unknown logger {name!r}; known: ['none', 'tensorboard', 'wandb']")


def make_log_writer(ctx: Any, log_dir: Path) -> Any:
    """The log writer instance itself (for kfa's own training loops)."""
    cfg = log_writer_cfg(ctx)
    module, cls = cfg.pop("class_name").split(":")
    return getattr(importlib.import_module(module), cls)(str(log_dir), **cfg)
