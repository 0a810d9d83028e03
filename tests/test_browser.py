"""End to end: the explorer served by Voila, driven in headless Chromium by Playwright.

Needs Debian's ``chromium`` (``/usr/bin/chromium``, or CHROMIUM=path); Playwright drives it via
``executable_path`` and downloads no browser. Skipped when no browser is installed, unless
FLEXARM_REQUIRE_BROWSER=1 (CI sets it, so there a missing browser is a failure).
"""
import os
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
CHROMIUM = os.environ.get("CHROMIUM") or shutil.which("chromium") or "/usr/bin/chromium"
REQUIRED = os.environ.get("FLEXARM_REQUIRE_BROWSER") == "1"
FLAGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"]


def _missing():
    if not Path(CHROMIUM).exists():
        return f"no Chromium at {CHROMIUM} (apt-get install chromium)"
    try:
        import playwright.sync_api  # noqa: F401
        import voila  # noqa: F401
    except ImportError as exc:
        return f"missing Python package: {exc.name}"
    return None


reason = _missing()
if reason and REQUIRED:
    raise RuntimeError(f"browser test required (FLEXARM_REQUIRE_BROWSER=1) but {reason}")
pytestmark = pytest.mark.skipif(reason is not None, reason=reason or "")


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def app_url(tmp_path_factory):
    port = _free_port()
    env = {k: v for k, v in os.environ.items() if k != "MPLBACKEND"}
    log = open(tmp_path_factory.mktemp("voila") / "voila.log", "w")
    voila = Path(sys.executable).with_name("voila")
    proc = subprocess.Popen([str(voila), "app/explorer.ipynb", f"--port={port}", "--no-browser",
                             "--Voila.ip=127.0.0.1"], cwd=ROOT, env=env, stdout=log,
                            stderr=subprocess.STDOUT)
    url = f"http://127.0.0.1:{port}/"
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        try:
            with urllib.request.urlopen(url, timeout=2) as r:
                if r.status == 200:
                    break
        except OSError:
            time.sleep(0.5)
    else:
        proc.terminate()
        pytest.fail("Voila did not answer within 60 s")
    yield url
    proc.terminate()
    try:
        proc.wait(timeout=10)
    except subprocess.TimeoutExpired:
        proc.kill()
    log.close()


def _set_slider(page, css_class, text):
    readout = page.locator(f".{css_class} .widget-readout")
    readout.click()
    page.keyboard.press("Control+A")
    page.keyboard.type(text)
    page.keyboard.press("Enter")


def _wait_change(page, selector, old, attr=None, timeout=30.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        new = page.get_attribute(selector, attr) if attr else page.inner_text(selector)
        if new != old:
            return new
        time.sleep(0.2)
    raise AssertionError(f"{selector} did not change within {timeout} s")


def test_sliders_change_plot_and_metrics(app_url):
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, headless=True, args=FLAGS)
        try:
            page = browser.new_page(viewport={"width": 1200, "height": 1000})
            page.goto(app_url, timeout=60_000)
            page.wait_for_selector(".flexarm-metrics-box table", timeout=60_000)
            page.wait_for_selector("img.flexarm-figure", timeout=60_000)
            metrics0 = page.inner_text(".flexarm-metrics-box")
            img0 = page.get_attribute("img.flexarm-figure", "src")
            assert "estimation error" in metrics0

            _set_slider(page, "flexarm-delta-ms", "4")
            metrics1 = _wait_change(page, ".flexarm-metrics-box", metrics0)
            img1 = _wait_change(page, "img.flexarm-figure", img0, attr="src")
            assert page.locator(".flexarm-delta-ms .widget-readout").inner_text().startswith("4")

            _set_slider(page, "flexarm-frequency-hz", "12")
            metrics2 = _wait_change(page, ".flexarm-metrics-box", metrics1)
            _wait_change(page, "img.flexarm-figure", img1, attr="src")
            assert "12" in page.locator(".flexarm-frequency-hz .widget-readout").inner_text()

            def error_of(text):
                line = next(l for l in text.splitlines() if "continuous" in l)
                return float(line.split()[-3])          # "... 0.0113 N m"

            # the error law: four times delta, then about three times the frequency
            assert error_of(metrics1) > 2 * error_of(metrics0)
            assert error_of(metrics2) > 1.5 * error_of(metrics1)
            assert not page.locator(".flexarm-metrics-box").inner_text() == ""
        finally:
            browser.close()
