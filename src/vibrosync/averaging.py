"""Moved to :mod:`vibrosync.analysis.averaging` (layer 5, analysis);
this path keeps working for one release with a DeprecationWarning."""

from vibrosync._compat import moved
from vibrosync.analysis.averaging import *  # noqa: F403

__getattr__ = moved(__name__, "vibrosync.analysis.averaging")
