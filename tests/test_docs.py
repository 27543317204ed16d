"""The examples in the README and the docs print what their ``text`` blocks say.

A fenced ``python`` block followed directly by a ``text`` block is run (in a fresh temporary
folder) and its output compared with the block: words exactly, numbers to 1e-6 relative, and
numbers below 1e-8 in magnitude (error measures) only as being below 1e-8. Run this file as a
script with ``--update`` to rewrite the ``text`` blocks from a fresh run.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
BLOCK = re.compile(r"```python\n(?P<code>.*?)```\n\n```text\n(?P<out>.*?)```", re.S)
NUMBER = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?")


def examples(page: Path) -> list[re.Match]:
    return list(BLOCK.finditer(page.read_text(encoding="utf-8")))


def run(code: str, folder: Path) -> str:
    out = subprocess.run(
        [sys.executable, "-c", code], cwd=folder, capture_output=True, text=True, timeout=600
    )
    if out.returncode != 0:
        raise AssertionError(f"example failed:\n{code}\n{out.stderr}")
    return out.stdout


def same(got: str, want: str) -> bool:
    if NUMBER.sub("#", got).split() != NUMBER.sub("#", want).split():
        return False
    for a, b in zip(NUMBER.findall(got), NUMBER.findall(want), strict=True):
        x, y = float(a), float(b)
        if max(abs(x), abs(y)) < 1e-8:
            continue
        if abs(x - y) > 1e-6 * max(abs(x), abs(y)):
            return False
    return True


CASES = [(p, i) for p in PAGES for i in range(len(examples(p)))]


@pytest.mark.parametrize(("page", "index"), CASES, ids=[f"{p.name}-{i}" for p, i in CASES])
def test_example_prints_its_text_block(page, index, tmp_path):
    match = examples(page)[index]
    got = run(match["code"], tmp_path)
    assert same(got, match["out"]), f"{page.name} example {index} printed:\n{got}"


def update() -> None:
    """Rewrite every ``text`` block from a fresh run of its example."""
    import tempfile

    for page in PAGES:
        text = page.read_text(encoding="utf-8")

        def fresh(m: re.Match) -> str:
            with tempfile.TemporaryDirectory() as folder:
                out = run(m["code"], Path(folder))
            return f"```python\n{m['code']}```\n\n```text\n{out}```"

        page.write_text(BLOCK.sub(fresh, text), encoding="utf-8")


if __name__ == "__main__":
    if sys.argv[1:] == ["--update"]:
        update()


@pytest.mark.parametrize("page", [*PAGES, *sorted((ROOT / "docs" / "commands").glob("*.md"))],
                         ids=lambda p: p.name)  # fmt: skip
def test_pages_hold_no_control_characters(page):
    """A formula written from a Python string without ``r""`` turns ``\\frac`` into a form
    feed and ``\\bar`` into a backspace: the page then renders garbage."""
    bad = [(n, line) for n, line in enumerate(page.read_text().splitlines(), 1)
           if any(ord(c) < 32 and c != "\t" for c in line)]  # fmt: skip
    assert not bad, bad
