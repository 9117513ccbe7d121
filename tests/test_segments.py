"""run_segments (vibrosync.simulation.events): the driver of the compiled steppers between
kicks, shared by simulate() and the generated machines.  A fake stepper that reaches its
target exactly shows the contract: pauses at whole seconds when progress is reported, the
kick applied between segments only, the first failure stops the run."""

from __future__ import annotations

from vibrosync.simulation.events import run_segments


def _fake(fail_at: float | None = None):
    calls: list[tuple[float, float, float]] = []

    def advance(t: float, t1: float, t_pause: float) -> tuple[int, float]:
        calls.append((t, t1, t_pause))
        if fail_at is not None and t < fail_at <= t_pause:
            return 3, fail_at
        return 0, t_pause

    return advance, calls


def test_pauses_each_second_with_progress_and_kicks_between_segments() -> None:
    advance, calls = _fake()
    seen: list[float] = []
    kicks: list[tuple[int, float]] = []
    status, t, wall, n_seg = run_segments(advance, [1.5, 3.0], seen.append,
                                          lambda k, t: kicks.append((k, t)))
    assert (status, t, n_seg) == (0, 3.0, 2) and wall >= 0.0
    assert [c[2] for c in calls] == [1.0, 1.5, 2.0, 3.0]
    assert seen == [1.0, 1.5, 2.0, 3.0]
    assert kicks == [(0, 1.5)]  # after the first segment only, none after the last


def test_without_progress_one_call_per_segment() -> None:
    advance, calls = _fake()
    status, t, _, n_seg = run_segments(advance, [2.5, 4.0], None, lambda k, t: None)
    assert (status, t, n_seg) == (0, 4.0, 2)
    assert calls == [(0.0, 2.5, 2.5), (2.5, 4.0, 4.0)]


def test_first_failure_stops_before_the_next_kick() -> None:
    advance, calls = _fake(fail_at=1.2)
    kicks: list[int] = []
    status, t, _, n_seg = run_segments(advance, [2.0, 5.0], None,
                                       lambda k, t: kicks.append(k))
    assert (status, t, n_seg) == (3, 1.2, 1) and kicks == [] and len(calls) == 1
