"""Find kfa run folders, read their records and group them by everything but the seed.

A run folder is a folder with ``resolved_config.yaml`` (``python -m kfa.run`` writes it before
training, ``metrics.json`` after evaluation). Folders are searched recursively below each given
path, so a run folder, a study folder of run folders and a Hydra multirun sweep folder
(``multirun.yaml`` beside ``<job num>[_<name>...]/``) all work; the search does not descend into a
run folder, hidden folders or symbolic links.

Grouping rule: two runs belong to one group when their resolved configs are equal after removing
:data:`PER_RUN_KEYS` (and any ``--ignore`` keys); ``resume`` counts only as set or not set. A key
that only one of two runs records does not separate them when they ran from different kfa commits
(kfa's config gained keys, e.g. ``algo.max_time_s``, between them; the report lists such keys),
except with ``strict``; at one commit, or when a commit is unknown, it does. Results that
``python -m kfa.eval`` wrote (``evaluation_of`` in ``metrics.json``) form groups of their own.
"""

from __future__ import annotations

import json
import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable

import yaml

from kfa.errors import KfaError, missing_file

RUN_FILE = "resolved_config.yaml"
METRICS_FILE = "metrics.json"
PROVENANCE_FILE = "provenance.json"
# Keys that differ between the seeds of one experiment or only say where results go:
# the seed itself, the run folder a run resumed from, logger destinations (wandb project, mode,
# group) and the switches for eval.plot / eval.video (pictures, not numbers). Hydra's own node
# (run and sweep dirs) is not in resolved_config.yaml; it is dropped too should it appear.
PER_RUN_KEYS = ("seed", "resume", "logger", "hydra", "eval.plot", "eval.video")
FLAG_KEYS = ("resume",)  # reduced to "set or not": a resumed run is a different experiment
_NUMBER = (int, float)
REQUIRED_METRICS: dict[str, tuple[type, ...]] = {
    "run_name": (str,), "seed": (int,), "budget": (dict,), "successes": (int,), "num_trials": (int,),
    "e_mpboe": _NUMBER, "smoothness": _NUMBER, "mean_tracked_s": _NUMBER,
}
EXPECTED = "expected a kfa run's metrics.json (written by python -m kfa.run)"


class CompareError(KfaError):
    """Bad input to ``kfa.compare``: a path, a file or a flag."""


@dataclass
class Run:
    """One run folder: its grouping key and, when it finished, its metrics and provenance."""

    path: Path
    run_name: str
    seed: int
    config: dict[str, Any]  # the resolved config as dotted leaves (see flatten)
    key: dict[str, Any]
    metrics: dict[str, Any] | None
    provenance: dict[str, Any] | None
    config_provenance: dict[str, Any] | None = None  # kfa.eval results: the training run's provenance


@dataclass
class Group:
    """Runs with equal grouping keys; ``missing`` holds those without ``metrics.json``."""

    run_name: str
    key: dict[str, Any]
    runs: list[Run] = field(default_factory=list)
    missing: list[Run] = field(default_factory=list)
    label: str = ""


@dataclass
class Collection:
    groups: list[Group]
    ignored: list[Path]  # metrics.json files outside any run folder


def _natural(name: str) -> list:
    return [int(t) if t.isdigit() else t for t in re.split(r"(\d+)", name)]


def find_run_folders(path: Path, ignored: list[Path]) -> list[Path]:
    """Run folders at or below ``path`` in natural name order (``2/`` before ``10/``)."""
    try:
        with os.scandir(path) as it:
            entries = sorted(it, key=lambda e: _natural(e.name))
    except OSError as exc:
        raise CompareError(f"{path}: cannot list ({type(exc).__name__}: {exc.strerror or exc})") from None
    names = {e.name for e in entries}
    if RUN_FILE in names:
        return [path]
    if METRICS_FILE in names:
        ignored.append(path / METRICS_FILE)
    found: list[Path] = []
    for e in entries:
        if not e.name.startswith(".") and e.is_dir(follow_symlinks=False):
            found += find_run_folders(Path(e.path), ignored)
    return found


def _read(path: Path) -> str:
    try:
        return path.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise CompareError(f"{path}: cannot read ({type(exc).__name__}: {exc})") from None


def _load_yaml(path: Path) -> dict[str, Any]:
    loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
    try:
        data = yaml.load(_read(path), Loader=loader)
    except yaml.YAMLError as exc:
        raise CompareError(f"{path}: not YAML ({' '.join(str(exc).split())}); expected a kfa run's "
                           f"resolved config") from None
    if not isinstance(data, dict) or not isinstance(data.get("run_name"), str):
        raise CompareError(f"{path}: no 'run_name'; expected a kfa run's resolved config (a mapping)")
    return data


def _load_json(path: Path, expected: str) -> dict[str, Any]:
    try:
        data = json.loads(_read(path))
    except json.JSONDecodeError as exc:
        raise CompareError(f"{path}: not JSON ({exc}); {expected}") from None
    if not isinstance(data, dict):
        raise CompareError(f"{path}: a JSON {type(data).__name__}, not an object; {expected}")
    return data


def check_metrics(path: Path, m: dict[str, Any]) -> None:
    """Raise when ``m`` lacks a key kfa.compare reads or holds a value of the wrong type."""
    absent = [k for k in REQUIRED_METRICS if k not in m]
    if absent:
        raise CompareError(f"{path}: missing key(s) {', '.join(repr(k) for k in absent)}; {EXPECTED}")
    for k, types in REQUIRED_METRICS.items():
        if not isinstance(m[k], types) or isinstance(m[k], bool):
            raise CompareError(f"{path}: {k!r} is {str(m[k])[:60]!r}; expected "
                               f"{' or '.join(t.__name__ for t in types)}")
    # (entry, its numbers, whether they may be null): contact_phase.overall is null without contacts
    for k, sub, nullable in (("recovery", ("recovered", "num_trials"), False), ("contact_phase", ("overall",), True)):
        v = m.get(k)
        if v is None:
            continue
        ok = _NUMBER + ((type(None),) if nullable else ())
        if not isinstance(v, dict) or any(s not in v or not isinstance(v[s], ok) for s in sub):
            raise CompareError(f"{path}: {k!r} is {str(v)[:60]}; expected null or an object with "
                               f"number{'s' if len(sub) > 1 else ''} {', '.join(repr(s) for s in sub)}")


def flatten(node: Any, prefix: str = "") -> dict[str, Any]:
    """Dotted leaf keys of a nested mapping; lists stay whole (JSON-encoded, hashable)."""
    if isinstance(node, dict) and node:
        out: dict[str, Any] = {}
        for k, v in node.items():
            out.update(flatten(v, f"{prefix}{k}."))
        return out
    if isinstance(node, (list, dict)):
        node = json.dumps(node, sort_keys=True)
    return {prefix[:-1]: node}


def _drops(key: str, prefixes: Iterable[str]) -> bool:
    return any(key == p or key.startswith(p + ".") for p in prefixes)


def grouping_key(flat: dict[str, Any], ignore: Iterable[str] = ()) -> dict[str, Any]:
    """The flattened resolved config without the per-run keys (see the module docstring)."""
    key = {k: v for k, v in flat.items() if not _drops(k, (*PER_RUN_KEYS, *ignore))}
    for k in FLAG_KEYS:
        key[k] = flat.get(k) is not None
    return key


def load_run(folder: Path, ignore: Iterable[str] = ()) -> Run:
    """Read one run folder; metrics and provenance are None when the file is absent."""
    config = _load_yaml(folder / RUN_FILE)
    seed = config.get("seed")
    metrics = provenance = None
    if (folder / METRICS_FILE).is_file():
        metrics = _load_json(folder / METRICS_FILE, EXPECTED)
        check_metrics(folder / METRICS_FILE, metrics)
        if (metrics["run_name"], metrics["seed"]) != (config["run_name"], seed):
            raise CompareError(f"{folder}: {METRICS_FILE} is run {metrics['run_name']!r} seed {metrics['seed']}, "
                               f"{RUN_FILE} run {config['run_name']!r} seed {seed}; expected the files of one run")
    if (folder / PROVENANCE_FILE).is_file():
        provenance = _load_json(folder / PROVENANCE_FILE, "expected a kfa run's provenance.json")
    flat = flatten(config)
    key = grouping_key(flat, ignore)
    source = (metrics or {}).get("evaluation_of") or {}
    key["re-evaluated"] = bool(source)  # kfa.eval output: its own group
    config_provenance = None
    trained = Path(source["training_run"]) / PROVENANCE_FILE if source.get("training_run") else None
    if trained is not None and trained.is_file():  # its config was composed by the training run's kfa
        config_provenance = _load_json(trained, "expected a kfa run's provenance.json")
    return Run(folder, config["run_name"], seed if isinstance(seed, int) else -1, flat, key, metrics, provenance,
               config_provenance)


def collect(paths: Iterable[str | Path], ignore: Iterable[str] = (), strict: bool = False) -> Collection:
    """Every run folder below ``paths``, grouped; bad input raises :class:`CompareError`."""
    ignore = tuple(ignore)
    folders: list[Path] = []
    ignored: list[Path] = []
    for p in map(Path, paths):
        if not p.exists():
            raise CompareError(missing_file(p, "run or sweep folder"))
        if not p.is_dir():
            raise CompareError(f"{p}: a file; expected a run folder (with {RUN_FILE}) or a folder of runs")
        found = find_run_folders(p, ignored)
        if not found:
            raise CompareError(f"{p}: no run folders below it; expected a kfa run folder (with {RUN_FILE}) "
                               f"or a folder of them (a study or multirun sweep folder)")
        folders += found
    unique = list(dict.fromkeys(f.resolve() for f in folders))  # one path given inside another
    runs = [load_run(f, ignore) for f in unique]
    for k in ignore:
        if not any(_drops(leaf, [k]) for r in runs for leaf in r.config):
            raise CompareError(f"--ignore {k}: no run has this config key; expected a dotted key of "
                               f"{RUN_FILE}, e.g. algo.path")
    return Collection(group_runs(runs, strict), ignored)


def commit(r: Run) -> str | None:
    """kfa's git commit the run recorded in provenance.json (None when unknown)."""
    return ((r.provenance or {}).get("kfa_git") or {}).get("commit")


def config_commit(r: Run) -> str | None:
    """The kfa commit that composed the run's config: the training run's for kfa.eval results."""
    source = r.config_provenance or r.provenance or {}
    return (source.get("kfa_git") or {}).get("commit")


def key_conflicts(a: Run, b: Run, strict: bool = False) -> tuple[list[str], list[str]]:
    """(keys both runs have with different values, keys only one of them has). Keys only one has
    are tolerated between runs of different known commits (kfa's config grew between them) unless
    ``strict``; then they are conflicts too."""
    diff = a.key.items() ^ b.key.items()
    keys = {k for k, _ in diff}
    conflicts = sorted(k for k in keys if k in a.key and k in b.key)
    only = sorted(keys.difference(conflicts))
    ca, cb = config_commit(a), config_commit(b)
    if only and (strict or None in (ca, cb) or ca == cb):
        return conflicts + only, []
    return conflicts, only


def group_runs(runs: list[Run], strict: bool = False) -> list[Group]:
    """Groups in order of their first run: a run joins the first group with whose every run it
    has no key conflict; labels are run names, disambiguated where needed."""
    groups: list[Group] = []
    for r in runs:
        for g in groups:
            if g.run_name == r.run_name and all(not key_conflicts(r, m, strict)[0] for m in (*g.runs, *g.missing)):
                break
        else:
            g = Group(r.run_name, r.key)
            groups.append(g)
        (g.runs if r.metrics is not None else g.missing).append(r)
    _label(groups)
    return groups


def schema_gaps(g: Group) -> list[str]:
    """Config keys that only some runs of ``g`` record (tolerated across commits, see key_conflicts)."""
    members = [*g.runs, *g.missing]
    common = set.intersection(*(set(m.key) for m in members)) if members else set()
    return sorted(set().union(*(m.key for m in members)) - common)


def _short(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, float) and math.isfinite(value):
        return f"{value:g}"
    text = str(value)
    if "/" in text and not text.startswith("["):
        text = text.rstrip("/").rsplit("/", 1)[-1]
    return text if len(text) <= 32 else text[:29] + "..."


def _label(groups: list[Group], shown: int = 2) -> None:
    """Label = run name. Of groups that share one, the one with the most runs (on a tie, the first)
    keeps it; each other one adds how its config differs from that one's: plugin names first
    (``algo=fast_sac``, its other ``algo.*`` keys left out), then ``motion.path``, values both have,
    and keys only one has (``~key``: this group lacks it; at most ``shown``)."""
    by_name: dict[str, list[Group]] = {}
    for g in groups:
        by_name.setdefault(g.run_name, []).append(g)
    for name, same in by_name.items():
        ref = max(same, key=lambda g: len(g.runs) + len(g.missing))  # max keeps the first on a tie
        for g in same:
            keys = {k for k in g.key.keys() | ref.key.keys() if g.key.get(k, ...) != ref.key.get(k, ...)}
            plugins = sorted(k[:-5] for k in keys if k.endswith(".name"))
            rest = sorted((k for k in keys if not k.endswith(".name") and not _drops(k, plugins)),
                          key=lambda k: (k != "motion.path", not (k in g.key and k in ref.key), k))
            items = [f"{p}={_short(g.key.get(p + '.name'))}" for p in plugins]
            items += [f"{k}={_short(g.key[k])}" if k in g.key else f"~{k}" for k in rest]
            more = f", +{len(items) - shown} more" if len(items) > shown else ""
            g.label = f"{name} [{', '.join(items[:shown])}{more}]" if g is not ref else name
    seen: dict[str, int] = {}
    for g in groups:  # groups that show the same values (a difference beyond `shown`): number them
        seen[g.label] = seen.get(g.label, 0) + 1
        if seen[g.label] > 1:
            g.label = f"{g.label} #{seen[g.label]}"
