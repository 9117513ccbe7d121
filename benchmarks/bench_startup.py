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
figures with this command.  ``--parts`` also times the steps of ``simulate --json`` in one
process.

Findings (issue 12, item 4; ``simulate --preset fig8 --t-end 1 --json``, warm cache):

* ``scipy.optimize`` came in only for the motors' ``brentq`` (two or three roots per run),
  about 0.3 s with the ``scipy.linalg`` it imports.  The motors now call
  :func:`vibrosync._roots.brentq`, a statement-by-statement port of SciPy's C routine
  (tests/test_roots.py: the same roots to the last bit, the same points evaluated, the
  same counts and errors), so every run is bit-identical.
* xarray and pandas (about 0.25 s) came in only to build the run's Dataset, which the
  digest does not need: a run keeps its NumPy samples (:mod:`vibrosync.simulation.samples`)
  and builds ``SimulationResult.data`` on first access; the lock test, speeds and
  amplitudes read the arrays (the same record, float for float).  The motors' sizing
  took ``frf`` through ``theory.response``, whose ``trajectories`` imported xarray and
  ``scipy.spatial``; it now takes it from ``theory.damped``.  Rich (the progress bar) is
  imported only where a bar can be shown.
* What is left is the libraries' own start-up, none of it vibrosync's (``--parts``,
  16:05 UTC, load 3.5, medians of 5): NumPy 0.15 s; the CLI 0.10 s (Typer, and pydantic
  which Typer 0.29 uses to convert option values); Numba 0.17 s; the rest of
  ``vibrosync.simulation`` 0.10 s; Numba's CPU target at the first call of compiled code
  0.37 s, of which ``scipy.linalg`` about 0.12-0.16 s (Numba imports
  ``scipy.linalg.cython_blas`` for its BLAS bindings; ``scipy._lib``'s array-API layer
  then clones NumPy's namespace, importing ``numpy.f2py`` and ``numpy.ma``); sizing the
  motors 0.01 s; loading the cached stepper and the 1 s run 0.03-0.06 s; the digest
  0.001 s.
* One run (``--runs 5 --parts --compare-with SRC``, SRC = main before these changes;
  16:01 UTC, load average 3.5): simulate 1.273 s (SRC 1.464 s; last stop 1.388 s;
  target 1.0 s), sync 0.544 s (0.353 s; last stop 0.292 s: unchanged code, the load),
  lock-range 2.656 s (2.656 s; last stop 1.890 s), import time of vibrosync 0.113 s
  (0.116 s).  The same command 7 times alternately at 16:02 UTC (load 2.9): wall median
  1.082 s, best 0.989 s, CPU time 0.994 s, against 1.578 s, 1.483 s and 1.492 s before.
  The 1.0 s target is reached only on a machine with a free core: the libraries above
  take about 0.8 s of CPU time before the first step.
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

#: The medians of the previous stop (``--runs 5``), printed beside this run's, s.
LAST_STOP = {"simulate --preset fig8 --t-end 1 --json": 1.388,
             "sync --preset fig8 --json": 0.292,
             "lock-range --preset fig9 --json": 1.890}

#: Where the time of ``simulate --preset fig8 --t-end 1 --json`` goes, in one process
#: (``--parts``): each step's wall time, in the order the command takes them.
_PARTS = """
import time
t0 = time.perf_counter()
import numpy
t1 = time.perf_counter()
import vibrosync.cli.app
t2 = time.perf_counter()
import numba
t3 = time.perf_counter()
import vibrosync.simulation as S
t4 = time.perf_counter()
import vibrosync
from vibrosync.cli.inputs import build_motors
p = vibrosync.preset("fig8")
motors = build_motors(p, "kloss", {})
t5 = time.perf_counter()
from numba.core.registry import cpu_target
cpu_target.target_context.refresh()  # what the first call of compiled code starts with
t6 = time.perf_counter()
r = S.simulate(p, motors=motors, t_end=1.0)
t7 = time.perf_counter()
r.to_dict()
t8 = time.perf_counter()
print(t1 - t0, t2 - t1, t3 - t2, t4 - t3, t5 - t4, t6 - t5, t7 - t6, t8 - t7)
"""
_PART_NAMES = ("import numpy", "import the CLI (vibrosync, Typer, pydantic)", "import numba",
               "import vibrosync.simulation (rest)", "size the motors (operating points)",
               "Numba's CPU target (registries, scipy.linalg BLAS, entry points)",
               "simulate(t_end=1): cached stepper loaded, 1 s run", "the digest (to_dict)")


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


def _parts(src: Path) -> list[float]:
    """The wall time of each step of :data:`_PARTS` in a fresh process, s."""
    out = subprocess.run([sys.executable, "-c", _PARTS], env=_env(src), check=True,
                         capture_output=True, text=True).stdout
    return [float(v) for v in out.split()]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=7)
    ap.add_argument("--compare-with", default=None,
                    help="another version's src directory, run alternately")
    ap.add_argument("--parts", action="store_true",
                    help="also where the time of simulate --json goes (one process per run)")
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
            if args.parts:
                times.setdefault((name, "parts"), []).append(_parts(src))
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
        if label in LAST_STOP:
            row += f"  last stop: {LAST_STOP[label]:.3f} s"
        row += f"  issue: {issue} s" + (f", target {target:g} s" if target else "")
        print(row)
    if args.parts:
        print("where simulate --preset fig8 --t-end 1 --json spends its time (median, s):")
        for j, part in enumerate(_PART_NAMES):
            row = f"  {part:66s}"
            for name, _ in sources:
                row += f"  {name}: {statistics.median(r[j] for r in times[(name, 'parts')]):6.3f}"
            print(row)


if __name__ == "__main__":
    main()
