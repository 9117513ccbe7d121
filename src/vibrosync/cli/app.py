"""The Typer application, the error contract of every command, Ctrl-C, result warnings.

Contract (every command of :mod:`vibrosync.cli`):

- an expected failure (a :class:`~vibrosync.errors.VibrosyncError`) prints one line
  ``error: ...`` on stderr and exits with the error's code (:mod:`vibrosync.errors`: 2 bad
  input, 1 a run that failed); ``VIBROSYNC_DEBUG=1`` shows its traceback instead;
- Ctrl-C prints one line ``interrupted: ...`` (what was kept, set by the command with
  :func:`on_interrupt`) and exits with 130;
- usage errors of the option parser (an unknown option or command, a value of the wrong
  type) print one line and exit with 2 (:func:`main`);
- anything else is a bug and keeps its traceback;
- warnings about results (:class:`~vibrosync.errors.VibrosyncWarning`) are collected by
  :func:`result_warnings` and printed as ``warning: ...`` lines by :func:`print_warnings`
  (or put into the ``warnings`` list of ``--json`` output by the command).
"""

from __future__ import annotations

import functools
import os
import signal
import sys
import warnings
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from typing import Any, TypeVar

import typer

from vibrosync.errors import EXIT_INTERRUPTED, VibrosyncError, VibrosyncWarning

__all__ = [
    "app",
    "main",
    "cli_errors",
    "command",
    "on_interrupt",
    "result_warnings",
    "print_warnings",
]

app = typer.Typer(
    name="vibrosync",
    help=(
        "Design and analysis of vibrating machines driven by self-synchronizing "
        "eccentric-rotor exciters (Hou et al., Machines 2025, 13, 534)."
    ),
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
)

F = TypeVar("F", bound=Callable[..., Any])


def _one_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return " ".join(text.split()) if text else type(exc).__name__


#: What to tell the user after Ctrl-C in the running command (set by the command).
_INTERRUPT_HINT = {"text": "nothing was written"}


def on_interrupt(text: str) -> None:
    """Set the line printed if the user presses Ctrl-C from here on."""
    _INTERRUPT_HINT["text"] = text


def _exit_now(signum: int, frame: Any) -> None:
    os._exit(EXIT_INTERRUPTED)


def _exit_after_interrupt() -> None:
    """Exit with 130 after a handled Ctrl-C: run the exit handlers (local pools are shut
    down there), flush, and leave without the interpreter's own finalization.

    CPython remembers a KeyboardInterrupt that interrupted code it ran through its
    ``PyRun`` API (as some extension modules do while being imported) even when the
    exception is caught later, and then ends the process by SIGINT (exit -2) after our
    message; ``os._exit`` keeps the promised exit code.
    """
    import atexit

    # the exit handlers are short: a second Ctrl-C ends the process at once instead of
    # interrupting them halfway
    signal.signal(signal.SIGINT, _exit_now)
    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):
            pass
    os._exit(EXIT_INTERRUPTED)


def _by_ctrl_c(exc: BaseException) -> bool:
    """True if ``exc`` was caused by a Ctrl-C: an extension module interrupted while being
    imported (a lazy import inside a command) fails with ``ImportError("initialization
    failed")`` raised from the KeyboardInterrupt."""
    seen: set[int] = set()
    cause: BaseException | None = exc
    while cause is not None and id(cause) not in seen:
        if isinstance(cause, KeyboardInterrupt):
            return True
        seen.add(id(cause))
        cause = cause.__cause__ or cause.__context__
    return False


def cli_errors(func: F) -> F:
    """Turn the package's errors (:class:`~vibrosync.errors.VibrosyncError`) into one line
    on stderr and their exit code, Ctrl-C into exit code 130 (also when it interrupted an
    import); anything else is a bug and keeps its traceback."""

    @functools.wraps(func)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        debug = bool(os.environ.get("VIBROSYNC_DEBUG"))
        _INTERRUPT_HINT["text"] = "nothing was written"
        _INTERRUPT_HINT.pop("seen", None)
        try:
            return func(*args, **kwargs)
        except VibrosyncError as exc:
            if debug:
                raise
            typer.echo(f"error: {_one_line(exc)}", err=True)
            raise typer.Exit(code=exc.exit_code) from None
        except (KeyboardInterrupt, ImportError) as exc:
            if debug or not _by_ctrl_c(exc):
                raise
            _INTERRUPT_HINT["seen"] = "yes"
            typer.echo(f"interrupted: {_INTERRUPT_HINT['text']}", err=True)
            raise typer.Exit(code=EXIT_INTERRUPTED) from None

    return wrapper  # type: ignore[return-value]


def command(name: str, **kwargs: Any) -> Callable[[F], F]:
    """Register a function as the subcommand ``name`` of :data:`app`, its errors handled by
    :func:`cli_errors` (every command of the package is registered this way)."""

    def register(func: F) -> F:
        return app.command(name, **kwargs)(cli_errors(func))

    return register


@contextmanager
def result_warnings() -> Iterator[list[str]]:
    """Collect the package's warnings about results raised inside the block.

    The list is filled when the block ends; other warnings are shown as usual.
    """
    notes: list[str] = []
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", VibrosyncWarning)
        yield notes
    for w in caught:
        if issubclass(w.category, VibrosyncWarning):
            text = " ".join(str(w.message).split())
            if text not in notes:
                notes.append(text)
        else:
            warnings.showwarning(w.message, w.category, w.filename, w.lineno)


def print_warnings(notes: Sequence[str]) -> None:
    """One ``warning: ...`` line on stderr per note."""
    for text in notes:
        typer.echo(f"warning: {text}", err=True)


def main() -> None:
    """Console-script entry point.

    Usage errors found by the option parser (an unknown option or command, a value of the
    wrong type) are printed as one line too, with exit code 2, like the errors the
    commands find themselves.
    """
    try:
        code = app(standalone_mode=False)
    except typer.Abort:
        typer.echo("error: aborted (no input)", err=True)
        sys.exit(1)
    except typer.TyperException as exc:  # the parser's usage errors (click exceptions)
        if type(exc).__name__ == "NoArgsIsHelpError":  # no arguments: the help, as is
            typer.echo(exc.format_message(), err=True)  # type: ignore[attr-defined]
            sys.exit(int(getattr(exc, "exit_code", 2)))
        message = " ".join(str(exc.format_message()).split())  # type: ignore[attr-defined]
        ctx = getattr(exc, "ctx", None)
        hint = f" (see `{ctx.command_path} --help`)" if ctx is not None else ""
        typer.echo(f"error: {message}{hint}", err=True)
        sys.exit(int(getattr(exc, "exit_code", 2)))
    except KeyboardInterrupt:
        typer.echo("interrupted: nothing was written", err=True)
        sys.exit(EXIT_INTERRUPTED)
    if _INTERRUPT_HINT.get("seen"):
        _exit_after_interrupt()
    if code == EXIT_INTERRUPTED:
        # a Ctrl-C outside the command's own body (while the options are parsed or the
        # context is set up): Typer turns it into a silent exit code 130
        typer.echo("interrupted: nothing was written", err=True)
    sys.exit(code if isinstance(code, int) else 0)
