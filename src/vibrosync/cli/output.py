"""What the commands print: JSON or a table on stdout, progress on stderr.

- ``--json``: one JSON document on stdout under the package's one policy
  (:func:`vibrosync._json.dumps`: SI units, rad, non-finite numbers as ``null``);
- otherwise a table of (quantity, value, unit) rows (Rich);
- progress bars and stage lines go to stderr only, and only when stderr is a terminal or
  ``VIBROSYNC_PROGRESS=1``, so that a script reading stdout or stderr sees only results,
  errors and warnings.
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from typing import Any

import numpy as np
import typer

from vibrosync._json import dumps
from vibrosync.cli.app import print_warnings

__all__ = ["print_json", "fmt", "print_table", "emit", "progress_bar", "stage_progress"]


def print_json(data: Any) -> None:
    """``data`` as indented JSON on stdout (the package's JSON policy)."""
    typer.echo(dumps(data))


def fmt(value: Any) -> str:
    """A value as table text: numbers to 6 significant digits, sequences comma-separated."""
    if isinstance(value, (list, tuple, np.ndarray)):
        return ", ".join(fmt(v) for v in np.asarray(value).ravel().tolist())
    if isinstance(value, (bool, np.bool_)) or value is None:
        return str(value)
    if isinstance(value, (int, float, np.floating, np.integer)):
        return f"{float(value):.6g}"
    return str(value)


def print_table(title: str, rows: Sequence[tuple[str, Any, str]]) -> None:
    """A table of (quantity, value, unit) rows on stdout."""
    from rich.console import Console
    from rich.table import Table

    table = Table(title=title)
    table.add_column("quantity")
    table.add_column("value", justify="right")
    table.add_column("unit")
    for name, value, unit in rows:
        table.add_row(name, fmt(value), unit)
    Console().print(table)


def emit(
    title: str,
    data: Mapping[str, Any],
    units: Mapping[str, str],
    as_json: bool,
    notes: Sequence[str] | None = None,
) -> None:
    """Print ``data`` as JSON or as a table with the unit of each key.

    With ``notes`` (warnings about the results) JSON output carries a ``warnings`` list and
    table output prints them on stderr.
    """
    if as_json:
        print_json(data if notes is None else {**data, "warnings": list(notes)})
    else:
        print_table(title, [(k, v, units.get(k, "")) for k, v in data.items()])
        print_warnings(notes or ())


@contextmanager
def progress_bar(
    description: str, total: float, *, unit: str | None = None
) -> Iterator[Callable[[float], None]]:
    """A Rich progress bar on stderr (never stdout, so ``--json`` stays clean); yields
    ``update(done)``.  With ``unit`` it shows done/total, the rate and the time left.

    Shown when stderr is a terminal, or when ``VIBROSYNC_PROGRESS=1``; otherwise Rich is
    not even imported (a few tens of ms of a command's start-up).
    """
    forced = bool(os.environ.get("VIBROSYNC_PROGRESS"))
    if not forced and not _may_be_terminal():
        yield lambda done: None
        return
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        ProgressColumn,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )
    from rich.text import Text

    class _Rate(ProgressColumn):
        def render(self, task: Any) -> Text:
            speed = task.finished_speed or task.speed
            return Text(f"{speed:.3g} {unit}/s" if speed else f"- {unit}/s")

    console = Console(stderr=True, force_terminal=True if forced else None)
    columns: list[Any] = [TextColumn("{task.description}"), BarColumn()]
    if unit is not None:
        columns += [MofNCompleteColumn(), TextColumn(unit), _Rate(), TimeElapsedColumn()]
    else:
        columns.append(TextColumn("{task.percentage:>5.1f}%"))
    columns.append(TimeRemainingColumn())
    with Progress(
        *columns,
        console=console,
        transient=not forced,
        disable=not console.is_terminal and not forced,
    ) as progress:
        task = progress.add_task(description, total=total)
        yield lambda done: progress.update(task, completed=done)


def _may_be_terminal() -> bool:
    """False only where Rich's ``Console(stderr=True).is_terminal`` is False too: stderr is
    not a terminal and neither ``TTY_COMPATIBLE=1`` nor ``FORCE_COLOR`` says otherwise."""
    if os.environ.get("TTY_COMPATIBLE") == "1" or os.environ.get("FORCE_COLOR"):
        return True
    try:
        return bool(sys.stderr.isatty())
    except (AttributeError, ValueError):  # no stream, or a closed one
        return False


@contextmanager
def stage_progress() -> Iterator[Any]:
    """``report.reproduce`` progress on stderr: "stage i of N", elapsed time, an estimate
    of the time left (the mean stage time so far times the stages left: stages differ a
    lot, so it is rough and says so).

    Shown, like the progress bars, when stderr is a terminal or ``VIBROSYNC_PROGRESS=1``,
    so that a script reading stderr sees only errors and warnings.
    """
    from rich.console import Console

    console = Console(stderr=True, highlight=False, soft_wrap=True)
    shown = console.is_terminal or bool(os.environ.get("VIBROSYNC_PROGRESS"))
    t0 = time.perf_counter()
    done = {"n": 0}

    def progress(stage: str, status: str = "start", **info: Any) -> None:
        if not shown:
            return
        elapsed = time.perf_counter() - t0
        if status == "start":
            i, total = int(info.get("index", done["n"])) + 1, info.get("total", "?")
            left = ""
            if done["n"] and isinstance(total, int):
                rest = elapsed / done["n"] * (total - done["n"])
                left = f", about {_duration(rest)} left (rough)"
            title = info.get("title", stage)
            console.print(
                f"[bold]stage {i} of {total}[/bold]: {title} "
                f"(elapsed {_duration(elapsed)}{left})"
            )
        else:
            done["n"] += 1
            wall = info.get("wall_s")
            message = info.get("message") or ""
            took = f" in {_duration(float(wall))}" if wall is not None else ""
            console.print(f"  {stage}: {status}{took}{': ' + message if message else ''}")

    yield progress


def _duration(seconds: float) -> str:
    if seconds < 60:
        return f"{seconds:.0f} s"
    return f"{int(seconds // 60)} min {int(seconds % 60):02d} s"
