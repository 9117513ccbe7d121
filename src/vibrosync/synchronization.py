"""Moved to :mod:`vibrosync.theory.synchronization` (layer 1, the closed-form theory);
this path keeps working for one release with a DeprecationWarning."""

from vibrosync._compat import moved
from vibrosync.theory.synchronization import *  # noqa: F403

__getattr__ = moved(__name__, "vibrosync.theory.synchronization")
