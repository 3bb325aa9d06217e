"""Wall time of ``python -m kfa.plugins list``, split into importing every plugin and the rest.

Runs in one process, ``--repeat`` times on a fresh cache each: the plugin imports (once: every
in-tree kind and every ``kfa.plugins`` entry point), then the listing itself (source package and
summary of each plugin), with the number of ``importlib.metadata.packages_distributions()``
calls it made. Target: the listing ≤ 1 s, with one such call (each scans every installed
distribution). The end-to-end command, interpreter start included, is timed in a subprocess as
the reference measured in the same run.

    python benchmarks/plugins_list.py [--repeat 3]
"""

from __future__ import annotations

import argparse
import contextlib
import importlib.metadata
import io
import statistics
import subprocess
import sys
import time


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()

    import kfa.registry
    from kfa.plugins.__main__ import cmd_list

    t0 = time.perf_counter()
    count = sum(len(kfa.registry.REGISTRY.names(kind)) for kind in kfa.registry.KINDS)
    imports = time.perf_counter() - t0

    real = importlib.metadata.packages_distributions
    calls = []

    def counted():
        calls.append(1)
        return real()

    importlib.metadata.packages_distributions = counted
    times = []
    for _ in range(args.repeat):
        calls.clear()
        kfa.registry._distributions.clear()
        t0 = time.perf_counter()
        with contextlib.redirect_stdout(io.StringIO()):
            cmd_list(list(kfa.registry.KINDS))
        times.append(time.perf_counter() - t0)
    importlib.metadata.packages_distributions = real

    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "kfa.plugins", "list"], check=True, capture_output=True)
    whole = time.perf_counter() - t0
    listing = statistics.median(times)
    print(f"{count} plugins; importing them {imports:.2f} s (once)")
    print(f"listing: median {listing:.3f} s, best {min(times):.3f} s over {args.repeat}; "
          f"{len(calls)} packages_distributions() call(s); ratio median / 1 s = {listing:.2f} (target <= 1)")
    print(f"python -m kfa.plugins list end to end: {whole:.1f} s")


if __name__ == "__main__":
    main()
