"""The console output of one sweep job, every line prefixed with the job's number.

Jobs of a parallel launcher (joblib) share the terminal; with ``[job 3] `` at the start of each
line, and each line written whole, their lines can be told apart. Files (``run.log``) are left
as they are."""

from __future__ import annotations

import contextlib
import logging
import re
import sys
import threading
from typing import Any, Iterator, TextIO

_LINE_END = re.compile(r"(?<=[\n\r])")  # split after each line end, keeping it


class PrefixedLines:
    """A text stream that writes ``prefix`` at the start of every line to ``stream`` and passes
    complete lines on together (a partial line waits for its end, or for :meth:`flush`)."""

    def __init__(self, stream: TextIO, prefix: str) -> None:
        self.stream = stream
        self.prefix = prefix
        self._pending: list[str] = []
        self._at_line_start = True
        self._lock = threading.Lock()

    def write(self, text: str) -> int:
        with self._lock:
            for piece in _LINE_END.split(text):
                if not piece:
                    continue
                if self._at_line_start:
                    self._pending.append(self.prefix)
                self._pending.append(piece)
                self._at_line_start = piece[-1] in "\n\r"
            if self._at_line_start:
                self._emit()
        return len(text)

    def flush(self) -> None:
        with self._lock:
            self._emit()

    def end_line(self) -> None:
        """Flush, ending a partial line (so that what follows starts a line of its own)."""
        with self._lock:
            if not self._at_line_start:
                self._pending.append("\n")
                self._at_line_start = True
            self._emit()

    def _emit(self) -> None:
        if self._pending:
            self.stream.write("".join(self._pending))
            self._pending.clear()
        self.stream.flush()

    def isatty(self) -> bool:
        return self.stream.isatty()

    def __getattr__(self, name: str) -> Any:  # encoding, fileno, ...: those of the wrapped stream
        if name == "stream":
            raise AttributeError(name)
        return getattr(self.stream, name)


def _console_handlers() -> list[logging.StreamHandler]:
    """Every logging handler that writes to a stream, not to a file."""
    loggers = [logging.getLogger(), *(lg for lg in logging.Logger.manager.loggerDict.values()
                                      if isinstance(lg, logging.Logger))]
    found: dict[int, logging.StreamHandler] = {}
    for lg in loggers:
        for h in lg.handlers:
            if isinstance(h, logging.StreamHandler) and not isinstance(h, logging.FileHandler):
                found[id(h)] = h
    return list(found.values())


@contextlib.contextmanager
def prefixed_output(prefix: str) -> Iterator[None]:
    """Within: what goes to ``sys.stdout`` or ``sys.stderr``, directly or through a logging
    handler that writes there, starts each line with ``prefix``. Everything is restored after."""
    out, err = sys.stdout, sys.stderr
    wrapped = {id(out): PrefixedLines(out, prefix), id(err): PrefixedLines(err, prefix)}
    swapped = [(h, h.stream) for h in _console_handlers() if id(h.stream) in wrapped]
    for h, stream in swapped:
        h.setStream(wrapped[id(stream)])
    sys.stdout, sys.stderr = wrapped[id(out)], wrapped[id(err)]
    try:
        yield
    finally:
        sys.stdout, sys.stderr = out, err
        for w in wrapped.values():
            w.end_line()
        for h, stream in swapped:
            h.setStream(stream)
