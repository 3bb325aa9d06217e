"""Hydra's composition errors as kfa's one line, ``<key>: <problem>`` with a did-you-mean.

``python -m kfa.run`` composes the config once before Hydra's own main does (:func:`check_composition`),
so a misspelt key (``env.num_env=4``), an unknown group option (``algo=ppo2``), a value of the
wrong type (``env.num_envs=abc``) or an override that does not parse ends with
``kfa: error: ...``, exit status 2 and no run folder. ``HYDRA_FULL_ERROR=1`` shows Hydra's own
traceback instead.
"""

from __future__ import annotations

import difflib
import os
import re
import sys
from pathlib import Path
from typing import Any, Callable

from hydra._internal.hydra import Hydra
from hydra._internal.utils import create_automatic_config_search_path, get_args_parser
from hydra.core.config_search_path import SearchPathQuery
from hydra.core.global_hydra import GlobalHydra
from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.errors import MissingConfigException, OverrideParseException
from hydra.types import RunMode
from omegaconf import DictConfig, OmegaConf

CONFIG_PATH = "pkg://kfa.conf"
CONFIG_NAME = "config"
RUN_FILE = str(Path(__file__).with_name("run.py"))
TYPE_NAMES = {"Integer": "an integer", "Float": "a number", "Boolean": "true or false", "String": "a string"}


def suggest(name: str, known: list[str]) -> str | None:
    """The closest of ``known`` to ``name``: by spelling, else the one containing its letters
    (``ppo2`` → ``rsl_ppo``)."""
    close = difflib.get_close_matches(name, known, n=1, cutoff=0.6)
    if close:
        return close[0]
    core = re.sub(r"[\d_\-]+$", "", name).lower()
    holding = sorted((k for k in known if len(core) >= 3 and core in k.lower()), key=len)
    return holding[0] if holding else None


def _hint(name: str, known: list[str]) -> str:
    best = suggest(name, known)
    return f" (did you mean {best!r}?)" if best else ""


def _cause(exc: BaseException) -> BaseException | None:
    return exc.__cause__ or exc.__context__


def _first_line(text: str) -> str:
    return " ".join(str(text).strip().splitlines()[0].split()) if str(text).strip() else ""


def explain(exc: BaseException, overrides: list[str], keys_of: Callable[[str], list[str]]) -> str:
    """One line for a composition error ``exc`` of the command line ``overrides``; ``keys_of(node)``
    lists the keys of a config node (for spelling hints), or [] when it cannot tell."""
    text = str(exc)
    if isinstance(exc, MissingConfigException):
        m = re.search(r"Could not find '([^']+)/([^'/]+)'", text)
        options = sorted(getattr(exc, "options", None) or [])
        if m and options:
            group, name = m.group(1), m.group(2)
            return f"{group}: unknown option {name!r}{_hint(name, options)}; known: {options}"
        if m:
            return f"{m.group(1)}={m.group(2)}: no config {m.group(1)}/{m.group(2)}.yaml on the search path"
    if isinstance(exc, OverrideParseException):
        bad = _unparsable(overrides)
        detail = _first_line(str(_cause(exc) or exc))
        return f"{bad or ' '.join(overrides)}: not a valid override ({detail}); expected key=value, +key=value or ~key"
    cause = _cause(exc)
    full_key = getattr(cause, "full_key", None) if cause is not None else None
    msg = str(cause) if cause is not None else text
    if full_key:
        parent, _, leaf = str(full_key).rpartition(".")
        if re.search(r"Key '[^']+' (not in|is not in struct)", msg):
            known = [k for k in keys_of(parent) if k != leaf]
            hint, value = _hint(leaf, known), _override_value(overrides, str(full_key))
            add = (f"; to set a key the config does not list yet (a plugin parameter left at its default), "
                   f"write +{full_key}={value}") if value is not None and not hint else ""
            return f"{full_key}: no such key{hint}{add}"
        m = re.search(r"Value '(.*)' of type '\w+' could not be converted to (\w+)", msg)
        if m:
            return f"{full_key}: expected {TYPE_NAMES.get(m.group(2), m.group(2))}, got {m.group(1)!r}"
        if "does not support deletion" in msg:
            return f"{full_key}: a core key cannot be deleted; set a value instead"
        return f"{full_key}: {_first_line(msg)}"
    text = _first_line(text)
    extra = _first_line(msg) if cause is not None else ""
    return f"{text}: {extra}" if extra and extra not in text else (text or type(exc).__name__)


def _override_value(overrides: list[str], key: str) -> str | None:
    for o in overrides:
        k, sep, v = o.partition("=")
        if sep and k.lstrip("+~") == key:
            return v
    return None


def _unparsable(overrides: list[str]) -> str | None:
    parser = OverridesParser.create()
    for o in overrides:
        try:
            parser.parse_overrides([o])
        except Exception:
            return o
    return None


def make_hydra(args: Any) -> Any:
    """Hydra's own composer for kfa's app (``kfa/launch/run.py``'s config path and search path), from the
    parsed command line ``args`` (``--config-path``, ``--config-dir``)."""
    search_path = create_automatic_config_search_path(RUN_FILE, None, args.config_path or CONFIG_PATH)
    if args.config_dir is not None:
        conf_dir = os.path.abspath(args.config_dir)
        if not os.path.isdir(conf_dir):
            raise FileNotFoundError(conf_dir)
        search_path.prepend(provider="command-line", path=f"file://{conf_dir}", anchor=SearchPathQuery(provider="schema"))
    return Hydra.create_main_hydra2(task_name="run", config_search_path=search_path)


def node_keys(compose: Callable[[list[str]], Any], overrides: list[str]) -> Callable[[str], list[str]]:
    """``keys_of(node)`` for :func:`explain`: the node's keys in the config composed without the
    overrides that touch it (empty when even that fails)."""

    def keys_of(node: str) -> list[str]:
        rest = [o for o in overrides if not o.partition("=")[0].lstrip("+~").startswith(f"{node}." if node else "")]
        try:
            cfg = compose(rest)
        except Exception:
            return []
        sub = OmegaConf.select(cfg, node) if node else cfg
        return [str(k) for k in sub.keys()] if isinstance(sub, DictConfig) else []

    return keys_of


def check_composition(argv: list[str]) -> bool:
    """Compose the single run that ``argv`` asks for (sweeps are checked by kfa.launch.sweep's pre-flight);
    on a composition error print ``kfa: error: <key>: <problem>`` and exit 2. Returns True when it
    composed a single run (False: a sweep, ``--help`` and the like, or left to Hydra). The caller has
    registered kfa's schema, resolvers and config sources (``kfa.run`` does on import)."""
    if os.environ.get("HYDRA_FULL_ERROR") == "1":
        return False
    try:
        args = get_args_parser().parse_args(argv)
    except SystemExit:
        return False
    if args.help or args.hydra_help or args.shell_completion or args.multirun:
        return False
    overrides = list(args.overrides)
    config_name = args.config_name or CONFIG_NAME
    try:
        hydra = make_hydra(args)
    except Exception:
        return False
    try:
        def compose(ovr: list[str]) -> Any:
            return hydra.compose_config(config_name=config_name, overrides=ovr, run_mode=RunMode.RUN,
                                        with_log_configuration=False)

        try:
            cfg = compose(overrides)  # one composition; the mode only matters when it fails
        except Exception as exc:
            if hydra.get_mode(config_name=config_name, overrides=overrides) == RunMode.MULTIRUN:
                return False  # hydra.mode=MULTIRUN with sweep values: the pre-flight's to check
            line = explain(exc, overrides, node_keys(compose, overrides))
            print(f"kfa: error: {line}", file=sys.stderr)
            sys.exit(2)
        return OmegaConf.select(cfg, "hydra.mode") != RunMode.MULTIRUN
    finally:
        GlobalHydra.instance().clear()
