"""The explore page in a real browser: headless Chromium driven by Playwright, offline.

The page is opened with every network request routed, recorded and refused; it computes the
trajectories, the readouts and the model after a slider moves in JavaScript, and each is
compared here with the library. Set ``HYDROSLEIGH_SCREENSHOT=docs/images/explore.png`` to
write the screenshot the docs show.
"""

from __future__ import annotations

import base64
import json
import os
import shutil
import statistics
import time
from pathlib import Path

import numpy as np
import pytest

from hydrosleigh import Sleigh, State, explore, simulate
from hydrosleigh.analysis import LABELS, analyze, exact_solution, region_labels
from hydrosleigh.analysis.energies import state_energy
from hydrosleigh.io import load_config_text
from hydrosleigh.model import Body
from hydrosleigh.plotting.phase import phase_window, region_centres
from hydrosleigh.report.defaults import REPRODUCE_EXAMPLE

pytestmark = pytest.mark.browser

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--no-first-run"]  # fmt: skip
AGREEMENT = 1e-6
"""Relative agreement with the library, of each series against its largest magnitude."""


def _missing() -> str | None:
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        return "Playwright's Python package is not installed (the [test] extra has it)"
    if not os.path.exists(CHROMIUM):
        return f"no Chromium at {CHROMIUM} (Debian: apt-get install chromium)"
    return None


@pytest.fixture(scope="module")
def context(tmp_path_factory):
    reason = _missing()
    if reason is not None:
        if os.environ.get("CI") == "true":
            pytest.fail(f"CI must run the browser tests: {reason}")
        pytest.skip(reason)
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        ctx = p.chromium.launch_persistent_context(
            str(tmp_path_factory.mktemp("chromium-profile")), executable_path=CHROMIUM,
            headless=True, args=FLAGS, viewport={"width": 1280, "height": 1000},
            accept_downloads=True,
        )  # fmt: skip
        yield ctx
        ctx.close()


@pytest.fixture(scope="module")
def config():
    return load_config_text(REPRODUCE_EXAMPLE)


@pytest.fixture(scope="module")
def page_file(config, tmp_path_factory):
    path = tmp_path_factory.mktemp("explore") / "explore.html"
    explore(config.sleigh, config.body, flow=config.flow, out=path)
    return path


class Opened:
    """A page with its console errors and every request it tried."""

    def __init__(self, context, path: Path, fragment: str = "") -> None:
        self.url = path.as_uri()
        self.page = context.new_page()
        self.errors: list[str] = []
        self.requests: list[str] = []
        self.page.on("console", lambda m: m.type == "error" and self.errors.append(m.text))
        self.page.on("pageerror", lambda e: self.errors.append(str(e)))
        self.page.route("**/*", self._route)
        self.page.goto(self.url + fragment)
        self.wait("window.hydrosleigh && window.hydrosleigh.ready")

    def _route(self, route) -> None:
        self.requests.append(route.request.url)
        if route.request.url.split("#")[0] == self.url:  # the file itself, nothing else
            route.continue_()
        else:
            route.abort()

    def js(self, expression: str):
        return self.page.evaluate(expression)

    def wait(self, expression: str, seconds: float = 60.0) -> None:
        """Poll ``expression`` from here (Playwright's own polling evaluates strings in the
        page, which its content security policy forbids)."""
        deadline = time.monotonic() + seconds
        while not self.js(expression):
            assert time.monotonic() < deadline, f"timed out waiting for {expression}"
            time.sleep(0.02)

    def close(self) -> None:
        assert self.errors == []
        assert [u.split("#")[0] for u in self.requests] == [self.url]  # no request but the page
        self.page.close()


def _agree(page_values, library_values) -> float:
    """The largest difference of the series, relative to the library's largest magnitude."""
    lib = np.asarray(library_values, dtype=float)
    return float(np.max(np.abs(np.asarray(page_values, dtype=float) - lib)) / np.max(np.abs(lib)))


def _set_slider(opened: Opened, name: str, value: float) -> None:
    opened.js(f"(() => {{ const el = document.getElementById('in-{name}'); el.value = {value}; "
              "el.dispatchEvent(new Event('input')); })()")  # fmt: skip


def _library_sleigh(config, params: dict) -> Sleigh:
    b = config.body
    body = Body(b.shape, b.mass, b.inertia, b.centre_of_mass, (params["r"], params["s"]),
                params["angle"])  # fmt: skip
    return Sleigh.from_body(body, rho=config.sleigh.rho, kappa=params["kappa"])


def test_page_opens_offline_and_matches_the_embedded_library_samples(context, page_file):
    opened = Opened(context, page_file)
    opened.wait("window.hydrosleigh.selfCheck !== null")
    checks = opened.js("window.hydrosleigh.selfCheck")
    assert {c["region"] for c in checks} == set(LABELS)
    assert {c["direction"] for c in checks} == {"forward", "backward"}
    assert max(c["max_relative_error"] for c in checks) < AGREEMENT
    assert "largest relative difference" in opened.page.inner_text("#check")
    opened.close()


def test_three_clicks_in_three_regions_agree_with_the_library(context, page_file, config):
    sleigh = config.sleigh
    wx, wy = phase_window(sleigh)
    om, v = np.meshgrid(np.linspace(-wx, wx, 120), np.linspace(-wy, wy, 120))
    centres = region_centres(region_labels(sleigh, om, v))
    opened = Opened(context, page_file)
    worst = {}
    for n in (1, 4, 7):  # I (periodic), IV and VII (from one circle to another)
        i, j = centres[n]
        opened.page.mouse.click(*opened.js(f"window.hydrosleigh.toClient({om[i, j]}, {v[i, j]})"))
        tr = opened.js("(() => { const t = window.hydrosleigh.traces.at(-1); return {t: t.t, "
                       "omega: t.omega, v1: t.v1, theta: t.theta, x: t.x, y: t.y, "
                       "omega0: t.omega0, v10: t.v10}; })()")  # fmt: skip
        start = State(tr["omega0"], tr["v10"])
        lib = simulate(sleigh, start, (0.0, tr["t"][-1]), t_eval=np.asarray(tr["t"]))
        names = ("omega", "v1", "theta", "x", "y")
        worst[LABELS[n - 1]] = max(_agree(tr[k], getattr(lib, k)) for k in names)
        assert worst[LABELS[n - 1]] < AGREEMENT, LABELS[n - 1]
        exact = exact_solution(sleigh, start).velocities(np.asarray(tr["t"]))
        assert _agree(tr["omega"], exact[0]) < AGREEMENT and _agree(tr["v1"], exact[1]) < AGREEMENT
        shown, record = opened.js("window.hydrosleigh.readouts"), analyze(sleigh, start)
        assert shown["region"] == record["region"] == LABELS[n - 1]
        for key in ("h", "period", "delta_theta", "r_plus", "r_minus"):
            if record[key] is None:
                assert shown[key] is None, key
            else:
                assert shown[key] == pytest.approx(record[key], rel=AGREEMENT), key
        for key in ("planar_motion", "cusps", "same_direction"):
            assert shown[key] == record[key], key
        row = opened.js(
            "[...document.querySelectorAll('#readouts tr')]"
            ".find((r) => r.cells[0].textContent === 'region').cells[1].textContent"
        )
        assert row == LABELS[n - 1]
    print(json.dumps({"largest relative difference from simulate": worst}))
    assert opened.js("window.hydrosleigh.traces.length") == 3
    opened.page.click("#undo")
    assert opened.js("window.hydrosleigh.traces.length") == 2
    opened.close()


def test_sliders_move_the_boundaries_to_the_library_values(context, page_file, config):
    opened = Opened(context, page_file)
    start = opened.js("window.hydrosleigh.params")
    _set_slider(opened, "kappa", -4.5)
    _set_slider(opened, "angle", -1.2)
    params = opened.js("window.hydrosleigh.params")
    assert params["kappa"] != start["kappa"] and params["angle"] != start["angle"]
    sleigh = _library_sleigh(config, params)
    model = opened.js("(() => { const m = window.hydrosleigh.model; return {source: m.source, "
                      "h: [m.sleigh.h0, m.sleigh.h1, m.sleigh.h2], window: m.window, "
                      "levels: m.levels, equilibria: m.equilibria, n: m.regions.n, "
                      "labels: Array.from(m.regions.labels)}; })()")  # fmt: skip
    assert model["source"] == "page"
    assert model["h"] == pytest.approx([sleigh.h0, sleigh.h1, sleigh.h2], rel=1e-12)
    assert sleigh.h0 != pytest.approx(config.sleigh.h0, rel=1e-3)  # they moved
    for level in model["levels"]:
        if level["name"] is not None:  # the drawn separatrices lie on the library's levels
            h = [state_energy(sleigh, a, b) for a, b in zip(level["omega"], level["v1"],
                                                            strict=True)]  # fmt: skip
            assert h == pytest.approx([getattr(sleigh, level["name"])] * len(h), rel=1e-12)
    wx, wy = phase_window(sleigh)
    assert model["window"] == pytest.approx([wx, wy], rel=1e-12)
    n = model["n"]
    om, v = np.meshgrid(np.linspace(-wx, wx, n), np.linspace(-wy, wy, n))
    labels = region_labels(sleigh, om, v).ravel()
    assert np.count_nonzero(labels != np.asarray(model["labels"])) <= 2  # cells on a boundary
    opened.page.click("#reset")
    assert opened.js("window.hydrosleigh.model.source") == "library"
    assert opened.js("window.hydrosleigh.params") == start
    opened.close()


def test_a_view_is_restored_from_its_address(context, page_file, config):
    opened = Opened(context, page_file)
    _set_slider(opened, "kappa", -6.0)
    opened.page.select_option("#direction", "backward")
    for point in ((0.1, 0.4), (-0.5, -1.2)):
        opened.page.mouse.click(*opened.js(f"window.hydrosleigh.toClient({point[0]}, {point[1]})"))
    fragment = "#" + opened.js("location.hash").lstrip("#")
    ends = "window.hydrosleigh.traces.map((t) => [t.direction, t.x.at(-1), t.y.at(-1)])"
    first = opened.js(ends)
    csv = opened.js("window.hydrosleigh.csv()")
    with opened.page.expect_download() as download:
        opened.page.click("#export-csv")
    assert Path(download.value.path()).read_text() == csv
    opened.close()
    lines = csv.splitlines()
    assert lines[0] == "trajectory,direction,t,omega,v1,theta,x,y" and len(lines) == 1 + 2 * 1001
    restored = Opened(context, page_file, fragment)
    assert restored.js("window.hydrosleigh.params")["kappa"] == pytest.approx(-6.0, abs=0.02)
    again = restored.js(ends)
    assert again == first and {d for d, *_ in again} == {"backward"}
    assert restored.js("document.getElementById('direction').value") == "backward"
    restored.close()


def test_flow_tab_adds_up_the_library_fields(context, page_file, config):
    from hydrosleigh.flow import PotentialFlow
    from hydrosleigh.plotting.flow import flow_grid

    opened = Opened(context, page_file)
    opened.page.mouse.click(*opened.js("window.hydrosleigh.toClient(0.2, 0.9)"))
    opened.page.click("#tab-flow")
    shown = opened.js("window.hydrosleigh.flow")
    psi = np.asarray(opened.js("window.hydrosleigh.flowPsi()"), dtype=float)
    body = config.body
    xi = body.velocity_in_shape_frame((*shown["state"], 0.0))
    assert shown["xi"] == pytest.approx(list(xi), rel=1e-12, abs=1e-15)
    flow = PotentialFlow(body.shape, tol=1e-7)
    z = flow_grid(body.shape, margin=1.0, resolution=80)
    lib = flow.stream_function(z, xi, config.sleigh.kappa).ravel()
    assert np.array_equal(np.isnan(psi), np.isnan(lib))
    assert _agree(psi[~np.isnan(psi)], lib[~np.isnan(lib)]) < 1e-9
    assert "tab=flow" in opened.js("location.hash")
    png = opened.js("window.hydrosleigh.png()")
    assert base64.b64decode(png.split(",", 1)[1]).startswith(b"\x89PNG")
    opened.close()


def test_a_sleigh_without_regions_says_so(context, tmp_path):
    uniform = Sleigh(J=2.0, M=1.0, L1=0.0, L2=0.3, Z=0.0, rho=1.0, alpha=0.0)
    path = tmp_path / "uniform.html"
    explore(uniform, out=path)
    opened = Opened(context, path)
    assert "No regions" in opened.page.inner_text("#regions-note")
    assert opened.js("document.getElementById('in-kappa').disabled")
    opened.page.mouse.click(*opened.js("window.hydrosleigh.toClient(0.3, 0.2)"))
    assert opened.js("window.hydrosleigh.readouts.boundary") == "equilibrium"
    opened.close()


def test_time_to_interactive_and_the_screenshot(context, page_file, tmp_path):
    """Median time from navigation to the page being ready, over five loads (reported; the
    bound is loose so that it holds on a loaded machine)."""
    times = []
    for _ in range(5):
        opened = Opened(context, page_file)
        times.append(opened.js("window.hydrosleigh.readyAt"))
        opened.close()
    median = statistics.median(times)
    print(json.dumps({"size_bytes": page_file.stat().st_size, "ready_ms": times,
                      "median_ms": median}))  # fmt: skip
    assert median < 10000.0
    opened = Opened(context, page_file)
    for point in ((0.0, 0.35), (0.3, 1.6), (-0.6, -2.2)):
        opened.page.mouse.click(*opened.js(f"window.hydrosleigh.toClient({point[0]}, {point[1]})"))
    target = Path(os.environ.get("HYDROSLEIGH_SCREENSHOT") or tmp_path / "explore.png")
    opened.page.screenshot(path=str(target), clip={"x": 0, "y": 0, "width": 1280, "height": 1000})
    assert target.read_bytes().startswith(b"\x89PNG")
    opened.close()
