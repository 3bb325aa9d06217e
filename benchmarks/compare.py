"""Wall time of ``python -m kfa.compare`` over 100 run folders, against its 5 s target.

Builds ``--runs`` run folders in a temporary directory from real ones: the ``metrics.json``,
``resolved_config.yaml`` and ``provenance.json`` of every finished run below ``--source``
(default ``outputs/ablation/default``), copied round-robin with a new seed (config and metrics
alike) and perturbed metrics (E_mpboe, Smooth, tracked seconds ×U(0.9, 1.1), successes redrawn).
Without such runs (a fresh clone) it uses ``experiments/ablation/default/*_metrics.json`` with
each row's config composed by Hydra. Then times the CLI end to end (interpreter start, reading,
grouping, compare.md/.csv/.png) ``--repeat`` times and prints the best and median wall time, the
ratio median / 5 s (target ≤ 1) and, as the baseline measured in the same run, the start-up alone
(``python -c "import kfa.compare.__main__"``).

    python benchmarks/compare.py [--runs 100] [--repeat 3] [--source outputs/ablation/default]
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

REPO = Path(__file__).resolve().parents[1]
TARGET_S = 5.0


def real_templates(source: Path) -> list[tuple[dict, dict, dict | None]]:
    """(metrics, resolved config, provenance) of every finished run folder below ``source``."""
    out = []
    for m in sorted(source.glob("**/metrics.json")):
        cfg = m.parent / "resolved_config.yaml"
        if cfg.is_file():
            prov = m.parent / "provenance.json"
            out.append((json.loads(m.read_text()), yaml.safe_load(cfg.read_text()),
                        json.loads(prov.read_text()) if prov.is_file() else None))
    return out


def composed_templates() -> list[tuple[dict, dict, dict | None]]:
    """The tracked ablation metrics with each experiment's config composed as ``kfa.run`` would."""
    from hydra import compose, initialize_config_module
    from omegaconf import OmegaConf

    from kfa.launch.schema import register_schema
    from kfa.provenance import provenance

    register_schema()
    prov, configs, out = provenance(), {}, []
    with initialize_config_module(version_base="1.3", config_module="kfa.conf"):
        for p in sorted((REPO / "experiments" / "ablation" / "default").glob("*_s[0-9]_metrics.json")):
            if p.name.startswith("diag_"):  # a diagnostic variant: not its row's config
                continue
            m = json.loads(p.read_text())
            if m["run_name"] not in configs:
                cfg = compose(config_name="config", overrides=[f"+experiment={m['run_name']}"])
                configs[m["run_name"]] = OmegaConf.to_container(cfg, resolve=True)
            out.append((m, configs[m["run_name"]], prov))
    return out


def build(root: Path, templates: list, runs: int, seed: int = 0) -> None:
    rng = np.random.default_rng(seed)
    for i in range(runs):
        metrics, config, prov = (json.loads(json.dumps(x)) for x in templates[i % len(templates)])
        s = 100 + i // len(templates)
        metrics["seed"] = config["seed"] = s
        for key in ("e_mpboe", "smoothness", "mean_tracked_s"):
            metrics[key] *= rng.uniform(0.9, 1.1)
        metrics["successes"] = int(rng.integers(0, metrics["num_trials"] + 1))
        metrics["success"] = metrics["successes"] / metrics["num_trials"]
        run = root / f"{config['run_name']}_{i % len(templates)}_s{s}"
        run.mkdir(parents=True)
        (run / "metrics.json").write_text(json.dumps(metrics, indent=2))
        (run / "resolved_config.yaml").write_text(yaml.safe_dump(config, sort_keys=False))
        if prov is not None:
            (run / "provenance.json").write_text(json.dumps(prov, indent=2))


def wall(cmd: list[str]) -> float:
    t = time.perf_counter()
    res = subprocess.run(cmd, capture_output=True, text=True)
    dt = time.perf_counter() - t
    if res.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed:\n{res.stderr}")
    return dt


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=100)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--source", type=Path, default=REPO / "outputs" / "ablation" / "default")
    a = ap.parse_args()
    templates = real_templates(a.source) if a.source.is_dir() else []
    origin = f"{len(templates)} real run folders below {a.source}"
    if not templates:
        templates, origin = composed_templates(), "experiments/ablation/default metrics + composed configs"
    with tempfile.TemporaryDirectory(prefix="kfa_compare_bench_") as tmp:
        root = Path(tmp) / "runs"
        build(root, templates, a.runs)
        cmd = [sys.executable, "-m", "kfa.compare", str(root), "--out", str(Path(tmp) / "out")]
        times = [wall(cmd) for _ in range(a.repeat)]
        startup = min(wall([sys.executable, "-c", "import kfa.compare.__main__"]) for _ in range(a.repeat))
        groups = sum(1 for _ in open(Path(tmp) / "out" / "compare.csv")) - 1
    med = statistics.median(times)
    print(f"kfa.compare over {a.runs} run folders ({origin}; {groups} groups): best {min(times):.2f} s, "
          f"median {med:.2f} s of {a.repeat}; ratio median / {TARGET_S:g} s target = {med / TARGET_S:.2f} "
          f"(target <= 1); start-up alone (interpreter + imports) {startup:.2f} s")


if __name__ == "__main__":
    main()
