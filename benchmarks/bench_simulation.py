"""Benchmark of the simulator (Hou et al., Machines 2025, 13, 534, Section 7 scenario).

Run as ``python benchmarks/bench_simulation.py [--scipy-runs N] [--repeat N]``.  Prints:

* first-call compile time of the compiled backend (fresh process, empty Numba cache) and
  the cached start-up time (fresh process, warm cache): import + a 0.01 s simulation;
* the cost of one right-hand-side evaluation, measured inside compiled code (a compiled
  loop of 10^7 calls);
* the 40 s fig8 scenario (default Kloss motors, pi/2 kick on EB2 at 20 s) at rtol 1e-8,
  atol 1e-10 with the compiled and the scipy backend in the same process, and the ratio.

Medians over the repeats; timings on shared machines drift by +-20 % between processes.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

_CHILD = r"""
import time
t0 = time.perf_counter()
from vibrosync import simulation as S
from vibrosync.theory.params import preset
t1 = time.perf_counter()
r = S.simulate(preset("fig8"), t_end=0.01)
t2 = time.perf_counter()
r = S.simulate(preset("fig8"), t_end=0.01)
t3 = time.perf_counter()
print(f"{t1 - t0:.6f} {t2 - t1:.6f} {t3 - t2:.6f}")
"""


def _fresh_process(cache_dir: str) -> tuple[float, float, float]:
    env = dict(os.environ, NUMBA_CACHE_DIR=cache_dir)
    out = subprocess.run([sys.executable, "-c", _CHILD], env=env, check=True,
                         capture_output=True, text=True).stdout.split()
    return float(out[0]), float(out[1]), float(out[2])


def _timed(repeat: int, run):
    """Wall times of ``repeat`` calls of ``run()`` and the last result."""
    times, result = [], None
    for _ in range(repeat):
        tic = time.perf_counter()
        result = run()
        times.append(time.perf_counter() - tic)
    return times, result


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5, help="compiled runs of the scenario")
    ap.add_argument("--scipy-runs", type=int, default=1, help="scipy runs of the scenario")
    args = ap.parse_args()

    # --- compile and cached start-up, fresh processes
    with tempfile.TemporaryDirectory() as cache:
        imp, first, again = _fresh_process(cache)
        print(f"first call, empty cache : import {imp:.2f} s, first simulate {first:.2f} s, "
              f"second {again:.2f} s: compile ~ {first - again:.2f} s")
        warm = [_fresh_process(cache) for _ in range(3)]
        print("cached start-up         : import + first simulate "
              f"{statistics.median(w[0] + w[1] for w in warm):.2f} s (median of 3; import "
              f"{statistics.median(w[0] for w in warm):.2f} s, first simulate "
              f"{statistics.median(w[1] for w in warm):.2f} s)")

    from vibrosync import simulation as S
    from vibrosync.integrate import dop853 as _dop853
    from vibrosync.machine import dynamics as dyn
    from vibrosync.theory.params import preset

    p = preset("fig8")
    motors = S.default_motors(p)

    # --- cost of one RHS evaluation inside compiled code
    P = dyn.pack_params(p)
    y = S.linear_steady_state(p, (49.2, 147.6))
    kinds = np.array([motors[0].kind, motors[1].kind, 0, 0], dtype=np.int64)
    mp1, mp2 = motors[0].pack(), motors[1].pack()
    _dop853.rhs_loop(10, y, P, kinds, mp1, mp2)
    n = 10_000_000
    cost, cpu = [], []
    for _ in range(5):
        tic, tic_cpu = time.perf_counter(), time.process_time()
        _dop853.rhs_loop(n, y, P, kinds, mp1, mp2)
        cost.append((time.perf_counter() - tic) / n)
        cpu.append((time.process_time() - tic_cpu) / n)
    print(f"RHS evaluation (compiled): {statistics.median(cost) * 1e9:.0f} ns wall, "
          f"{statistics.median(cpu) * 1e9:.0f} ns CPU (median of 5 loops of {n:.0e} calls; "
          "Kloss motors, exact rotation; CPU time is the robust figure on a shared machine)")

    # --- the 40 s fig8 scenario
    kw = dict(motors=motors, t_end=40.0, events=(S.paper_kick(),), rtol=1e-8, atol=1e-10)
    S.simulate(p, t_end=0.01)  # warm (compiled or cached)
    comp, r = _timed(args.repeat, lambda: S.simulate(p, backend="compiled", **kw))
    st = r.stats
    print(f"fig8 40 s, compiled      : {statistics.median(comp) * 1e3:.0f} ms per call "
          f"(median of {args.repeat}; integration {st.wall_s * 1e3:.0f} ms, "
          f"{st.n_steps} steps, {st.n_rejected} rejected, {st.n_rhs} RHS, status {r.status})")
    if args.scipy_runs < 1:
        return
    sci, rs = _timed(args.scipy_runs, lambda: S.simulate(p, backend="scipy", **kw))
    ss = rs.stats
    print(f"fig8 40 s, scipy         : {statistics.median(sci):.1f} s per call "
          f"(median of {args.scipy_runs}; {ss.n_steps} steps, ~{ss.n_rejected} rejected, "
          f"{ss.n_rhs} RHS, status {rs.status})")
    print(f"speed-up compiled/scipy  : {statistics.median(sci) / statistics.median(comp):.0f}x")
    d = np.max(np.abs(r.data.theta.values[: rs.data.sizes['t']] - rs.data.theta.values))
    print(f"max |theta_compiled - theta_scipy| over the run: {d:.2e} rad "
          "(rtol 1e-8: both carry their own integration error)")


if __name__ == "__main__":
    main()
