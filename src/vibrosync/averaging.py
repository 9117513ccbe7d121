"""Moved to :mod:`vibrosync.analysis.averaging` (layer 5, analysis); this path keeps working for
one release with a DeprecationWarning."""

import warnings

from vibrosync.analysis import averaging as _target
from vibrosync.analysis.averaging import *  # noqa: F403

warnings.warn(
    "vibrosync.averaging moved to vibrosync.analysis.averaging; this import path will be removed",
    DeprecationWarning,
    stacklevel=2,
)


def __getattr__(name: str):
    return getattr(_target, name)
