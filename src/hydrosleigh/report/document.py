"""``report.md`` and a self-contained ``index.html`` from the built figures.

The HTML embeds every image (base64 PNG) and its style sheet: it opens offline and loads
nothing from the network. Math is written in Unicode, so no script is needed to read it.
"""

from __future__ import annotations

import base64
import html
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from hydrosleigh.report.captions import CAPTIONS, PANELS
from hydrosleigh.report.errata import Erratum

__all__ = ["FigureEntry", "render_html", "render_markdown"]


@dataclass(frozen=True)
class FigureEntry:
    """One figure of the report: its number, files, numbers and notes."""

    number: int
    png: str
    pdf: str
    numbers: Mapping[str, Any]
    notes: Sequence[str]
    seconds: float


def _value(v: Any) -> str:
    if isinstance(v, bool) or v is None:
        return "—" if v is None else str(v).lower()
    if isinstance(v, float):
        return "∞" if math.isinf(v) and v > 0 else "−∞" if math.isinf(v) else f"{v:.6g}"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, Sequence) and not isinstance(v, str):
        return "(" + ", ".join(_value(x) for x in v) + ")"
    return str(v)


def _rows(numbers: Mapping[str, Any], prefix: str = "") -> list[tuple[str, str]]:
    out = []
    for key, value in numbers.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            out += _rows(value, f"{name} · ")
        else:
            out.append((name, _value(value)))
    return out


def _panels(number: int) -> list[str]:
    return [f"({letter}) {text}" for letter, text in zip("abc", PANELS[number], strict=False)
            if text]  # fmt: skip


def render_markdown(
    title: str, summary: Mapping[str, Any], figures: Sequence[FigureEntry], errata: list[Erratum]
) -> str:
    """The report as Markdown, with the images linked by their file names."""
    lines = [f"# {title}", "", "## The sleigh", "", "| quantity | value |", "|---|---|"]
    lines += [f"| {k} | {v} |" for k, v in _rows(summary)]
    for entry in figures:
        n = entry.number
        lines += ["", f"## Figure {n}", "", f"![Figure {n}]({entry.png})", "",
                  f"*Paper's caption:* {CAPTIONS[n]}", ""]  # fmt: skip
        lines += [f"- {p}" for p in _panels(n)]
        lines += ["", f"Files: [{entry.png}]({entry.png}), [{entry.pdf}]({entry.pdf}); built in "
                  f"{entry.seconds:.2f} s.", ""]  # fmt: skip
        lines += [f"> **Note.** {note}" for note in entry.notes]
        if entry.numbers:
            lines += ["", "| quantity | value |", "|---|---|"]
            lines += [f"| {k} | {v} |" for k, v in _rows(entry.numbers)]
    lines += ["", "## The paper's formulas and their verdicts", "",
              "From the errata of the library (`docs/errata.md`), one row per claim.", "",
              "| entry | subject | verdict |", "|---|---|---|"]  # fmt: skip
    lines += [f"| {e.id} | {e.title} | {e.short_verdict.replace('|', '∣')} |" for e in errata]
    return "\n".join(lines) + "\n"


_STYLE = """
body { font-family: system-ui, sans-serif; max-width: 72rem; margin: 2rem auto; padding: 0 1rem;
       color: #1d1d1f; line-height: 1.45; }
figure { margin: 0; }
img { max-width: 100%; border: 1px solid #ddd; }
table { border-collapse: collapse; margin: 0.6rem 0 1.2rem; font-size: 0.9rem; }
td, th { border: 1px solid #ccc; padding: 0.2rem 0.5rem; text-align: left; vertical-align: top; }
section { border-top: 2px solid #eee; margin-top: 2rem; }
.caption { font-style: italic; }
.note { background: #fff6d6; padding: 0.4rem 0.7rem; border-left: 4px solid #e0b400; }
code { font-size: 0.85rem; }
"""


_EXPLORE = (
    '<p><a href="explore.html">Explore the phase plane</a> (explore.html, beside this '
    "page): click to start trajectories, move the fin and the circulation, see the "
    "flow; it works offline too.</p>"
)


def _table(rows: list[tuple[str, ...]], head: tuple[str, ...]) -> str:
    body = "".join(
        "<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in row) + "</tr>" for row in rows
    )
    return ("<table><thead><tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in head)
            + f"</tr></thead><tbody>{body}</tbody></table>")  # fmt: skip


def render_html(
    title: str,
    summary: Mapping[str, Any],
    figures: Sequence[FigureEntry],
    errata: list[Erratum],
    images: Mapping[str, bytes],
) -> str:
    """The report as one HTML page with every image embedded (``images`` maps file names to
    PNG bytes)."""
    parts = [f"<h1>{html.escape(title)}</h1>", _EXPLORE, "<h2>The sleigh</h2>",
             _table(_rows(summary), ("quantity", "value"))]  # fmt: skip
    for entry in figures:
        n = entry.number
        data = base64.b64encode(images[entry.png]).decode("ascii")
        panels = "".join(f"<li>{html.escape(p)}</li>" for p in _panels(n))
        notes = "".join(f'<p class="note">{html.escape(note)}</p>' for note in entry.notes)
        parts.append(
            f'<section id="figure-{n}"><h2>Figure {n}</h2><figure>'
            f'<img alt="Figure {n}" src="data:image/png;base64,{data}"><figcaption>'
            f'<p class="caption">Paper\'s caption: {html.escape(CAPTIONS[n])}</p>'
            f"<ul>{panels}</ul></figcaption></figure>{notes}"
            f"<p>Files: {html.escape(entry.png)}, {html.escape(entry.pdf)}; built in "
            f"{entry.seconds:.2f} s.</p>"
            + (_table(_rows(entry.numbers), ("quantity", "value")) if entry.numbers else "")
            + "</section>"
        )
    parts.append("<section><h2>The paper's formulas and their verdicts</h2>"
                 "<p>From the errata of the library (<code>docs/errata.md</code>), one row per "
                 "claim.</p>" + _table([(e.id, e.title, e.short_verdict) for e in errata],
                                       ("entry", "subject", "verdict")) + "</section>")  # fmt: skip
    return (f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
            f"<title>{html.escape(title)}</title><style>{_STYLE}</style></head><body>"
            + "".join(parts) + "</body></html>\n")  # fmt: skip
