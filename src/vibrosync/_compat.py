"""Old import paths of moved modules (layer 0): one warning and one forwarding rule."""

from __future__ import annotations

import importlib
import warnings
from collections.abc import Callable
from typing import Any

__all__ = ["moved"]


def moved(old: str, new: str) -> Callable[[str], Any]:
    """Warn that module ``old`` moved to ``new`` and return the ``__getattr__`` that
    forwards every other name to it (kept for one release)."""
    warnings.warn(
        f"{old} moved to {new}; this import path will be removed", DeprecationWarning,
        stacklevel=3,
    )
    target = importlib.import_module(new)

    def __getattr__(name: str) -> Any:
        return getattr(target, name)

    return __getattr__
