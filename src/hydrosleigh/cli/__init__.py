"""Command line interface: ``hydrosleigh simulate | analyze | cite``."""

from hydrosleigh.cli._common import process_signals
from hydrosleigh.cli.app import app

__all__ = ["app", "main"]


def main() -> None:
    """Entry point of the ``hydrosleigh`` console script."""
    process_signals(lambda: app(prog_name="hydrosleigh"))
