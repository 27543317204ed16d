"""What every command shares: one-line errors, signals, safe printing, progress, figures.

Every failure ends a command with one line ``error: <message>`` on stderr and nothing else
there: bad input and usage errors exit 2, a failed run 1, an interrupt 130 (SIGINT) or 143
(SIGTERM); nothing is left on disk.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import shutil
import signal
import sys
import threading
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import NoReturn

import typer
from rich import box
from rich.console import Console
from rich.table import Table
from typer.core import TyperGroup

from hydrosleigh.flow import ConvergenceError
from hydrosleigh.integrate import IntegrationError
from hydrosleigh.io import atomic_write

__all__ = [
    "OneLineErrors",
    "Terminated",
    "can_encode",
    "committed",
    "emit",
    "fail",
    "out_option",
    "print_json",
    "print_table",
    "print_text",
    "process_signals",
    "progress_bar",
    "render",
    "reported",
    "signals_as_exceptions",
    "write_png",
]


def _one_line(message: str) -> str:
    return " ".join(str(message).split())


class OneLineErrors(TyperGroup):
    """Usage errors (unknown or missing command, option or value, extra argument) as one
    line ``error: ...`` with a pointer to ``--help``, exit 2."""

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
        try:
            code = super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        except typer.TyperException as exc:  # typer's click errors: usage errors exit 2
            ctx = getattr(exc, "ctx", None)
            hint = f" (see '{ctx.command_path} --help')" if ctx is not None else ""
            typer.echo(f"error: {_one_line(exc.format_message())}{hint}", err=True)
            code = exc.exit_code
        except typer.Abort:
            typer.echo("error: aborted", err=True)
            code = 1
        if not standalone_mode:
            return code
        sys.exit(code or 0)


class Terminated(BaseException):
    """SIGTERM, raised where the program is (a ``BaseException``, like ``KeyboardInterrupt``,
    so that the clean-up of the output folder runs and nothing swallows it)."""


def _out_path(value: str) -> Path:
    if value.startswith("-"):
        raise typer.BadParameter(
            f"{value!r} looks like an option, not a path; a name that begins with '-' is "
            f"given as --out=./{value}"
        )
    return Path(value)


def out_option(help: str) -> typer.models.OptionInfo:
    """The ``--out`` / ``-o`` option of every command that writes: a value that begins with
    ``-`` (an option's name, taken as the value by mistake) is refused."""
    return typer.Option("--out", "-o", help=help, parser=_out_path, metavar="PATH")


def fail(message: str, code: int = 2) -> NoReturn:
    typer.echo(f"error: {_one_line(message)}", err=True)
    raise typer.Exit(code)


@contextlib.contextmanager
def reported(failures: tuple[type[BaseException], ...] = ()) -> Iterator[None]:
    """Turn every failure into one line on stderr: bad input exits 2, a failed run (an
    :class:`~hydrosleigh.integrate.IntegrationError`, a flow solver's
    :class:`~hydrosleigh.flow.ConvergenceError` or one of ``failures``) 1, an interrupt 130
    or 143 (also when the clean-up it interrupted failed in its turn, as matplotlib's
    writers do); anything else is an internal error (a bug), exit 1."""
    _signalled.clear()
    try:
        try:
            yield
        except typer.Exit:
            raise
        except Exception:
            if _signalled:
                raise (KeyboardInterrupt if _signalled[0] == signal.SIGINT else Terminated)(
                ) from None  # fmt: skip
            raise
    except typer.Exit:
        raise
    except failures as exc:
        fail(str(exc), code=1)
    except KeyboardInterrupt:
        fail("interrupted (SIGINT)", code=130)
    except Terminated:
        fail("terminated (SIGTERM)", code=143)
    except (IntegrationError, ConvergenceError) as exc:
        fail(str(exc), code=1)
    except (ValueError, OSError, ImportError) as exc:
        fail(str(exc) or type(exc).__name__)
    except MemoryError:
        fail("out of memory: lower [run] samples or --max-steps", code=1)
    except Warning as exc:
        fail(f"numerical trouble: {type(exc).__name__}: {exc}", code=1)
    except Exception as exc:  # a bug (an unnamed ArithmeticError too): one line, saying so
        fail(f"internal error, please report it: {type(exc).__name__}: {exc}", code=1)


SIGNALS = (signal.SIGINT, signal.SIGTERM)
_held: list[int] = []  # signals that came outside a command, to raise when it begins
_signalled: list[int] = []  # the signal raised in the command, if one was


def _hold(signum, frame) -> None:
    _held.append(signum)


def _raise(signum: int) -> NoReturn:
    for sig in SIGNALS:
        signal.signal(sig, signal.SIG_IGN)
    _signalled.append(signum)
    raise KeyboardInterrupt if signum == signal.SIGINT else Terminated


def _handle(handler) -> dict:
    """Install ``handler`` for the signals the caller does not ignore (nohup, a background
    job); return the handlers it replaced."""
    if threading.current_thread() is not threading.main_thread():
        return {}
    return {sig: signal.signal(sig, handler) for sig in SIGNALS
            if signal.getsignal(sig) is not signal.SIG_IGN}  # fmt: skip


@contextlib.contextmanager
def signals_as_exceptions() -> Iterator[None]:
    """SIGINT raises ``KeyboardInterrupt`` and SIGTERM :class:`Terminated`, once: a second
    signal is ignored, so that the clean-up it interrupts can finish. A signal held back
    before the block (by :func:`process_signals`) is raised at its start."""
    previous = _handle(lambda signum, frame: _raise(signum))
    try:
        if previous and _held:
            signum = _held[0]
            _held.clear()
            _raise(signum)
        yield
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)


def _surface() -> None:
    """Raise the signal's exception again if it was raised and lost: raised inside a ctypes
    callback (numba's compiler calls back into Python), it is printed and dropped."""
    if _signalled:
        raise KeyboardInterrupt if _signalled[0] == signal.SIGINT else Terminated


def committed() -> None:
    """Call when the output is written and only its move into place is left (or, for a
    command that only prints, its result is computed): from here on a SIGINT or SIGTERM is
    dropped, and the command ends with success (moments later); before, it ends the command
    with nothing left on disk (also when its exception was lost)."""
    _surface()
    _handle(lambda signum, frame: None)


def process_signals(command: Callable[[], object]) -> None:
    """Run ``command`` (the whole program) so that no signal cuts its end short: one that
    comes outside a command's :func:`signals_as_exceptions` is held back (and raised when
    one begins); once ``command`` has ended, the process exits with the code it chose."""
    _handle(_hold)
    try:
        command()
    finally:
        _handle(signal.SIG_IGN)


def emit(text: str) -> None:
    """Write ``text`` to stdout in its encoding (what it cannot encode is replaced); a
    failed write (a full device, a closed pipe) is an ``OSError``."""
    stream = sys.stdout
    if stream is None:
        raise OSError("standard output is closed")
    encoding = getattr(stream, "encoding", None) or "utf-8"
    try:
        stream.write(text.encode(encoding, "replace").decode(encoding))
        stream.flush()
    except OSError:
        with contextlib.suppress(AttributeError, OSError, ValueError):
            # the interpreter flushes stdout again at exit: let that go nowhere
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, stream.fileno())
            os.close(devnull)
        raise


def can_encode(text: str) -> bool:
    try:
        text.encode(getattr(sys.stdout, "encoding", None) or "utf-8")
    except (UnicodeError, LookupError):
        return False
    return True


def render(table: Table) -> str:
    """The table as plain text, in box characters the terminal's encoding has."""
    if table.box is not None and not can_encode(str(table.box)):
        table.box = box.ASCII
    width = shutil.get_terminal_size(fallback=(80, 24)).columns
    console = Console(file=io.StringIO(), width=width, color_system=None, legacy_windows=False)
    console.print(table)
    return console.file.getvalue()


def write_png(path: Path, figure) -> None:
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(figure)
    with atomic_write(path, binary=True) as f:
        figure.savefig(f, format="png", dpi=120)


@contextlib.contextmanager
def progress_bar(
    enabled: bool | None, label: str = "integrating"
) -> Iterator[Callable[[float], None] | None]:
    """A rich progress bar on stderr, drawn from the first report (after 0.1 s of work) and
    erased at the end; by default only when stderr is a terminal (a person waits), always
    with ``--progress``."""
    forced = enabled is True
    if enabled is None:
        enabled = sys.stderr is not None and sys.stderr.isatty()
    if not enabled:
        yield None
        return
    from rich.progress import Progress

    console = Console(stderr=True, force_terminal=True if forced else None)
    bar = Progress(console=console, transient=True)
    task = None

    def report(fraction: float) -> None:
        nonlocal task
        if task is None:
            bar.start()
            task = bar.add_task(label, total=1.0)
        bar.update(task, completed=fraction)

    try:
        yield report
    finally:
        bar.stop()


def print_text(text: str, written: Path | None = None) -> None:
    """Print ``text``; a failed write is one error line and exit 1 (an output folder
    ``written`` stays complete)."""
    try:
        emit(text)
    except OSError as exc:
        kept = f"; the output folder {written} is complete" if written is not None else ""
        fail(f"cannot write to standard output: {exc}{kept}", code=1)


def print_table(table: Table, written: Path | None = None) -> None:
    """Print ``table`` (see :func:`print_text`)."""
    print_text(render(table), written)


def print_json(record) -> None:
    """Print ``record`` as strict JSON (non-finite numbers as ``null``)."""
    from hydrosleigh.io import jsonable

    print_text(json.dumps(jsonable(record), indent=2, allow_nan=False) + "\n")
