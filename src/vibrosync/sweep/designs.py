"""Sweep designs: the points a sweep visits, and how they are cut into blocks (layer 6).

A design is a :class:`Grid` (orthogonal named axes, points numbered in C order) or a
:class:`MonteCarlo` sample (dimension ``point``).  Both give the same small interface the
runner and the stores use: ``dims``, ``names`` (the swept quantities), ``shape``, ``size``,
``coords()``, ``block_values(block)`` (flat values at the points of one block),
``broadcast_values()`` (arrays that broadcast against each other, for one vectorized
evaluation of the closed forms, Eq. 10-27 of Hou et al., *Machines* 2025, 13, 534) and
``spec()`` (what a store records to recognise the same design on resume: kind, dims, shape,
seed and distributions, and a SHA-256 of the coordinate values).

:func:`block_shape` and :func:`blocks` partition a design's shape into rectangular blocks:
block ``i`` in C order is task ``i`` and Zarr chunk ``i`` of every stored array, so the
partition is part of the store layout and must not change.

The text syntax of axes and distributions (``--axis``, ``--sample``) lives in
:mod:`vibrosync.syntax`.
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from vibrosync.errors import ParameterError
from vibrosync.syntax import DISTRIBUTIONS

__all__ = ["Design", "Grid", "MonteCarlo", "block_shape", "block_size", "blocks"]


def _as_axis(name: str, values: Any) -> np.ndarray:
    arr = np.asarray(values, dtype=float)
    if arr.ndim == 0:
        arr = arr.reshape(1)
    if arr.ndim != 1 or arr.size == 0:
        raise ParameterError(
            f"sweep axis {name} must be a non-empty 1-d sequence, got shape {arr.shape}",
            field_name=name,
        )
    if not np.all(np.isfinite(arr)):
        raise ParameterError(f"sweep axis {name} has non-finite values", field_name=name)
    arr = arr.copy()
    arr.setflags(write=False)
    return arr


def _sha(arrays: Iterable[np.ndarray]) -> str:
    h = hashlib.sha256()
    for a in arrays:
        h.update(np.ascontiguousarray(a, dtype=np.float64).tobytes())
        h.update(b"|")
    return h.hexdigest()


@dataclass(frozen=True, eq=False)
class Grid:
    """Orthogonal named axes: ``Grid({"kpsi1": np.linspace(2e4, 8e4, 61), "rl": [1, 2]})``.

    Axis names are :class:`Params` fields or axes the quantity accepts (for simulations
    ``motor1.<field>``/``motor2.<field>``); in a sweep of a described machine
    (:class:`vibrosync.machines.Machine`) they are its field paths, e.g.
    ``Grid({"body.screen.mass": [500, 600], "exciter.motor-2.motor.f_supply": [32, 33]})``
    (:mod:`vibrosync.machines.paths`).  The grid's dimensions are the axes in the order
    given; points are numbered in C order.
    """

    axes: Mapping[str, Any]

    def __post_init__(self) -> None:
        if not isinstance(self.axes, Mapping) or not self.axes:
            raise ParameterError("Grid needs a mapping of at least one axis name -> values")
        object.__setattr__(
            self, "axes", {str(k): _as_axis(str(k), v) for k, v in self.axes.items()}
        )

    @property
    def dims(self) -> tuple[str, ...]:
        return tuple(self.axes)

    @property
    def names(self) -> tuple[str, ...]:
        """Swept quantities (here the axes themselves)."""
        return self.dims

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(a.size for a in self.axes.values())

    @property
    def size(self) -> int:
        return math.prod(self.shape)

    def coords(self) -> dict[str, tuple[tuple[str, ...], np.ndarray]]:
        return {k: ((k,), v) for k, v in self.axes.items()}

    def block_values(self, block: tuple[slice, ...]) -> dict[str, np.ndarray]:
        """Values of every axis at each point of ``block`` (flat, C order)."""
        parts = [v[s] for v, s in zip(self.axes.values(), block, strict=True)]
        mesh = np.meshgrid(*parts, indexing="ij")
        return {k: m.ravel() for k, m in zip(self.axes, mesh, strict=True)}

    def broadcast_values(self) -> dict[str, np.ndarray]:
        """Axes reshaped to broadcast against each other (as :meth:`Params.grid`)."""
        k = len(self.axes)
        out = {}
        for i, (name, v) in enumerate(self.axes.items()):
            shape = [1] * k
            shape[i] = v.size
            out[name] = v.reshape(shape)
        return out

    def spec(self) -> dict[str, Any]:
        return {
            "kind": "grid",
            "dims": list(self.dims),
            "shape": list(self.shape),
            "sha256": _sha(self.axes.values()),
        }

    def describe(self) -> str:
        return " x ".join(f"{k}({v.size}: {v[0]:g}..{v[-1]:g})" for k, v in self.axes.items())


@dataclass(frozen=True, eq=False)
class MonteCarlo:
    """Random sample: ``MonteCarlo({"kpsi1": ("uniform", 2e4, 8e4)}, n=1000, seed=1)``.

    Distributions: ``("uniform", lo, hi)``, ``("loguniform", lo, hi)``,
    ``("normal", mean, std)``.  The sample is drawn once, with ``numpy.random.default_rng(
    seed)``, one variable after the other in the order given, so the same arguments give the
    same points.  The dimension is ``point``; the sampled values are coordinates along it.
    """

    distributions: Mapping[str, tuple[Any, ...]]
    n: int
    seed: int = 0
    samples: dict[str, np.ndarray] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if not isinstance(self.distributions, Mapping) or not self.distributions:
            raise ParameterError("MonteCarlo needs a mapping of at least one name -> distribution")
        if int(self.n) != self.n or self.n < 1:
            raise ParameterError(f"MonteCarlo n = {self.n!r}: must be a positive integer")
        object.__setattr__(self, "n", int(self.n))
        rng = np.random.default_rng(self.seed)
        dists: dict[str, tuple[Any, ...]] = {}
        samples: dict[str, np.ndarray] = {}
        for name, dist in self.distributions.items():
            if not isinstance(dist, Sequence) or len(dist) != 3 or dist[0] not in DISTRIBUTIONS:
                raise ParameterError(
                    f"MonteCarlo {name} = {dist!r}: expected (kind, a, b) with kind one of "
                    f"{', '.join(DISTRIBUTIONS)}",
                    field_name=name,
                )
            kind, a, b = dist[0], float(dist[1]), float(dist[2])
            if kind == "uniform":
                if not a <= b:
                    raise ParameterError(f"MonteCarlo {name}: uniform needs lo <= hi, got {a}, {b}")
                x = rng.uniform(a, b, self.n)
            elif kind == "loguniform":
                if not 0 < a <= b:
                    raise ParameterError(
                        f"MonteCarlo {name}: loguniform needs 0 < lo <= hi, got {a}, {b}"
                    )
                x = np.exp(rng.uniform(math.log(a), math.log(b), self.n))
            else:
                if not b >= 0:
                    raise ParameterError(f"MonteCarlo {name}: normal needs std >= 0, got {b}")
                x = rng.normal(a, b, self.n)
            x.setflags(write=False)
            dists[str(name)] = (kind, a, b)
            samples[str(name)] = x
        object.__setattr__(self, "distributions", dists)
        object.__setattr__(self, "samples", samples)

    @property
    def dims(self) -> tuple[str, ...]:
        return ("point",)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(self.samples)

    @property
    def shape(self) -> tuple[int, ...]:
        return (self.n,)

    @property
    def size(self) -> int:
        return self.n

    def coords(self) -> dict[str, tuple[tuple[str, ...], np.ndarray]]:
        out: dict[str, tuple[tuple[str, ...], np.ndarray]] = {
            "point": (("point",), np.arange(self.n, dtype=np.int64))
        }
        out.update({k: (("point",), v) for k, v in self.samples.items()})
        return out

    def block_values(self, block: tuple[slice, ...]) -> dict[str, np.ndarray]:
        (s,) = block
        return {k: v[s] for k, v in self.samples.items()}

    def broadcast_values(self) -> dict[str, np.ndarray]:
        return dict(self.samples)

    def spec(self) -> dict[str, Any]:
        return {
            "kind": "montecarlo",
            "dims": ["point"],
            "shape": [self.n],
            "seed": self.seed,
            "distributions": {k: list(v) for k, v in self.distributions.items()},
            "sha256": _sha(self.samples.values()),
        }

    def describe(self) -> str:
        d = ", ".join(f"{k}~{v[0]}({v[1]:g}, {v[2]:g})" for k, v in self.distributions.items())
        return f"MonteCarlo(n={self.n}, seed={self.seed}: {d})"


#: What ``sweep(..., grid=...)`` visits.
Design = Grid | MonteCarlo


# ---------------------------------------------------------------------- blocks


def block_shape(shape: tuple[int, ...], chunk_size: int) -> tuple[int, ...]:
    """Shape of a rectangular block of about ``chunk_size`` points (last axes first),
    splitting a partly covered axis into equal pieces."""
    remaining = max(1, int(chunk_size))
    block: list[int] = []
    for size in reversed(shape):
        if remaining >= size:
            block.append(size)
            remaining //= size
        else:
            pieces = math.ceil(size / remaining)
            block.append(math.ceil(size / pieces))
            remaining = 1
    return tuple(reversed(block))


def blocks(shape: tuple[int, ...], block: tuple[int, ...]) -> list[tuple[slice, ...]]:
    """All blocks in C order; block ``i`` is Zarr chunk ``i`` of arrays chunked by ``block``."""
    counts = [math.ceil(s / b) for s, b in zip(shape, block, strict=True)]
    out = []
    for idx in np.ndindex(*counts):
        out.append(
            tuple(
                slice(i * b, min((i + 1) * b, s)) for i, b, s in zip(idx, block, shape, strict=True)
            )
        )
    return out


def block_size(block: tuple[slice, ...]) -> int:
    """Number of points in ``block``."""
    return math.prod(s.stop - s.start for s in block)

