"""``reproduce`` (the main job) and ``animate`` from the command line."""

from __future__ import annotations

import re

import pytest
from PIL import Image
from test_cli import assert_refused, run

from hydrosleigh.report.captions import CAPTIONS
from hydrosleigh.report.defaults import REPRODUCE_EXAMPLE
from hydrosleigh.report.errata import errata


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce") / "paper"
    result = run("reproduce", "--out", out)
    assert result.exit_code == 0, result.output
    return out, result


def test_reproduce_writes_every_figure_and_the_report(report):
    out, result = report
    names = {p.name for p in out.iterdir()}
    for n in range(1, 8):
        assert {f"figure-{n}.png", f"figure-{n}.pdf"} <= names
        with Image.open(out / f"figure-{n}.png") as png:
            assert min(png.size) > 300
        assert (out / f"figure-{n}.pdf").read_bytes().startswith(b"%PDF")
    assert {"report.md", "index.html"} <= names
    assert "figure 7" in result.stdout


def test_the_report_puts_each_figure_beside_its_caption_and_numbers(report):
    out, _ = report
    md = (out / "report.md").read_text()
    for n, caption in CAPTIONS.items():
        assert f"![Figure {n}](figure-{n}.png)" in md
        assert caption in md
    for name in ("h0", "h1", "h2", "period", "delta_theta", "r_plus", "centre_distance"):
        assert name in md
    rows = [e.id for e in errata()]
    assert all(f"| {r} |" in md for r in rows) and "E27" in rows


def test_index_html_is_self_contained(report):
    out, _ = report
    page = (out / "index.html").read_text()
    sources = re.findall(r'(?:src|href)="([^"]*)"', page)
    assert sources and all(s.startswith("data:image/png;base64,") for s in sources[1:])
    assert sources[0] == "explore.html" and (out / "explore.html").is_file()
    assert "<script" not in page and "@import" not in page and "url(" not in page
    assert page.count("<img") == 7


def test_reproduce_refuses_an_existing_folder_and_a_config_without_a_body(report, tmp_path):
    out, _ = report
    assert_refused(run("reproduce", "--out", out), "exists")
    (tmp_path / "t.toml").write_text(
        "[sleigh]\nJ=2.5\nM=1.2\nL1=0.4\nL2=0.2\nZ=-0.6\nrho=1\nalpha=-0.9\n"
        "[initial]\nomega=0\nv1=0.8\n"
    )
    assert_refused(run("reproduce", "--out", tmp_path / "r", tmp_path / "t.toml"), "[body]")
    assert not (tmp_path / "r").exists()


def test_reproduce_names_the_region_a_config_does_not_have(tmp_path):
    centred = REPRODUCE_EXAMPLE.replace("contact = [-1.6, -0.4]", "contact = [0.0, 0.0]")
    (tmp_path / "c.toml").write_text(centred)  # alpha = kappa r_fin = 0: no region I
    line = assert_refused(run("reproduce", "--out", tmp_path / "r", tmp_path / "c.toml"))
    assert "region I" in line or "Figure 5" in line
    assert not (tmp_path / "r").exists()


def test_animate_writes_a_gif_with_its_frames(tmp_path):
    (tmp_path / "c.toml").write_text(REPRODUCE_EXAMPLE + "[run]\nt_final = 5.0\nsamples = 51\n")
    result = run("animate", tmp_path / "c.toml", "--out", tmp_path / "a.gif", "--frames", "8")
    assert result.exit_code == 0, result.output
    with Image.open(tmp_path / "a.gif") as gif:
        assert gif.n_frames == 8
    assert_refused(run("animate", tmp_path / "c.toml", "--out", tmp_path / "a.gif"), "exists")
    assert_refused(run("animate", tmp_path / "c.toml", "--out", tmp_path / "a.avi"), ".gif")
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []
