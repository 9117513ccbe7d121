"""The full ``vibrosync reproduce`` (issue 12: at most 60 s on this 2-core machine).

Run as ``python benchmarks/bench_reproduce.py [--quick] [--compare-with SRC] [--keep DIR]``.
Each version runs ``vibrosync.reproduce.reproduce(out)`` in a fresh process (the package
taken from this checkout's ``src``, or from ``SRC`` with ``--compare-with``; the Numba
cache on disk warm), and the benchmark prints the wall time of every stage as the run
records it in ``summary.json``, the run's own total and the process's wall time (import
and start-up included), beside the last measured figures (78.9 s in all, fig2 13.5 s,
fig6 10.2 s) and the 60 s target, with the load average before and after.  With
``--compare-with`` both versions' ``summary.json`` are also compared leaf by leaf (every
number bit for bit; the timings, the creation time and the call are left out) and the
differing leaves are listed.

Timings on this shared machine move with the other processes' load: compare the figures
of one run, and read the load average printed with them.

Findings (15:10 UTC, load average 1.2-4.0, cProfile of the stages one by one; times of a
run at load 1.5):
* total 86.6 s (106 s on a cold Numba cache): fig2 13.8 s, fig6 10.6 s, beyond 33.0 s,
  the four averaging stages 13.9 s, the four simulation stages 7.4 s, motor map 3.1 s.
* fig2 and fig6: most of the time is drawing, not computing.  Each of the twelve
  1000 x 1000 maps was a ``pcolormesh`` (a QuadMesh of 1e6 quads), colour-mapped and
  drawn twice (PNG, then SVG; the Agg quad-mesh drawing and the colour look-up of 1e6
  values each time): in fig6 7.8 s of 9.6 s of saving under the profiler, in fig2 the
  same plus 1.8 s of computing the cell edges.  The grids are regular, so an image
  (``imshow``, nearest sampling, cell edges at the midpoints as ``shading="nearest"``
  puts them) draws the same picture in a fraction of the time.
* fig2's computation: ``amplitudes`` evaluates Y1, Y2, X1, X2 and zeta on every 1e6
  grid, while the map needs zeta only (X1, X2 are two peak searches more), and both
  conventions' maps of the y chain (the convention changes psi only).
* fig6's computation: ``sync_coefficients`` on twelve grids of 1.1e6 points (six maps,
  six threshold searches on a 101 x 11 006 grid), of which H1 alone is used; chi, the
  sorted zeros, the stable and unstable zeros and the capture torque are computed for
  nothing, and every field was copied out of ``np.broadcast_to`` (1.5 s) although it had
  its full shape already (the same copies in ``amplification``).
* beyond: 36.8 s of 45.5 s (under load) is the comparison of Fig. 7 with numerical
  averaging: 18 independent shooting problems (``averaged_phase_dynamics``, compiled
  flow), the two simulated locking ranges 7.5 s.  Nothing of it is redundant; it can
  only run beside the other stages.

What was done: the maps drawn as images (``plotting.common.grid_map``; fig6's PNG and SVG
byte-identical, fig2's PNG within one unit of 8-bit colour), ``stability_coefficient``
and ``absorption_coefficient`` (H1, zeta alone: the same arrays), no copies of full-size
result arrays, and the stages side by side in two spawned worker processes
(``reproduce(workers=2)``, the default of the full run; ``vibrosync.reproduce.parallel``)
with the longest chain (averaging of fig8 and fig9, then "beyond", then the centre runs)
started first.  That chain, about 45 s, now sets the total.

Measured (16:21 UTC, ``python3 benchmarks/bench_reproduce.py --compare-with SRC`` with SRC
the ``src`` of main before these changes, its Numba cache warm; one run each, one after
the other; load average 3.2 before, 3.2 between, 1.8 after): total of the run 53.5 s
against 70.4 s (process wall 55.1 s against 72.7 s; CPU time of the process and its
workers 71.2 s against 74.4 s); "beyond" 40.8 s against 25.7 s (it shares the cores with
the other worker), fig2 10.3 s against 9.4 s, fig6 6.0 s against 8.0 s; every leaf of
summary.json equal.  Two earlier runs of the pair at 16:14 and 16:17 UTC, with load
coming and going: 50.5 s against 113.5 s (the other version's cache still cold) and
116.8 s against 88.2 s (load average 3.2 rising to 6.4 during this version's run).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent.parent / "src"

#: The last measured figures (issue 12's last stop), s: total and the stages named.
LAST_STOP = {"total": 78.9, "fig2": 13.5, "fig6": 10.2}
TARGET = 60.0

#: Leaves of summary.json that differ between any two runs.
_VOLATILE = {"wall_s", "created_utc", "call"}


def _load() -> str:
    try:
        return " ".join(f"{v:.2f}" for v in os.getloadavg())
    except OSError:
        return "?"


def _run(src: Path, out: Path, quick: bool) -> tuple[float, float, dict]:
    code = (f"from vibrosync.reproduce import reproduce; "
            f"reproduce({str(out)!r}, quick={quick!r})")
    env = dict(os.environ, PYTHONPATH=str(src))
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    tic = time.perf_counter()
    subprocess.run([sys.executable, "-c", code], env=env, check=True,
                   stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - tic
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    return wall, cpu, json.loads((out / "summary.json").read_text())


def leaves(node: object, path: tuple = ()) -> dict[tuple, object]:
    """Every leaf of a JSON tree by its path (volatile leaves left out)."""
    if isinstance(node, dict):
        out: dict[tuple, object] = {}
        for k, v in node.items():
            if k not in _VOLATILE:
                out.update(leaves(v, (*path, k)))
        return out
    if isinstance(node, list):
        out = {}
        for i, v in enumerate(node):
            out.update(leaves(v, (*path, i)))
        return out
    return {path: node}


def _same(a: object, b: object) -> bool:
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return type(a) is type(b) and a == b


def compare(a: dict, b: dict) -> list[str]:
    """Differences between two summary.json trees, leaf by leaf (bit for bit)."""
    la, lb = leaves(a), leaves(b)
    diffs = [f"only in this: {'/'.join(map(str, k))}" for k in la.keys() - lb.keys()]
    diffs += [f"only in other: {'/'.join(map(str, k))}" for k in lb.keys() - la.keys()]
    for k in la.keys() & lb.keys():
        if not _same(la[k], lb[k]):
            diffs.append(f"{'/'.join(map(str, k))}: {la[k]!r} vs {lb[k]!r}")
    return sorted(diffs)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="the quick run (coarse, 20 s runs)")
    ap.add_argument("--compare-with", default=None,
                    help="another version's src directory, run after this one")
    ap.add_argument("--keep", default=None, help="write the outputs under this folder")
    args = ap.parse_args()
    sources = [("this", HERE)]
    if args.compare_with:
        sources.append(("other", Path(args.compare_with).resolve()))
    root = Path(args.keep) if args.keep else Path(tempfile.mkdtemp(prefix="bench-repro-"))
    results = {}
    for label, src in sources:
        before = _load()
        wall, cpu, summary = _run(src, root / label, args.quick)
        results[label] = (wall, summary, before, _load(), cpu)
    names = list(results["this"][1]["stages"])
    head = f"{'stage':<14}" + "".join(f"{lab:>10}" for lab in results) + f"{'last stop':>11}"
    print(f"vibrosync reproduce{' --quick' if args.quick else ''}, wall time per stage (s)")
    print(head)
    for name in names:
        row = f"{name:<14}"
        for _wall, summary, *_rest in results.values():
            st = summary["stages"].get(name)
            row += f"{st['wall_s']:>10.2f}" if st else f"{'-':>10}"
        last = LAST_STOP.get(name)
        print(row + (f"{last:>11.1f}" if last is not None else ""))
    row = f"{'total (run)':<14}"
    for _wall, summary, *_rest in results.values():
        row += f"{summary['meta']['wall_s']:>10.2f}"
    print(row + f"{LAST_STOP['total']:>11.1f}   target {TARGET:g}")
    row = f"{'process wall':<14}"
    for wall, *_ in results.values():
        row += f"{wall:>10.2f}"
    print(row)
    row = f"{'process CPU':<14}"
    for *_rest, cpu in results.values():
        row += f"{cpu:>10.2f}"
    print(row + "   (user + system time of the run and its workers)")
    for label, (_w, _s, before, after, _c) in results.items():
        print(f"load average ({label}): before {before}, after {after}")
    if "other" in results:
        diffs = compare(results["this"][1], results["other"][1])
        print(f"summary.json leaves differing: {len(diffs)}")
        for d in diffs[:50]:
            print("  " + d)
    print(f"outputs in {root}")


if __name__ == "__main__":
    main()
