"""Run kfa's commands (``python -m kfa.run …``) in a new process forked from a warm one.

A ``python -m kfa.run`` process spends 8–10 s importing torch, rsl-rl (tensordict, torch._dynamo),
matplotlib, onnx and Hydra before it does anything, and the suite starts about a hundred of them.
:func:`run_module` instead asks a *zygote* — one single-threaded Python process per test worker,
started on first use, that has imported those packages and nothing else — to ``fork()`` a child
that runs the module exactly as ``python -m`` would: ``runpy`` as ``__main__`` with the given
argv, working directory, environment and fresh stdout/stderr files, its exit status returned as
``subprocess.run`` would give it. Each command still runs in its own process; only the import
work is shared.

Extra ``PYTHONPATH`` entries (a plugin package beside the tests) go onto the child's ``sys.path``
where a fresh interpreter puts them, after the working directory. It falls back to a plain
``subprocess.run`` when a fork could not reproduce a fresh interpreter: an environment that changes
what is imported or how (other ``PYTHON*`` variables, ``MUJOCO_GL``, thread counts, …), a
``PYTHONPATH`` entry with Hydra plugins (Hydra scanned for those when the zygote imported it), or
``KFA_TEST_FRESH_PROCESS=1`` (which runs the whole suite the plain way, to compare).
"""

from __future__ import annotations

import atexit
import json
import os
import select
import signal
import subprocess
import sys
import tempfile
from pathlib import Path

PRELOAD = ("kfa", "numpy", "mujoco", "torch", "scipy.spatial.transform", "hydra", "omegaconf", "matplotlib.pyplot",
           "onnx", "onnxruntime", "tqdm", "kfa.launch.run", "kfa.launch.app", "kfa.launch.eval",
           "kfa.plugins.algorithm._rsl_base", "kfa.fastsac")
_IMPORT_TIME_ENV = ("PYTHON", "MUJOCO_GL", "DISPLAY", "OMP_", "MKL_", "CUDA", "LD_", "PYOPENGL", "MPLBACKEND")


def _import_time_env(env: dict[str, str], mujoco_gl: str | None) -> dict[str, str]:
    """The variables that a fresh interpreter reads while importing (``PYTHONPATH`` aside, see
    :func:`_extra_path`); ``MUJOCO_GL`` as it is after ``import kfa`` (which chooses EGL without a
    display) when ``env`` leaves it to kfa."""
    picked = {k: v for k, v in env.items() if k.startswith(_IMPORT_TIME_ENV) and k != "PYTHONPATH"}
    if "MUJOCO_GL" not in picked and mujoco_gl is not None:
        picked["MUJOCO_GL"] = mujoco_gl
    return picked


def _extra_path(env: dict[str, str], zygote_env: dict[str, str]) -> list[str] | None:
    """``env``'s ``PYTHONPATH`` entries beyond the zygote's, or None when a fork cannot honour them."""
    mine = [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p]
    base = [p for p in zygote_env.get("PYTHONPATH", "").split(os.pathsep) if p]
    if mine[len(mine) - len(base):] != base:
        return None
    extra = mine[:len(mine) - len(base)]
    return None if any((Path(p) / "hydra_plugins").exists() for p in extra) else extra


class _Zygote:
    """The warm process and its two pipes (requests in, pids and exit statuses out)."""

    def __init__(self) -> None:
        self.env = dict(os.environ)
        self.proc = subprocess.Popen([sys.executable, "-c", _ZYGOTE_MAIN, *PRELOAD], stdin=subprocess.PIPE,
                                     stdout=subprocess.PIPE, text=True, env=self.env, cwd=Path(__file__).parent)
        self._buf = b""  # replies read from the pipe but not yet consumed (a line at a time)
        ready = self._read(timeout=300)
        if ready.get("ready") is not True:
            raise RuntimeError(f"the warm test process did not start: {ready}")
        self.mujoco_gl = ready["mujoco_gl"]

    def alive(self) -> bool:
        return self.proc.poll() is None

    def _read(self, timeout: float | None) -> dict:
        """The next reply line, read from the pipe's file descriptor itself (a buffered reader could
        hold two replies while ``select`` waits for a third)."""
        fd = self.proc.stdout.fileno()
        while b"\n" not in self._buf:
            r, _, _ = select.select([fd], [], [], timeout)
            if not r:
                raise TimeoutError
            chunk = os.read(fd, 65536)
            if not chunk:
                raise RuntimeError("the warm test process exited")
            self._buf += chunk
        line, self._buf = self._buf.split(b"\n", 1)
        return json.loads(line)

    def run(self, module: str, args: list[str], cwd: Path, env: dict[str, str], extra_path: list[str],
            timeout: float) -> subprocess.CompletedProcess:
        with tempfile.TemporaryDirectory(prefix="kfa_warm_") as tmp:
            out, err = Path(tmp, "stdout"), Path(tmp, "stderr")
            request = {"module": module, "args": args, "cwd": str(cwd), "env": env, "path": extra_path,
                       "stdout": str(out), "stderr": str(err)}
            self.proc.stdin.write(json.dumps(request) + "\n")
            self.proc.stdin.flush()
            pid = self._read(timeout=60)["pid"]
            try:
                status = self._read(timeout=timeout)["returncode"]
            except TimeoutError:
                try:
                    os.killpg(pid, signal.SIGKILL)
                except ProcessLookupError:  # it ended just now
                    pass
                self._read(timeout=60)
                raise subprocess.TimeoutExpired([module, *args], timeout, out.read_text(), err.read_text()) from None
            return subprocess.CompletedProcess([sys.executable, "-m", module, *args], status, out.read_text(),
                                               err.read_text())

    def close(self) -> None:
        if self.alive():
            self.proc.stdin.close()
            self.proc.wait(timeout=30)


_zygote: _Zygote | None = None


def run_module(module: str, args: list, cwd: Path, timeout: float = 600, env: dict | None = None,
               ) -> subprocess.CompletedProcess:
    """``python -m module *args`` in ``cwd`` with ``os.environ`` updated by ``env``; returns what
    ``subprocess.run(..., capture_output=True, text=True)`` would (stdout, stderr, returncode)."""
    global _zygote
    args = [str(a) for a in args]
    full_env = {**os.environ, **(env or {})}
    if os.environ.get("KFA_TEST_FRESH_PROCESS") != "1":
        if _zygote is None or not _zygote.alive():
            _zygote = _Zygote()
            atexit.register(_zygote.close)
        gl = _zygote.mujoco_gl
        extra = _extra_path(full_env, _zygote.env)
        if extra is not None and _import_time_env(full_env, gl) == _import_time_env(_zygote.env, gl):
            return _zygote.run(module, args, Path(cwd), full_env, extra, timeout)
    return subprocess.run([sys.executable, "-m", module, *args], cwd=cwd, capture_output=True, text=True,
                          timeout=timeout, env=full_env)


# The zygote: import PRELOAD, then for each request line fork a child that runs the module as
# ``python -m`` would. Its own stdin/stdout carry the protocol; fds 0 and 1 are pointed elsewhere so
# that nothing an import prints reaches the pipe.
_ZYGOTE_MAIN = r"""
import importlib, json, os, sys
requests = os.fdopen(os.dup(0), "r")
replies = os.fdopen(os.dup(1), "w", buffering=1)
devnull = os.open(os.devnull, os.O_RDWR)
os.dup2(devnull, 0)
os.dup2(2, 1)
sys.path[0] = os.getcwd()  # like -c: the first entry is replaced per request by the child's cwd
for name in sys.argv[1:]:
    importlib.import_module(name)
base_path = list(sys.path[1:])
mujoco_gl = os.environ.get("MUJOCO_GL")
replies.write(json.dumps({"ready": True, "mujoco_gl": os.environ.get("MUJOCO_GL")}) + "\n")


def child(req):
    import atexit, runpy
    os.setsid()
    os.chdir(req["cwd"])
    os.environ.clear()
    os.environ.update(req["env"])
    if mujoco_gl is not None:
        os.environ.setdefault("MUJOCO_GL", mujoco_gl)  # what import kfa set here, and would set there
    for fd, path in ((1, req["stdout"]), (2, req["stderr"])):
        f = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        os.dup2(f, fd)
        os.close(f)
    sys.path[:] = [req["cwd"], *req["path"], *base_path]
    sys.argv = ["-m", *req["args"]]
    code = 0
    try:
        runpy.run_module(req["module"], run_name="__main__", alter_sys=True)
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
        if not isinstance(exc.code, (int, type(None))):
            print(exc.code, file=sys.stderr)
    except BaseException:
        import traceback
        traceback.print_exc()
        code = 1
    try:  # what interpreter shutdown does: join the threads (and their exit hooks), then atexit
        import threading
        threading._shutdown()
        atexit._run_exitfuncs()
    finally:
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)


for line in requests:
    req = json.loads(line)
    sys.stdout.flush()
    sys.stderr.flush()
    pid = os.fork()
    if pid == 0:
        requests.close()
        replies.close()
        child(req)
    replies.write(json.dumps({"pid": pid}) + "\n")
    _, status = os.waitpid(pid, 0)
    code = os.waitstatus_to_exitcode(status)
    replies.write(json.dumps({"returncode": code}) + "\n")
"""
