"""Checks shared by every constructor: each names the parameter and the rule it broke."""

from __future__ import annotations

import math
import os
import stat
from numbers import Integral, Real

import numpy as np

TINY = np.finfo(float).tiny
"""The smallest normal float: quantities that must be resolved may not be below it."""

SPD_MARGIN = 1e-12
"""Smallest eigenvalue that the unit-diagonal form ``S I S`` (``S = diag(I)^(-1/2)``) of a
positive-definite matrix must keep: below it the matrix is singular to within rounding."""


TOL_FLOOR = 1e-14
"""The smallest relative tolerance a self-convergence estimate can reach: it is the
difference of two results each rounded to about ``1e-15`` (a few ``eps``)."""

LENGTHS = (1e-50, 1e50)
"""The sizes a body may have: its added inertia grows as ``size^4`` and the sleigh's
``D = J M - L2^2`` as ``size^6``, which must stay normal floats."""

SLIVER = 1e-4
"""The smallest ``area / size^2`` of a body (a 1 x 2.5e-5 rectangle): the flow solver needs
panels about as fine as the thickness of a thinner one, more than 10^4 nodes, and its
``24 N^2`` bytes are then over 2 GB."""


def real(name: str, value) -> float:
    """``value`` as a finite float, or a ``TypeError``/``ValueError`` that names ``name``."""
    if isinstance(value, bool) or not isinstance(value, Real | np.floating | np.integer):
        raise TypeError(f"{name} must be a real number, got {type(value).__name__} {value!r}")
    try:
        value = float(value)
    except OverflowError:
        raise ValueError(f"{name} must be finite, got an integer too large for a float") from None
    if not math.isfinite(value):
        raise ValueError(f"{name} must be finite, got {value}")
    return value


def positive(name: str, value) -> float:
    """``value`` as a float that is finite and > 0."""
    value = real(name, value)
    if value <= 0.0:
        raise ValueError(f"{name} must be > 0, got {value}")
    return value


def tolerance(name: str, value) -> float:
    """A relative tolerance in ``[TOL_FLOOR, 1)``: below the floor double precision cannot
    reach it."""
    value = positive(name, value)
    if not TOL_FLOOR <= value < 1.0:
        raise ValueError(
            f"{name} must be in [{TOL_FLOOR:g}, 1) (double precision reaches no smaller "
            f"relative error), got {value:g}"
        )
    return value


def length(name: str, value) -> float:
    """A length that sets a body's size: finite and in :data:`LENGTHS`."""
    value = positive(name, value)
    low, high = LENGTHS
    if not low <= value <= high:
        raise ValueError(f"{name} must be in [{low:g}, {high:g}] (a body's size), got {value:g}")
    return value


def complex_number(name: str, value) -> complex:
    """``value`` (a real or complex number, not a bool) as a finite complex number."""
    if isinstance(value, bool) or not isinstance(value, complex | Real | np.number):
        raise TypeError(f"{name} must be a number, got {type(value).__name__} {value!r}")
    try:
        value = complex(value)
    except OverflowError:
        raise ValueError(f"{name} must be finite, got an integer too large for a float") from None
    if not (math.isfinite(value.real) and math.isfinite(value.imag)):
        raise ValueError(f"{name} must be finite, got {value}")
    return value


MAX_NODES = 10**9
"""More boundary nodes than any memory holds (12 kB a node): refused as a number, before the
solver's own budget (its memory estimate, before it allocates) is asked."""


def nodes(name: str, value) -> int:
    """A number of boundary nodes of the flow solver: an integer in ``[32, MAX_NODES]``."""
    value = count(name, value, minimum=32)
    if value > MAX_NODES:
        shown = value if value < 10**20 else f"an integer of {len(str(value))} digits"
        raise ValueError(f"{name} must be <= {MAX_NODES} (about 12 kB of memory a node), "
                         f"got {shown}")  # fmt: skip
    return value


def positive_or_inf(name: str, value) -> float:
    """``value`` as a float that is > 0, ``inf`` allowed (e.g. an unbounded step)."""
    if isinstance(value, Real | np.floating) and value == math.inf:
        return math.inf
    return positive(name, value)


def point(name: str, value, form: str = "(x, y)") -> tuple[float, float]:
    """A pair of finite floats; ``form`` names the pair in messages."""
    try:
        if isinstance(value, str | bytes):
            raise TypeError
        x, y = value
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a pair of numbers {form}, got {value!r}") from None
    return real(f"{name}[0]", x), real(f"{name}[1]", y)


def times(name: str, value) -> np.ndarray:
    """A non-empty 1-D array of finite floats (times, for instance)."""
    if isinstance(value, str | bytes):
        raise TypeError(f"{name} must be an array of real numbers, got {value!r}")
    array = numbers(name, value, "an array of real numbers")
    if array.dtype.kind == "c":
        raise TypeError(f"{name} must be an array of real numbers, got dtype {array.dtype}")
    array = np.atleast_1d(array.astype(float))
    if array.ndim != 1:
        raise ValueError(f"{name} must be 1-D, got shape {array.shape}")
    if array.size == 0:
        raise ValueError(f"{name} must hold at least one time")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be finite, got {array[~np.isfinite(array)][0]}")
    return array


def reals(name: str, value) -> np.ndarray:
    """``value`` (a number or an array of any shape) as an array of real floats; not bool,
    complex, strings or objects. Non-finite entries are left to the caller."""
    if isinstance(value, str | bytes):
        raise TypeError(f"{name} must be a real number or an array of them, got {value!r}")
    array = numbers(name, value, "a real number or an array of them")
    if array.dtype.kind == "c":
        raise TypeError(f"{name} must be real, got dtype {array.dtype}")
    try:
        return array.astype(float)
    except OverflowError:
        raise ValueError(f"{name} must be finite, got an integer too large for a float") from None


def spd(name: str, matrix) -> np.ndarray:
    """A symmetric positive-definite matrix of finite floats, checked at its own scale.

    The test is scale-free: with ``S = diag(m)^(-1/2)`` the matrix ``S m S`` has a unit
    diagonal, and ``m`` is accepted if its smallest eigenvalue is at least
    :data:`SPD_MARGIN`, whatever the sizes of the entries.
    """
    if isinstance(matrix, str | bytes):
        raise TypeError(f"{name} must be a square matrix of real numbers, got {matrix!r}")
    try:
        rows = [list(row) for row in matrix]
    except TypeError:
        raise TypeError(f"{name} must be a square matrix of real numbers") from None
    n = len(rows)
    if n == 0 or any(len(row) != n for row in rows):
        raise ValueError(
            f"{name} must be a square matrix, got rows of lengths {[len(row) for row in rows]}"
        )
    m = np.array(
        [[real(f"{name}[{i}, {j}]", v) for j, v in enumerate(row)] for i, row in enumerate(rows)]
    )
    diagonal = np.diag(m)
    if np.any(diagonal <= 0.0):
        i = int(np.argmax(diagonal <= 0.0))
        raise ValueError(
            f"{name} must be positive definite: its diagonal entry [{i}, {i}] is "
            f"{diagonal[i]}, not > 0"
        )
    root = np.sqrt(diagonal)
    unit = m / root[:, None] / root[None, :]
    if not np.allclose(unit, unit.T, rtol=0.0, atol=1e-12):
        raise ValueError(f"{name} must be symmetric")
    unit = 0.5 * (unit + unit.T)
    smallest = float(np.linalg.eigvalsh(unit)[0])
    if smallest < SPD_MARGIN:
        raise ValueError(
            f"{name} must be positive definite: scaled to a unit diagonal its smallest "
            f"eigenvalue is {smallest:.3g}, below {SPD_MARGIN:g} (singular within rounding)"
        )
    return np.where(m == m.T, m, 0.5 * m + 0.5 * m.T)


def count(name: str, value, minimum: int = 1) -> int:
    """An integer ``>= minimum`` (not a bool)."""
    if isinstance(value, bool) or not isinstance(value, Integral | np.integer):
        raise TypeError(f"{name} must be an integer, got {type(value).__name__} {value!r}")
    if value < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {value}")
    return int(value)


def numbers(name: str, value, what: str) -> np.ndarray:
    """``value`` as a numeric array (not of bools or objects), or a ``TypeError`` saying that
    ``name`` must be ``what``."""
    try:
        a = np.asarray(value)
        if a.dtype.kind in "iu" and any(
            isinstance(v, bool) for v in np.asarray(value, dtype=object).ravel()
        ):  # a list with True in it converts to integers
            raise TypeError(f"{name} must be {what}, got a boolean among them")
    except ValueError:
        raise TypeError(f"{name} must be {what}") from None
    if a.dtype.kind not in "iufc":
        raise TypeError(f"{name} must be {what}, got dtype {a.dtype}")
    return a


def shape_scale(name: str, shape, solved: bool = True) -> None:
    """Refuse a body ``shape`` whose size (half its bounding box's diagonal) is outside
    :data:`LENGTHS`, or, when the flow solver is to solve it (``solved``), whose area is
    below :data:`SLIVER` ``size^2``; ``name`` is what sets the geometry."""
    size, area = shape.size, shape.area
    low, high = LENGTHS
    if not low <= size <= high:
        raise ValueError(
            f"{name}: the body's size (half its bounding box's diagonal) is {size:.3g}, outside "
            f"[{low:g}, {high:g}] (its added inertia grows as size^4, D as size^6); rescale "
            "the units"
        )
    if solved and not area >= SLIVER * size * size:
        raise ValueError(
            f"{name}: the body is a sliver: its area is {area / (size * size):.3g} size^2, "
            f"below {SLIVER:g} size^2; the flow solver cannot resolve it: make it thicker"
        )


def regular_file(name: str, path, max_bytes: int | None = None) -> int:
    """The size of the regular file ``path``, refused (naming ``name``) if it is a folder, a
    FIFO, a device or a socket (that a read could wait on forever or never finish), or larger
    than ``max_bytes`` (if given). Call it before opening the file."""
    info = os.stat(path)
    if not stat.S_ISREG(info.st_mode):
        kind = ("a folder" if stat.S_ISDIR(info.st_mode) else
                "a FIFO" if stat.S_ISFIFO(info.st_mode) else
                "a device" if stat.S_ISCHR(info.st_mode) or stat.S_ISBLK(info.st_mode) else
                "a socket" if stat.S_ISSOCK(info.st_mode) else "not a regular file")  # fmt: skip
        raise ValueError(f"{name} {os.fspath(path)}: {kind}, not a regular file")
    if max_bytes is not None and info.st_size > max_bytes:
        raise ValueError(
            f"{name} {os.fspath(path)}: {info.st_size} bytes, more than the {max_bytes} "
            "bytes such a file may have"
        )
    return info.st_size
