"""Where kfa's Hydra configs live: ``conf/`` in a checkout (``kfa/conf`` in an installed wheel), plus
the config packages of plugin packages.

A plugin package ships its YAML (reward sets, experiments, ...) in a package of its own, say
``my_plugins.conf``, and names it under the entry-point group ``kfa.configs``; kfa appends
``pkg://my_plugins.conf`` to Hydra's search path. That works in every install mode (wheel,
``pip install -e`` in setuptools' default or strict mode, ``--target`` + ``PYTHONPATH``), because
``pkg://`` reads through ``importlib.resources``. Hydra search-path plugins (a package under the
``hydra_plugins`` namespace) keep working too; the ones installed by setuptools' default editable
mode, which Hydra's plugin scan cannot list, are registered here by hand.
"""

from __future__ import annotations

import importlib
import importlib.metadata
import importlib.util
import inspect
import os
import pkgutil
import sys
from importlib import resources
from pathlib import Path

from hydra._internal.utils import create_config_search_path
from hydra.core.config_search_path import ConfigSearchPath
from hydra.core.plugins import Plugins
from hydra.plugins.search_path_plugin import SearchPathPlugin

CONFIG_ENTRY_POINT_GROUP = "kfa.configs"


def conf_dir() -> Path:
    return Path(str(resources.files("kfa.conf")))


def plugin_config_packages() -> list[tuple[str, str]]:
    """(distribution, package) of every ``kfa.configs`` entry point, in a stable order."""
    out = []
    for ep in importlib.metadata.entry_points(group=CONFIG_ENTRY_POINT_GROUP):
        dist = getattr(getattr(ep, "dist", None), "name", None) or ep.name
        out.append((str(dist), ep.value.strip()))
    return sorted(set(out))


class KfaPluginConfigs(SearchPathPlugin):
    """Appends ``pkg://<package>`` for every ``kfa.configs`` entry point (kfa registers it with Hydra)."""

    def manipulate_search_path(self, search_path: ConfigSearchPath) -> None:
        for dist, package in plugin_config_packages():
            search_path.append(provider=dist, path=f"pkg://{package}")


_REGISTERED = False


def register_config_sources() -> None:
    """Put plugin packages' configs on Hydra's search path (idempotent; call before composing)."""
    global _REGISTERED
    if _REGISTERED:
        return
    _REGISTERED = True
    plugins = Plugins.instance()
    known = set(plugins.discover(SearchPathPlugin))
    for cls in [KfaPluginConfigs, *hidden_search_path_plugins()]:
        if cls not in known:
            plugins.register(cls)


def _editable_hydra_plugin_dirs() -> tuple[dict[str, str], list[str]]:
    """Packages under ``hydra_plugins`` that an editable finder maps (name → folder), and the
    ``hydra_plugins`` path entries that are neither folders nor such a finder."""
    try:
        import hydra_plugins
    except ImportError:
        return {}, []
    mapped: dict[str, str] = {}
    opaque = []
    for entry in list(getattr(hydra_plugins, "__path__", [])):
        if os.path.isdir(entry):
            continue
        finder = pkgutil.get_importer(entry)
        mapping = getattr(sys.modules.get(getattr(finder, "__module__", ""), None), "MAPPING", None)
        if not isinstance(mapping, dict):
            opaque.append(str(entry))
            continue
        for name, folder in mapping.items():
            if name.startswith("hydra_plugins.") and name.count(".") == 1 and os.path.isdir(folder):
                mapped[name] = folder
    return mapped, opaque


def hidden_search_path_plugins() -> list[type]:
    """SearchPathPlugin classes of ``hydra_plugins.<x>`` packages that Hydra's own scan does not
    see (setuptools' default editable install puts them behind an import hook, not a folder)."""
    mapped, _ = _editable_hydra_plugin_dirs()
    out: list[type] = []
    for name, folder in sorted(mapped.items()):
        modules = [name] + [m.name for m in pkgutil.walk_packages([folder], prefix=f"{name}.")]
        for mod_name in modules:
            leaf = mod_name.rsplit(".", 1)[-1]
            if leaf.startswith("_") and not leaf.startswith("__"):  # Hydra's own rule for its scan
                continue
            try:
                mod = importlib.import_module(mod_name)
            except Exception as exc:
                print(f"kfa: warning: {mod_name} (a Hydra search-path plugin) failed to import: "
                      f"{type(exc).__name__}: {exc}", file=sys.stderr)
                continue
            for _, obj in inspect.getmembers(mod, inspect.isclass):
                if issubclass(obj, SearchPathPlugin) and obj is not SearchPathPlugin and obj.__module__ == mod_name:
                    out.append(obj)
    return out


def _yaml_files(root) -> bool:
    """Whether the importlib.resources folder ``root`` holds a ``.yaml`` file at any depth."""
    stack = [root]
    while stack:
        node = stack.pop()
        try:
            children = list(node.iterdir())
        except (OSError, NotADirectoryError):
            continue
        for child in children:
            if child.is_dir():
                stack.append(child)
            elif child.name.endswith((".yaml", ".yml")):
                return True
    return False


def pkg_source_problem(package: str, provider: str) -> str | None:
    """One line on why ``pkg://<package>`` (added by ``provider``) gives Hydra no configs, else None."""
    where = f"search path pkg://{package} (added by {provider})"
    try:
        spec = importlib.util.find_spec(package)
    except (ImportError, ValueError) as exc:
        spec, why = None, f"{type(exc).__name__}: {exc}"
    else:
        why = "no such package is installed"
    if spec is None:
        return f"{where}: package {package!r} cannot be imported ({why}); install it, or fix the name"
    if spec.submodule_search_locations is None:
        return f"{where}: {package!r} is a module, not a package folder of YAML files"
    if not _yaml_files(resources.files(package)):
        return (f"{where}: package {package!r} holds no YAML files; ship them as package data "
                f"([tool.setuptools.package-data] \"{package}\" = [\"**/*.yaml\"]) and reinstall")
    return None


def unloadable_search_path_plugins() -> list[str]:
    """Folders under the ``hydra_plugins`` namespace that hold Python files but no ``__init__.py``:
    Hydra silently skips the search-path plugins in them, so their YAML never shows up. Path
    entries that are not folders (editable installs) are skipped."""
    try:
        import hydra_plugins
    except ImportError:
        return []
    out = []
    for root in map(Path, getattr(hydra_plugins, "__path__", [])):
        if not root.is_dir():
            continue
        for sub in sorted(p for p in root.iterdir() if p.is_dir() and not p.name.startswith(("_", "."))):
            if any(sub.glob("*.py")) and not (sub / "__init__.py").is_file():
                out.append(str(sub))
    return out


def search_path_problems() -> list[str]:
    """One line per config source that cannot work: a search-path plugin folder Hydra skips, a
    ``pkg://`` entry whose package cannot be imported or holds no YAML, an editable install of a
    search-path plugin that kfa cannot read."""
    out = [f"{folder} has no __init__.py, so Hydra ignores the search-path plugin in it and its configs are not "
           "found; add an empty __init__.py" for folder in unloadable_search_path_plugins()]
    _, opaque = _editable_hydra_plugin_dirs()
    out += [f"hydra_plugins path entry {entry!r} is an editable install that neither Hydra nor kfa can scan; "
            f"name your config package under the entry-point group {CONFIG_ENTRY_POINT_GROUP!r} (CONTRIBUTING.md), "
            "or install with pip install -e . --config-settings editable_mode=strict" for entry in opaque]
    for provider, path in search_path_entries():
        if path.startswith("pkg://") and provider not in ("hydra", "main", "schema"):
            problem = pkg_source_problem(path[len("pkg://"):].strip("/").replace("/", "."), provider)
            if problem:
                out.append(problem)
    return out


def search_path_entries() -> list[tuple[str, str]]:
    """(provider, path) of Hydra's config search path for kfa's app, as ``--info searchpath`` shows it."""
    register_config_sources()
    search_path = create_config_search_path("pkg://kfa.conf")
    return [(e.provider, e.path) for e in search_path.get_path()]


def warn_search_path_problems() -> list[str]:
    """Print each of :func:`search_path_problems` as ``kfa: warning: ...``; returns them."""
    problems = search_path_problems()
    for line in problems:
        print(f"kfa: warning: {line}", file=sys.stderr)
    return problems
