"""The stages of ``vibrosync reproduce`` side by side (``reproduce(..., workers=2)``): the
same report and summary.json as one by one, a failing stage recorded as there, and the
progress protocol with stages that overlap."""

from __future__ import annotations

import json
from concurrent.futures import ThreadPoolExecutor

import pytest

from vibrosync import reproduce as reproduce_pkg
from vibrosync.errors import ParameterError
from vibrosync.reproduce import stage_titles
from vibrosync.reproduce.stages.base import NotAvailable

#: Leaves of summary.json that differ between any two runs.
VOLATILE = {"wall_s", "created_utc", "call"}


def _strip(node):
    if isinstance(node, dict):
        return {k: _strip(v) for k, v in node.items() if k not in VOLATILE}
    if isinstance(node, list):
        return [_strip(v) for v in node]
    return node


def _summary(result) -> dict:
    return json.loads(result.summary_json.read_text(encoding="utf-8"))


@pytest.fixture(scope="module")
def both(tmp_path_factory):
    root = tmp_path_factory.mktemp("side-by-side")
    events: list[tuple] = []
    serial = reproduce_pkg.reproduce(root / "serial", quick=True, workers=1)
    parallel = reproduce_pkg.reproduce(root / "parallel", quick=True, workers=2,
                                       progress=lambda *a, **k: events.append((*a, k)))
    return serial, parallel, events


@pytest.mark.slow
def test_side_by_side_writes_what_one_by_one_writes(both):
    serial, parallel, _ = both
    assert serial.ok and parallel.ok
    a, b = _summary(serial), _summary(parallel)
    # every leaf the same, in the same order (quantities, stages, files), timings apart
    assert json.dumps(_strip(a)) == json.dumps(_strip(b))
    assert [s.name for s in parallel.stages] == [n for n, _t in stage_titles()]
    assert [p.name for p in parallel.figures] == [p.name for p in serial.figures]
    assert [p.name for p in parallel.runs] == [p.name for p in serial.runs]
    for p, q in zip(serial.figures, parallel.figures, strict=True):
        if p.suffix == ".png":
            assert p.read_bytes() == q.read_bytes(), p.name
    md = [r.report_md.read_text(encoding="utf-8").splitlines() for r in (serial, parallel)]
    # the stage table and the header carry the wall times; every other line is the same
    same = [x == y for x, y in zip(*md, strict=True)]
    assert sum(not s for s in same) <= len(stage_titles()) + 2


@pytest.mark.slow
def test_side_by_side_progress_protocol(both):
    _, parallel, events = both
    names = [n for n, _t in stage_titles()]
    starts = [e for e in events if e[1] == "start"]
    ends = [e for e in events if e[1] != "start"]
    # one start and one end per stage, each end after its start, "write" last
    assert sorted(e[0] for e in starts) == sorted(names)
    assert sorted(e[0] for e in ends) == sorted(names)
    pos = {(e[0], e[1] == "start"): i for i, e in enumerate(events)}
    for n in names:
        assert pos[(n, True)] < pos[(n, False)]
        start = events[pos[(n, True)]]
        assert start[2]["index"] == names.index(n) and start[2]["total"] == len(names)
        assert events[pos[(n, False)]][1] == parallel.stage(n).status
    assert events[-2][0] == events[-1][0] == "write"
    # a stage starts only after the stages it needs: the simulations after fig7 and
    # their averaging, the centre runs after "beyond"
    for n in ("sim_fig8", "sim_fig9"):
        assert pos[(n, True)] > pos[("fig7", False)]
        assert pos[(n, True)] > pos[(f"avg_{n[4:]}", False)]
    assert pos[("centre_fig8", True)] > pos[("beyond", False)]
    assert pos[("tables", True)] > max(pos[(n, False)] for n in names[:-2])


def _fakes(monkeypatch):
    # stages replaced by fakes (seconds): "beyond" raises a real bug, the others are not
    # available, the modal stage runs for real
    from vibrosync.reproduce.stages import averaging, beyond, motor_map, response, simulation, sync

    def not_here(*args, **kwargs):
        raise NotAvailable("left out of this test")

    def bug(*args, **kwargs):
        raise ZeroDivisionError("a real bug")

    for mod, names in ((response, ("fig2", "fig3", "fig4_5")), (sync, ("fig6", "fig7")),
                       (averaging, ("run",)), (simulation, ("run",)), (motor_map, ("run",))):
        for name in names:
            monkeypatch.setattr(mod, name, not_here)
    monkeypatch.setattr(beyond, "run", bug)


def test_a_failing_stage_side_by_side_is_recorded_as_one_by_one(tmp_path, monkeypatch):
    _fakes(monkeypatch)
    serial = reproduce_pkg.reproduce(tmp_path / "serial", quick=True, workers=1)
    with ThreadPoolExecutor(2) as pool:  # threads: the fakes are seen by the workers
        parallel = reproduce_pkg.reproduce(tmp_path / "parallel", quick=True, workers=2,
                                           executor=pool)
    for result in (serial, parallel):
        assert not result.ok
        rec = result.stage("beyond")
        assert rec.status == "failed" and rec.message == "ZeroDivisionError: a real bug"
        assert "ZeroDivisionError" in rec.detail and "Traceback" in rec.detail
        centre = result.stage("centre_fig8")
        assert centre.status == "not available"
        assert centre.message == "stage failed: ZeroDivisionError: a real bug"
        assert result.stage("modal").status == "ok"
        assert result.stage("write").status == "ok"
    assert _strip(_summary(serial)) == _strip(_summary(parallel))
    md = parallel.report_md.read_text(encoding="utf-8")
    assert "No run at the centre of the locking range (stage failed:" in md


def test_workers_must_be_a_whole_number(tmp_path):
    for bad in (0, -1, 1.5, True):
        with pytest.raises(ParameterError, match="workers"):
            reproduce_pkg.reproduce(tmp_path, quick=True, workers=bad)


def test_the_command_takes_the_number_of_workers(cli, tmp_path, monkeypatch):
    seen = {}

    def fake(out, *, quick=False, progress=None, workers=None):
        seen.update(out=out, quick=quick, workers=workers)
        raise NotAvailable("stop here")  # a VibrosyncError: the command reports it

    monkeypatch.setattr(reproduce_pkg, "reproduce", fake)
    cli("reproduce", "--out", tmp_path / "a", "--quick", "--workers", 3)
    assert seen["workers"] == 3 and seen["quick"] is True
    cli("reproduce", "--out", tmp_path / "b")
    assert seen["workers"] is None  # the library's default: 2 for the full run
    bad = cli("reproduce", "--out", tmp_path / "c", "-w", 0)
    assert bad.exit_code == 2 and "--workers = 0: must be >= 1" in bad.stderr
    assert not (tmp_path / "c").exists()


def test_the_stage_workers_leave_ctrl_c_to_the_run_and_are_terminated_on_failure():
    # the full run's pool is started as the sweeps' local pools are: its workers ignore
    # SIGINT (the run handles Ctrl-C and stops them), run one Numba thread, and a failure
    # terminates a worker still busy with another stage instead of waiting for it
    import signal
    import time

    import numba

    from vibrosync.reproduce.parallel import process_pool
    from vibrosync.sweep.executors import terminate_pool

    pool = process_pool(1)
    try:
        assert pool.submit(signal.getsignal, signal.SIGINT).result() == signal.SIG_IGN
        assert pool.submit(numba.get_num_threads).result() == 1
        busy = pool.submit(time.sleep, 60.0)
        time.sleep(0.2)
        procs = list(pool._processes.values())
        tic = time.monotonic()
        terminate_pool(pool)
        for proc in procs:
            proc.join(timeout=10.0)
            assert not proc.is_alive()
        assert time.monotonic() - tic < 10.0 and busy.done()
    finally:
        pool.shutdown(wait=False, cancel_futures=True)
