"""Moved to :mod:`vibrosync.machine.motors` (layer 2, the machine); this path keeps working
for one release with a DeprecationWarning."""

import warnings

from vibrosync.machine import motors as _target
from vibrosync.machine.motors import *  # noqa: F403

warnings.warn(
    "vibrosync.motors moved to vibrosync.machine.motors; this import path will be removed",
    DeprecationWarning,
    stacklevel=2,
)


def __getattr__(name: str):
    return getattr(_target, name)
