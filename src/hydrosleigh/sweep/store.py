"""The output folder of a sweep: the spec, the flat working store and the final dataset.

::

    DIR/spec.json      the spec and its digest, written first
    DIR/work.zarr/     one flat 1-D array per variable, chunked like the work, and `done`
    DIR/sweep.zarr     the final N-D dataset (or DIR/sweep.nc)

Only the client writes. A chunk's data is written before its ``done`` record, so a chunk
marked done is complete; an interrupted chunk is computed again. The digest is also kept in
the working store's attributes, and a folder with another digest is never continued. When
every chunk is done the final dataset is written lazily (chunk by chunk, with dask's
synchronous scheduler) under a temporary name, moved into place, and the working store is
removed.
"""

from __future__ import annotations

import contextlib
import json
import os
import warnings
from collections.abc import Iterator, Mapping
from pathlib import Path

import numpy as np

from hydrosleigh.io.files import _SiblingNames, _signals_deferred, remove, write_json
from hydrosleigh.sweep.spec import PARAMETERS, SweepSpec

__all__ = ["FINAL", "SWEEP_FILES", "SweepFolder", "estimate_bytes", "to_dataset"]

FINAL = {"zarr": "sweep.zarr", "netcdf": "sweep.nc"}
"""File name of the final dataset, by format."""
SWEEP_FILES = ("spec.json", "work.zarr", *FINAL.values())
"""What a sweep writes in its folder: all that ``overwrite`` may delete."""
UNITS_NOTE = (
    "SI per unit depth of the planar body: lengths in m, times in s, angles in rad, masses "
    "per unit depth in kg m-1, energies per unit depth in kg m s-2 (J m-1); the model is "
    "unit-agnostic, any consistent set of units gives the same numbers"
)


def _require(module: str):
    try:
        return __import__(module)
    except ImportError:
        raise ImportError(
            f"sweeps need {module}: install the sweep extra, pip install 'hydrosleigh[sweep]'"
        ) from None


def variables(spec: SweepSpec) -> dict[str, str]:
    """Flat variables of the working store and their dtypes."""
    out = {name: q.dtype for name, q in spec.outputs.items()}
    if spec.sample is not None:
        out.update(dict.fromkeys(spec.parameters, "f8"))
    return out


def estimate_bytes(spec: SweepSpec) -> int:
    """Disk space of the working store plus the final dataset, uncompressed."""
    per_point = sum(np.dtype(d).itemsize for d in variables(spec).values())
    return 2 * spec.size * per_point + spec.n_chunks * 1024


def _nd_chunks(shape: tuple[int, ...], target: int) -> tuple[int, ...]:
    """Regular chunks of at most about ``target`` points, whole along the last axes."""
    chunks, room = [], max(1, target)
    for n in reversed(shape):
        c = min(n, room)
        chunks.append(c)
        room = max(1, room // c)
    return tuple(reversed(chunks))


def to_dataset(spec: SweepSpec, flat: Mapping[str, object]):
    """The N-D :class:`xarray.Dataset` of a sweep from its flat arrays (numpy or dask)."""
    xr = _require("xarray")
    if spec.sample is not None:
        dims = ("sample",)
        coords = {"sample": ("sample", np.arange(spec.size), {"long_name": "sample number"})}
        for p in spec.parameters:
            units, long_name = PARAMETERS[p]
            coords[p] = ("sample", flat[p], {"units": units, "long_name": long_name})
    else:
        dims = spec.parameters
        coords = {}
        for a in spec.grid:
            units, long_name = PARAMETERS[a.name]
            coords[a.name] = (a.name, np.array(a.array()), {"units": units, "long_name": long_name})
    data = {}
    for q, quantity in spec.outputs.items():
        arr = flat[q]
        if hasattr(arr, "rechunk"):  # dask: reshape, then regular chunks for the writers
            arr = arr.reshape(spec.shape).rechunk(_nd_chunks(spec.shape, spec.chunk))
        else:
            arr = np.asarray(arr).reshape(spec.shape)
        data[q] = (dims, arr, quantity.attrs())
    attrs = {
        "title": "hydrosleigh sweep",
        "Conventions": "CF-1.8",
        "units_convention": UNITS_NOTE,
        "sweep_digest": spec.digest,
        "sweep_spec": json.dumps(spec.to_dict(), sort_keys=True),
        "points": spec.size,
    }
    return xr.Dataset(data, coords=coords, attrs=attrs)


@contextlib.contextmanager
def _zarr_quiet() -> Iterator[None]:
    """Silence the warning zarr-python 3 gives about consolidated metadata (not used here)."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*[Cc]onsolidated metadata.*")
        yield


class SweepFolder:
    """An output folder ``path`` for ``spec``; see the module docstring for its layout."""

    def __init__(self, path: str | os.PathLike[str], spec: SweepSpec, fmt: str = "zarr"):
        if fmt not in FINAL:
            raise ValueError(f"format must be one of {', '.join(FINAL)}, got {fmt!r}")
        self.path, self.spec, self.format = Path(path).absolute(), spec, fmt
        self.work = self.path / "work.zarr"
        self.final = self.path / FINAL[fmt]

    # ---- what is there ----------------------------------------------------------------
    def recorded_digest(self) -> str | None:
        """The digest in ``spec.json``, or ``None`` if the folder holds no sweep."""
        try:
            return json.loads((self.path / "spec.json").read_text(encoding="utf-8"))["digest"]
        except (OSError, ValueError, KeyError, TypeError):
            return None

    def is_complete(self) -> bool:
        return self.final.exists()

    def other_final(self) -> Path | None:
        """A final dataset in the other format, if there is one."""
        for fmt, name in FINAL.items():
            if fmt != self.format and (self.path / name).exists():
                return self.path / name
        return None

    # ---- the working store ------------------------------------------------------------
    def create(self) -> None:
        """Write ``spec.json`` and an empty working store (the folder must hold no sweep)."""
        zarr = _require("zarr")
        self.path.mkdir(parents=True, exist_ok=True)
        spec = self.spec
        write_json(self.path / "spec.json", {"digest": spec.digest, "spec": spec.to_dict()})
        with _zarr_quiet():
            group = zarr.open_group(self.work, mode="w")
            group.attrs["sweep_digest"] = spec.digest
            for name, dtype in variables(spec).items():
                fill = np.nan if dtype == "f8" else -1
                group.create_array(
                    name, shape=(spec.size,), chunks=(spec.chunk,), dtype=dtype, fill_value=fill
                )
            group.create_array(
                "done", shape=(spec.n_chunks,), chunks=(1,), dtype="bool", fill_value=False
            )

    def _group(self, mode: str = "r+"):
        zarr = _require("zarr")
        with _zarr_quiet():
            group = zarr.open_group(self.work, mode=mode)
        if group.attrs.get("sweep_digest") != self.spec.digest:
            raise ValueError(f"working store {self.work} belongs to another sweep")
        return group

    def has_work(self) -> bool:
        return self.work.exists()

    def done(self) -> np.ndarray:
        """Which chunks are complete."""
        return np.asarray(self._group("r")["done"][:], dtype=bool)

    def writer(self):
        """``write(index, result)``: the chunk's data, then its done record."""
        group = self._group()
        arrays = {name: group[name] for name in variables(self.spec)}
        done = group["done"]

        def write(index: int, result: Mapping[str, np.ndarray]) -> None:
            start, stop = self.spec.chunk_bounds(index)
            for name, arr in arrays.items():
                arr[start:stop] = result[name]
            done[index] = True

        return write

    # ---- the final dataset ------------------------------------------------------------
    def finish(self):
        """Write the final dataset from the complete working store; remove the store."""
        dask = _require("dask")
        import dask.array as da

        group = self._group("r")
        if not np.all(group["done"][:]):
            raise RuntimeError(f"{self.work}: not every chunk is done")
        # zarr hands out blocks with an explicit '<' byte order, which netCDF4 warns about
        flat = {
            name: da.from_zarr(group[name]).map_blocks(_native, dtype=np.dtype(dtype))
            for name, dtype in variables(self.spec).items()
        }
        for name in self.spec.parameters if self.spec.sample is not None else ():
            flat[name] = flat[name].compute()  # coordinates are held in memory
        ds = to_dataset(self.spec, flat)
        tmp = _SiblingNames(self.final).temporary("tmp")  # removed by the next run if killed
        try:
            with dask.config.set(scheduler="synchronous"), _zarr_quiet():
                if self.format == "zarr":
                    ds.to_zarr(tmp, mode="w", consolidated=False)
                else:
                    ds.to_netcdf(tmp)
            with _signals_deferred():
                os.replace(tmp, self.final)
                remove(self.work)
        except BaseException:
            remove(tmp)
            raise

    def open(self):
        """The final dataset, lazily (dask arrays)."""
        xr = _require("xarray")
        with _zarr_quiet():
            if self.format == "zarr":
                return xr.open_zarr(self.final, consolidated=False)
            return xr.open_dataset(self.final, chunks={})


def _native(block: np.ndarray) -> np.ndarray:
    return block.astype(block.dtype.newbyteorder("="))
