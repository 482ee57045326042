"""``railride app`` in a real browser: a headless Chromium driven by Playwright.

The server is the command itself (``railride app --port N --no-browser --cube CUBE``, in a
subprocess on a free port of 127.0.0.1). Each test opens its own page (its own session)
and takes steps on it as a user would; each step checks the page's numbers against the
API, read from the readout's ``data-`` attributes and the plots' Bokeh data sources, not
from pixels. A screenshot after each step goes to ``out/app/`` for people to look at.

Chromium is Debian's (``apt-get install -y chromium``, ``make browser``); Playwright is
pointed at it, since no browser is downloaded. Without Playwright or Chromium the module is
skipped, saying which is missing.
"""

from __future__ import annotations

import json
import math
import os
import queue
import shutil
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

pytest.importorskip("panel", reason="railride app needs Panel: pip install 'railride[app]'")
pytest.importorskip("bokeh", reason="railride app needs Bokeh: pip install 'railride[app]'")
sync_api = pytest.importorskip(
    "playwright.sync_api", reason="the browser tests need Playwright: pip install playwright")

CHROMIUM = os.environ.get("RAILRIDE_CHROMIUM") or shutil.which("chromium") or "/usr/bin/chromium"
if not Path(CHROMIUM).is_file():
    pytest.skip(f"the browser tests need Chromium (no {CHROMIUM}): apt-get install -y chromium "
                "(make browser)", allow_module_level=True)

import railride as rr  # noqa: E402
from railride.app.compute import FRF_FREQUENCY_HZ  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
SHOTS = REPO / "out" / "app"
EXAMPLES = REPO / "examples"
TIMEOUT_S = 60.0  # one update on a busy 2-core machine takes well under a second
RTOL = 1e-9  # the page's numbers against the API's
STEP_HZ = float(FRF_FREQUENCY_HZ[1] - FRF_FREQUENCY_HZ[0])
POINTS = [0.0, 9.6, -9.6]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.fixture(scope="module")
def cube(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A small sweep cube: 3 speeds x 3 x 4 damping ratios x 2 points."""
    path = tmp_path_factory.mktemp("cube") / "cube.nc"
    spec = rr.SweepSpec(vehicle=rr.paper_vehicle(), speed_kmh=np.array([80.0, 160.0, 240.0]),
                        zeta_primary=np.array([0.15, 0.3, 0.45]),
                        zeta_secondary=np.array([0.05, 0.15, 0.25, 0.35]),
                        x=np.array([0.0, 9.6]))
    rr.run_sweep(spec, path, workers=1)
    return path


@pytest.fixture(scope="module")
def server(cube: Path) -> Iterator[str]:
    """``railride app`` serving on a free port; its URL."""
    port = _free_port()
    proc = subprocess.Popen(
        [sys.executable, "-m", "railride.cli", "app", "--port", str(port), "--no-browser",
         "--cube", str(cube)],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, cwd=REPO)
    lines: queue.Queue[str] = queue.Queue()
    threading.Thread(target=lambda: [lines.put(ln) for ln in proc.stdout or ()],
                     daemon=True).start()
    url = f"http://127.0.0.1:{port}/"
    seen: list[str] = []
    deadline = time.monotonic() + 120.0
    while time.monotonic() < deadline:
        try:
            line = lines.get(timeout=0.5)
        except queue.Empty:
            if proc.poll() is not None:
                break
            continue
        seen.append(line)
        if url in line:
            break
    else:
        proc.kill()
        pytest.fail("railride app did not start:\n" + "".join(seen))
    if proc.poll() is not None:
        pytest.fail("railride app exited:\n" + "".join(seen))
    yield url
    proc.terminate()
    try:
        proc.wait(timeout=10)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    with sync_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, headless=True)
        yield b
        b.close()


@pytest.fixture
def page(browser: Any, server: str) -> Iterator[Any]:
    """A new session of the page, loaded and updated once."""
    ctx = browser.new_context(viewport={"width": 1600, "height": 1100}, accept_downloads=True)
    pg = ctx.new_page()
    pg.set_default_timeout(TIMEOUT_S * 1000)
    pg.goto(server)
    pg.locator("#readout[data-state=ok]").wait_for()
    yield pg
    ctx.close()


def shot(pg: Any, name: str) -> None:
    SHOTS.mkdir(parents=True, exist_ok=True)
    pg.screenshot(path=str(SHOTS / f"{name}.png"), full_page=True)


def readout(pg: Any) -> dict[str, Any]:
    """The readout's data attributes, the RMS values and the points."""
    r = pg.locator("#readout")
    data: dict[str, Any] = r.evaluate("e => Object.assign({}, e.dataset)")
    data["rms"] = [float(v) for v in r.locator(".rms").evaluate_all(
        "els => els.map(e => e.dataset.rms)")]
    data["update"] = int(data["update"])
    return data


def wait_update(pg: Any, after: int, **expect: str) -> dict[str, Any]:
    """The readout of the first update after ``after`` whose attributes match ``expect``."""
    deadline = time.monotonic() + TIMEOUT_S
    while True:
        d = readout(pg)
        if d["update"] > after and all(d.get(k) == v for k, v in expect.items()):
            return d
        if time.monotonic() > deadline:
            pytest.fail(f"no update after {after} with {expect}; the readout is {d}")
        pg.wait_for_timeout(100)


def poll(fn: Any, ok: Any, pg: Any, what: str) -> Any:
    """``fn()`` once ``ok`` of it holds (checked every 0.1 s, up to the timeout)."""
    deadline = time.monotonic() + TIMEOUT_S
    while not ok(value := fn()):
        if time.monotonic() > deadline:
            pytest.fail(f"{what}: {value!r}")
        pg.wait_for_timeout(100)
    return value


def source(pg: Any, name: str) -> dict[str, Any]:
    """A Bokeh data source's columns, read in the browser (typed arrays as lists)."""
    return pg.evaluate("""name => {
        const d = Bokeh.documents[0].get_model_by_name(name).data;
        const plain = v => (v != null && typeof v === 'object' && v.length !== undefined)
            ? Array.from(v, plain) : v;
        const out = {};
        for (const k of Object.keys(d)) out[k] = plain(d[k]);
        return out;
    }""", name)


def api_rms(vehicle: rr.Vehicle, d: dict[str, Any]) -> np.ndarray:
    """``railride.rms`` for the inputs the readout states."""
    return rr.rms(vehicle, float(d["speedKmh"]) / 3.6, json.loads(d["points"]),
                  band=rr.get_band(d["band"]), track=rr.get_spectrum(d["track"]),
                  filtering=d["filtering"]).carbody


def type_value(pg: Any, key: str, value: str) -> None:
    """Type ``value`` into the box of control ``key`` and commit it (Enter)."""
    box = pg.locator(f".ctl-{key.replace('.', '-')} input").first
    box.fill(value)
    box.press("Enter")


def cli_error(tmp: Path, name: str, *args: str) -> str:
    """The command line's message (after ``Error: ``) for ``railride ARGS`` run in ``tmp``."""
    out = subprocess.run([sys.executable, "-m", "railride.cli", *args], cwd=tmp,
                         capture_output=True, text=True, check=False)
    assert out.returncode == 1, out
    text = out.stderr.strip()
    assert text.startswith("Error: "), text
    return text.removeprefix("Error: ")


def step_loaded(page: Any) -> None:
    d = readout(page)
    assert d["state"] == "ok"
    assert d["vehicle"] == "Passenger car of the reference paper"
    assert json.loads(d["points"]) == POINTS
    expected = rr.rms(rr.paper_vehicle(), 160 / 3.6, POINTS).carbody
    np.testing.assert_allclose(d["rms"], expected, rtol=RTOL, atol=0)
    fn = page.locator(".modes td.fn").evaluate_all("els => els.map(e => +e.dataset.value)")
    m = rr.modes(rr.build_model(rr.paper_vehicle()))
    np.testing.assert_allclose(fn, m.natural_frequencies_hz, rtol=RTOL, atol=0)
    body = source(page, "body")
    comfort = rr.comfort.vehicle.comfort(rr.paper_vehicle(), 160 / 3.6, body["x"][::5])
    np.testing.assert_allclose(body["n"][::5], comfort.comfort_index_n, rtol=RTOL, atol=0)
    shot(page, "01-loaded")


def step_secondary_damping_slider(page: Any) -> None:
    first = before = readout(page)
    handle = page.locator(".ctl-zeta_secondary .noUi-handle").first
    box = handle.bounding_box()
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    page.mouse.move(x, y)
    page.mouse.down()
    page.mouse.move(x + 70, y, steps=7)
    page.mouse.up()
    deadline = time.monotonic() + TIMEOUT_S
    while True:  # the last update of the drag: its value is the slider's
        d = wait_update(page, before["update"], state="ok")
        shown = float(page.locator(".ctl-zeta_secondary input").first.input_value())
        if math.isclose(float(d["zetaSecondary"]), shown, rel_tol=1e-6):
            break
        assert time.monotonic() < deadline, (d, shown)
        before = d
    z = float(d["zetaSecondary"])
    assert 0.15 < z < 1.0  # moved from 0.1, to the right
    vehicle = rr.paper_vehicle().with_damping_ratios(secondary=z)
    np.testing.assert_allclose(d["rms"], api_rms(vehicle, d), rtol=RTOL, atol=0)
    assert d["rms"][1] != pytest.approx(first["rms"][1], rel=1e-6)
    shot(page, "02-secondary-damping")


def _notch(frf: dict[str, Any], column: int, expected: float) -> float:
    """The frequency of the smallest |H| within 15 % of ``expected`` [Hz]."""
    f = np.asarray(frf["xs"][column], dtype=float)
    h = np.asarray(frf["ys"][column], dtype=float)
    window = (f > 0.85 * expected) & (f < 1.15 * expected)
    k = int(np.nanargmin(np.where(window, h, np.inf)))
    edges = h[window][[0, -1]]
    assert h[k] < 1e-2 * float(np.min(edges)), "no notch there"
    return float(f[k])


def step_speed_moves_the_wheelbase_notch(page: Any) -> None:
    a1 = rr.paper_vehicle().a1
    found = {}
    for speed_kmh in (160.0, 200.0):
        if speed_kmh != float(readout(page)["speedKmh"]):
            before = readout(page)["update"]
            type_value(page, "speed_kmh", f"{speed_kmh:g}")
            wait_update(page, before, state="ok", speedKmh=repr(speed_kmh))
        frf = source(page, "frf")
        assert frf["label"][1] == "x = 9.6 m" and frf["label"][-1] == "bogie pitch above the axle"
        v = speed_kmh / 3.6
        # the car body sees the mean of a bogie's axles, cos(omega a1 / V): zero at
        # V / (4 a1) = V / (2 * wheelbase); the bogie pitch their difference: V / (2 a1).
        # Above the bogie (x = 9.6 m) the bogie distance's zeros are not zeros of |H|, so
        # the wheelbase's is the one deep notch there
        body = _notch(frf, 1, v / (4 * a1))
        pitch = _notch(frf, len(frf["label"]) - 1, v / (2 * a1))
        assert abs(body - v / (4 * a1)) <= STEP_HZ
        assert abs(pitch - v / (2 * a1)) <= STEP_HZ
        found[speed_kmh] = body
        marks = source(page, "frf_notches")["f"]
        np.testing.assert_allclose(marks[:2], [v / (4 * a1), v / (2 * a1)], rtol=1e-12)
    assert found[200.0] - found[160.0] == pytest.approx(40 / 3.6 / (4 * a1), abs=2 * STEP_HZ)
    shot(page, "03-speed-200")


def step_upload_a_vehicle(page: Any) -> None:
    before = readout(page)["update"]
    path = EXAMPLES / "flexible_vehicle.toml"
    page.locator(".ctl-upload input[type=file]").set_input_files(str(path))
    d = wait_update(page, before, state="ok", vehicle="Paper's car, flexible body")
    assert page.locator(".ctl-carbody-flexibility-first_bending_frequency_hz").is_visible()
    vehicle = rr.load_vehicle(path).with_damping_ratios(
        primary=float(d["zetaPrimary"]), secondary=float(d["zetaSecondary"]))
    np.testing.assert_allclose(d["rms"], api_rms(vehicle, d), rtol=RTOL, atol=0)
    m = rr.modes(rr.build_model(vehicle))
    marks = source(page, "frf_modes")["f"]
    np.testing.assert_allclose(marks, m.natural_frequencies_hz, rtol=RTOL)
    assert any(lab.startswith("carbody.bend") for lab in m.labels)
    shot(page, "08-upload-flexible")


def step_broken_upload_and_bad_values(page: Any, tmp_path: Path) -> None:
    text = (EXAMPLES / "paper_vehicle.toml").read_text(encoding="utf-8")
    broken = tmp_path / "broken.toml"
    broken.write_text(text.replace("[geometry]", "[geometry"), encoding="utf-8")
    expected = cli_error(tmp_path, "broken.toml", "rms", "broken.toml", "--speed-kmh", "160")
    page.locator(".ctl-upload input[type=file]").set_input_files(str(broken))
    message = page.locator(".upload-error")
    message.wait_for()
    assert message.inner_text() == expected
    assert "broken TOML" in expected
    shot(page, "05-broken-upload")

    # a mass of 0 and a bogie distance shorter than the wheelbase, typed in: the messages
    # of the same values in a vehicle file, beside the controls
    zero = tmp_path / "zero.toml"
    zero.write_text(text.replace("mass_kg = 30000.0", "mass_kg = 0.0"), encoding="utf-8")
    cli = cli_error(tmp_path, "zero.toml", "rms", "zero.toml", "--speed-kmh", "160")
    before = readout(page)["update"]
    type_value(page, "carbody.mass_kg", "0")
    assert wait_update(page, before)["state"] == "error"
    beside = page.locator(".msg-ctl-carbody-mass_kg .input-error-text")
    assert beside.inner_text() == cli.replace(" in zero.toml", "")
    assert "carbody.mass_kg: must be at least 1000 kg" in cli
    type_value(page, "carbody.mass_kg", "30000")
    wait_update(page, before + 1, state="ok")
    assert beside.count() == 0

    short = tmp_path / "short.toml"
    short.write_text(text.replace("bogie_distance_m = 19.2", "bogie_distance_m = 2.0"),
                     encoding="utf-8")
    cli = cli_error(tmp_path, "short.toml", "rms", "short.toml", "--speed-kmh", "160")
    before = readout(page)["update"]
    type_value(page, "geometry.bogie_distance_m", "2")
    assert wait_update(page, before)["state"] == "error"
    for key in ("wheelbase_m", "bogie_distance_m"):
        beside = page.locator(f".msg-ctl-geometry-{key} .input-error-text")
        assert beside.inner_text() == cli.replace(" in short.toml", "")
    shot(page, "06-bad-values")

    # the page keeps working: the value corrected, a new speed, the API's numbers
    type_value(page, "geometry.bogie_distance_m", "19.2")
    before = wait_update(page, before + 1, state="ok")["update"]
    type_value(page, "speed_kmh", "120")
    d = wait_update(page, before, state="ok", speedKmh="120.0")
    np.testing.assert_allclose(d["rms"], api_rms(rr.paper_vehicle(), d), rtol=RTOL, atol=0)
    shot(page, "07-working-again")


def step_download_reads_back_in_the_cli(page: Any, tmp_path: Path) -> None:
    before = readout(page)["update"]
    type_value(page, "secondary.stiffness_n_per_m", "500000")
    d = wait_update(page, before, state="ok")
    assert json.loads(d["design"])["secondary"]["stiffness_n_per_m"] == 500000.0
    with page.expect_download() as info:
        page.locator(".ctl-download button, .ctl-download a").first.click()
    path = tmp_path / "design.toml"
    info.value.save_as(path)
    vehicle = rr.load_vehicle(path)
    assert vehicle == rr.vehicle_from_mapping(json.loads(d["design"]))
    assert vehicle.secondary_stiffness == 500000.0
    out = subprocess.run(
        [sys.executable, "-m", "railride.cli", "rms", str(path), "--speed-kmh", d["speedKmh"],
         *[a for x in json.loads(d["points"]) for a in ("--x", repr(x))], "--json"],
        capture_output=True, text=True, check=True)
    np.testing.assert_allclose(json.loads(out.stdout)["rms_m_s2"], d["rms"], rtol=RTOL,
                               atol=0)
    assert f"railride rms design.toml --speed-kmh {float(d['speedKmh']):g}" in path.read_text(
        encoding="utf-8")
    shot(page, "04-download")


def test_sweep_cube_heat_map(page: Any, cube: Path) -> None:
    import xarray as xr

    with xr.open_dataset(cube, engine="h5netcdf") as ds:
        ds = ds.load()

    def expected(fixed: str) -> np.ndarray:
        value = ds[fixed].values[ds[fixed].size // 2]
        da = ds["rms_m_s2"].sel({fixed: value, "x_m": 0.0})
        return np.asarray(da.transpose(*[d for d in da.dims]).values).ravel()

    page.locator(".cube-fixed").scroll_into_view_if_needed()
    np.testing.assert_allclose(source(page, "cube")["value"], expected("speed_kmh"),
                               rtol=1e-12, atol=0)
    page.locator(".cube-fixed select").select_option("zeta_secondary")
    want = expected("zeta_secondary")
    got = poll(lambda: np.asarray(source(page, "cube")["value"], dtype=float),
               lambda g: g.shape == want.shape and np.allclose(g, want, rtol=1e-12, atol=0),
               page, "the heat map did not follow the held coordinate")
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=0)
    # the cursor's value: hover the middle of the map (its largest canvas)
    page.locator(".cube-map").first.scroll_into_view_if_needed()
    boxes = [c.bounding_box() for c in page.locator(".cube-map canvas").all()]
    b = max(boxes, key=lambda r: r["width"] * r["height"])
    page.mouse.move(b["x"] + b["width"] * 0.45, b["y"] + b["height"] * 0.5)
    cursor = page.locator(".cube-cursor[data-value]")
    cursor.wait_for()
    assert float(cursor.get_attribute("data-value")) in set(want.tolist())
    shot(page, "09-cube")


# Each test is one session of the page (a page load costs seconds on a busy machine), its
# steps in the order a user would take them.


def test_slider_speed_and_download(page: Any, tmp_path: Path) -> None:
    step_loaded(page)
    step_secondary_damping_slider(page)
    step_speed_moves_the_wheelbase_notch(page)
    step_download_reads_back_in_the_cli(page, tmp_path)


def test_refused_values_and_uploads(page: Any, tmp_path: Path) -> None:
    step_broken_upload_and_bad_values(page, tmp_path)
    step_upload_a_vehicle(page)
