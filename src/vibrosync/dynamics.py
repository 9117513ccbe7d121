"""Moved to :mod:`vibrosync.machine.dynamics` (layer 2, the machine);
this path keeps working for one release with a DeprecationWarning."""

from vibrosync._compat import moved
from vibrosync.machine.dynamics import *  # noqa: F403

__getattr__ = moved(__name__, "vibrosync.machine.dynamics")
