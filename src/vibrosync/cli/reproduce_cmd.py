"""The ``reproduce`` command: every figure and table of the paper, and the report.

The ``--out`` folder is checked writable before the first stage; the stages run (side by
side in ``--workers`` processes, by default two for the full run) with their progress on
stderr (:func:`vibrosync.cli.output.stage_progress`).  After Ctrl-C the files
written so far stay in the folder and the same command regenerates everything.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from vibrosync._io import check_output_dir
from vibrosync.cli.app import command, on_interrupt
from vibrosync.cli.output import stage_progress
from vibrosync.errors import CliError

__all__ = ["reproduce_cmd"]


@command("reproduce")
def reproduce_cmd(
    out: Annotated[Path, typer.Option("--out", "-o", help="Output folder.")] = Path(
        "reproduce-out"
    ),
    quick: Annotated[
        bool, typer.Option("--quick", help="Coarse grids and short runs (for tests).")
    ] = False,
    workers: Annotated[
        int | None,
        typer.Option("--workers", "-w", help="Stages side by side in this many processes "
                     "(1: one by one; default 2 for the full run on 2+ cores, 1 with --quick)."),
    ] = None,
) -> None:
    """Regenerate every figure and table of the paper and write report.html/.md/summary.json."""
    if workers is not None and workers < 1:
        raise CliError(f"--workers = {workers}: must be >= 1")
    check_output_dir(out, what="--out folder")  # before the first stage, not after it
    on_interrupt(
        f"reproduction stopped; the files written so far are in {str(out)!r}: run the same "
        "command again to regenerate everything"
    )
    from vibrosync import reproduce as report

    with stage_progress() as progress:
        # the library's default unless --workers is given
        extra = {} if workers is None else {"workers": workers}
        result = report.reproduce(out, quick=quick, progress=progress, **extra)
    typer.echo(f"report written to {Path(out) / 'report.html'}")
    del result
