"""Scaffolding shared by the figure modules: axes grids, pi-labelled axes, gaps at
jumps of wrapped angles, shared legends, and writing a figure to files (layer 7,
plotting; imports Matplotlib and the layer-0 I/O helpers only).

The helpers only prepare what is drawn (tick positions, a wrapped copy of an angle for
display); none of them computes a physical quantity.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from matplotlib.figure import Figure

__all__ = [
    "axes_grid",
    "pi_axis",
    "pi_ticks",
    "break_jumps",
    "wrap_about",
    "shared_legend",
    "save",
    "grid_map",
]

_PI_TICKS = (0.0, np.pi / 2, np.pi, 3 * np.pi / 2, 2 * np.pi)
_PI_LABELS = ("0", "π/2", "π", "3π/2", "2π")


def save(fig: Figure, stem: str | Any, formats: Sequence[str] = ("png", "svg")) -> list[Any]:
    """Write ``fig`` as ``stem.png`` and ``stem.svg``; return the paths written."""
    from pathlib import Path

    from vibrosync._io import atomic_write_with, output_error

    stem = Path(stem)
    try:
        stem.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise output_error("figure folder", stem.parent, exc) from None
    out = []
    for fmt in formats:
        path = stem.with_suffix("." + fmt)
        # the figures use constrained layout, so no second "tight" layout pass is needed;
        # written to a temporary file and renamed, so a failure leaves no partial image
        atomic_write_with(
            path, lambda fh, fmt=fmt: fig.savefig(fh, format=fmt), what=f"{fmt} figure"
        )
        out.append(path)
    return out


def grid_map(ax: Any, x: np.ndarray, y: np.ndarray, z: np.ndarray, **kwargs: Any) -> Any:
    """Draw ``z`` (shape ``(len(y), len(x))``) over the grid axes ``x``, ``y`` as
    ``pcolormesh(x, y, z, shading="nearest", rasterized=True)`` draws it: one cell per
    value, centred on its grid point, edges half-way between points (and half a step beyond
    the ends); returns the artist (a colour-mapped ScalarMappable, ``kwargs`` its ``cmap``,
    ``norm`` etc.).

    Where both axes are evenly spaced the cells are drawn as one image (``imshow``,
    nearest sampling, the extent of those edges): the same picture, but without a mesh of
    ``len(x) * len(y)`` quads to colour-map and draw at every save (a 1000 x 1000 map took
    seconds per file).  Uneven axes fall back to the mesh.
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    if _even(x) and _even(y):
        dx, dy = (x[-1] - x[0]) / (x.size - 1), (y[-1] - y[0]) / (y.size - 1)
        extent = (x[0] - dx / 2, x[-1] + dx / 2, y[0] - dy / 2, y[-1] + dy / 2)
        return ax.imshow(z, origin="lower", extent=extent, aspect="auto",
                         interpolation="nearest", rasterized=True, **kwargs)
    return ax.pcolormesh(x, y, z, shading="nearest", rasterized=True, **kwargs)


def _even(a: np.ndarray) -> bool:
    """True for an increasing 1-D axis of at least two evenly spaced values."""
    if a.ndim != 1 or a.size < 2:
        return False
    d = np.diff(a)
    return bool(d[0] > 0 and np.all(np.abs(d - d[0]) <= 1e-9 * abs(d[0])))


def axes_grid(
    axes: Any, nrows: int, ncols: int, figsize: tuple[float, float]
) -> tuple[Figure, Any]:
    """``(figure, axes)`` with axes as an (nrows, ncols) object array: the given ``axes``
    reshaped, or a new constrained-layout :class:`~matplotlib.figure.Figure` (no pyplot)."""
    if axes is None:
        fig = Figure(figsize=figsize, layout="constrained")
        axes = fig.subplots(nrows, ncols, squeeze=False)
        return fig, axes
    axes = np.asarray(axes, dtype=object).reshape(nrows, ncols)
    return axes.flat[0].figure, axes


def pi_axis(ax: Any, axis: str = "y") -> None:
    """Limit an axis to [0, 2 pi] with ticks at the multiples of pi/2."""
    if axis == "y":
        ax.set_ylim(0, 2 * np.pi)
        ax.set_yticks(_PI_TICKS, _PI_LABELS)
    else:
        ax.set_xlim(0, 2 * np.pi)
        ax.set_xticks(_PI_TICKS, _PI_LABELS)


def break_jumps(y: np.ndarray, jump: float = 1.0) -> np.ndarray:
    """Insert NaN where consecutive samples jump by more than ``jump`` (no vertical lines)."""
    y = np.asarray(y, dtype=float).copy()
    if y.size > 1:
        big = np.abs(np.diff(y)) > jump
        y[1:][big] = np.nan
    return y


def wrap_about(values: Any, centre: float) -> np.ndarray:
    """Values wrapped into [centre - pi, centre + pi)."""
    return np.mod(np.asarray(values, dtype=float) - centre + np.pi, 2 * np.pi) + centre - np.pi


def pi_ticks(ax: Any, lo: float, hi: float) -> None:
    """y ticks at the multiples of pi/2 in [lo, hi], labelled in pi."""
    names = {0: "0", 1: "π/2", 2: "π", 3: "3π/2", 4: "2π"}
    ks = range(int(np.ceil(lo / (np.pi / 2))), int(np.floor(hi / (np.pi / 2))) + 1)
    ticks, labels = [], []
    for k in ks:
        a = abs(k)
        text = names.get(a, f"{a / 2:g}π" if a % 2 == 0 else f"{a}π/2")
        ticks.append(k * np.pi / 2)
        labels.append(("−" if k < 0 else "") + text)
    ax.set_yticks(ticks, labels)


def shared_legend(fig: Figure, artists: Sequence[Any], ncol: int | None = None) -> None:
    """One legend below all panels, one entry per distinct label."""
    seen: dict[str, Any] = {}
    for artist in artists:
        seen.setdefault(artist.get_label(), artist)
    fig.legend(list(seen.values()), list(seen), loc="outside lower center",
               ncol=ncol or len(seen))
