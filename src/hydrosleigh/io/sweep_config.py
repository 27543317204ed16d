"""SWEEP.toml: a run configuration plus a ``[sweep]`` table that says what to vary.

::

    [sweep]
    config = "run.toml"          # the base configuration (relative to this file); or give
                                 # its tables ([body], [fin], ... or [sleigh]) in this file
    quantities = ["h0", "period", "region"]
    chunk = 512                  # points per chunk (optional)

    [sweep.grid]                 # the product of the axes, in this order
    "fin.angle" = { start = -1.0, stop = 1.0, num = 21 }
    "fin.contact[0]" = [0.0, 0.5, 1.0]
    "initial.energy_fraction" = { start = 1e-3, stop = 0.9, num = 10, log = true }

or, instead of ``[sweep.grid]``, uniform random points::

    [sweep.sample]
    count = 1000
    seed = 7
    "fluid.kappa" = [-2.0, 2.0]

Every refusal is a :class:`~hydrosleigh.io.ConfigError` naming the table and key.
"""

from __future__ import annotations

import os
import tomllib
from pathlib import Path

from hydrosleigh import _validate as check
from hydrosleigh.io.config import MAX_CONFIG_BYTES, ConfigError

__all__ = ["load_sweep", "load_sweep_text"]

_SWEEP_KEYS = ("config", "quantities", "chunk", "grid", "sample")
_AXIS_KEYS = ("start", "stop", "num", "log")


def _axis(name: str, entry):
    from hydrosleigh.sweep.spec import Axis

    if isinstance(entry, list):
        return Axis(name, values=tuple(entry))
    if not isinstance(entry, dict):
        raise ConfigError(
            f'[sweep.grid] "{name}" must be a list of values or a table '
            f"{{ start, stop, num }}, got {type(entry).__name__}"
        )
    for key in entry:
        if key not in _AXIS_KEYS:
            raise ConfigError(
                f'unknown key [sweep.grid] "{name}" {key} (known keys: {", ".join(_AXIS_KEYS)})'
            )
    return Axis(name, **entry)


def _sample(table: dict):
    from hydrosleigh.sweep.spec import Sample

    table = dict(table)
    count, seed = table.pop("count", None), table.pop("seed", 0)
    if count is None:
        raise ConfigError("missing key [sweep.sample] count")
    ranges = []
    for name, bounds in table.items():
        if not (isinstance(bounds, list) and len(bounds) == 2):
            raise ConfigError(f'[sweep.sample] "{name}" must be [low, high], got {bounds!r}')
        ranges.append((name, *bounds))
    return Sample(count=count, ranges=tuple(ranges), seed=seed)


def _spec_from_document(doc: dict, folder: Path):
    from hydrosleigh.sweep.spec import SweepSpec

    doc = dict(doc)
    sweep = doc.pop("sweep", None)
    if not isinstance(sweep, dict):
        raise ConfigError("missing table [sweep]")
    for key in sweep:
        if key not in _SWEEP_KEYS:
            raise ConfigError(f"unknown key [sweep] {key} (known keys: {', '.join(_SWEEP_KEYS)})")
    if "config" in sweep:
        if doc:
            raise ConfigError(
                "give the base configuration either as [sweep] config = FILE or as tables in "
                f"this file, not both (found [{'], ['.join(doc)}])"
            )
        path = sweep["config"]
        if not isinstance(path, str):
            raise ConfigError(f"[sweep] config must be a file name, got {path!r}")
        try:
            doc = tomllib.loads(_read(folder / path, "[sweep] config"))
        except tomllib.TOMLDecodeError as exc:
            raise ConfigError(f"[sweep] config {path}: invalid TOML: {exc}") from None
        folder = (folder / path).parent
    body = doc.get("body")
    if isinstance(body, dict) and isinstance(body.get("file"), str):  # a measured outline
        doc["body"] = {**body, "file": str((folder / body["file"]).absolute())}
    if "quantities" not in sweep:
        raise ConfigError("missing key [sweep] quantities")
    if ("grid" in sweep) == ("sample" in sweep):
        raise ConfigError("give exactly one of [sweep.grid] or [sweep.sample]")
    grid = sweep.get("grid", {})
    if not isinstance(grid, dict):
        raise ConfigError("[sweep.grid] must be a table")
    if "sample" in sweep and not isinstance(sweep["sample"], dict):
        raise ConfigError("[sweep.sample] must be a table")
    if "grid" in sweep and not grid:
        raise ConfigError("[sweep.grid] is empty: the grid would have no point")
    try:
        return SweepSpec(
            base=doc,
            quantities=sweep["quantities"],
            grid=tuple(_axis(name, entry) for name, entry in grid.items()),
            sample=_sample(sweep["sample"]) if "sample" in sweep else None,
            chunk=sweep.get("chunk"),
        )
    except ConfigError:
        raise
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"[sweep] {exc}") from None


def load_sweep_text(text: str, folder: str | os.PathLike[str] = "."):
    """A :class:`~hydrosleigh.sweep.SweepSpec` from SWEEP.toml text; ``config = FILE`` is
    read relative to ``folder``."""
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"invalid TOML: {exc}") from None
    return _spec_from_document(doc, Path(folder))


def load_sweep(path: str | os.PathLike[str]):
    """Read a SWEEP.toml file (see the module docstring) into a
    :class:`~hydrosleigh.sweep.SweepSpec`.

    The base configuration is checked against the model when the sweep runs
    (:func:`hydrosleigh.sweep.preflight`), before any work.

    Raises
    ------
    ConfigError
        A ``ValueError`` naming the table, key and rule.
    OSError
        If a file cannot be read.
    """
    path = Path(path)
    return load_sweep_text(_read(path, "the sweep"), path.parent)


def _read(path: Path, name: str) -> str:
    """The text of a regular file of at most :data:`~hydrosleigh.io.config.MAX_CONFIG_BYTES`
    (a FIFO or a device is refused before it is opened)."""
    try:
        check.regular_file(name, path, MAX_CONFIG_BYTES)
        return path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{name} {path}: not UTF-8 text ({exc.reason})") from None
    except ValueError as exc:
        raise ConfigError(str(exc)) from None
