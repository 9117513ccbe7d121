"""Start-up of the command line and of ``import vibrosync`` (issue 12, item 4).

Run as ``python benchmarks/bench_startup.py [--runs 7] [--compare-with SRC]``.  Each
command runs ``--runs`` times as a fresh process (``python -m vibrosync.cli ...``, the
package taken from this checkout's ``src``, or from ``SRC`` with ``--compare-with``, the
two alternating run by run so that load from other processes hits both alike), after one
warm-up run of each (the Numba cache on disk is then warm).  Prints the median wall time
of each, beside issue 12's figure and its target:

* ``vibrosync simulate --preset fig8 --t-end 1 --json`` (issue: 2.0-2.5 s, target 1.0 s);
* ``vibrosync sync --preset fig8 --json`` (0.8 s, target 0.5 s);
* ``vibrosync lock-range --preset fig9 --json`` (7.3 s, target 3 s);
* ``python -c "import vibrosync"`` and the cumulative import time of ``vibrosync`` that
  ``python -X importtime`` reports (issue: about 1.1 s for the import alone).

What the commands import is checked by tests/test_startup.py (which modules, never how
long).  Timings on this shared 2-core machine move with the load of the other processes:
compare the figures of one run.  The closing note of docs/PERFORMANCE.md quotes measured
figures with this command.
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent.parent / "src"

#: (label, arguments of ``python``, issue 12's figure, target), seconds
COMMANDS = [
    ("simulate --preset fig8 --t-end 1 --json",
     ["-m", "vibrosync.cli", "simulate", "--preset", "fig8", "--t-end", "1", "--json"],
     "2.0-2.5", 1.0),
    ("sync --preset fig8 --json", ["-m", "vibrosync.cli", "sync", "--preset", "fig8", "--json"],
     "0.8", 0.5),
    ("lock-range --preset fig9 --json",
     ["-m", "vibrosync.cli", "lock-range", "--preset", "fig9", "--json"], "7.3", 3.0),
    ('python -c "import vibrosync"', ["-c", "import vibrosync"], "1.1", None),
]


def _env(src: Path) -> dict[str, str]:
    return dict(os.environ, PYTHONPATH=str(src))


def _wall(args: list[str], src: Path) -> float:
    tic = time.perf_counter()
    subprocess.run([sys.executable, *args], env=_env(src), check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - tic


def _import_time(src: Path) -> float:
    """Cumulative import time of ``vibrosync`` (s), as ``python -X importtime`` reports."""
    out = subprocess.run([sys.executable, "-X", "importtime", "-c", "import vibrosync"],
                         env=_env(src), check=True, capture_output=True, text=True).stderr
    for line in out.splitlines():
        m = re.match(r"import time:\s+\d+ \|\s+(\d+) \| vibrosync$", line)
        if m:
            return int(m.group(1)) * 1e-6
    raise RuntimeError("no import time line for vibrosync")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=7)
    ap.add_argument("--compare-with", default=None,
                    help="another version's src directory, run alternately")
    args = ap.parse_args()
    sources = [("this", HERE)]
    if args.compare_with:
        sources.append(("other", Path(args.compare_with).resolve()))
    for _, src in sources:  # warm-up: the Numba cache on disk, the OS file cache
        for _, argv, _, _ in COMMANDS:
            _wall(argv, src)
    times: dict[tuple[str, str], list[float]] = {}
    for _ in range(args.runs):
        for name, src in sources:
            for label, argv, _, _ in COMMANDS:
                times.setdefault((name, label), []).append(_wall(argv, src))
            times.setdefault((name, "importtime"), []).append(_import_time(src))
    try:
        load = os.getloadavg()[0]
    except OSError:
        load = float("nan")
    print(f"start-up, median of {args.runs} runs (load average {load:.1f}, "
          f"{os.cpu_count()} CPUs); this: {HERE}"
          + (f", other: {sources[1][1]}" if len(sources) > 1 else ""))
    for label, _, issue, target in [*COMMANDS, ("import vibrosync (-X importtime, cumulative)",
                                                None, "1.1", None)]:
        key = "importtime" if label.startswith("import vibrosync (") else label
        row = f"{label:46s}"
        for name, _ in sources:
            row += f"  {name}: {statistics.median(times[(name, key)]):6.3f} s"
        row += f"  issue: {issue} s" + (f", target {target:g} s" if target else "")
        print(row)


if __name__ == "__main__":
    main()
