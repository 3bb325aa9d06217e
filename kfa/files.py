"""Generic file helpers: writing so that no half-written file is ever left (every kfa output goes
through here), and the SHA-256 that provenance records name a file by."""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Callable, Iterator


@contextmanager
def atomic_output(path: Path) -> Iterator[Path]:
    """``with atomic_output(path) as tmp:`` write ``tmp``; on leaving the block it is renamed onto
    ``path`` (parents created), so no half-written file is ever left; on any error the temporary
    file is removed and the error raised."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=path.suffix, dir=path.parent)
    os.close(fd)
    try:
        yield Path(tmp)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def atomic_write(path: Path, write: Callable[[Path], Any]) -> None:
    """Call ``write(tmp_path)`` inside :func:`atomic_output`."""
    with atomic_output(path) as tmp:
        write(tmp)


def write_json(path: Path, data: Any) -> None:
    """``data`` as indented JSON (with a final newline), atomically."""
    atomic_write(Path(path), lambda tmp: tmp.write_text(json.dumps(data, indent=2) + "\n"))


def file_sha256(path: Path) -> str:
    """SHA-256 (hex) of the file's bytes."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()
