"""``python -m hydrosleigh``: the command line."""

from hydrosleigh.cli import main

if __name__ == "__main__":
    main()
