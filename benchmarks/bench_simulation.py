"""Benchmark of the simulator (Hou et al., Machines 2025, 13, 534, Section 7 scenario).

Run as ``python benchmarks/bench_simulation.py [--repeat N] [--scipy-runs N]
[--compare-with SRC] [--tolerances]``.  Prints, in one run, each figure beside issue 12's
"today" (and the figure of the session before this benchmark was rewritten), with the
ratio:

* first-call compile time of the compiled backend (fresh process, empty Numba cache) and
  the cached start-up (fresh process, warm cache): import + a 0.01 s simulation;
* the cost of one right-hand-side evaluation inside compiled code (a compiled loop of
  10^7 calls), reference (``method="dop853"``) and fast (``"dop853-fast"``);
* the 40 s fig8 scenario (default Kloss motors, pi/2 kick on EB2 at 20 s, rtol 1e-8,
  atol 1e-10): per ``simulate()`` call, integration, steps, rejected steps, RHS
  evaluations and the cost per RHS inside the run, for both methods, interleaved;
* ``--compare-with SRC``: the same scenario with the package in ``SRC`` (e.g. a checkout
  of an earlier version) in a child process of this run, for ratios measured side by
  side; ``--scipy-runs N``: the SciPy backend too.

Where the time goes (fig8, 40 s, Kloss, kick; the findings behind the fast path):

* Steps.  25 832 steps (3 442 rejected) against 11 606 with ideal drives: the light
  rotor on the steep Kloss curve adds a real eigenvalue of about -1.2e3 1/s (rotor 1;
  -470 1/s rotor 2) to the body modes (up to 186 rad/s).  At the steps taken, h lambda
  is about -1.9 (-2.8 at most), well inside DOP853's real stability interval (-6.4):
  the step is limited by the accuracy of the forced response of that mode (an explicit
  method's error in following a fast-relaxing mode driven at 150 rad/s grows like
  (h lambda)^k; measured on y' = lambda (y - sin 150 t) + 150 cos 150 t: 4e-6 of the
  amplitude per step at h lambda = -3), and the error estimate sees it mostly in the
  IB velocities x2', y2' (78 % of the accepted steps) and in phi1' (21 %), never in the
  unbounded rotor angles (their error weight rtol |phi| only loosens with time).  Stiff
  methods do not pay at rtol 1e-8: an IMEX Runge-Kutta (ARK5(4)8L[2]SA, Kloss torque
  implicit) removes the rejections but needs 121 490 steps (850 719 RHS, twice
  DOP853's) for a 10x larger theta error, as its order 5 against 8 costs more than the
  stiffness; other controllers (PI 0.7/0.4, 0.6/0.2, ...) take more steps.
* Accuracy, not stability, sets the step (``--tolerances``, one run, load average 2):
  from rtol 1e-5 to 1e-10 the steps grow by x1.27-1.36 per decade of rtol, Kloss and
  ideal drives alike, the 10^(1/8) = 1.33 of an error controlled at order 8; a step
  limited by stability would not shrink with the tolerance.  Kloss needs 2.2-2.4x the
  steps of ideal drives at every tolerance (11 241 / 4 880 at 1e-5, 25 828 / 11 606 at
  1e-8, 46 316 / 20 699 at 1e-10), i.e. an error constant about 2.3^8 ~ 800x larger,
  and its theta error against a rtol 1e-12 run falls with the tolerance (7.8e-4 rad at
  1e-5, 1.7e-6 at 1e-8, 1.5e-9 at 1e-10): the steps buy accuracy that is there to buy.
  The rejections (2 600-4 300 whatever the tolerance, about 85 per simulated second,
  spread evenly over the run: the error estimate swinging within each vibration period)
  cost 10 % of the RHS.  An error weight on each component's largest magnitude so far
  (instead of max(|y_n|, |y_n+1|), which shrinks as a velocity crosses zero) took 5 %
  fewer steps for a 3x larger theta error at each rtol (1e-7 ... 1e-10, measured with an
  instrumented copy of the stepper): worse at equal accuracy, not adopted.  So at the
  fig8 machine's own accuracy the step count is the method's.  The C reference's 14 246
  steps (docs/PERFORMANCE.md) are 1.23x the ideal drives' 11 606 here and 0.55x Kloss's:
  what a motor law much softer than fig8's Kloss curve would give (its parameters are
  not published there, so this is an inference, not a measurement).
* Per step.  Before: 19 000 instructions per step of the stepper's own arithmetic (sums
  over stages with a variable stage index, one component at a time) and about 40 atomic
  reference-count operations per RHS call (Numba's NRT on array arguments and views):
  1 177 M instructions per run (callgrind), 551 M of them the stepper.  The torques at
  the samples already came from the motor models (no RHS per sample since the session
  before).  Dense output is built only for steps that hold a sample: 97 % of the steps
  at sample_dt = 1 ms (mean step 1.55 ms).
* Right-hand side.  683 instructions of arithmetic, 382 of the C library's sin/cos
  (already fused into sincos by the compiler) and 176 of reference counting per call.

What changed: the stages are spelled out with constant stage numbers (sums unrolled,
coefficients folded in, zero coefficients skipped, components on vector registers:
bit-identical), no reference counting in the stepper and the right-hand side; the fast
right-hand side (reciprocals packed, fused multiply-adds written out, a reduced sincos:
615 instead of 951 instructions in the run).  One simulate() call: 1 177 M -> 446 M
instructions.  Measured with this script on the quiet machine (--repeat 7,
--compare-with a checkout of the version before): 38.6 ms per call (integration
35.1 ms, 82 ns per RHS in the run) against 161.5 ms for the version before in the same
run (4.2x) and issue 12's 190 ms (4.9x); one RHS 45 ns (reference 68 ns).

Medians over the repeats; timings on this shared 2-core machine drift by +-20 % between
processes and more under load: compare the figures of one run (the ratios), and the
instruction counts (valgrind --tool=callgrind) when the machine is busy.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

#: issue 12 "today" (one run against a C DOP853 on this machine) and the session before
TODAY = dict(call_ms=190.0, integ_ms=180.0, steps=35079, rejected=4425, rhs=570683,
             ns_per_rhs=315.0, rhs_alone_ns=127.0, compile_s=(5.0, 22.0))
LAST = dict(call_ms=138.0, integ_ms=127.0, steps=25832, rhs=426609, rhs_alone_ns=124.0)
TARGET = dict(call_ms=40.0, ns_per_rhs=100.0)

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

_SCENARIO = r"""
import json, statistics, sys, time
from vibrosync import simulation as S
try:
    from vibrosync.theory.params import preset
except ImportError:
    from vibrosync.params import preset
p = preset("fig8")
motors = S.default_motors(p)
kw = dict(motors=motors, t_end=40.0, events=(S.paper_kick(),), rtol=1e-8, atol=1e-10)
S.simulate(p, t_end=0.01)
calls, integ = [], []
for _ in range(int(sys.argv[1])):
    tic = time.perf_counter()
    r = S.simulate(p, **kw)
    calls.append(time.perf_counter() - tic)
    integ.append(r.stats.wall_s)
st = r.stats
print(json.dumps(dict(call=statistics.median(calls), integ=statistics.median(integ),
                      steps=st.n_steps, rejected=st.n_rejected, rhs=st.n_rhs,
                      theta=float(r.data.theta.values[-1]))))
"""


def _fresh_process(cache_dir: str) -> tuple[float, float, float]:
    env = dict(os.environ, NUMBA_CACHE_DIR=cache_dir)
    out = subprocess.run([sys.executable, "-c", _CHILD], env=env, check=True,
                         capture_output=True, text=True).stdout.split()
    return float(out[0]), float(out[1]), float(out[2])


def _compare_with(src: str, repeat: int) -> dict:
    env = dict(os.environ, PYTHONPATH=src)
    out = subprocess.run([sys.executable, "-c", _SCENARIO, str(repeat)], env=env,
                         check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def _row(label, call, integ, st):
    ns = integ / st.n_rhs * 1e9 if st is not None else None
    text = (f"{label:28s} call {call * 1e3:6.1f} ms  integration {integ * 1e3:6.1f} ms  "
            f"{st.n_steps:6d} steps ({st.n_rejected:5d} rej.)  {st.n_rhs:7d} RHS  "
            f"{ns:4.0f} ns/RHS in the run")
    print(text)
    return ns


def _tolerance_scan(p, motors) -> None:
    """Work against accuracy: steps, rejected steps and RHS of the fig8 scenario at rtol
    1e-5 ... 1e-10 (atol = rtol / 100), Kloss and ideal drives, and the largest error of
    theta(t) over the run against a run at rtol 1e-12, atol 1e-14 (Kloss)."""
    from vibrosync import simulation as S

    kw = dict(t_end=40.0, events=(S.paper_kick(),))
    ref = S.simulate(p, motors=motors, rtol=1e-12, atol=1e-14, **kw).data.theta.values
    print("tolerance scan (fig8 40 s, kick; atol = rtol/100; theta error against rtol 1e-12):")
    prev: dict[str, int] = {}
    for rtol in (1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10):
        for label, mot in (("Kloss", motors), ("ideal", "ideal")):
            r = S.simulate(p, motors=mot, rtol=rtol, atol=rtol * 1e-2, **kw)
            st = r.stats
            err = (f"max |theta - ref| {np.max(np.abs(r.data.theta.values - ref)):.2e} rad"
                   if label == "Kloss" else "")
            grow = (f"x{st.n_steps / prev[label]:.2f} per decade" if label in prev else "")
            prev[label] = st.n_steps
            print(f"  rtol {rtol:.0e} {label:5s}: {st.n_steps:6d} steps ({st.n_rejected:5d} "
                  f"rej.) {st.n_rhs:7d} RHS  {grow:16s} {err}")
    print("  (an error controlled at order 8 grows the steps by 10^(1/8) = x1.33 per decade)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7, help="runs of the scenario per method")
    ap.add_argument("--scipy-runs", type=int, default=0, help="scipy runs of the scenario")
    ap.add_argument("--compare-with", default=None,
                    help="a source tree (its src/ folder) of another version to run too")
    ap.add_argument("--no-startup", action="store_true", help="skip the fresh processes")
    ap.add_argument("--tolerances", action="store_true",
                    help="also the tolerance scan (steps and theta error, rtol 1e-5..1e-10)")
    args = ap.parse_args()

    if not args.no_startup:
        with tempfile.TemporaryDirectory() as cache:
            imp, first, again = _fresh_process(cache)
            print(f"first call, empty cache : import {imp:.2f} s, first simulate {first:.2f} s"
                  f", second {again:.2f} s: compile ~ {first - again:.2f} s (issue: "
                  f"{TODAY['compile_s'][0]:g}-{TODAY['compile_s'][1]:g} s)")
            warm = [_fresh_process(cache) for _ in range(3)]
            print("cached start-up         : import + first simulate "
                  f"{statistics.median(w[0] + w[1] for w in warm):.2f} s (median of 3; import "
                  f"{statistics.median(w[0] for w in warm):.2f} s, first simulate "
                  f"{statistics.median(w[1] for w in warm):.2f} s)")

    from vibrosync import simulation as S
    from vibrosync.integrate import dop853 as _dop853
    from vibrosync.machine import dynamics as dyn
    from vibrosync.machine.fast_rhs import pack_fast
    from vibrosync.theory.params import preset

    p = preset("fig8")
    motors = S.default_motors(p)

    # --- cost of one RHS evaluation inside compiled code
    P = dyn.pack_params(S.with_motor_inertia(p, motors))
    y = S.linear_steady_state(p, (49.2, 147.6))
    y[6], y[7] = 3000.0, 9000.0  # rotor angles as in the middle of a 40 s run
    kinds = np.array([motors[0].kind, motors[1].kind, 0, 0], dtype=np.int64)
    mp1, mp2 = motors[0].pack(), motors[1].pack()
    Q = pack_fast(P, kinds, mp1, mp2)
    loops = {"reference (dop853)": (P, _dop853.SYSTEM_MACHINE),
             "fast (dop853-fast)": (Q, _dop853.SYSTEM_FAST)}
    scratch = (np.empty(16), np.empty(16), np.empty(2))
    for PP, system in loops.values():
        _dop853.rhs_cost_loop(10, y, PP, kinds, mp1, mp2, system, *scratch)
    n = 10_000_000
    cost = {k: ([], []) for k in loops}
    for _ in range(5):
        for k, (PP, system) in loops.items():
            tic, tic_cpu = time.perf_counter(), time.process_time()
            _dop853.rhs_cost_loop(n, y, PP, kinds, mp1, mp2, system, *scratch)
            cost[k][0].append((time.perf_counter() - tic) / n)
            cost[k][1].append((time.process_time() - tic_cpu) / n)
    for k, (w, c) in cost.items():
        ns = statistics.median(c) * 1e9
        print(f"RHS evaluation, {k:18s}: {statistics.median(w) * 1e9:5.1f} ns wall, "
              f"{ns:5.1f} ns CPU  (issue: {TODAY['rhs_alone_ns']:g} ns, "
              f"{TODAY['rhs_alone_ns'] / ns:.2f}x; last session {LAST['rhs_alone_ns']:g} ns)")

    # --- the 40 s fig8 scenario, both methods interleaved
    kw = dict(motors=motors, t_end=40.0, events=(S.paper_kick(),), rtol=1e-8, atol=1e-10)
    methods = ("dop853-fast", "dop853")
    for m in methods:
        S.simulate(p, method=m, t_end=0.01)
    calls = {m: [] for m in methods}
    integ = {m: [] for m in methods}
    last = {}
    half = max(1, args.repeat // 2)
    other = _compare_with(args.compare_with, half) if args.compare_with else None
    for _ in range(args.repeat):
        for m in methods:
            tic = time.perf_counter()
            r = S.simulate(p, method=m, **kw)
            calls[m].append(time.perf_counter() - tic)
            integ[m].append(r.stats.wall_s)
            last[m] = r
    if args.compare_with:
        again = _compare_with(args.compare_with, args.repeat - half)
        other = dict(other, call=statistics.median([other["call"], again["call"]]),
                     integ=statistics.median([other["integ"], again["integ"]]))
    print(f"fig8 40 s (Kloss, kick), median of {args.repeat} simulate() calls per method, "
          "interleaved:")
    res = {}
    for m in methods:
        c, i = statistics.median(calls[m]), statistics.median(integ[m])
        res[m] = (c, i, _row(f"  {m}", c, i, last[m].stats))
    if other:
        ns = other["integ"] / other["rhs"] * 1e9
        print(f"  {'--compare-with':26s} call {other['call'] * 1e3:6.1f} ms  integration "
              f"{other['integ'] * 1e3:6.1f} ms  {other['steps']:6d} steps "
              f"({other['rejected']:5d} rej.)  {other['rhs']:7d} RHS  {ns:4.0f} ns/RHS in the run"
              f"  ({args.compare_with})")
    print(f"  {'issue 12 today':26s} call {TODAY['call_ms']:6.1f} ms  integration "
          f"{TODAY['integ_ms']:6.1f} ms  {TODAY['steps']:6d} steps ({TODAY['rejected']:5d} rej.)"
          f"  {TODAY['rhs']:7d} RHS  {TODAY['ns_per_rhs']:4.0f} ns/RHS in the run")
    print(f"  {'session before':26s} call {LAST['call_ms']:6.1f} ms  integration "
          f"{LAST['integ_ms']:6.1f} ms  {LAST['steps']:6d} steps {'':12s}  {LAST['rhs']:7d} RHS")
    c_fast, i_fast, ns_fast = res["dop853-fast"]
    c_ref, i_ref, _ = res["dop853"]
    print(f"ratios: reference / fast (this run) call {c_ref / c_fast:.2f}x, integration "
          f"{i_ref / i_fast:.2f}x; issue today / fast call {TODAY['call_ms'] / 1e3 / c_fast:.1f}x"
          f", session before / fast call {LAST['call_ms'] / 1e3 / c_fast:.1f}x")
    if other:
        print(f"ratios: --compare-with / fast (this run) call {other['call'] / c_fast:.2f}x, "
              f"integration {other['integ'] / i_fast:.2f}x")
    print(f"targets: call <= {TARGET['call_ms']:g} ms: {c_fast * 1e3:.1f} ms; <= "
          f"{TARGET['ns_per_rhs']:g} ns per RHS in the run: {ns_fast:.0f} ns")
    d = np.max(np.abs(last["dop853-fast"].data.theta.values - last["dop853"].data.theta.values))
    print(f"max |theta_fast - theta_reference| over the run: {d:.2e} rad (rtol 1e-8; "
          "tests/test_methods.py checks both against a rtol 1e-12 reference)")

    if args.tolerances:
        _tolerance_scan(p, motors)
    if args.scipy_runs < 1:
        return
    sci = []
    for _ in range(args.scipy_runs):
        tic = time.perf_counter()
        rs = S.simulate(p, backend="scipy", **kw)
        sci.append(time.perf_counter() - tic)
    ss = rs.stats
    print(f"fig8 40 s, scipy            : {statistics.median(sci):.1f} s per call "
          f"(median of {args.scipy_runs}; {ss.n_steps} steps, ~{ss.n_rejected} rejected, "
          f"{ss.n_rhs} RHS, status {rs.status}); {statistics.median(sci) / c_fast:.0f}x the "
          "fast method")


if __name__ == "__main__":
    main()
