"""``explore`` without a browser: the page's file, what it embeds, its size, bad input.

The page itself is driven in Chromium by ``tests/test_explore_browser.py``.
"""

from __future__ import annotations

import base64
import json
import re

import numpy as np
import pytest
from conftest import sleighs
from hypothesis import given, settings
from hypothesis import strategies as st
from test_cli import assert_refused, run

from hydrosleigh import Sleigh, State, explore, simulate
from hydrosleigh.analysis import LABELS, region_labels
from hydrosleigh.io import load_config_text
from hydrosleigh.model import Body
from hydrosleigh.plotting.explore import page_data
from hydrosleigh.report.defaults import REPRODUCE_EXAMPLE
from hydrosleigh.shapes import Ellipse

MAX_BYTES = 5_000_000


def embedded(page: str) -> dict:
    """The JSON data block of a page."""
    match = re.search(r'<script type="application/json" id="hs-data">(.*?)</script>', page, re.S)
    assert match is not None
    return json.loads(match.group(1))


@pytest.fixture(scope="module")
def config():
    return load_config_text(REPRODUCE_EXAMPLE)


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    """``hydrosleigh explore --out page.html`` on the default sleigh."""
    out = tmp_path_factory.mktemp("explore") / "page.html"
    result = run("explore", "--out", out)
    assert result.exit_code == 0, result.output
    return out, result


def test_the_command_writes_one_self_contained_page(written):
    out, result = written
    page = out.read_text(encoding="utf-8")
    assert out.stat().st_size < MAX_BYTES and "MB" in result.stdout
    assert page.startswith("<!DOCTYPE html>") and page.count("<script") == 2
    assert "default-src 'none'" in page  # the browser may fetch nothing
    links = re.findall(r'(?:src|href)="([^"]*)"', page)
    assert links == ["data:,"]  # the empty icon: no file, no address
    assert "http://" not in page and "https://" not in page


def test_the_page_embeds_the_library_results(written, config):
    data = embedded(written[0].read_text(encoding="utf-8"))
    sleigh = config.sleigh
    assert [data["sleigh"][n] for n in ("h0", "h1", "h2")] == [sleigh.h0, sleigh.h1, sleigh.h2]
    lib = data["library"]
    wx, wy = lib["window"]
    om, v = np.meshgrid(np.linspace(-wx, wx, lib["regions"]["n"]),
                        np.linspace(-wy, wy, lib["regions"]["n"]))  # fmt: skip
    labels = np.frombuffer(base64.b64decode(lib["regions"]["labels"]), dtype=np.int8)
    np.testing.assert_array_equal(labels, region_labels(sleigh, om, v).ravel())
    assert lib["note"] == ""  # all seven regions
    refs = data["references"]
    assert {r["region"] for r in refs} == set(LABELS)
    for ref in refs[:3]:  # the samples are the library's own, to the last bit
        t = np.asarray(ref["t"])
        tr = simulate(sleigh, State(ref["omega0"], ref["v10"]), (0.0, t[-1]), t_eval=t)
        for name in ("omega", "v1", "theta", "x", "y"):
            np.testing.assert_array_equal(ref[name], getattr(tr, name))
    body = data["body"]
    assert body["contact"] == list(config.body.contact) and body["kappa"] == sleigh.kappa
    assert len(data["flow"]["fields"]) == 4


def test_the_output_rule(written, tmp_path):
    out, _ = written
    assert_refused(run("explore", "--out", out), "exists")
    assert_refused(run("explore", "--out", tmp_path), "folder")
    link = tmp_path / "link.html"
    link.symlink_to(out)
    assert_refused(run("explore", "--out", link, "--overwrite"), "symbolic link")
    assert_refused(run("explore", "--out", tmp_path / "p.html", tmp_path / "missing.toml"))
    assert not (tmp_path / "p.html").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link.html"]  # nothing else left


def test_a_sleigh_given_by_its_tensor_and_a_degenerate_one(tmp_path):
    (tmp_path / "t.toml").write_text(
        "[sleigh]\nJ=2.5\nM=1.2\nL1=0.4\nL2=0.2\nZ=-0.6\nrho=1\nalpha=-0.9\n"
        "[initial]\nomega=0\nv1=0.8\n"
    )
    result = run("explore", tmp_path / "t.toml", "--out", tmp_path / "t.html")
    assert result.exit_code == 0, result.output
    data = embedded((tmp_path / "t.html").read_text(encoding="utf-8"))
    assert data["body"] is None and data["flow"] is None and "no body" in data["flow_note"]
    # a fin at the centre of a symmetric body without circulation: alpha = Z = L1 = 0
    still = Sleigh.ellipse(2.0, 1.0, density=1.0)
    assert still.alpha == still.Z == still.L1 == 0.0
    page = explore(still, Body.uniform(Ellipse(2.0, 1.0), 1.0), out=tmp_path / "still.html")
    assert (tmp_path / "still.html").read_text(encoding="utf-8") == page
    note = re.search(r'<p id="regions-note" class="note">([^<]*)</p>', page)
    assert note is not None and note.group(1).startswith("No regions")
    assert embedded(page)["references"] == []


def test_the_api_keeps_the_output_rule(config, tmp_path):
    path = tmp_path / "page.html"
    tensor_only = Sleigh(J=2.5, M=1.2, L1=0.4, L2=0.2, Z=-0.6, rho=1.0, alpha=-0.9)
    first = explore(tensor_only, out=path)
    with pytest.raises(FileExistsError, match="exists"):
        explore(tensor_only, out=path)
    assert explore(tensor_only, out=path, overwrite=True) == first == path.read_text()
    with pytest.raises(ValueError, match="not built from this body"):
        explore(config.sleigh, Body.uniform(Ellipse(2.0, 1.0), 1.0))
    with pytest.raises(ValueError, match="flow"):
        explore(tensor_only, flow=config.flow or object())


hostile = st.one_of(st.none(), st.integers(), st.floats(allow_nan=True), st.text(max_size=5),
                    st.lists(st.floats(), max_size=3), st.dictionaries(st.text(max_size=2),
                                                                       st.integers()))  # fmt: skip


@settings(max_examples=30)
@given(hostile, hostile)
def test_hostile_arguments_are_refused_by_name(value, other):
    sleigh = Sleigh(J=2.5, M=1.2, L1=0.4, L2=0.2, Z=-0.6, rho=1.0, alpha=-0.9, kappa=1.0)
    with pytest.raises(TypeError, match="sleigh"):
        explore(value)
    if value is not None:
        with pytest.raises(TypeError, match="body"):
            explore(sleigh, value)
    if not isinstance(other, str):
        with pytest.raises(TypeError, match="title"):
            explore(sleigh, title=other)


@settings(max_examples=5)
@given(sleighs())
def test_any_sleigh_gets_a_page(sleigh):
    data = page_data(sleigh)
    assert data["library"]["regions"]["n"] ** 2 == len(
        base64.b64decode(data["library"]["regions"]["labels"])
    )
    assert all(len(r["t"]) == len(r["x"]) for r in data["references"])
    json.dumps(data, allow_nan=False)
