#!/usr/bin/env python3
"""The explorer page in headless Chromium (ctest label `browser`).

Loads the page, moves sliders (value + an `input` event) and the camera (drag, wheel,
an axis button), checks that the frame changes, that it equals `ibatm render` of the
saved config exactly (the PNG; the EXR's pixels), that the URL restores the view, that
the neighbourhood thumbnails appear and that the console holds no error.
Skips (exit 0 with a message) when Chromium, chromedriver or Selenium is missing.

Usage: explorer_browser_test.py IBATM [--screenshot PNG]
       explorer_browser_test.py IBATM --latency CONFIG --out DIR [--moves 50]
The second form measures, in the page with performance.now(), the time from a slider's
input event to its preview and to its full frame on screen (results/explorer/).
"""
import argparse
import base64
import json
import os
import random
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "explorer"))
from explorer_server import Explorer, png_rgb  # noqa: E402

CHROMIUM, CHROMEDRIVER = "/usr/bin/chromium", "/usr/bin/chromedriver"

try:
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By
except ImportError:
    webdriver = None


def skip_reason():
    if webdriver is None:
        return "python3-selenium is not installed"
    for p in (CHROMIUM, CHROMEDRIVER):
        if not os.access(p, os.X_OK):
            return p + " is missing (apt-get install chromium chromium-driver)"
    return None


def start_browser():
    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    for a in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--window-size=1200,1100",
              "--disable-gpu", "--force-color-profile=srgb"):
        opts.add_argument(a)
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    return webdriver.Chrome(service=Service(CHROMEDRIVER), options=opts)


def wait(driver, script, timeout=120, what="the page"):
    deadline = time.time() + timeout
    while time.time() < deadline:
        v = driver.execute_script(script)
        if v:
            return v
        time.sleep(0.02)
    raise AssertionError(f"timed out waiting for {what}: {script}")


def wait_full(driver, seq=None, timeout=120):
    """Waits until the full frame of input `seq` (default: the newest) is on screen."""
    s = "window.ibatm.seq" if seq is None else str(seq)
    return wait(driver, f"return window.ibatm.timings.find(t => t.seq === {s} && t.kind === 'full') || null",
                timeout, "a full frame")


def wait_exact(driver, seq=None, timeout=120):
    """Waits until the exact frame of input `seq` (default: the newest) is on screen: its
    full frame when rendered as such, else the exact one that follows a recomposited one."""
    s = "window.ibatm.seq" if seq is None else str(seq)
    return wait(driver, f"return window.ibatm.timings.find(t => t.seq === {s} && "
                f"(t.kind === 'exact' || (t.kind === 'full' && !t.recomposited))) || null", timeout, "an exact frame")


def frame_rgb(driver):
    """The #frame canvas's pixels as RGB8 bytes."""
    b64 = driver.execute_script("""
        const c = document.getElementById('frame');
        const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
        let s = '';
        for (let i = 0; i < d.length; i += 4) s += String.fromCharCode(d[i], d[i + 1], d[i + 2]);
        return btoa(s);""")
    return base64.b64decode(b64)


def move_slider(driver, key, position, index=None):
    sel = f'input[data-key="{key}"]' + ("" if index is None else f'[data-index="{index}"]')
    return driver.execute_script(f"""
        const e = document.querySelector('{sel}');
        e.value = String({position});
        e.dispatchEvent(new Event('input', {{bubbles: true}}));
        return window.ibatm.seq;""")


def console_errors(driver):
    return [e for e in driver.get_log("browser") if e["level"] == "SEVERE"]


def check_page(ibatm, screenshot):
    work = tempfile.mkdtemp(prefix="ibatm_explorer_browser_")
    config = os.path.join(work, "phantom.yaml")
    with open(config, "w") as f:
        f.write("volume: {generator: shepp_logan, size: 96}\n"
                "camera: {type: orbit, azimuth: 30, elevation: 20, width: 256, height: 256}\n"
                "transfer_function: {opacity_scale: 0.5}\nshading: {enabled: true}\n"
                "compositing: {mode: ibatm, weights: {max_intensity: 1.0}}\n")
    saves = os.path.join(work, "saves")
    server = Explorer(ibatm, config, saves)
    driver = start_browser()
    try:
        driver.get(server.url)
        wait_full(driver)
        keys = driver.execute_script("return [...document.querySelectorAll('[data-key]')].map(e => e.dataset.key)")
        for k in ("compositing.weights.max_gradient", "compositing.mode", "compositing.gamma",
                  "transfer_function.opacity_scale", "transfer_function.thresholds.intensity",
                  "transfer_function.thresholds.gradient", "tonemap.brightness", "tonemap.contrast",
                  "tonemap.gamma", "shading.enabled", "sampling.step", "camera"):
            assert k in keys, f"no control with data-key {k}"
        first = frame_rgb(driver)
        assert len(first) == 256 * 256 * 3 and max(first) > 0, "the first frame is empty"

        wait_full(driver, move_slider(driver, "compositing.weights.max_gradient", 500))
        weighted = frame_rgb(driver)
        assert weighted != first, "moving the max_gradient weight did not change the frame"
        wait_full(driver, move_slider(driver, "transfer_function.thresholds.intensity", 150, 0))
        thresholded = frame_rgb(driver)
        assert thresholded != weighted, "the intensity threshold did not change the frame"

        # Rapid inputs: older frames are superseded, none is shown after a newer input,
        # and the last frame is the server's render of the last state.
        shown_before = len(driver.execute_script("return window.ibatm.timings"))
        for p in range(300, 700, 20):
            last = move_slider(driver, "compositing.weights.max_gradient", p)
            time.sleep(0.01)
        wait_exact(driver, last)
        shown = driver.execute_script("return window.ibatm.timings")[shown_before:]
        seqs = [t["seq"] for t in shown]
        assert seqs == sorted(seqs), f"a frame was shown after a newer one: {seqs}"
        kinds = [(t["seq"], t["kind"]) for t in shown]
        for i, (seq, kind) in enumerate(kinds):
            assert kind == "preview" or (seq, "preview") not in kinds[i + 1:], f"a preview after its full frame: {kinds}"
        assert kinds[-1][0] == last and kinds[-1][1] in ("full", "exact"), kinds
        # Weight moves after the first are composited from the runs recorded, without a preview.
        assert any(t["recomposited"] for t in shown if t["kind"] == "full"), kinds
        status, _, expected = server.render(driver.execute_script("return window.ibatm.state()"))
        assert status == 200 and frame_rgb(driver) == expected, "the last frame is not the last state's"
        weighted = frame_rgb(driver)

        frame = driver.find_element(By.ID, "frame")
        before = driver.execute_script("return window.ibatm.seq")
        ActionChains(driver).move_to_element(frame).click_and_hold().move_by_offset(40, 15).release().perform()
        wait(driver, f"return window.ibatm.seq > {before}", what="the drag")
        wait_full(driver)
        dragged = frame_rgb(driver)
        assert dragged != weighted, "dragging did not turn the camera"
        before = driver.execute_script("return window.ibatm.seq")
        driver.execute_script("document.getElementById('frame').dispatchEvent("
                              "new WheelEvent('wheel', {deltaY: -200, bubbles: true, cancelable: true}))")
        wait(driver, f"return window.ibatm.seq > {before}", what="the wheel")
        wait_full(driver)
        zoomed = frame_rgb(driver)
        assert zoomed != dragged, "the wheel did not zoom"
        driver.find_element(By.CSS_SELECTOR, 'button[data-view="+z"]').click()
        wait_full(driver)
        top = frame_rgb(driver)
        assert top != zoomed, "the +z view button did nothing"
        wait(driver, "return (window.ibatm.thumbnails || 0) > 0", what="the neighbourhood thumbnails")
        # At rest the view is recorded, so that its next weight move is composited at once.
        wait(driver, "const r = window.ibatm.recorded; return r && r.seq === window.ibatm.seq && r.measures.length > 0",
             what="the view at rest recorded")

        # Save and export; `ibatm render` of the saved config is the frame on screen.
        driver.find_element(By.ID, "name").clear()
        driver.find_element(By.ID, "name").send_keys("browser view")
        driver.find_element(By.ID, "save").click()
        wait(driver, "return document.getElementById('message').textContent.startsWith('saved')", what="Save")
        driver.find_element(By.ID, "export").click()
        wait(driver, "return document.getElementById('message').textContent.startsWith('exported')", what="Export")
        driver.find_element(By.ID, "add").click()
        wait(driver, "return document.getElementById('message').textContent.startsWith('added')", what="Add")
        out = os.path.join(work, "rerender")
        os.makedirs(out)
        subprocess.run([ibatm, "render", os.path.join(saves, "browser_view.yaml"), "--quiet", "--set",
                        "output.hdr=r.exr", "--set", "output.ldr=r.png"], cwd=out, check=True)
        assert png_rgb(os.path.join(out, "r.png")) == top, "the frame on screen is not ibatm render's PNG"
        same = subprocess.run(["idiff", "-fail", "0", "-warn", "0", os.path.join(out, "r.exr"),
                               os.path.join(saves, "browser_view.exr")], capture_output=True, text=True)
        assert same.returncode == 0, "the exported EXR is not ibatm render's: " + same.stdout

        # The URL restores the view.
        url = driver.current_url
        assert "compositing.weights.max_gradient" in url, url
        driver.get("about:blank")
        driver.get(url)
        wait_exact(driver)
        assert frame_rgb(driver) == top, "reloading the URL did not restore the frame"

        errors = console_errors(driver)
        assert not errors, f"console errors: {errors}"
        if screenshot:
            os.makedirs(os.path.dirname(os.path.abspath(screenshot)), exist_ok=True)
            driver.save_screenshot(screenshot)
        print("browser test: OK (sliders, drag, wheel, axis view, thumbnails, save = ibatm render, URL, console)")
    finally:
        driver.quit()
        server.stop()
        shutil.rmtree(work, ignore_errors=True)


def summary(timings, kind):
    t = [x for x in timings if x["kind"] == kind]
    if not t:
        return None
    ms, render = [x["ms"] for x in t], [x["renderMs"] for x in t]
    return {"frames": len(t), "median_input_to_frame_ms": statistics.median(ms), "min_input_to_frame_ms": min(ms),
            "median_render_ms": statistics.median(render), "recomposited": sum(1 for x in t if x["recomposited"])}


def measure_latency(ibatm, config, out, moves, screenshot):
    """Two series of `moves` slider moves to random positions, each waited for: the
    max_gradient weight (full frames recomposited after the first move), then the
    opacity scale (a preview, then the full frame rendered as such)."""
    work = tempfile.mkdtemp(prefix="ibatm_explorer_latency_")
    server = Explorer(ibatm, config, os.path.join(work, "saves"))
    driver = start_browser()
    series = {}
    try:
        state = {"compositing.mode": "ibatm", "camera.width": 512, "camera.height": 512}
        info = json.loads(server.request("/api/info")[2])
        for m in info["measures"]:
            if m["available"]:
                state["compositing.weights." + m["name"]] = 1 if m["name"] in ("max_intensity", "max_gradient") else 0
        from urllib.parse import urlencode
        driver.get(server.url + "#" + urlencode({k: json.dumps(v) for k, v in state.items()}))
        wait_full(driver, timeout=300)
        rng = random.Random(50)
        for key, lo, hi in (("compositing.weights.max_gradient", 50, 500), ("transfer_function.opacity_scale", 100, 400)):
            first = driver.execute_script("return window.ibatm.seq") + 1
            for i in range(moves):
                seq = move_slider(driver, key, rng.randrange(lo, hi))
                wait_full(driver, seq, timeout=300)
            series[key] = [t for t in driver.execute_script("return window.ibatm.timings") if t["seq"] >= first]
        errors = console_errors(driver)
        if screenshot:
            wait(driver, "return (window.ibatm.thumbnails || 0) > 0", timeout=300, what="the thumbnails")
            driver.save_screenshot(screenshot)
    finally:
        driver.quit()
        server.stop()
        shutil.rmtree(work, ignore_errors=True)
    result = {"config": os.path.basename(config), "moves": moves, "size": [512, 512],
              "weights": {"max_intensity": 1, "max_gradient": 1}, "console_errors": len(errors), "series": {}}
    for key, timings in series.items():
        result["series"][key] = {"full": summary(timings, "full"), "preview": summary(timings, "preview"),
                                 "timings": timings}
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, "latency.json"), "w") as f:
        json.dump(result, f, indent=1)
    brief = {k: {kind: v[kind] for kind in ("full", "preview")} for k, v in result["series"].items()}
    print(json.dumps(brief, indent=1))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("ibatm")
    ap.add_argument("--screenshot")
    ap.add_argument("--latency", metavar="CONFIG")
    ap.add_argument("--out", default="results/explorer")
    ap.add_argument("--moves", type=int, default=50)
    a = ap.parse_args()
    reason = skip_reason()
    if reason:
        print("browser test skipped: " + reason)
        return 0
    if a.latency:
        measure_latency(os.path.abspath(a.ibatm), a.latency, a.out, a.moves, a.screenshot)
    else:
        check_page(os.path.abspath(a.ibatm), a.screenshot)
    return 0


if __name__ == "__main__":
    sys.exit(main())
