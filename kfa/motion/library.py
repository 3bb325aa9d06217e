"""A motion library: the clips one policy learns, from a single file, a folder or a manifest.

``motion.path`` may name
- a motion file (or a shipped motion's name): a library of one clip;
- a folder: every motion file below it (by suffix, sorted by relative path; hidden files and
  folders skipped), or, when the folder holds ``manifest.yaml``, the clips that manifest lists;
- a manifest (``.yaml``/``.yml``): ``clips:`` (or the file itself) is a list of entries
  ``{path: <file, relative to the manifest>, weight: <float > 0, default 1>, tags: [..], name: ..}``
  (an entry may also be just the path).

A clip's name is its manifest ``name``, else its path relative to the folder or manifest without
the suffix. ``tags`` keep the clips that carry any of the given tags. By default any bad clip (an
unreadable file, a wrong joint set, NaN, a missing manifest entry) stops the whole load with one
line naming it; ``skip_bad`` drops it with a warning instead.
"""

from __future__ import annotations

import hashlib
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable

import yaml

from kfa.errors import MotionFileError
from kfa.files import atomic_write, file_sha256
from kfa.motion.io import load_motion, resolve_motion_path
from kfa.motion.motion import Motion
from kfa.registry import REGISTRY

MANIFEST_NAME = "manifest.yaml"
MANIFEST_SUFFIXES = (".yaml", ".yml")


@dataclass
class ClipEntry:
    """One clip of a manifest or folder, before it is read."""

    path: Path
    name: str
    weight: float = 1.0
    tags: list[str] = field(default_factory=list)


@dataclass
class MotionLibrary:
    """Clips (each a :class:`Motion` in the robot's joint order) with names, weights and tags.
    ``source`` names the file, folder or manifest it came from; ``skipped`` lists the clips
    ``skip_bad`` dropped, each with its one-line reason."""

    snapshot = False  # fixed once built: not part of an env's resumable state (kfa.env.snapshot)

    clips: list[Motion]
    names: list[str]
    weights: list[float]
    tags: list[list[str]]
    source: str
    skipped: list[str] = field(default_factory=list)

    def __post_init__(self) -> None:
        if not self.clips:
            raise MotionFileError(f"{self.source}: the motion library has no clips")
        if not len(self.clips) == len(self.names) == len(self.weights) == len(self.tags):
            raise ValueError("MotionLibrary: clips, names, weights and tags differ in length")

    @classmethod
    def single(cls, motion: Motion, name: str | None = None) -> "MotionLibrary":
        """A library of one clip."""
        return cls([motion], [name or Path(str(motion.source)).stem], [1.0], [[]], str(motion.source))

    @property
    def num_clips(self) -> int:
        return len(self.clips)

    @property
    def is_single(self) -> bool:
        return len(self.clips) == 1

    def index(self, name: str, key: str = "eval.clips") -> int:
        """The index of the clip ``name``; an unknown name raises MotionFileError naming ``key``."""
        if name not in self.names:
            shown = self.names[:10] + (["..."] if len(self.names) > 10 else [])
            raise MotionFileError(f"{key}: no clip named {name!r} in {self.source}; clips: {shown}")
        return self.names.index(name)


def motion_suffixes() -> list[str]:
    """File suffixes the motion-format plugins read (lower case, with the dot)."""
    return sorted({s for n in REGISTRY.names("motion_format") for s in REGISTRY.get("motion_format", n).obj.suffixes})


def is_library_path(path: str | Path) -> bool:
    """True when ``path`` names a folder or a manifest rather than one motion file."""
    p = resolve_motion_path(path)
    return p.is_dir() or p.suffix.lower() in MANIFEST_SUFFIXES


def folder_entries(folder: Path) -> list[ClipEntry]:
    """The clips of a folder: its manifest's when it has one, else every motion file below it."""
    if (folder / MANIFEST_NAME).is_file():
        return manifest_entries(folder / MANIFEST_NAME)
    suffixes = set(motion_suffixes())
    files = sorted(p for p in folder.rglob("*") if p.is_file() and p.suffix.lower() in suffixes
                   and not any(part.startswith(".") for part in p.relative_to(folder).parts))
    if not files:
        raise MotionFileError(f"{folder}: no motion files in this folder (looked for {sorted(suffixes)} below it, "
                              f"or a {MANIFEST_NAME})")
    return [ClipEntry(p, p.relative_to(folder).with_suffix("").as_posix()) for p in files]


def manifest_entries(manifest: Path) -> list[ClipEntry]:
    """The clips a manifest lists (module doc), paths resolved against the manifest's folder."""
    if not manifest.is_file():
        raise MotionFileError(f"{manifest}: manifest not found")
    try:
        doc = yaml.safe_load(manifest.read_text())
    except yaml.YAMLError as exc:
        raise MotionFileError(f"{manifest}: not a readable YAML manifest ({' '.join(str(exc).split())[:200]})") from None
    items = doc.get("clips") if isinstance(doc, dict) else doc
    if not isinstance(items, list) or not items:
        raise MotionFileError(f"{manifest}: expected a non-empty list of clips (a top-level list, or under 'clips:')")
    entries, seen = [], set()
    for i, item in enumerate(items):
        where = f"{manifest}: clip {i}"
        item = {"path": item} if isinstance(item, str) else item
        if not isinstance(item, dict) or not isinstance(item.get("path"), str):
            raise MotionFileError(f"{where}: expected a path or {{path: ..., weight: ..., tags: [...]}}, got {item!r}")
        unknown = sorted(set(item) - {"path", "weight", "tags", "name"})
        if unknown:
            raise MotionFileError(f"{where}: unknown key(s) {unknown}; known: ['name', 'path', 'tags', 'weight']")
        weight = item.get("weight", 1.0)
        if isinstance(weight, bool) or not isinstance(weight, (int, float)) or not weight > 0:
            raise MotionFileError(f"{where} ({item['path']}): weight must be a number > 0, got {weight!r}")
        tags = item.get("tags", [])
        tags = [tags] if isinstance(tags, str) else tags
        if not isinstance(tags, list) or not all(isinstance(t, str) for t in tags):
            raise MotionFileError(f"{where} ({item['path']}): tags must be a list of strings, got {item.get('tags')!r}")
        path = Path(item["path"]).expanduser()
        path = path if path.is_absolute() else manifest.parent / path
        name = str(item.get("name") or Path(item["path"]).with_suffix("").as_posix())
        if name in seen:
            raise MotionFileError(f"{where}: clip name {name!r} appears twice")
        seen.add(name)
        entries.append(ClipEntry(path, name, float(weight), list(tags)))
    return entries


def load_library(path: str | Path | None, robot, fmt: str = "auto", tags: Iterable[str] = (),
                 skip_bad: bool = False, default: str = "default") -> MotionLibrary:
    """Read the clips ``path`` names (module doc; None: the ``default`` shipped motion) in the
    robot's joint order. ``tags``: keep clips with any of them. ``skip_bad``: drop unreadable clips
    (warned once, listed in ``skipped``) instead of failing."""
    text = str(path) if path is not None else default
    tags = [str(t) for t in tags]
    if not is_library_path(text):
        if tags:
            raise MotionFileError(f"motion.tags: {tags} selects clips of a folder or manifest, but motion.path is one "
                                  f"file ({text})")
        return MotionLibrary.single(load_motion(text, robot, fmt=fmt))
    p = resolve_motion_path(text)
    if not p.exists():
        raise MotionFileError(f"{p}: motion folder or manifest not found")
    entries = folder_entries(p) if p.is_dir() else manifest_entries(p)
    if tags:
        entries = _select_tags(entries, tags, p)
    clips, kept, skipped = [], [], []
    for e in entries:
        try:
            if not e.path.is_file():
                raise MotionFileError(f"{p}: clip {e.name!r}: motion file {e.path} not found")
            clips.append(load_motion(e.path, robot, fmt=fmt))
            kept.append(e)
        except MotionFileError as exc:
            if not skip_bad:
                raise MotionFileError(f"{exc} (clip {e.name!r} of {p}; motion.skip_bad=true skips bad clips)") from None
            skipped.append(f"{e.name}: {exc}")
    if skipped:
        warnings.warn(f"{p}: skipped {len(skipped)} of {len(entries)} clip(s) (motion.skip_bad=true): "
                      + "; ".join(skipped[:3]) + (" ..." if len(skipped) > 3 else ""), stacklevel=2)
    if not clips:
        raise MotionFileError(f"{p}: no readable clip among {len(entries)}: " + "; ".join(skipped[:3]))
    return MotionLibrary(clips, [e.name for e in kept], [e.weight for e in kept], [e.tags for e in kept], str(p), skipped)


def motion_digest(path: str | Path | None, default: str = "default") -> str | None:
    """SHA-256 (hex) of what ``motion.path`` names, by content rather than by path string: a file's
    bytes; a folder's or manifest's clips (name, weight, tags and each file's bytes). None when it
    cannot be read (missing, or a library with a missing clip)."""
    p = resolve_motion_path(str(path) if path is not None else default)
    try:
        if not is_library_path(p):
            return file_sha256(p)
        h = hashlib.sha256()
        for e in folder_entries(p) if p.is_dir() else manifest_entries(p):
            h.update(repr((e.name, e.weight, e.tags)).encode())
            h.update(file_sha256(e.path).encode())
        return h.hexdigest()
    except (OSError, MotionFileError):
        return None


def _select_tags(entries: list[ClipEntry], tags: list[str], source: Path) -> list[ClipEntry]:
    chosen = [e for e in entries if set(e.tags) & set(tags)]
    if not chosen:
        known = sorted({t for e in entries for t in e.tags})
        raise MotionFileError(f"motion.tags: no clip of {source} carries any of {tags}; tags there: {known}")
    return chosen


def write_manifest(path: Path, entries: list[ClipEntry]) -> None:
    """Write a manifest listing ``entries`` (paths relative to the manifest's folder), atomically."""
    rows = []
    for e in entries:
        rel = Path(e.path)
        try:
            rel = rel.resolve().relative_to(path.parent.resolve())
        except ValueError:
            pass
        rows.append({"name": e.name, "path": rel.as_posix(), "weight": float(e.weight), "tags": list(e.tags)})
    atomic_write(path, lambda tmp: tmp.write_text(yaml.safe_dump({"clips": rows}, sort_keys=False)))


__all__ = ["ClipEntry", "MotionLibrary", "load_library", "is_library_path", "manifest_entries", "folder_entries",
           "write_manifest", "motion_suffixes", "motion_digest", "MANIFEST_NAME"]
