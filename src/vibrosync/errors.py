"""The exception and warning tree of vibrosync (layer 0: imports nothing from the package).

Every error the package raises on purpose is a :class:`VibrosyncError`; the command line
turns each into one line on stderr and an exit code chosen by its class
(:attr:`VibrosyncError.exit_code`): 2 for bad input (the user can fix the command), 1 for
a run that failed (I/O, a simulation or sweep that could not finish).  Ctrl-C stays a
``KeyboardInterrupt`` in the library (what completed is kept: sweeps resume from their
store); the command line reports it in one line with exit code 130.  Anything else that
escapes is a bug and keeps its traceback.

The classes keep the built-in bases they always had (``ParameterError`` is a
``ValueError``, ``SimulationError`` a ``RuntimeError``, ``OutputError`` an ``OSError``),
so ``except ValueError`` in existing code still catches them.  They are re-exported from
the modules that used to define them (``vibrosync.theory.params.ParameterError``, ...).

::

    VibrosyncError
    +-- ParameterError (ValueError)         bad value, name, file entry: exit 2
    |   +-- MotorParameterError             a motor model field
    |   +-- AveragingError                  numerical averaging cannot run on this input
    |   +-- StoreMismatchError              the store holds another sweep
    |   +-- CliError                        a command-line option (syntax, combination)
    +-- OutputError (OSError)               cannot write an output file or folder: exit 1
    +-- RunFailed (RuntimeError)            a computation could not finish: exit 1
    |   +-- SimulationError                 a simulation ended early (status, t_fail)
    |   +-- SweepError                      a sweep could not continue (resumable)
    |   +-- SchedulerError                  the Dask scheduler cannot be reached

    VibrosyncWarning (UserWarning)
    +-- ResonanceWarning                    a closed form evaluated at or near a pole
    +-- SingularWarning                     a closed form without a defined value here
"""

from __future__ import annotations

__all__ = [
    "VibrosyncError",
    "ParameterError",
    "MotorParameterError",
    "AveragingError",
    "StoreMismatchError",
    "CliError",
    "OutputError",
    "RunFailed",
    "SimulationError",
    "SweepError",
    "SchedulerError",
    "VibrosyncWarning",
    "ResonanceWarning",
    "SingularWarning",
    "EXIT_BAD_INPUT",
    "EXIT_RUN_FAILED",
    "EXIT_INTERRUPTED",
]

#: Exit code of the command line for bad input (options, values, files to read).
EXIT_BAD_INPUT = 2
#: Exit code for a run that failed (an output that cannot be written, a run cut short).
EXIT_RUN_FAILED = 1
#: Exit code after Ctrl-C (128 + SIGINT, the shell convention).
EXIT_INTERRUPTED = 130


class VibrosyncError(Exception):
    """Base of every error vibrosync raises on purpose (message: one line)."""

    #: Exit code of the command line for this kind of failure.
    exit_code: int = EXIT_RUN_FAILED


class ParameterError(VibrosyncError, ValueError):
    """A parameter value, name or file entry is invalid.

    The message is a single line naming the field, the offending value and the unit
    expected, e.g. ``M1 = -3.0: must be > 0 (unit: kg)``.
    """

    exit_code = EXIT_BAD_INPUT

    def __init__(self, message: str, *, field_name: str | None = None) -> None:
        super().__init__(message)
        self.field_name = field_name


class MotorParameterError(ParameterError):
    """A motor model field is invalid (name, value and unit in the message)."""


class AveragingError(ParameterError):
    """The numerical averaging cannot be carried out for these inputs."""


class StoreMismatchError(ParameterError):
    """The store holds a different sweep (grid, base parameters or quantity)."""


class CliError(ParameterError):
    """A command-line option is malformed or conflicts with another one."""


class OutputError(VibrosyncError, OSError):
    """An output file or folder cannot be written (missing, read-only, full disk...).

    A failed write leaves the previous file in place, or nothing: outputs go to a
    temporary name in the target folder and are renamed only once complete.
    """

    exit_code = EXIT_RUN_FAILED

    def __str__(self) -> str:
        # OSError's str() shows "[Errno n] ..." only when built with errno; we always pass
        # one message.
        return str(self.args[0]) if self.args else "output error"


class RunFailed(VibrosyncError, RuntimeError):
    """A computation could not finish (what completed is kept where the message says)."""

    exit_code = EXIT_RUN_FAILED


class SimulationError(RunFailed):
    """A simulation did not finish: status, message and the time of failure."""


class SweepError(RunFailed):
    """The sweep could not continue (e.g. a worker process died); the store keeps what
    completed and running the same sweep again resumes."""


class SchedulerError(RunFailed):
    """The Dask scheduler given as the executor cannot be reached."""


class VibrosyncWarning(UserWarning):
    """Base of the warnings vibrosync emits about results that need care."""


class ResonanceWarning(VibrosyncWarning):
    """An undamped closed form evaluated at or near one of its poles (huge or infinite
    values; the damped response is the physical one there)."""


class SingularWarning(VibrosyncWarning):
    """A closed form has no defined value at this parameter set (e.g. no coupling)."""
