"""``python -m kfa.plugins list [KIND]`` and ``python -m kfa.plugins show KIND NAME``: every
registered plugin, in-tree and external (``kfa.plugins`` entry points), with its source package,
parameters (type, default) and docstring."""

from __future__ import annotations

import argparse
import dataclasses
import inspect
import re
import sys
import typing

from kfa.errors import KfaError
from kfa.ranges import Range
from kfa.registry import KINDS, REGISTRY, Plugin, source_package


def summary(plugin: Plugin, width: int = 100) -> str:
    """First sentence of the plugin's own docstring (not one a class inherits) or its module's, at
    most ``width`` characters."""
    obj = plugin.obj
    own = obj.__dict__.get("__doc__") if isinstance(obj, type) else obj.__doc__
    doc = inspect.cleandoc(own) if own else inspect.getdoc(sys.modules.get(obj.__module__)) or ""
    text = " ".join(doc.strip().split("\n\n")[0].split())
    end = re.search(r"(?<!\.)\.(?!\.)\s", text)  # a sentence's full stop, not an ellipsis
    text = text[: end.start() + 1] if end else text
    return text if len(text) <= width else text[: width - 1] + "…"


def _type_name(t) -> str:
    return getattr(t, "__name__", None) if isinstance(t, type) else str(t).replace("typing.", "")


def parameters(plugin: Plugin) -> list[tuple[str, str, str]]:
    """(name, type, default) of every parameter of the plugin's dataclass."""
    if plugin.params is None:
        return []
    try:
        hints = typing.get_type_hints(plugin.params)
    except Exception:
        hints = {}
    out = []
    for f in dataclasses.fields(plugin.params):
        if f.default is not dataclasses.MISSING:
            default = repr(f.default)
        elif f.default_factory is not dataclasses.MISSING:
            default = repr(f.default_factory())
        else:
            default = "(required)"
        out.append((f.name, _type_name(hints.get(f.name, f.type)), default))
    return out


def cmd_list(kinds: list[str]) -> None:
    for kind in kinds:
        names = REGISTRY.names(kind)
        print(f"{kind} ({len(names)}):")
        width = max((len(n) for n in names), default=0)
        for name in names:
            p = REGISTRY.get(kind, name)
            print(f"  {name:<{width}}  [{source_package(p.obj)}]  {summary(p)}")


def cmd_show(kind: str, name: str) -> None:
    p = REGISTRY.get(kind, name, key=f"{kind} {name}")
    print(f"{kind} {name}  [{source_package(p.obj)}: {p.obj.__module__}]")
    doc = inspect.getdoc(sys.modules.get(p.obj.__module__)) or inspect.getdoc(p.obj) or ""
    if doc:
        print()
        print(doc)
    params = parameters(p)
    print()
    if not params:
        print("parameters: none")
        return
    print("parameters:")
    w1 = max(len(n) for n, _, _ in params)
    w2 = max(len(t) for _, t, _ in params)
    ranges = {f.name: f.metadata.get("range") for f in dataclasses.fields(p.params)}
    for n, t, d in params:
        rng = ranges.get(n)
        print(f"  {n:<{w1}}  {t:<{w2}}  default {d}" + (f"  range {rng}" if isinstance(rng, Range) else ""))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m kfa.plugins", description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    a = sub.add_parser("list", help="registered plugins, one line each")
    a.add_argument("kind", nargs="?", choices=KINDS)
    b = sub.add_parser("show", help="one plugin: source, docstring, parameters")
    b.add_argument("kind", choices=KINDS)
    b.add_argument("name")
    args = ap.parse_args(argv)
    try:
        if args.cmd == "list":
            cmd_list([args.kind] if args.kind else list(KINDS))
        else:
            cmd_show(args.kind, args.name)
    except KfaError as exc:
        print(f"kfa.plugins: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
