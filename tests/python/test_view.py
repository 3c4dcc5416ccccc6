"""`brdfkit view` in headless Chromium (Debian's chromium and chromium-driver, driven by
Selenium): the page loads with no console errors, a slider change gives polar data equal to
what `brdfkit eval` returns for the new parameter (read through window.brdfkitView, not from
pixels), and the time from a slider input to every view redrawn, measured in the browser
with performance.now(), is reported (out/view-timing.json). The WebGL2 views: the lit
sphere's pixels (gl.readPixels, 8 bits) equal a CPU evaluation (`brdfkit eval --dirs` at each
pixel's directions) within one 8-bit step, before and after a slider change; the split-sum
environment adds light. The exports are made by clicking the page's buttons and parsed.
Screenshots go to docs/gallery/viewer-*.png.
"""
import base64
import re
import struct
import time
import xml.etree.ElementTree as ET
import zlib
import json
import os
import shutil
import statistics
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pytest

from conftest import BIN, REPO

CHROMIUM = Path(os.environ.get("BRDFKIT_CHROMIUM", "/usr/bin/chromium"))
CHROMEDRIVER = Path(os.environ.get("BRDFKIT_CHROMEDRIVER", "/usr/bin/chromedriver"))
GALLERY = REPO / "docs" / "gallery"
TIMING = REPO / "out" / "view-timing.json"

webdriver = pytest.importorskip("selenium.webdriver")
from selenium.webdriver.chrome.options import Options  # noqa: E402
from selenium.webdriver.chrome.service import Service  # noqa: E402
from selenium.webdriver.common.by import By  # noqa: E402
from selenium.webdriver.common.keys import Keys  # noqa: E402
from selenium.webdriver.support.ui import WebDriverWait  # noqa: E402


@pytest.fixture(scope="module")
def server():
    """`brdfkit view 'ggx alpha=0.3' 'lambert kd=0.5'` in a folder holding one synthetic
    in-plane measurement of GGX α = 0.2 (s.json); its URL."""
    cwd = tempfile.mkdtemp(prefix="brdfkit-view-")
    subprocess.run([str(BIN), "synth", "ggx", "-p", "alpha=0.2", "-p", "kd=0.05", "-p", "ks=0.6",
                    "--pattern", "inplane", "--count", "9", "-o", "s.json"], cwd=cwd, check=True,
                   capture_output=True)
    proc = subprocess.Popen([str(BIN), "view", "ggx alpha=0.3", "lambert kd=0.5"], cwd=cwd,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    url = proc.stdout.readline().strip()
    assert url.startswith("http://127.0.0.1:"), url
    yield url
    proc.send_signal(2)
    assert proc.wait(timeout=20) == 0, proc.stderr.read()
    assert os.listdir(cwd) == ["s.json"], "the server wrote into its folder"
    shutil.rmtree(cwd)


@pytest.fixture(scope="module")
def browser():
    for p in (CHROMIUM, CHROMEDRIVER):
        if not p.is_file():
            pytest.fail(f"{p} is missing: scripts/test installs chromium and chromium-driver", pytrace=False)
    profile = tempfile.mkdtemp(prefix="brdfkit-chromium-")
    opts = Options()
    opts.binary_location = str(CHROMIUM)
    # WebGL2 without a GPU: ANGLE over SwiftShader (software Vulkan), which this headless
    # chromium only enables for WebGL when told that the software path is acceptable.
    for a in ["--headless", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--disable-gpu-compositing",
              "--disable-quic", "--no-first-run",
              "--disable-background-networking", "--disable-component-update", "--disable-sync",
              "--disable-dev-shm-usage", f"--user-data-dir={profile}", "--window-size=1400,1800"]:
        opts.add_argument(a)
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(executable_path=str(CHROMEDRIVER)), options=opts)
    driver.downloads = Path(tempfile.mkdtemp(prefix="brdfkit-downloads-"))
    driver.execute_cdp_cmd("Browser.setDownloadBehavior", {"behavior": "allow", "downloadPath": str(driver.downloads)})
    yield driver
    driver.quit()
    shutil.rmtree(profile, ignore_errors=True)
    shutil.rmtree(driver.downloads, ignore_errors=True)


def settled(driver, after=0):
    """Waits until the page has redrawn past `after` and has nothing pending; the count."""
    WebDriverWait(driver, 30).until(lambda d: d.execute_script(
        "const v = window.brdfkitView; return v && v.ready && v.idle() && v.redraws() > arguments[0];", after))
    return driver.execute_script("return window.brdfkitView.redraws();")


def severe(driver):
    """Console errors, and WebGL's errors (logged as warnings: "GL_INVALID_OPERATION: ...",
    "WebGL: ..."), not its performance notes ("GPU stall due to ReadPixels")."""
    return [e for e in driver.get_log("browser")
            if e["level"] == "SEVERE" or "GL_INVALID" in e["message"] or "WebGL: " in e["message"]]


def brdfkit_eval(desc, pairs):
    """f_r of the model `desc` at [wi, wo] pairs through `brdfkit eval --dirs`."""
    args = [str(BIN), "eval", desc["model"], "--variant", desc["variant"], "--dirs", "-", "--json"]
    for k, v in desc["params"].items():
        args += ["-p", f"{k}={','.join(repr(float(x)) for x in v) if isinstance(v, list) else repr(float(v))}"]
    for k, v in desc.get("choices", {}).items():
        args += ["-p", f"{k}={v}"]
    text = "".join(",".join(repr(float(x)) for x in wi + wo) + "\n" for wi, wo in pairs)
    out = subprocess.run(args, input=text, capture_output=True, text=True, check=True)
    return json.loads(out.stdout)["values"]


def max_rel(a, b):
    return max(abs(x - y) / max(abs(y), 1e-12) for ra, rb in zip(a, b) for x, y in zip(ra, rb))


def test_page_loads_without_console_errors(server, browser):
    browser.get(server)
    settled(browser)
    assert severe(browser) == []
    data = browser.execute_script("return window.brdfkitView.polarData();")
    assert [d["desc"]["model"] for d in data] == ["ggx", "lambert"]
    assert browser.execute_script("return window.brdfkitView.sliceData().resolution;") == 64
    GALLERY.mkdir(parents=True, exist_ok=True)
    browser.save_screenshot(str(GALLERY / "viewer-page.png"))
    assert browser.execute_script("return window.brdfkitView.spherePixels() !== null;")
    for view in ("polar", "slice", "albedo", "sphere", "lobe3d"):
        browser.find_element(By.ID, view).screenshot(str(GALLERY / f"viewer-{view}.png"))


def test_slider_change_gives_the_polar_data_of_brdfkit_eval(server, browser):
    browser.get(server)
    n = settled(browser)
    before = browser.execute_script("return window.brdfkitView.polarData()[0];")
    slider = browser.find_element(By.CSS_SELECTOR, '#brdfs > li:first-child input[data-param="alpha_x"]')
    slider.send_keys(Keys.ARROW_RIGHT * 40)
    settled(browser, n)
    after = browser.execute_script("return window.brdfkitView.polarData()[0];")
    a0, a1 = before["desc"]["params"]["alpha_x"], after["desc"]["params"]["alpha_x"]
    assert a0 == 0.3 and a1 > a0, (a0, a1)
    assert after["desc"]["params"]["alpha_y"] == 0.3
    wi = [float(x) for x in browser.execute_script(
        "const s = window.brdfkitView.state; return [s.thetaI, s.phiI];")]
    assert wi == [30.0, 0.0]
    for plane in ("incidence", "perpendicular"):
        p = after["planes"][plane]
        assert abs(after["wi"][0] - 0.5) < 1e-15 and after["wi"][1] == 0.0
        pairs = [(after["wi"], wo) for wo in p["wo"]]
        want = brdfkit_eval(after["desc"], pairs)
        assert max_rel(p["rgb"], want) < 1e-9, plane
        # The check can fail: the values before the change are not what eval gives now.
        assert max_rel(before["planes"][plane]["rgb"], want) > 1e-3, plane
    assert severe(browser) == []


def test_redraw_time_after_a_slider_input(server, browser):
    browser.get(server)
    n = settled(browser)
    slider = browser.find_element(By.CSS_SELECTOR, '#brdfs > li:first-child input[data-param="alpha_x"]')
    times = []
    for k in range(30):
        slider.send_keys(Keys.ARROW_LEFT if k % 2 else Keys.ARROW_RIGHT)
        n = settled(browser, n)
        times.append(browser.execute_script("return window.brdfkitView.lastRedrawMs();"))
    phases = browser.execute_script("return window.brdfkitView.redrawPhases();")[-len(times):]
    TIMING.parent.mkdir(parents=True, exist_ok=True)
    result = {"what": "slider input to polar, slice, albedo, lit sphere and 3D lobe redrawn (GPU work waited for), "
                      "two analytic BRDFs, headless chromium (WebGL2 on SwiftShader)",
              "count": len(times), "median_ms": statistics.median(times), "max_ms": max(times), "times_ms": times,
              "median_phase_ends_ms": {k: statistics.median(p[k] for p in phases) for k in phases[-1]},
              "load_average": Path("/proc/loadavg").read_text().split()[:3]}
    TIMING.write_text(json.dumps(result, indent=1) + "\n")
    print(f"\nredraw after a slider input: median {result['median_ms']:.1f} ms, max {result['max_ms']:.1f} ms over {len(times)}; "
          f"median phase ends {result['median_phase_ends_ms']}, load {result['load_average']}")
    assert all(t > 0 for t in times)


def add_the_measured_file(browser, n):
    """Loads s.json through the page's path field (the third BRDF); the redraw count."""
    browser.find_element(By.ID, "add-file").send_keys("s.json")
    browser.find_element(By.ID, "add-file-btn").click()
    WebDriverWait(browser, 30).until(lambda d: d.execute_script("return window.brdfkitView.state.brdfs.length") == 3)
    return settled(browser, n)


def fit_the_measured_file(browser, n):
    """Its "fit" button (GGX): waits for the fit to be the fourth BRDF; the redraw count."""
    browser.find_element(By.CSS_SELECTOR, "#brdfs > li:last-child .actions button").click()
    WebDriverWait(browser, 120).until(lambda d: d.execute_script("return window.brdfkitView.state.brdfs.length") == 4)
    return settled(browser, n)


class Url(str):
    """A server's URL that also knows the server's folder (`cwd`)."""


@pytest.fixture(scope="module")
def merl_server():
    """`brdfkit view 'ggx alpha=0.3'` in a folder holding a MERL-size table (m.binary, a
    synthetic GGX α = 0.2 in the MERL binary format, 1 096 216 bins); its URL."""
    cwd = tempfile.mkdtemp(prefix="brdfkit-view-merl-")
    subprocess.run([str(BIN), "synth", "ggx", "-p", "alpha=0.2", "--pattern", "merl", "-o", "m.binary"],
                   cwd=cwd, check=True, capture_output=True)
    assert os.path.getsize(Path(cwd) / "m.binary") == 34992012
    proc = subprocess.Popen([str(BIN), "view", "ggx alpha=0.3"], cwd=cwd,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    url = Url(proc.stdout.readline().strip())
    assert url.startswith("http://127.0.0.1:"), url
    url.cwd = cwd
    yield url
    proc.send_signal(2)
    assert proc.wait(timeout=20) == 0, proc.stderr.read()
    shutil.rmtree(cwd)


def test_a_merl_size_table_loads_and_is_drawn(merl_server, browser):
    """The time from the page's "add" to the server's answer and to the redraw that shows
    the table (its curves, slice and albedo from the table, its points near θi), reported."""
    browser.get(merl_server)
    n = settled(browser)
    browser.find_element(By.ID, "add-file").send_keys("m.binary")
    browser.find_element(By.ID, "add-file-btn").click()
    WebDriverWait(browser, 60).until(lambda d: d.execute_script("return window.brdfkitView.state.brdfs.length") == 2)
    settled(browser, n)
    WebDriverWait(browser, 60).until(lambda d: d.execute_script("const l = window.brdfkitView.lastLoad(); return l && l.drawn_ms !== null;"))
    load = browser.execute_script("return window.brdfkitView.lastLoad();")
    polar = browser.execute_script("return window.brdfkitView.polarData();")
    measured = [p for p in polar if p["desc"].get("file")]
    assert len(measured) == 1, [p["desc"] for p in polar]
    # Its curves are the table's: GGX α = 0.2 peaks in the mirror direction, above α = 0.3's.
    peaks = [max(p["planes"]["incidence"]["lum"]) for p in polar]
    assert peaks[1] > 1.5 * peaks[0], peaks
    points = browser.execute_script("return window.brdfkitView.pointsData();")
    assert len(points) == 1 and len(points[0]["planes"]["incidence"]["theta_o"]) > 10, points
    # Selected, it is drawn as a 3D lobe from the server's values on the lobe's grid, which
    # are the table's (brdfkit eval --data at the same directions).
    n = settled(browser)
    browser.find_element(By.CSS_SELECTOR, "#brdfs > li:last-child .label").click()
    settled(browser, n)
    lobe = browser.execute_script("return window.brdfkitView.lobeData();")
    assert lobe is not None and lobe["desc"].get("file"), lobe and lobe["desc"]
    label = browser.find_element(By.ID, "lobe3d-label").text
    assert "not drawn" not in label, label
    t, p = np.radians(lobe["theta_o"]), np.radians(lobe["phi_o"])
    wo = [[float(np.sin(a) * np.cos(b)), float(np.sin(a) * np.sin(b)), float(np.cos(a))] for a in t for b in p]
    assert len(wo) == len(lobe["lum"]) == 37 * 73
    picks = list(range(0, len(wo), 37))
    args = [str(BIN), "eval", "--data", "m.binary", "--dirs", "-", "--json"]
    text = "".join(",".join(repr(x) for x in lobe["wi"] + wo[k]) + "\n" for k in picks)
    out = subprocess.run(args, input=text, capture_output=True, text=True, check=True, cwd=merl_server.cwd)
    want = np.array(json.loads(out.stdout)["values"]) @ np.array([0.2126, 0.7152, 0.0722])
    got = np.array(lobe["lum"])[picks]
    assert np.abs(got - want).max() <= 1e-9 * max(1.0, np.abs(want).max()), np.abs(got - want).max()
    assert (want > 0).sum() > 10
    # The canvas itself (it keeps its drawing buffer), whatever part of it the window shows.
    data = browser.execute_script("return document.getElementById('lobe3d').toDataURL('image/png');")
    (GALLERY / "viewer-lobe3d-measured.png").write_bytes(base64.b64decode(data.split(",", 1)[1]))
    result = {"what": "page's add of a MERL-size table (34 992 012 bytes) to the server's answer and to its first redraw done",
              **load, "load_average": Path("/proc/loadavg").read_text().split()[:3]}
    TIMING.parent.mkdir(parents=True, exist_ok=True)
    (TIMING.parent / "view-merl-load.json").write_text(json.dumps(result, indent=1) + "\n")
    print(f"\nMERL-size table: answered in {load['answer_ms']:.0f} ms, drawn in {load['drawn_ms']:.0f} ms, "
          f"load {result['load_average']}")
    assert severe(browser) == []


def test_a_measured_file_shows_its_points_and_a_fit_of_it_appears(server, browser):
    browser.get(server)
    n = add_the_measured_file(browser, settled(browser))
    points = browser.execute_script("return window.brdfkitView.pointsData();")
    assert len(points) == 1
    inc = points[0]["planes"]["incidence"]
    # The in-plane pattern has θi = 30° and 19 θo from -80° to 80° there.
    assert len(inc["theta_o"]) == 19, inc
    fit_the_measured_file(browser, n)
    fit = browser.execute_script("return window.brdfkitView.state.brdfs[3].desc;")
    assert fit["kind"] == "fit" and fit["model"] == "ggx"
    # In-plane data fix α along the plane (x) and the albedos; α_y is left unconstrained.
    assert abs(fit["params"]["alpha_x"] - 0.2) < 1e-3, fit["params"]
    assert abs(fit["params"]["kd"][0] - 0.05) < 1e-3, fit["params"]
    assert severe(browser) == []
    browser.save_screenshot(str(GALLERY / "viewer-measured-fit.png"))


# ---------- the lit sphere against the CPU ----------

def srgb(c):
    c = np.clip(c, 0.0, 1.0)
    return np.where(c <= 0.0031308, 12.92 * c, 1.055 * np.power(c, 1 / 2.4) - 0.055)


def sphere_reference(px, step=9):
    """The pixels of the sphere the page drew (`spherePixels()`), every `step`-th pixel inside
    |p| < 0.95, and the CPU value of each: 255 sRGB(clamp(E f_r(wi, wo) cos θL)) with f_r from
    `brdfkit eval --dirs` at the pixel's local directions. Same geometry as the shader: p the
    pixel centre in [-1, 1]², N = (p, sqrt(1 - |p|²)), X = normalize(N.z, 0, -N.x), Y = N × X,
    V = (0, 0, 1); row 0 is the bottom row."""
    w, h = px["width"], px["height"]
    rgba = np.frombuffer(base64.b64decode(px["rgba_base64"]), dtype=np.uint8).reshape(h, w, 4)
    j, i = np.mgrid[step // 2:h:step, step // 2:w:step]
    p = np.stack([2 * (i + 0.5) / w - 1, 2 * (j + 0.5) / h - 1], axis=-1).reshape(-1, 2)
    keep = (p ** 2).sum(1) < 0.95 ** 2
    p, i, j = p[keep], i.reshape(-1)[keep], j.reshape(-1)[keep]
    n = np.column_stack([p, np.sqrt(1 - (p ** 2).sum(1))])
    x = np.column_stack([n[:, 2], np.zeros(len(n)), -n[:, 0]])
    x /= np.linalg.norm(x, axis=1, keepdims=True)
    y = np.cross(n, x)
    light = np.array(px["light"], dtype=float)
    view = np.array([0.0, 0.0, 1.0])
    local = lambda d: np.column_stack([x @ d, y @ d, n @ d])
    wi, wo = local(light), local(view)
    wi /= np.linalg.norm(wi, axis=1, keepdims=True)
    wo /= np.linalg.norm(wo, axis=1, keepdims=True)
    f = np.array(brdfkit_eval(px["desc"], list(zip(wi.tolist(), wo.tolist()))))
    want = 255 * srgb(px["irradiance"] * f * np.maximum(n @ light, 0)[:, None])
    got = rgba[j, i, :3].astype(float)
    return got, want


# 8-bit output: the GPU rounds each channel to the nearest of 255 steps (0.5 step), the
# float32 shader is within 1e-4 relative of the f64 model (tests/brdf_shaders_cpu.rs), which
# through the sRGB curve is below 0.02 step: one step bounds both.
SPHERE_TOLERANCE = 1.0


def test_the_lit_sphere_matches_a_cpu_evaluation(server, browser):
    browser.get(server)
    n = settled(browser)
    before = browser.execute_script("return window.brdfkitView.spherePixels();")
    assert before["desc"]["model"] == "ggx" and before["env"] == "none"
    got, want = sphere_reference(before)
    err = np.abs(got - want)
    print(f"\nsphere vs CPU, {len(got)} pixels: max {err.max():.3f} of 255, "
          f"{(want > 1).mean():.0%} of the channels lit")
    assert err.max() <= SPHERE_TOLERANCE, err.max()
    assert (want > 20).sum() > 30  # the highlight is in the sample
    # A change of α_x and of the light: the new pixels match the new reference, and the old
    # pixels do not (the comparison can fail).
    slider = browser.find_element(By.CSS_SELECTOR, '#brdfs > li:first-child input[data-param="alpha_x"]')
    slider.send_keys(Keys.ARROW_RIGHT * 60)
    n = settled(browser, n)
    browser.find_element(By.ID, "theta-l").send_keys(Keys.ARROW_RIGHT * 20)
    settled(browser, n)
    after = browser.execute_script("return window.brdfkitView.spherePixels();")
    assert after["desc"]["params"]["alpha_x"] > 0.3 and after["light"] != before["light"]
    got2, want2 = sphere_reference(after)
    assert np.abs(got2 - want2).max() <= SPHERE_TOLERANCE, np.abs(got2 - want2).max()
    stale = np.abs(got - want2)
    assert (stale > 5 * SPHERE_TOLERANCE).sum() > 20, stale.max()
    assert severe(browser) == []


def test_the_lit_sphere_of_phong_at_a_large_exponent(server, browser):
    """Phong's shader forms (1 - d)^n from d with bk_unit_defect, the helper whose ES form
    replaces double; at n = 5000 its narrow highlight matches the CPU. (8 bits cannot tell the
    ES form from a plain float32 1 - |w|^2, which would be 6e-4 relative off: 0.15 step.)"""
    from selenium.webdriver.support.ui import Select
    browser.get(server)
    n = settled(browser)
    Select(browser.find_element(By.ID, "add-model")).select_by_value("phong")
    browser.find_element(By.ID, "add-model-btn").click()
    n = settled(browser, n)
    entry = browser.find_element(By.CSS_SELECTOR, '#brdfs > li:last-child input[data-param-entry="n"]')
    # Typed entry (set and committed as a change; clear() would commit the empty field first).
    browser.execute_script("arguments[0].value = '5000'; arguments[0].dispatchEvent(new Event('change'));", entry)
    n = settled(browser, n)
    browser.find_element(By.CSS_SELECTOR, "#brdfs > li:last-child .label").click()
    settled(browser, n)
    px = browser.execute_script("return window.brdfkitView.spherePixels();")
    assert px["desc"]["model"] == "phong" and px["desc"]["params"]["n"] == 5000, px["desc"]
    got, want = sphere_reference(px, step=3)
    print(f"\nphong n = 5000 sphere vs CPU, {len(got)} pixels: max {np.abs(got - want).max():.3f} of 255, "
          f"{(want > 20).sum()} channels above 20")
    assert np.abs(got - want).max() <= SPHERE_TOLERANCE
    assert (want > 20).sum() > 3  # the sample reaches the narrow highlight
    assert severe(browser) == []


def test_the_environment_lights_the_sphere(server, browser):
    from selenium.webdriver.support.ui import Select
    browser.get(server)
    n = settled(browser)
    browser.execute_script("const e = document.getElementById('irradiance'); e.value = '0'; "
                           "e.dispatchEvent(new Event('change'));")
    n = settled(browser, n)
    dark = browser.execute_script("return window.brdfkitView.spherePixels();")
    got, want = sphere_reference(dark)
    assert got.max() == 0 and want.max() == 0
    Select(browser.find_element(By.ID, "env")).select_by_value("sky")
    settled(browser, n)
    lit = browser.execute_script("return window.brdfkitView.spherePixels();")
    assert lit["env"] == "sky"
    got, _ = sphere_reference(lit)
    # GGX α = 0.3, kd = 0, ks = 1: the split sum alone lights every sampled pixel.
    assert got.min() > 10, got.min()
    assert severe(browser) == []
    browser.find_element(By.ID, "sphere").screenshot(str(GALLERY / "viewer-sphere-env.png"))


def albedo_of(url, brdf, samples=65536):
    """The server's directional albedo of `brdf` (luminance) at θo = 0°, 1°, ..., 88°."""
    import urllib.request
    req = urllib.request.Request(url + "api/albedo", method="POST", headers={"Content-Type": "application/json"},
                                 data=json.dumps({"brdf": brdf, "steps": 89, "samples": samples}).encode())
    with urllib.request.urlopen(req, timeout=60) as r:
        a = json.load(r)
    return np.array(a["theta_o"]), np.array(a["lum"])


def test_the_white_furnace_shows_the_directional_albedo(server, browser):
    """Under radiance 1 everywhere (and no point light) the split sum gives each pixel
    kd + ks (A + B) of the DFG table at its N·V, which is the model's directional albedo
    there (GGX, α = 0.8): compared with the CPU's importance-sampled albedo (65 536 samples per angle), in
    8-bit sRGB steps. The tolerance (2 steps) covers the 8-bit rounding (0.5), the 32 × 32
    table's bilinear interpolation and half floats, and its 256 samples per texel; a
    roughness read at α instead of √α (the usual slip) misses by more, so the check can fail."""
    from selenium.webdriver.support.ui import Select
    browser.get(server)
    n = settled(browser)
    browser.execute_script("const e = document.getElementById('irradiance'); e.value = '0'; "
                           "e.dispatchEvent(new Event('change'));")
    n = settled(browser, n)
    # A rough GGX (α = 0.8), whose albedo falls from 0.8 to 0.5 towards grazing.
    for name in ("alpha_x", "alpha_y"):
        entry = browser.find_element(By.CSS_SELECTOR, f'#brdfs > li:first-child input[data-param-entry="{name}"]')
        browser.execute_script("arguments[0].value = '0.8'; arguments[0].dispatchEvent(new Event('change'));", entry)
        n = settled(browser, n)
    Select(browser.find_element(By.ID, "env")).select_by_value("white")
    settled(browser, n)
    px = browser.execute_script("return window.brdfkitView.spherePixels();")
    assert px["env"] == "white" and px["desc"]["model"] == "ggx", px["desc"]
    assert px["desc"]["params"]["alpha_x"] == 0.8 and px["desc"]["params"]["alpha_y"] == 0.8, px["desc"]
    w, h = px["width"], px["height"]
    rgba = np.frombuffer(base64.b64decode(px["rgba_base64"]), dtype=np.uint8).reshape(h, w, 4)
    j, i = np.mgrid[2:h:5, 2:w:5]
    p = np.stack([2 * (i + 0.5) / w - 1, 2 * (j + 0.5) / h - 1], axis=-1).reshape(-1, 2)
    keep = (p ** 2).sum(1) < 0.95 ** 2
    theta = np.degrees(np.arccos(np.sqrt(1 - (p[keep] ** 2).sum(1))))
    got = rgba[j.reshape(-1)[keep], i.reshape(-1)[keep], :3].astype(float).mean(1)
    t, lum = albedo_of(server, px["desc"])
    want = 255 * srgb(np.interp(theta, t, lum))
    err = np.abs(got - want)
    alpha = px["desc"]["params"]["alpha_x"]
    slip = dict(px["desc"], params=dict(px["desc"]["params"], alpha_x=alpha * alpha, alpha_y=alpha * alpha))
    t2, lum2 = albedo_of(server, slip)
    wrong = np.abs(got - 255 * srgb(np.interp(theta, t2, lum2)))
    print(f"\nwhite furnace, ggx alpha = {alpha}: {len(got)} pixels, theta_o up to {theta.max():.1f} deg, "
          f"albedo {lum.min():.3f}..{lum.max():.3f}; max error {err.max():.2f} steps (median {np.median(err):.2f}); "
          f"against the albedo at alpha^2: max {wrong.max():.2f}")
    assert err.max() <= 2.0, err.max()
    assert wrong.max() > 2.0, wrong.max()
    assert severe(browser) == []


def test_dragging_orbits_the_3d_lobe(server, browser):
    from selenium.webdriver.common.action_chains import ActionChains
    browser.get(server)
    settled(browser)
    shot = "return document.getElementById('lobe3d').toDataURL();"
    before = browser.execute_script(shot)
    ActionChains(browser).drag_and_drop_by_offset(browser.find_element(By.ID, "lobe3d"), 60, 20).perform()
    WebDriverWait(browser, 10).until(lambda d: d.execute_script(shot) != before)
    assert severe(browser) == []


# ---------- exports through the page's buttons ----------

def downloaded(browser, name, timeout=20):
    path = browser.downloads / name
    end = time.time() + timeout
    while time.time() < end:
        if path.is_file() and not (browser.downloads / (name + ".crdownload")).exists():
            return path
        time.sleep(0.1)
    raise AssertionError(f"{name} was not downloaded: {os.listdir(browser.downloads)}")


def png_size(path):
    """Decodes a PNG's chunks (signature, CRCs, IHDR, the zlib stream of IDAT): its size."""
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", path
    pos, idat, size = 8, b"", None
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        crc, = struct.unpack(">I", data[pos + 8 + length:pos + 12 + length])
        assert zlib.crc32(kind + body) == crc, (path, kind)
        if kind == b"IHDR":
            w, h, depth, colour = struct.unpack(">IIBB", body[:10])
            size = (w, h)
            channels = {0: 1, 2: 3, 4: 2, 6: 4}[colour]
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    raw = zlib.decompress(idat)
    assert len(raw) == size[1] * (1 + size[0] * channels * depth // 8), path
    return size


def test_exports_through_the_buttons_parse(server, browser):
    browser.get(server)
    settled(browser)
    for f in browser.downloads.iterdir():
        f.unlink()
    first = '#brdfs > li:first-child'
    buttons = {b.text: b for b in browser.find_elements(By.CSS_SELECTOR, f"{first} .actions button")}
    buttons["export brdf"].click()
    brdf = downloaded(browser, "ggx.brdf").read_text()
    # The .brdf's shader with its parameter block as uniforms compiles (glslangValidator).
    params = re.search(r"::begin parameters\n(.*?)::end parameters", brdf, re.S).group(1)
    shader = re.search(r"::begin shader\n(.*?)::end shader", brdf, re.S).group(1)
    uniforms = "".join(f"uniform {'float' if l.split()[0] == 'float' else 'vec3'} {l.split()[1]};\n"
                       for l in params.splitlines() if l and not l.startswith("#"))
    assert "float alpha_x 0.001 1 0.3" in params
    glsl = browser.downloads / "ggx.frag"
    glsl.write_text("#version 410\n" + uniforms + shader + "\nout vec4 c;\nvoid main() { c = vec4(BRDF("
                    "vec3(0, 0, 1), vec3(0, 0, 1), vec3(0, 0, 1), vec3(1, 0, 0), vec3(0, 1, 0)), 1.0); }\n")
    if shutil.which("glslangValidator"):
        subprocess.run(["glslangValidator", str(glsl)], check=True, capture_output=True)
    buttons["export mitsuba"].click()
    xml = ET.parse(downloaded(browser, "ggx.xml")).getroot()
    assert xml.tag == "bsdf", xml.tag
    assert "export fit" not in buttons
    # PNG of every view.
    for view in ("polar", "slice", "albedo", "sphere", "lobe3d"):
        canvas = browser.find_element(By.ID, view)
        browser.find_element(By.CSS_SELECTOR, f'button.png[data-canvas="{view}"]').click()
        size = png_size(downloaded(browser, f"brdfkit-{view}.png"))
        assert size == (int(canvas.get_attribute("width")), int(canvas.get_attribute("height"))), view
    assert severe(browser) == []


def test_a_fits_exports_through_the_buttons_parse(server, browser):
    browser.get(server)
    fit_the_measured_file(browser, add_the_measured_file(browser, settled(browser)))
    for f in browser.downloads.iterdir():
        f.unlink()
    # Selected, the fit is what the sphere and the 3D lobe show.
    browser.find_element(By.CSS_SELECTOR, "#brdfs > li:last-child .label").click()
    fit_li = browser.find_element(By.CSS_SELECTOR, "#brdfs > li:last-child")
    buttons = {b.text: b for b in fit_li.find_elements(By.CSS_SELECTOR, ".actions button")}
    buttons["export fit"].click()
    path = downloaded(browser, "ggx.json")
    fit = json.loads(path.read_text())
    assert fit["model"] == "ggx"
    out = subprocess.run([str(BIN), "eval", "--fit", str(path), "--wi", "30,0", "--wo", "30,180", "--deg", "--json"],
                         capture_output=True, text=True, check=True)
    loaded = json.loads(out.stdout)
    assert loaded["model"] == "ggx" and loaded["value"][0] > 0, loaded
    assert abs(loaded["params"]["alpha_x"] - 0.2) < 1e-3, loaded
    buttons["export mitsuba"].click()
    assert ET.parse(downloaded(browser, "ggx.xml")).getroot().tag == "bsdf"
    assert severe(browser) == []
    settled(browser)
    px = browser.execute_script("return window.brdfkitView.spherePixels();")
    assert px["desc"]["model"] == "ggx" and "report" in px["desc"]
    got, want = sphere_reference(px)
    assert np.abs(got - want).max() <= SPHERE_TOLERANCE
