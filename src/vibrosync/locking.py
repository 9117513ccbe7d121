"""Moved to :mod:`vibrosync.analysis.locking` (layer 5, analysis); this path keeps working for
one release with a DeprecationWarning."""

import warnings

from vibrosync.analysis import locking as _target
from vibrosync.analysis.locking import *  # noqa: F403

warnings.warn(
    "vibrosync.locking moved to vibrosync.analysis.locking; this import path will be removed",
    DeprecationWarning,
    stacklevel=2,
)


def __getattr__(name: str):
    return getattr(_target, name)
