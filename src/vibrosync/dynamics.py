"""Moved to :mod:`vibrosync.machine.dynamics` (layer 2, the machine); this path keeps working
for one release with a DeprecationWarning."""

import warnings

from vibrosync.machine import dynamics as _target
from vibrosync.machine.dynamics import *  # noqa: F403

warnings.warn(
    "vibrosync.dynamics moved to vibrosync.machine.dynamics; this import path will be removed",
    DeprecationWarning,
    stacklevel=2,
)


def __getattr__(name: str):
    return getattr(_target, name)
