"""Atomic writers: a reader never sees a half-written file or a half-built output folder.

Each file is written to a temporary file in the same folder, flushed to disk and moved into
place with :func:`os.replace`. :func:`output_folder` builds a whole folder the same way.
"""

from __future__ import annotations

import contextlib
import dataclasses
import enum
import hashlib
import json
import math
import os
import re
import secrets
import shutil
import signal
import threading
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import IO, Any

import numpy as np

try:
    import fcntl
except ImportError:  # pragma: no cover - Windows
    fcntl = None

__all__ = [
    "OUTPUT_FILES",
    "OutputFolderBusy",
    "atomic_write",
    "jsonable",
    "output_file",
    "output_folder",
    "remove",
    "working_folder",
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


@contextlib.contextmanager
def _temporary_sibling(path: Path) -> Iterator[Path]:
    """A temporary file next to ``path`` that replaces ``path`` if the block succeeds."""
    tmp = _SiblingNames(path).temporary("tmp")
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
    """``obj`` as plain JSON data: numpy values to Python, non-finite floats to ``None``,
    complex numbers (points ``x + iy``) to ``[x, y]``.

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
    if isinstance(obj, complex):
        return [jsonable(obj.real), jsonable(obj.imag)]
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
def output_file(path: str | os.PathLike[str], overwrite: bool = False) -> Iterator[Path]:
    """A temporary file to write that becomes ``path`` when the block succeeds.

    The rule of :func:`output_folder`, for one file: ``path`` may not be a symbolic link, a
    folder or a protected folder; an existing file is refused unless ``overwrite``; one
    writer at a time; if the block raises, nothing is left behind (no temporary file, no
    lock, no parent folder this call created). The temporary name ends with ``path``'s
    suffix (writers that pick the format by the extension, such as Pillow's and ffmpeg's,
    see the right one).
    """
    target = _target(path, "output file")
    if target.is_dir():
        raise FileExistsError(f"output file {target} is a folder")
    if target.exists() and not overwrite:
        raise FileExistsError(f"output file {target} exists; pass --overwrite to replace it")
    names = _SiblingNames(target)
    with _parents(target), _locked(names.lock, target):
        names.remove_stale_temporaries()
        tmp = names.temporary("tmp" + target.suffix)
        try:
            yield tmp
            with _signals_deferred():
                os.replace(tmp, target)
        except BaseException:
            tmp.unlink(missing_ok=True)
            raise
    _fsync_dir(target.parent)


OUTPUT_FILES = ("summary.json", "trajectory.csv", "trajectory.png", "trajectory.nc", "vortices.csv")
"""The files ``hydrosleigh simulate`` writes: all that ``overwrite`` may replace."""


class OutputFolderBusy(FileExistsError):
    """Another writer holds the lock of the output folder."""


@contextlib.contextmanager
def output_folder(
    path: str | os.PathLike[str],
    overwrite: bool = False,
    replaceable: tuple[str, ...] = OUTPUT_FILES,
) -> Iterator[Path]:
    """Build an output folder in a temporary sibling and move it to ``path`` at the end.

    The rules:

    - Only one writer at a time: a lock file (a hidden sibling of ``path``, held with
      ``flock`` and removed at the end) refuses a second writer with :class:`OutputFolderBusy`.
    - If the block raises (a ``KeyboardInterrupt`` or a signal turned into an exception
      included), nothing is left behind: neither the folder, nor the lock, nor any parent
      folder this call created; an older folder at ``path`` is untouched.
    - ``path`` may not be a symbolic link, nor the root, your home folder, the current
      folder or a folder that contains one of them (so ``.``, ``..``, ``/`` and ``~``).
    - An existing non-empty folder is refused unless ``overwrite`` is true, and is replaced
      only if it holds nothing but regular files named in ``replaceable`` (so a wrong
      ``path`` cannot delete other files). The old files are first moved aside; the new
      folder is installed only if that worked, and if installing fails they are put back.
    - The hidden names of the temporary folder and the lock fit in the file system's
      ``NAME_MAX`` for any legal ``path``; temporary folders of killed runs are removed by the
      next run to the same ``path``.

    Parameters
    ----------
    path
        The folder to create.
    overwrite
        Replace an existing non-empty folder of the ``replaceable`` files.
    replaceable
        Names of the files an overwrite may delete.

    Yields
    ------
    Path
        The temporary folder to write into.

    Raises
    ------
    FileExistsError
        If ``path`` is a non-empty folder and ``overwrite`` is false, holds other files, is
        not a folder, or another writer holds the lock (:class:`OutputFolderBusy`).
    ValueError
        If ``path`` is a symbolic link or a protected folder (above).
    """
    target = _target(path, "output folder")
    names = _SiblingNames(target)
    with _parents(target), _locked(names.lock, target):
        _check_folder(target, overwrite, replaceable)
        names.remove_stale_temporaries()
        tmp = names.temporary("tmp")
        tmp.mkdir()
        try:
            yield tmp
            with _signals_deferred():
                _install(tmp, target, overwrite, replaceable, names)
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)
            raise
    _fsync_dir(target.parent)


@contextlib.contextmanager
def working_folder(
    path: str | os.PathLike[str], replaceable: tuple[str, ...], marker: str
) -> Iterator[Path]:
    """An output folder built in place, for a run that can be continued after a kill.

    The rule of :func:`output_folder`, except that the folder is written where it is: the
    lock is held for the whole block; ``path`` must be new, empty, or an earlier run's
    (it holds ``marker`` and nothing but ``replaceable`` files and folders, and their
    temporaries, which are removed), so that the block may delete any of those (an
    overwrite, with :func:`remove`). If the block raises, the folder stays if it holds
    anything (the run can be continued), otherwise it goes with the parent folders this
    call made.

    Raises
    ------
    FileExistsError, ValueError
        As :func:`output_folder`; also for a folder that holds files of someone else.
    """
    target = _target(path, "output folder")
    names = _SiblingNames(target)
    made = not target.exists()
    inner = [_SiblingNames(target / name) for name in replaceable]
    with _parents(target), _locked(names.lock, target):
        _check_folder(target, True, (*replaceable, *(n.pattern(n.stem) for n in inner)), True)
        for temporaries in inner:
            temporaries.remove_stale_temporaries()
        if target.is_dir() and os.listdir(target) and not (target / marker).is_file():
            raise FileExistsError(
                f"output folder {target} holds no {marker}, so no run of this command "
                "wrote it: move its files away or choose another folder"
            )
        try:
            yield target
        except BaseException:
            if made and target.is_dir() and not any(target.iterdir()):
                target.rmdir()
            raise


def remove(path: Path) -> None:
    """Remove the file or folder ``path``, if there is one."""
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path)
    else:
        path.unlink(missing_ok=True)


@contextlib.contextmanager
def _parents(target: Path) -> Iterator[None]:
    """Create the parent folders of ``target``; remove those it made if the block raises."""
    created = [p for p in (target.parent, *target.parent.parents) if not p.exists()]
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        yield
    except BaseException:
        for parent in created:  # deepest first
            with contextlib.suppress(OSError):
                parent.rmdir()
        raise


def _target(path, kind: str) -> Path:
    """``path`` made absolute (``.`` and ``..`` resolved, its parent's links followed), if
    the rule allows it: not a symbolic link, not the root, your home folder, the current
    folder or a folder that contains one of these."""
    raw = os.fspath(path)
    if not isinstance(raw, str) or not raw:
        raise ValueError(f"{kind} must be a non-empty path, got {path!r}")
    absolute = Path(os.path.abspath(raw))
    if absolute.is_symlink():
        raise ValueError(
            f"{kind} {absolute} is a symbolic link; give the path it points to "
            f"({absolute.resolve()}) or another name"
        )
    target = absolute.parent.resolve() / absolute.name if absolute.name else absolute
    home = os.path.expanduser("~")
    protected = {Path.cwd().resolve(): "the current folder"}
    if home != "~":
        protected[Path(home).resolve()] = "your home folder"
    for folder, name in list(protected.items()):
        if target == folder or target in folder.parents:
            what = name if target == folder else f"a folder that contains {name}"
            what = "the root folder" if target == Path(target.anchor) else what
            raise ValueError(
                f"{kind} {target} is {what}; write the output into a new folder instead"
            )
    return target


def _check_folder(target: Path, overwrite: bool, replaceable, folders: bool = False) -> None:
    """Refuse ``target`` unless it is new, empty, or (with ``overwrite``) an earlier run's:
    nothing but ``replaceable`` names (files, or also ``folders``) or patterns."""
    if target.exists() and not target.is_dir():
        raise FileExistsError(f"output path {target} exists and is not a folder")
    if target.is_dir() and any(target.iterdir()):
        if not overwrite:
            raise FileExistsError(
                f"output folder {target} exists and is not empty; "
                "pass overwrite=True (--overwrite) to replace it"
            )
        _replaceable_files(target, replaceable, folders)


def _replaceable_files(folder: Path, replaceable, folders: bool = False) -> list[str]:
    """The names in ``folder``, if all are ``replaceable``: names of regular files (or also
    of ``folders``), or patterns of any entry that is not a link."""
    names = sorted(os.listdir(folder))

    def ours(name: str) -> bool:
        entry = folder / name
        if entry.is_symlink():
            return False
        return any(
            r.fullmatch(name)
            if isinstance(r, re.Pattern)
            else r == name and (entry.is_file() or (folders and entry.is_dir()))
            for r in replaceable
        )

    foreign = [n for n in names if not ours(n)]
    if foreign:
        kinds = ", ".join(r for r in replaceable if isinstance(r, str))
        raise FileExistsError(
            f"output folder {folder} holds {', '.join(foreign[:3])}"
            f"{' and more' if len(foreign) > 3 else ''}, which a run does not write; "
            f"overwrite replaces only a folder of {kinds}: "
            "move those away or choose another folder"
        )
    return names


def _install(tmp: Path, target: Path, overwrite: bool, replaceable, names) -> None:
    """Move ``tmp`` to ``target``; an existing folder's files are moved aside first, put
    back if the move fails, and deleted only once the new folder is in place."""
    if not (overwrite and target.is_dir()):
        os.rename(tmp, target)  # replaces an empty folder; refuses a non-empty one
        return
    old = _replaceable_files(target, replaceable)
    trash = names.temporary("old")
    trash.mkdir()
    moved: list[str] = []
    try:
        for name in old:
            os.rename(target / name, trash / name)
            moved.append(name)
        os.rename(tmp, target)
    except BaseException:
        for name in reversed(moved):
            os.rename(trash / name, target / name)
        trash.rmdir()
        raise
    shutil.rmtree(trash)


class _SiblingNames:
    """Hidden names next to ``target`` for its lock and temporary folders:
    ``.NAME.hydrosleigh-lock``, ``.NAME.<12 hex>.tmp``; a ``NAME`` too long for ``NAME_MAX``
    is cut and suffixed with a hash of the whole name."""

    def __init__(self, target: Path) -> None:
        self.parent = target.parent
        try:
            name_max = os.pathconf(self.parent, "PC_NAME_MAX")
        except (AttributeError, OSError, ValueError):
            name_max = 255
        raw = os.fsencode(target.name)
        if len(raw) + len("..hydrosleigh-lock") > name_max:
            digest = hashlib.sha256(raw).hexdigest()[:12]
            raw = raw[: name_max - 40] + b"~" + digest.encode()
        self.stem = os.fsdecode(raw)
        self.lock = self.parent / f".{self.stem}.hydrosleigh-lock"

    def temporary(self, kind: str) -> Path:
        """An unused name ``.NAME.<12 hex>.kind`` (created with the umask's permissions,
        unlike :mod:`tempfile`, which makes private files)."""
        return self.parent / f".{self.stem}.{secrets.token_hex(6)}.{kind}"

    @staticmethod
    def pattern(stem: str) -> re.Pattern:
        """The names of the temporaries of ``stem``: ``.STEM.<12 hex>.tmp[.SUFFIX]``."""
        return re.compile(rf"\.{re.escape(stem)}\.[0-9a-f]{{12}}\.tmp(\.\w+)?")

    def remove_stale_temporaries(self) -> None:
        """Remove ``.NAME.*.tmp`` folders (and ``.NAME.*.tmp.SUFFIX`` files) of runs that
        were killed (only called under the lock, so no live run owns them)."""
        pattern = self.pattern(self.stem)
        if not self.parent.is_dir():
            return
        for entry in os.listdir(self.parent):
            if pattern.fullmatch(entry):
                stale = self.parent / entry
                if stale.is_dir() and not stale.is_symlink():
                    shutil.rmtree(stale, ignore_errors=True)
                else:
                    stale.unlink(missing_ok=True)


@contextlib.contextmanager
def _locked(lock: Path, target: Path) -> Iterator[None]:
    """Hold ``lock`` (``flock``; exclusive creation where there is no ``fcntl``)."""
    message = (
        f"output folder {target} is being written by another run (lock {lock}); "
        "wait for it to finish or choose another folder"
    )
    if fcntl is None:  # pragma: no cover - Windows
        try:
            fd = os.open(lock, os.O_WRONLY | os.O_CREAT | os.O_EXCL)
        except FileExistsError:
            raise OutputFolderBusy(message) from None
    else:
        while True:
            fd = os.open(lock, os.O_WRONLY | os.O_CREAT | getattr(os, "O_CLOEXEC", 0), 0o666)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                os.close(fd)
                raise OutputFolderBusy(message) from None
            try:  # the lock file may have been removed by its last holder meanwhile
                if os.path.samestat(os.fstat(fd), os.stat(lock)):
                    break
            except FileNotFoundError:
                pass
            os.close(fd)
    try:
        yield
    finally:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(lock)
        os.close(fd)


@contextlib.contextmanager
def _signals_deferred() -> Iterator[None]:
    """Hold back SIGINT and SIGTERM while the folder is moved in place, so that the move is
    not cut in half; a signal that came meanwhile is raised again at the end of the block.
    (Python runs signal handlers in the main thread only, so only there can it be done.)"""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    pending: list[int] = []
    previous = {}
    for sig in (signal.SIGINT, signal.SIGTERM):
        if signal.getsignal(sig) not in (signal.SIG_IGN, None):
            previous[sig] = signal.signal(sig, lambda signum, frame: pending.append(signum))
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        if pending:
            signal.raise_signal(pending[0])
