"""kfa's OmegaConf resolvers: ``${kfa_suffix:...}``, the run-folder suffix of conf/config.yaml."""

from __future__ import annotations

import hashlib
import re

from omegaconf import OmegaConf

MAX_SUFFIX = 160


def folder_suffix(overrides: str) -> str:
    """``_<overrides>`` for a run folder name (empty without overrides): only letters, digits and
    ``._=+-`` (braces, commas, quotes, slashes become ``-``), at most MAX_SUFFIX characters (longer
    ones end in a hash of the whole)."""
    if not overrides:
        return ""
    slug = re.sub(r"[^A-Za-z0-9._=+-]+", "-", overrides).strip("-")
    if len(slug) > MAX_SUFFIX:
        slug = f"{slug[:MAX_SUFFIX - 9]}-{hashlib.sha1(overrides.encode()).hexdigest()[:8]}"
    return f"_{slug}"


def register_resolvers() -> None:
    """``${kfa_suffix:${hydra.job.override_dirname}}`` in conf/config.yaml's folder names."""
    if not OmegaConf.has_resolver("kfa_suffix"):
        OmegaConf.register_new_resolver("kfa_suffix", lambda s: folder_suffix(str(s)))
