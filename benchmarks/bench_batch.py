"""Benchmark of many runs in one compiled multi-threaded call (``simulate_batch``).

Run as ``python benchmarks/bench_batch.py [--points 64] [--t-end 40] [--threads 1,2]
[--sweep] [--dask]``.  The scenario of issue 12: 64 runs of the fig8 machine (default Kloss motors
sized to each point, pi/2 kick on EB2 at 20 s, 40 s) over kpsi1 = 3e4 ... 7e4 N*m/rad.
Prints, in one run of this script:

* the set-up (motor sizing, steady start: Python, serial) per point;
* ``simulate_batch`` with 1 and 2 Numba threads: wall time per run, integration only
  and the whole call (set-up and result objects included), and the speed-up;
* ``simulate`` in a loop over the same points (the serial reference), and the summaries
  (``SimulationResult.summary()``, Python) per run;
* with ``--sweep``: the same points through ``vibrosync.sweep`` with a local pool of 2
  processes (``SimulationPoint``, one ``simulate`` per point: the path of today);
* with ``--dask``: the same points in chunks of 8 on a Dask ``LocalCluster`` of 1 and 2
  worker processes (one thread each; each task is one ``simulate_batch`` call with one
  thread), warm workers, and the speed-up.

Each figure is printed beside the issue's (64 runs on 2 cores: 32.9 ms per run through
``sweep`` with 2 worker processes; a C DOP853 with OpenMP: 7.0 ms per run; target 12 ms
per run).  Timings on this shared 2-core machine drift by +-20 % between processes:
compare figures of one run.  Medians over ``--repeat`` calls.

The figures are noisy here: with 1 ms sampling the 64 runs hold 370 MB of samples, and
calls that allocate that much vary by up to 2x on this virtual machine (the first touch
of fresh memory in a process alone costs seconds); with ``sample_dt=0.01`` the same calls
repeat within 10 %.  Sweeps should call ``simulate_batch`` per chunk of points.  The
closing note of docs/PERFORMANCE.md quotes measured figures with this command.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

ISSUE_SWEEP_MS = 32.9  # 64 runs, 2 worker processes, per run (issue 12)
ISSUE_C_MS = 7.0  # C DOP853 + OpenMP, 2 cores, per run (issue 12)
TARGET_MS = 12.0


def _median_call(fn, repeat):
    times, out = [], None
    for _ in range(repeat):
        tic = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - tic)
    return statistics.median(times), out


def _chunk_task(points, options):
    from vibrosync.simulation import simulate_batch

    runs = simulate_batch(points, threads=1, **options)
    return [r.summary() for r in runs]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=64)
    ap.add_argument("--t-end", type=float, default=40.0)
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--method", default="auto")
    ap.add_argument("--sample-dt", type=float, default=1e-3)
    ap.add_argument("--breakdown", action="store_true",
                    help="also 2 threads with Numba's static schedule (equal contiguous "
                         "shares) and with 10 ms sampling, to split the per-run cost")
    ap.add_argument("--dask", action="store_true")
    ap.add_argument("--sweep", action="store_true",
                    help="also the sweep of today (SimulationPoint, a pool of 2 processes)")
    args = ap.parse_args()

    import numba

    from vibrosync import simulation as S
    from vibrosync.simulation.core import _prepare
    from vibrosync.theory.params import preset

    base = preset("fig8")
    points = [base.replace(kpsi1=float(k)) for k in np.linspace(3e4, 7e4, args.points)]
    events = (S.paper_kick(),) if args.t_end > 20.0 else ()
    options = dict(t_end=args.t_end, events=events, method=args.method,
                   sample_dt=args.sample_dt)
    N = len(points)
    print(f"{N} runs of fig8, {args.t_end:g} s, kpsi1 3e4..7e4, default Kloss motors, "
          f"method {args.method!r}; Numba threads available: {numba.config.NUMBA_NUM_THREADS}")

    S.simulate_batch(points[:2], **dict(options, t_end=0.01, events=()))  # compile / load

    # --- set-up alone (what simulate_batch does in Python before the compiled call)
    def setup():
        for p in points:
            _prepare(p, motors=None, t_end=args.t_end, events=events, initial_state=None,
                     rtol=1e-8, atol=1e-10, backend="compiled", method=args.method,
                     exact_rotation=True, mount="paper", sample_dt=args.sample_dt,
                     max_step=np.inf, allocate=False)
    t_setup, _ = _median_call(setup, 1)
    print(f"set-up (sizing, steady start) : {t_setup / N * 1e3:6.2f} ms per point (serial "
          "Python, first call; the default motors and the operating speeds of a point are "
          "remembered after it)")

    # a full-size call first: the first touch of the sample arrays (370 MB for 64 runs of
    # 40 s) costs seconds on this virtual machine, once per process; then the thread
    # counts alternate, so that load from other processes hits them alike
    from vibrosync.simulation import batch as B

    thread_counts = [int(x) for x in args.threads.split(",")]
    S.simulate_batch(points, threads=max(thread_counts), **options)
    # (label, threads, parallel chunk size, sample_dt)
    configs = [(f"{th} thread(s)", th, B.PARALLEL_CHUNKSIZE, args.sample_dt)
               for th in thread_counts]
    if args.breakdown:
        th = max(thread_counts)
        configs += [(f"{th} threads, static schedule", th, 0, args.sample_dt),
                    (f"{th} threads, 10 ms sampling", th, B.PARALLEL_CHUNKSIZE, 0.01)]
    default_chunk = B.PARALLEL_CHUNKSIZE
    times = {c[0]: ([], []) for c in configs}
    for _ in range(args.repeat):
        for label, th, chunk, dt in configs:
            B.PARALLEL_CHUNKSIZE = chunk
            tic = time.perf_counter()
            runs = S.simulate_batch(points, threads=th, **dict(options, sample_dt=dt))
            times[label][0].append(time.perf_counter() - tic)
            times[label][1].append(sum(r.stats.wall_s for r in runs))
            del runs
    B.PARALLEL_CHUNKSIZE = default_chunk
    runs = S.simulate_batch(points, **options)
    st = [r.status for r in runs]
    steps = statistics.median(r.stats.n_steps for r in runs)
    results = {}
    for label, *_ in configs:
        wall, integ = statistics.median(times[label][0]), statistics.median(times[label][1])
        results[label] = (wall, integ)
        print(f"simulate_batch, {label:29s}: {wall / N * 1e3:6.2f} ms per run "
              f"(integration {integ / N * 1e3:6.2f} ms per run; median {steps:.0f} steps; "
              f"{st.count('ok')}/{N} ok)  issue: {ISSUE_SWEEP_MS} ms (sweep, 2 processes), "
              f"C {ISSUE_C_MS} ms, target {TARGET_MS} ms -> "
              f"{ISSUE_SWEEP_MS / (wall / N * 1e3):.2f}x the issue's sweep")
    one, two = "1 thread(s)", "2 thread(s)"
    if one in results and two in results:
        print(f"speed-up 2 threads / 1 thread : call {results[one][0] / results[two][0]:.2f}x, "
              f"integration {results[one][1] / results[two][1]:.2f}x")

    del runs
    loop, runs = _median_call(lambda: [S.simulate(p, **options) for p in points], 1)
    print(f"simulate in a loop (1 core)   : {loop / N * 1e3:6.2f} ms per run")
    t_sum, _ = _median_call(lambda: [r.summary() for r in runs], 1)
    print(f"summary() of the results      : {t_sum / N * 1e3:6.2f} ms per run (Python)")

    if args.sweep:
        from vibrosync.sweep import Grid, SimulationPoint, shutdown_pools, sweep

        fn = SimulationPoint({"t_end": args.t_end, "events": events, "method": args.method})
        grid = Grid({"kpsi1": np.linspace(3e4, 7e4, N)})
        sweep(base, grid, quantity=fn, executor=2, chunk_size=4)  # warm pool
        t_sw, _ = _median_call(lambda: sweep(base, grid, quantity=fn, executor=2),
                               args.repeat)
        shutdown_pools()
        print(f"sweep, pool of 2 processes    : {t_sw / N * 1e3:6.2f} ms per run (simulate and "
              f"summary per point; issue: {ISSUE_SWEEP_MS} ms)")

    if args.dask:
        from dask.distributed import Client, LocalCluster

        chunks = [points[k:k + 8] for k in range(0, N, 8)]
        per = {}
        for workers in (1, 2):
            with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                              dashboard_address=None) as cluster, Client(cluster) as client:
                # every worker loads the compiled code before the timed run (client.run:
                # on each worker; mapped warm-up tasks may all land on one worker)
                tic = time.perf_counter()
                client.run(_chunk_task, points[:1], dict(options, t_end=0.01, events=()))
                warm = time.perf_counter() - tic
                tic = time.perf_counter()
                futs = client.map(_chunk_task, chunks, [options] * len(chunks), pure=False)
                client.gather(futs)
                per[workers] = time.perf_counter() - tic
            print(f"Dask LocalCluster, {workers} worker(s): {per[workers] / N * 1e3:6.2f} ms "
                  f"per run (chunks of 8, summaries included; warm-up of the workers, "
                  f"not timed: {warm:.2f} s)")
        print(f"Dask speed-up 2 / 1 workers   : {per[1] / per[2]:.2f}x")


if __name__ == "__main__":
    main()
