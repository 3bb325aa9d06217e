"""``python -m kfa.run +experiment=<name> [overrides]``: kfa's Hydra app (train, then evaluate)."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

from kfa.errors import KfaError
from kfa.run_dirs import record_for_job, remove_created
from kfa.schema import register_schema

register_schema()


@hydra.main(version_base="1.3", config_path="pkg://kfa.conf", config_name="config")
def main(cfg: DictConfig) -> None:
    from kfa.app import run_experiment

    hc = HydraConfig.get()
    run_dir = Path(hc.runtime.output_dir)
    budget = f"compute={hc.runtime.choices.get('compute', 'custom')}"
    try:
        run_experiment(cfg, run_dir, progress=sys.stderr.isatty() or os.environ.get("KFA_PROGRESS") == "1",
                       budget=budget)
    except KfaError as exc:
        if os.environ.get("HYDRA_FULL_ERROR") == "1":
            raise
        remove_created(run_dir, record_for_job(run_dir, hc))
        print(f"kfa: error: {exc}", file=sys.stderr)
        sys.exit(2)


if __name__ == "__main__":
    main()
