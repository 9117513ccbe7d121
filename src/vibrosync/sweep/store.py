"""Where a sweep's results go: NumPy arrays in memory, or a resumable Zarr store (layer 6).

A sink receives each task's :class:`~vibrosync.sweep.tasks.ChunkResult` with its block of
the design (:func:`~vibrosync.sweep.designs.blocks`) and says which chunks are already
done (:meth:`ZarrSink.pending`).  :func:`open_sweep` reads a store back as an
:class:`xarray.Dataset`.

Store layout (format :data:`STORE_FORMAT`, Zarr v3; stores written by earlier versions of
this package open and resume unchanged):

* root attribute :data:`SPEC_ATTR` -- the sweep specification as JSON text (format,
  design spec, its description, base parameters, quantity key, block shape), written
  last when the store is created; :data:`INIT_ATTR` marks a store still being created;
* one array per coordinate, one per output (float64, ``units`` attribute) and
  ``wall_time``, ``message``, ``status``, all chunked by the task block, so a task writes
  whole Zarr chunks that no other task touches;
* :data:`DONE_ARRAY` -- one int8 completion flag per task chunk (one file per flag),
  written after the chunk's data; :data:`LOCK_FILE` -- the advisory ``flock`` of the
  one process writing the store.

Resume contract: a store is resumed only by the same sweep (:func:`check_spec`: same
format, design, base parameters and quantity key), with the block shape it was created
with; flagged chunks are never recomputed, unflagged ones are overwritten in place.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from vibrosync._io import output_error
from vibrosync._json import jsonable
from vibrosync.errors import OutputError, StoreMismatchError, SweepError
from vibrosync.sweep.designs import Design, MonteCarlo, block_size, blocks
from vibrosync.sweep.tasks import ChunkResult

__all__ = ["DONE_ARRAY", "INIT_ATTR", "LOCK_FILE", "SPEC_ATTR", "STORE_FORMAT", "MemorySink",
           "ZarrSink", "open_sweep", "spec_json", "sweep_spec"]

#: Version of the store layout written into the store's attributes.
STORE_FORMAT = 1
#: Root attribute holding the sweep specification (JSON text) once the store is complete.
SPEC_ATTR = "vibrosync_sweep"
#: Root attribute present while a new store is being initialised.
INIT_ATTR = "vibrosync_sweep_initializing"
#: Per-chunk completion flags (int8, one Zarr chunk per flag so each flag is its own file).
DONE_ARRAY = "_sweep/done"
#: Advisory lock file (inside the store) held by the process writing it.
LOCK_FILE = "_sweep/done/writer.lock"  # inside an array: not a hierarchy member


def spec_json(value: Any) -> str:
    """JSON text of a specification: the package's policy (:mod:`vibrosync._json`), keys
    sorted so that the same sweep always writes the same text."""
    return json.dumps(jsonable(value), sort_keys=True)


def sweep_spec(design: Design, base_params: Any, quantity_key: str) -> dict[str, Any]:
    """What identifies a sweep in its store (without the block shape, added on creation)."""
    return {
        "format": STORE_FORMAT,
        "design": design.spec(),
        "describe": design.describe(),
        "base_params": json.loads(spec_json(base_params.to_dict())),
        "quantity": quantity_key,
    }



class MemorySink:
    """Results held in NumPy arrays (``store=None``); nothing is ever pending."""

    def __init__(self, design: Design, units: Mapping[str, str]) -> None:
        self.design = design
        self.shape = design.shape
        self.units = dict(units)
        self.vars: dict[str, np.ndarray] = {}
        self.status = np.full(self.shape, "", dtype=object)
        self.message = np.full(self.shape, "", dtype=object)
        self.wall = np.full(self.shape, np.nan)

    def pending(self, n_chunks: int) -> np.ndarray:
        return np.zeros(n_chunks, dtype=bool)

    def write(self, chunk: int, block: tuple[slice, ...], result: ChunkResult) -> None:
        bshape = tuple(s.stop - s.start for s in block)
        for name, col in result.values.items():
            arr = self.vars.get(name)
            if arr is None:
                arr = self.vars[name] = np.full(self.shape, np.nan)
            arr[block] = col.reshape(bshape)
        self.wall[block] = result.wall.reshape(bshape)
        self.message[block] = np.array(result.message, dtype=object).reshape(bshape)
        self.status[block] = np.array(result.status, dtype=object).reshape(bshape)

    def dataset(self, spec: str) -> Any:
        import xarray as xr

        dims = self.design.dims
        ds = xr.Dataset(coords=self.design.coords())
        for name, arr in sorted(self.vars.items()):
            ds[name] = (dims, arr, _var_attrs(name, self.units))
        ds["wall_time"] = (dims, self.wall, _WALL_ATTRS)
        ds["message"] = (dims, self.message, _MESSAGE_ATTRS)
        ds["status"] = (dims, self.status, _STATUS_ATTRS)
        ds.attrs[SPEC_ATTR] = spec
        ds.attrs["n_points"] = int(np.prod(self.shape))
        ds.attrs["n_done"] = int(np.count_nonzero(self.status != ""))
        return ds


_STATUS_ATTRS = {
    "description": '"ok"; "error" (the point raised, see message); a simulation status '
    '("diverged", "stalled", "nonfinite"); "" = not computed yet'
}
_MESSAGE_ATTRS = {"description": "error or solver message of the point, '' if none"}
_WALL_ATTRS = {"units": "s", "description": "wall time of the point in its worker"}


def _var_attrs(name: str, units: Mapping[str, str]) -> dict[str, str]:
    return {"units": units[name]} if name in units else {}


class ZarrSink:
    """Results written chunk by chunk into a Zarr (v3) directory store (layout: the module
    docstring); opening an existing store checks its spec and takes the writer's lock."""

    def __init__(
        self,
        path: str | os.PathLike[str],
        design: Design,
        block: tuple[int, ...],
        n_chunks: int,
        spec: dict[str, Any],
        units: Mapping[str, str],
    ) -> None:
        import zarr

        self._lock_file: Any = None
        self.zarr = zarr
        self.path = Path(path)
        self.design = design
        self.block = block
        self.units = dict(units)
        self.dims = list(design.dims)
        self.coord_attr = (
            " ".join(n for n in design.coords() if n not in design.dims)
            if isinstance(design, MonteCarlo)
            else ""
        )
        existing = _read_spec(self.path)
        try:
            if existing is None:
                self._create(spec, n_chunks)
                self._lock()
            else:
                check_spec(self.path, existing, spec)
                self._lock()
                self.block = tuple(existing["block"])
                self.group = zarr.open_group(str(self.path), mode="r+")
                # Temporary files of writes cut short by a kill; the files they were to
                # replace are intact (writes go to a temporary name, then rename).
                for tmp in self.path.rglob("*.partial"):
                    tmp.unlink(missing_ok=True)
            self.done_arr = self.group[DONE_ARRAY]
            self.arrays = {k: self.group[k] for k in self.group.array_keys()}
        except OSError as exc:
            self.close()
            raise self._output_error(exc) from None

    def _output_error(self, exc: OSError) -> OSError:
        """A one-line error for a store that cannot be written (full disk, read-only...)."""
        if isinstance(exc, OutputError):
            return exc
        err = output_error("sweep store", self.path, exc)
        return OutputError(
            f"{err}; completed chunks are kept: fix that and run the same sweep again to resume"
        )

    def _lock(self) -> None:
        """One writer per store: an advisory lock held until the sweep ends (the kernel
        releases it when the process dies, even by kill -9)."""
        import fcntl

        self._lock_file = open(self.path / LOCK_FILE, "a+")  # noqa: SIM115 - held open
        try:
            fcntl.flock(self._lock_file, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            self._lock_file.close()
            raise SweepError(
                f"store {str(self.path)!r} is being written by another running sweep"
            ) from None

    def close(self) -> None:
        if self._lock_file is not None:
            self._lock_file.close()  # releases the lock
            self._lock_file = None

    # -- creation: INIT_ATTR first, spec last, so a half-created store is recognisable
    def _create(self, spec: dict[str, Any], n_chunks: int) -> None:
        zarr = self.zarr
        if self.path.exists() and any(self.path.iterdir()):
            if not _is_initializing(self.path):
                raise StoreMismatchError(
                    f"store {str(self.path)!r} exists and is not a vibrosync sweep store; "
                    "choose another path"
                )
        g = zarr.open_group(str(self.path), mode="w", zarr_format=3)
        g.attrs[INIT_ATTR] = True
        for name, (dims, values) in self.design.coords().items():
            arr = g.create_array(
                name,
                shape=values.shape,
                dtype=values.dtype,
                chunks=values.shape,
                dimension_names=list(dims),
                fill_value=0,
            )
            arr[...] = values
        self.group = g
        self._new_var("wall_time", np.float64, np.nan, _WALL_ATTRS)
        self._new_var("message", str, "", _MESSAGE_ATTRS)
        self._new_var("status", str, "", _STATUS_ATTRS)
        sub = g.require_group("_sweep")
        sub.create_array(
            "done", shape=(n_chunks,), chunks=(1,), dtype="int8", fill_value=0, compressors=None
        )
        spec = dict(spec, block=list(self.block))
        g.attrs.put({SPEC_ATTR: spec_json(spec)})  # one atomic metadata write, the last one

    def _new_var(self, name: str, dtype: Any, fill: Any, attrs: Mapping[str, str]) -> Any:
        attrs = dict(attrs)
        if self.coord_attr:
            attrs["coordinates"] = self.coord_attr
        arr = self.group.create_array(
            name,
            shape=self.design.shape,
            dtype=dtype,
            chunks=self.block,
            dimension_names=self.dims,
            fill_value=fill,
            attributes=attrs,
        )
        return arr

    def pending(self, n_chunks: int) -> np.ndarray:
        done = np.asarray(self.done_arr[...], dtype=bool)
        if done.size != n_chunks:
            raise StoreMismatchError(
                f"store {str(self.path)!r} has {done.size} chunks, expected {n_chunks}"
            )
        return done

    def write(self, chunk: int, block: tuple[slice, ...], result: ChunkResult) -> None:
        try:
            self._write(chunk, block, result)
        except OSError as exc:
            raise self._output_error(exc) from None

    def _write(self, chunk: int, block: tuple[slice, ...], result: ChunkResult) -> None:
        # Data first, the completion flag last: a flag implies complete data.
        bshape = tuple(s.stop - s.start for s in block)
        for name, col in result.values.items():
            arr = self.arrays.get(name)
            if arr is None:
                arr = self.arrays[name] = self._new_var(
                    name, np.float64, np.nan, _var_attrs(name, self.units)
                )
            arr[block] = col.reshape(bshape)
        self.arrays["wall_time"][block] = result.wall.reshape(bshape)
        self.arrays["message"][block] = np.array(result.message, dtype=object).reshape(bshape)
        self.arrays["status"][block] = np.array(result.status, dtype=object).reshape(bshape)
        if result.final:
            self.done_arr[chunk] = 1


def _root_attrs(path: Path) -> dict[str, Any] | None:
    """Attributes of the store's root group (None when there is no readable root)."""
    try:
        meta = json.loads((path / "zarr.json").read_text())
    except (OSError, ValueError):
        return None
    return meta.get("attributes", {})


def _read_spec(path: Path) -> dict[str, Any] | None:
    """The specification of a complete store, None for anything else."""
    attrs = _root_attrs(path)
    if attrs is None:
        return None
    text = attrs.get(SPEC_ATTR)
    if not text or attrs.get(INIT_ATTR):
        return None
    return json.loads(text)


def _is_initializing(path: Path) -> bool:
    attrs = _root_attrs(path)
    return attrs is not None and bool(attrs.get(INIT_ATTR))


def check_spec(path: Path, old: dict[str, Any], new: dict[str, Any]) -> None:
    """Refuse to resume store ``path`` (spec ``old``) with another sweep (spec ``new``)."""
    where = f"store {str(path)!r}"
    if old.get("format") != new["format"]:
        raise StoreMismatchError(
            f"{where}: layout format {old.get('format')}, expected {new['format']}"
        )
    od, nd = old["design"], new["design"]
    if od != nd:
        if od["kind"] != nd["kind"] or od["dims"] != nd["dims"] or od["shape"] != nd["shape"]:
            raise StoreMismatchError(
                f"{where} holds a {od['kind']} over {od['dims']} shape {od['shape']}; requested "
                f"{nd['kind']} over {nd['dims']} shape {nd['shape']} "
                "(use another store to run a different sweep)"
            )
        raise StoreMismatchError(
            f"{where}: same dimensions {nd['dims']} but different coordinate values "
            f"(or Monte-Carlo distributions/seed); requested {new['describe']}, stored "
            f"{old.get('describe')}"
        )
    if old["base_params"] != new["base_params"]:
        diff = sorted(
            k for k in new["base_params"] if old["base_params"].get(k) != new["base_params"][k]
        )
        detail = ", ".join(
            f"{k}: stored {old['base_params'].get(k)!r}, requested {new['base_params'][k]!r}"
            for k in diff[:3]
        )
        raise StoreMismatchError(f"{where} was computed for other base parameters ({detail})")
    if old["quantity"] != new["quantity"]:
        raise StoreMismatchError(
            f"{where} holds quantity {old['quantity']}; requested {new['quantity']}"
        )


def open_sweep(store: str | os.PathLike[str]) -> Any:
    """Open a sweep store as an :class:`xarray.Dataset` (lazy, Dask-backed).

    Works on a store that is still being written or was interrupted: points not computed
    yet have ``status == ""`` and NaN values.  Attributes: ``vibrosync_sweep`` (the JSON
    specification), ``n_points`` and ``n_done`` (points whose chunk is complete).
    """
    import xarray as xr
    import zarr

    path = Path(store)
    spec = _read_spec(path)
    if spec is None:
        raise StoreMismatchError(f"{str(path)!r} is not a complete vibrosync sweep store")
    ds = xr.open_zarr(str(path), consolidated=False, zarr_format=3)
    done = np.asarray(zarr.open_array(str(path / DONE_ARRAY), mode="r")[...], dtype=bool)
    shape = tuple(spec["design"]["shape"])
    parts = blocks(shape, tuple(spec["block"]))
    ds.attrs["n_points"] = int(math.prod(shape))
    ds.attrs["n_done"] = int(sum(block_size(parts[i]) for i in np.flatnonzero(done)))
    extra_coords = [k for k in ds.data_vars if k in spec["design"].get("distributions", {})]
    if extra_coords:
        ds = ds.set_coords(extra_coords)
    return _ordered(ds, [*spec["design"]["dims"], *extra_coords])


_LAST = ("wall_time", "message", "status")


def _ordered(ds: Any, coord_order: list[str]) -> Any:
    """Coordinates in grid order, outputs, then wall_time, message, status."""
    import xarray as xr

    names = [c for c in coord_order if c in ds.coords]
    names += [c for c in ds.coords if c not in names]
    out = xr.Dataset(coords={c: ds.coords[c] for c in names}, attrs=ds.attrs)
    outputs = sorted(k for k in ds.data_vars if k not in _LAST)
    for k in [*outputs, *(k for k in _LAST if k in ds.data_vars)]:
        # status/message as plain Python str objects, the same in memory and from a store
        out[k] = ds[k].astype(object) if ds[k].dtype.kind == "T" else ds[k]
    return out
