"""Command line interface: ``hydrosleigh simulate | analyze | cite``."""

from hydrosleigh.cli.app import app

__all__ = ["app", "main"]


def main() -> None:
    """Entry point of the ``hydrosleigh`` console script."""
    app(prog_name="hydrosleigh")
