"""Benchmarks of vibrosync.averaging (run: ``python benchmarks/bench_averaging.py``).

1. One period of the full machine (Kloss motors, 16 states; d-q motors, 24 states) by the
   compiled fixed-step 8th-order map, 256 steps: wall time per period.
2. One periodic orbit from scratch (inertia homotopy + Newton) and one by continuation.
3. A whole averaged_phase_dynamics curve (36 frozen theta) for fig8 / fig9, with the
   locked orbit and its Floquet multipliers.

Timings drift about +-20 % between processes on these machines (docs/PERFORMANCE.md):
compare numbers of one run only.  Prints medians of ``--repeat`` runs.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from vibrosync.analysis import averaging as av
from vibrosync.simulation import default_motors
from vibrosync.theory.params import preset


def _median(fn, repeat: int) -> float:
    out = []
    for _ in range(repeat):
        tic = time.perf_counter()
        fn()
        out.append(time.perf_counter() - tic)
    return statistics.median(out)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    for kind in ("kloss", "dq"):
        p = preset("fig8")
        m = default_motors(p, kind)
        orbit = av.periodic_orbit(p, motors=m, theta=1.0)  # also compiles
        mach = av._Machine(p, m, True, "paper", av.STEPS_PER_PERIOD)
        n = 200
        t = _median(lambda mach=mach, orbit=orbit, n=n: [
            mach.flow(orbit.state, orbit.period, orbit.f_supply2) for _ in range(n)],
            args.repeat) / n
        print(f"one period, fig8, {kind} ({mach.size} states, {av.STEPS_PER_PERIOD} steps): "
              f"{t * 1e3:.3f} ms")
        t = _median(lambda p=p, m=m: av.periodic_orbit(p, motors=m, theta=2.0), args.repeat)
        print(f"periodic orbit from scratch, fig8, {kind}: {t:.3f} s")
        t = _median(lambda p=p, m=m, orbit=orbit: av.periodic_orbit(
            p, motors=m, theta=1.1, guess=orbit), args.repeat)
        print(f"periodic orbit by continuation (dtheta = 0.1), fig8, {kind}: {t * 1e3:.1f} ms")
    for name in ("fig8", "fig9"):
        p = preset(name)
        m = default_motors(p, "kloss")
        th = np.linspace(0.0, 2.0 * np.pi, 36, endpoint=False)
        t = _median(lambda p=p, m=m, th=th: av.averaged_phase_dynamics(p, motors=m, thetas=th),
                    args.repeat)
        print(f"averaged_phase_dynamics, {name}, kloss, 36 theta: {t:.2f} s")


if __name__ == "__main__":
    main()
