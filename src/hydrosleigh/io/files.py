"""Atomic writers: a reader never sees a half-written file or a half-built output folder.

Each file is written to a temporary file in the same folder, flushed to disk and moved into
place with :func:`os.replace`. :func:`output_folder` builds a whole folder the same way.
"""

from __future__ import annotations

import contextlib
import dataclasses
import enum
import json
import math
import os
import secrets
import shutil
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import IO, Any

import numpy as np

__all__ = [
    "atomic_write",
    "jsonable",
    "output_folder",
    "write_csv",
    "write_json",
    "write_netcdf",
]


def _fsync_dir(folder: Path) -> None:
    fd = os.open(folder, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _sibling(path: Path, suffix: str) -> Path:
    """An unused hidden name next to ``path`` (created with the umask's permissions, unlike
    :mod:`tempfile`, which makes private files)."""
    return path.with_name(f".{path.name}.{secrets.token_hex(6)}{suffix}")


@contextlib.contextmanager
def _temporary_sibling(path: Path) -> Iterator[Path]:
    """A temporary file next to ``path`` that replaces ``path`` if the block succeeds."""
    tmp = _sibling(path, ".tmp")
    tmp.touch(exist_ok=False)
    try:
        yield tmp
        fd = os.open(tmp, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    _fsync_dir(path.parent)


@contextlib.contextmanager
def atomic_write(path: str | os.PathLike[str], binary: bool = False) -> Iterator[IO]:
    """Open ``path`` for writing, atomically: the file appears complete or not at all.

    Examples
    --------
    >>> with atomic_write("figure.png", binary=True) as f:  # doctest: +SKIP
    ...     fig.savefig(f, format="png")
    """
    with _temporary_sibling(Path(path)) as tmp:
        with open(tmp, "wb" if binary else "w", encoding=None if binary else "utf-8") as f:
            yield f


def write_csv(path: str | os.PathLike[str], columns: Mapping[str, np.ndarray]) -> None:
    """Write equal-length 1-D ``columns`` as CSV: a header row, then rows in ``%.17g``.

    ``%.17g`` round-trips every float64 exactly.
    """
    names = list(columns)
    data = [np.asarray(columns[n], dtype=float) for n in names]
    if not data or any(d.ndim != 1 or d.shape != data[0].shape for d in data):
        raise ValueError("columns must be a non-empty mapping of equal-length 1-D arrays")
    with atomic_write(path) as f:
        np.savetxt(
            f, np.column_stack(data), fmt="%.17g", delimiter=",", header=",".join(names),
            comments="",
        )  # fmt: skip


def jsonable(obj: Any) -> Any:
    """``obj`` as plain JSON data: numpy values to Python, non-finite floats to ``None``.

    Mappings, sequences, numpy arrays, dataclasses and enums are converted recursively.
    """
    if isinstance(obj, enum.Enum):
        return jsonable(obj.value)
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: jsonable(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, Mapping):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, np.ndarray | list | tuple):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def write_json(path: str | os.PathLike[str], obj: Any) -> None:
    """Write ``jsonable(obj)`` as indented JSON (strict: no NaN or Infinity literals)."""
    text = json.dumps(jsonable(obj), indent=2, allow_nan=False)
    with atomic_write(path) as f:
        f.write(text + "\n")


def write_netcdf(path: str | os.PathLike[str], dataset) -> None:
    """Write an ``xarray.Dataset`` to netCDF, atomically."""
    with _temporary_sibling(Path(path)) as tmp:
        dataset.to_netcdf(tmp)


@contextlib.contextmanager
def output_folder(path: str | os.PathLike[str], overwrite: bool = False) -> Iterator[Path]:
    """Build an output folder in a temporary sibling and move it to ``path`` at the end.

    If the block raises, nothing is left behind: neither the folder nor any parent folder
    this call created. A folder already at ``path`` is replaced only when the block succeeds.

    Parameters
    ----------
    path
        The folder to create.
    overwrite
        Replace an existing non-empty folder instead of refusing it.

    Yields
    ------
    Path
        The temporary folder to write into.

    Raises
    ------
    FileExistsError
        If ``path`` is a non-empty folder and ``overwrite`` is false, or is not a folder.
    """
    path = Path(path).absolute()
    if path.exists() and not path.is_dir():
        raise FileExistsError(f"output path {path} exists and is not a folder")
    if path.is_dir() and any(path.iterdir()) and not overwrite:
        raise FileExistsError(
            f"output folder {path} exists and is not empty; "
            "pass overwrite=True (--overwrite) to replace it"
        )
    created = [p for p in (path.parent, *path.parent.parents) if not p.exists()]
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = _sibling(path, ".tmp")
    tmp.mkdir()
    try:
        yield tmp
        if path.is_dir():
            old = _sibling(path, ".old")
            os.replace(path, old)
            try:
                os.replace(tmp, path)
            except BaseException:
                os.replace(old, path)
                raise
            shutil.rmtree(old)
        else:
            os.replace(tmp, path)
        _fsync_dir(path.parent)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        for parent in created:  # deepest first
            with contextlib.suppress(OSError):
                parent.rmdir()
        raise
