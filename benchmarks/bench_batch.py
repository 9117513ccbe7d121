"""Benchmark of many runs in one compiled multi-threaded call (``simulate_batch``).

Run as ``python benchmarks/bench_batch.py [--points 64] [--t-end 40] [--threads 1,2]
[--sample-dt 1e-3] [--breakdown] [--sweep] [--dask]``.  The scenario of issue 12: 64
runs of the fig8 machine (default Kloss motors sized to each point, pi/2 kick on EB2 at
20 s, 40 s) over kpsi1 = 3e4 ... 7e4 N*m/rad.
Prints, in one run of this script:

* the set-up (motor sizing, steady start: Python, serial) per point;
* ``simulate_batch`` with 1 and 2 Numba threads: wall time per run, integration only
  and the whole call (set-up and result objects included), and the speed-up;
* ``simulate`` in a loop over the same points (the serial reference), and the summaries
  (``SimulationResult.summary()``, Python) per run;
* with ``--sweep``: the same points through ``vibrosync.sweep`` with a local pool of 2
  processes (``SimulationPoint``: each task's points in one ``simulate_batch`` call with
  one thread);
* with ``--dask``: the same points in chunks of 8 on a Dask ``LocalCluster`` of 1 and 2
  worker processes (one thread each; each task is one ``simulate_batch`` call with one
  thread), warm workers, and the speed-up.

With ``--breakdown`` also: 2 threads with Numba's static schedule (equal contiguous
shares), with 10 ms sampling, and 1 and 2 threads with NumPy's own allocation of the
sample array (transparent huge pages).  Every line gives the wall time, the integration
time, the process's CPU time and its system part, the wall time of each call, and the
share of the machine's CPU time stolen by the hypervisor.

Each figure is printed beside the issue's (64 runs on 2 cores: 32.9 ms per run through
``sweep`` with 2 worker processes; a C DOP853 with OpenMP: 7.0 ms per run; target 12 ms
per run).  Medians over ``--repeat`` calls.  The machine is shared: compare figures of
one run, and read the CPU time beside the wall time.

Findings (``python3 benchmarks/bench_batch.py --repeat 3 --breakdown --sweep --dask``,
this 2-core virtual machine shared with other jobs, load average 1.1 to 2.8, 13:38 UTC;
ms per run, medians of 3 calls):

* The erratic results (the 1-thread anomaly) were system time, not integration: NumPy
  asks for transparent huge pages for arrays of 4 MB or more, and this kernel compacts
  memory on the first touch of such pages (``transparent_hugepage/defrag`` = madvise).
  With NumPy's allocation the 64 runs took 55.1 (1 thread) and 87.1 (2 threads) ms per
  run, of it 14.9 and 70.3 ms of system time per run, varying from call to call; with
  the sample array in base pages (``simulation.core.sample_array``, ``MADV_NOHUGEPAGE``)
  44.1 and 42.4 ms, of it 3.2 and 3.7 ms.  A loop of ``simulate`` over the same points
  (user and system time from ``getrusage``, measured apart from this script) showed the
  same: 1.6 to 48 ms of system time per run before, 2.5 to 3.7 after.
* Per-run work in the batch is that of a single run: 1 thread 44.1 ms per run (CPU
  42.4), a ``simulate`` loop 44.4 (CPU 44.4).  Sampling at 1 ms (dense output for every
  step that holds a sample, the polynomial and the torques at 40 000 samples, 5.8 MB
  written) costs about 10 ms of CPU per run: 2 threads with 10 ms sampling use 32.3 ms
  of CPU per run against 42.9 at 1 ms.  Python per run outside the compiled call: the
  set-up 6.2 ms per new point (sizing the motors, operating speeds, steady start, the
  chains' eigenvalues: now remembered for recent points, which repeated calls of the
  same points use), the result's Dataset, and ``summary()`` 5.9 ms.
* Threads: the median call on 2 threads took 42.4 ms per run with 42.9 ms of CPU per
  run, i.e. one core's worth: the other core was busy with other jobs; the best call took
  24.9 ms per run (18.1 with 10 ms sampling).  Handing runs out one at a time (Numba
  parallel chunk size 1) against equal contiguous shares: 42.4 vs 43.5 ms per run, the
  same within the noise here (the upper half of kpsi1 needs 9 % more right-hand sides;
  2 of the 64 runs stall and end early).
* 12 ms per run is out of reach on this machine: one run needs 426 534 right-hand sides
  at 81 ns each (docs/PERFORMANCE.md), 34.5 ms of CPU, so 17.3 ms per run on two fully
  available cores before any sampling, and about 21 ms with the 1 ms samples.  The C
  reference's 7.0 ms comes from 207 086 right-hand sides at 67 ns (13.9 ms per run on one
  core): the gap is the number of steps (the integrator), not the batching.
* Dask ``LocalCluster``, 1 vs 2 worker processes of one thread, chunks of 8 (one
  ``simulate_batch`` call with one thread per task), workers warmed one by one with
  ``client.run`` (mapped warm-up tasks can all land on one worker, which left the other
  worker loading the compiled code, about 1 s, inside the timed region): 67.5 vs 70.9
  ms per run (0.95x) in the run above, where even two threads of one process got one
  core; 79.1 vs 37.5 ms per run (2.11x) in a run at 13:34 UTC (load average 3.0) where
  the second core was free.  Eight tasks of 8 runs on 2 workers are 4 rounds: the
  granularity costs little; what decides is whether a second core is there.
* The sweep with a pool of 2 processes (now one ``simulate_batch`` call per task of 4
  points, one thread each): 56.3 ms per run above, 28.7 at 13:34.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import time

import numpy as np

ISSUE_SWEEP_MS = 32.9  # 64 runs, 2 worker processes, per run (issue 12)
ISSUE_C_MS = 7.0  # C DOP853 + OpenMP, 2 cores, per run (issue 12)
TARGET_MS = 12.0


def _cpu_stat() -> tuple[float, float]:
    """(steal, total) CPU time of the whole machine in s since boot (Linux /proc/stat; the
    time the hypervisor gave this VM's CPUs to others is "steal")."""
    try:
        with open("/proc/stat") as f:
            vals = [float(v) for v in f.readline().split()[1:]]
    except OSError:
        return float("nan"), float("nan")
    hz = 100.0
    return vals[7] / hz if len(vals) > 7 else float("nan"), sum(vals[:8]) / hz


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
          f"method {args.method!r}, sample_dt {args.sample_dt:g} s; Numba threads available: "
          f"{numba.config.NUMBA_NUM_THREADS}; load average {os.getloadavg()[0]:.1f}")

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
    from vibrosync.simulation import core as C

    small_pages = C._SMALL_PAGES_FROM
    configs = [(*c, small_pages) for c in configs]
    if args.breakdown:
        th = max(thread_counts)
        configs += [(f"{th} threads, static schedule", th, 0, args.sample_dt, small_pages),
                    (f"{th} threads, 10 ms sampling", th, B.PARALLEL_CHUNKSIZE, 0.01,
                     small_pages),
                    (f"{th} threads, NumPy's huge pages", th, B.PARALLEL_CHUNKSIZE,
                     args.sample_dt, 1 << 62),
                    ("1 thread(s), NumPy's huge pages", 1, B.PARALLEL_CHUNKSIZE,
                     args.sample_dt, 1 << 62)]
    default_chunk = B.PARALLEL_CHUNKSIZE
    times = {c[0]: ([], [], [], [], []) for c in configs}
    for _ in range(args.repeat):
        for label, th, chunk, dt, pages in configs:
            B.PARALLEL_CHUNKSIZE = chunk
            C._SMALL_PAGES_FROM = pages
            steal0, total0 = _cpu_stat()
            sys0 = resource.getrusage(resource.RUSAGE_SELF).ru_stime
            tic, cpu = time.perf_counter(), time.process_time()
            runs = S.simulate_batch(points, threads=th, **dict(options, sample_dt=dt))
            times[label][0].append(time.perf_counter() - tic)
            times[label][2].append(time.process_time() - cpu)
            times[label][4].append(resource.getrusage(resource.RUSAGE_SELF).ru_stime - sys0)
            steal1, total1 = _cpu_stat()
            times[label][3].append((steal1 - steal0) / max(total1 - total0, 1e-9))
            times[label][1].append(sum(r.stats.wall_s for r in runs))
            del runs
    B.PARALLEL_CHUNKSIZE = default_chunk
    C._SMALL_PAGES_FROM = small_pages
    runs = S.simulate_batch(points, **options)
    st = [r.status for r in runs]
    steps = statistics.median(r.stats.n_steps for r in runs)
    results = {}
    for label, *_ in configs:
        wall, integ = statistics.median(times[label][0]), statistics.median(times[label][1])
        cpu = statistics.median(times[label][2])
        steal = statistics.median(times[label][3])
        sys_t = statistics.median(times[label][4])
        spread = [round(w / N * 1e3, 1) for w in times[label][0]]
        results[label] = (wall, integ)
        print(f"simulate_batch, {label:29s}: {wall / N * 1e3:6.2f} ms per run "
              f"(integration {integ / N * 1e3:6.2f} ms per run; CPU time of the process "
              f"{cpu / N * 1e3:6.2f} ms per run, of it sys {sys_t / N * 1e3:5.2f}; calls "
              f"{spread} ms per run; steal "
              f"{steal:.0%} of the machine's CPU time; median {steps:.0f} steps; "
              f"{st.count('ok')}/{N} ok)  issue: {ISSUE_SWEEP_MS} ms (sweep, 2 processes), "
              f"C {ISSUE_C_MS} ms, target {TARGET_MS} ms -> "
              f"{ISSUE_SWEEP_MS / (wall / N * 1e3):.2f}x the issue's sweep")
    one, two = "1 thread(s)", "2 thread(s)"
    if one in results and two in results:
        print(f"speed-up 2 threads / 1 thread : call {results[one][0] / results[two][0]:.2f}x, "
              f"integration {results[one][1] / results[two][1]:.2f}x")

    del runs
    cpu = time.process_time()
    loop, runs = _median_call(lambda: [S.simulate(p, **options) for p in points], 1)
    cpu = time.process_time() - cpu
    integ = sum(r.stats.wall_s for r in runs)
    print(f"simulate in a loop (1 core)   : {loop / N * 1e3:6.2f} ms per run (integration "
          f"{integ / N * 1e3:6.2f} ms per run; CPU time {cpu / N * 1e3:6.2f} ms per run)")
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
