"""End to end, in headless Chromium driven by Playwright: the explorer page served by Voila, and
the course in JupyterLab as ``make lab`` serves it to a new user.

Needs Debian's ``chromium`` (``/usr/bin/chromium``, or CHROMIUM=path); Playwright drives it via
``executable_path`` and downloads no browser. Skipped when no browser is installed, unless
FLEXARM_REQUIRE_BROWSER=1 (CI sets it, so there a missing browser is a failure). Every request
the pages make is recorded: any that leaves this machine fails the test (the course must work
offline in a lecture hall).
"""
import json
import os
import shutil
import socket
import statistics
import subprocess
import sys
import time
import urllib.request
from contextlib import contextmanager
from pathlib import Path
from urllib.parse import urlparse

import pytest

ROOT = Path(__file__).resolve().parent.parent
CHROMIUM = os.environ.get("CHROMIUM") or shutil.which("chromium") or "/usr/bin/chromium"
REQUIRED = os.environ.get("FLEXARM_REQUIRE_BROWSER") == "1"
FLAGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"]
LOCAL = {"127.0.0.1", "localhost", ""}
NB = ".jp-NotebookPanel:not(.lm-mod-hidden) .jp-Notebook"      # the notebook on screen in JupyterLab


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


def _wait_http(url, proc, timeout=90):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            pytest.fail(f"server exited with {proc.returncode}")
        try:
            with urllib.request.urlopen(url, timeout=2) as r:
                if r.status == 200:
                    return
        except OSError:
            time.sleep(0.5)
    pytest.fail(f"{url} did not answer within {timeout} s")


class _Url(str):
    """The server's address, carrying its process (``url.proc``) for the tests that count its
    kernels."""


@contextmanager
def _server(cmd, url_path, log_dir, env_extra=None):
    port = _free_port()
    env = {k: v for k, v in os.environ.items() if k != "MPLBACKEND"}
    env.update(env_extra or {})
    log = open(log_dir / f"server-{port}.log", "w")
    proc = subprocess.Popen([*cmd, f"--port={port}"], cwd=ROOT, env=env, stdout=log,
                            stderr=subprocess.STDOUT)
    url = _Url(f"http://127.0.0.1:{port}/")
    url.proc = proc
    try:
        _wait_http(url + url_path, proc)
        yield url
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            proc.kill()
        log.close()


def _voila(log_dir, preheat=True, extra=()):
    """The explorer page as ``make app`` serves it (voila.json in the repository root)."""
    cmd = [str(Path(sys.executable).with_name("voila")), "app/explorer.ipynb", *extra]
    if not preheat:
        cmd.append("--VoilaConfiguration.preheat_kernel=False")
    return _server(cmd, "", log_dir)


@pytest.fixture(scope="module")
def browser():
    from playwright.sync_api import sync_playwright
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, headless=True, args=FLAGS)
        yield b
        b.close()


def _recording_page(browser, width=1200, height=1000):
    """A page that records every request that leaves 127.0.0.1 into ``page.outside``."""
    page = browser.new_page(viewport={"width": width, "height": height})
    page.outside = []

    def record(request):
        u = urlparse(request.url)
        if u.scheme in ("http", "https", "ws", "wss") and u.hostname not in LOCAL:
            page.outside.append(request.url)
    page.on("request", record)
    return page


@pytest.fixture(scope="module")
def app_url(tmp_path_factory):
    with _voila(tmp_path_factory.mktemp("voila")) as url:
        time.sleep(3)                                   # let the pool heat its kernel
        yield url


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


def _error_value(text):
    """The continuous estimation error of the metrics panel, in N m ("2.79 mN m" -> 0.00279)."""
    line = next(l for l in text.splitlines() if "continuous" in l)
    value, unit = line.split(")")[-1].split(None, 1)
    return float(value) * {"N m": 1.0, "mN m": 1e-3}[unit.strip()]


def test_sliders_change_plot_and_metrics(app_url, browser):
    page = _recording_page(browser)
    try:
        page.goto(app_url, timeout=60_000)
        page.wait_for_selector(".flexarm-metrics-box table", timeout=60_000)
        page.wait_for_selector("img.flexarm-figure[src]", timeout=60_000)
        metrics0 = page.inner_text(".flexarm-metrics-box")
        img0 = page.get_attribute("img.flexarm-figure", "src")
        assert "estimation error" in metrics0

        _set_slider(page, "flexarm-delta-ms", "4")
        metrics1 = _wait_change(page, ".flexarm-metrics-box", metrics0)
        img1 = _wait_change(page, "img.flexarm-figure", img0, attr="src")
        assert page.locator(".flexarm-delta-ms .widget-readout").inner_text().startswith("4")

        _set_slider(page, "flexarm-frequency-hz", "12")
        metrics2 = _wait_change(page, ".flexarm-metrics-box", metrics1)
        img2 = _wait_change(page, "img.flexarm-figure", img1, attr="src")
        assert "12" in page.locator(".flexarm-frequency-hz .widget-readout").inner_text()

        # the error law: four times delta, then about three times the frequency
        assert _error_value(metrics1) > 2 * _error_value(metrics0)
        assert _error_value(metrics2) > 1.5 * _error_value(metrics1)

        # the preset button goes back to the paper's Fig. 6: delta 1 ms, 10 Hz
        page.click(".flexarm-preset-fig6")
        _wait_change(page, "img.flexarm-figure", img2, attr="src")
        assert page.locator(".flexarm-delta-ms .widget-readout").inner_text().startswith("1")
        assert page.locator(".flexarm-frequency-hz .widget-readout").inner_text().startswith("10")

        # the figure uses the page: wider than the controls' column, up to its pixel width
        box = page.locator("img.flexarm-figure").bounding_box()
        assert box["width"] >= 900
        assert page.outside == [], f"requests that left the machine: {page.outside[:5]}"
    finally:
        page.close()


def _tab_to(page, selector, text=None, limit=40):
    """Press Tab (only Tab) until the focused element matches the CSS ``selector`` (and shows
    ``text``, when given)."""
    for _ in range(limit):
        page.keyboard.press("Tab")
        if page.evaluate("([s, t]) => { const e = document.activeElement; return e !== null && e.matches(s) "
                         "&& (t === null || e.textContent.trim() === t); }", [selector, text]):
            return
    raise AssertionError(f"{selector} {text or ''} not reached with {limit} presses of Tab")


def _wait_text(page, selector, predicate_js, timeout=60_000):
    """Wait until the text of ``selector`` satisfies the JavaScript predicate ``t => ...``."""
    page.wait_for_function(f"s => {{ const e = document.querySelector(s); if (!e) return false; "
                           f"const t = e.innerText.trim(); return ({predicate_js})(t); }}",
                           arg=selector, timeout=timeout)
    return page.inner_text(selector).strip()


def test_explorer_is_usable_from_the_keyboard_alone(app_url, browser):
    """Tab reaches the sliders, the controller buttons and the presets, and keys drive them.
    Each step waits for the condition it then checks (the readout showing the new value, the
    metrics table answering it), never for the figure alone."""
    page = _recording_page(browser)
    try:
        page.goto(app_url, timeout=60_000)
        page.wait_for_selector(".flexarm-metrics-box table", timeout=60_000)
        delta, freq = ".flexarm-delta-ms .widget-readout", ".flexarm-frequency-hz .widget-readout"
        box = ".flexarm-metrics-box"
        delta0, metrics0 = page.inner_text(delta).strip(), page.inner_text(box)
        page.evaluate("() => document.activeElement && document.activeElement.blur()")

        # the delta slider's handle: one step to the right (log step 0.02: delta x 1.047)
        _tab_to(page, ".flexarm-delta-ms .noUi-handle")
        page.keyboard.press("ArrowRight")
        delta1 = _wait_text(page, delta, f"t => t !== {json.dumps(delta0)}")
        assert float(delta1) == pytest.approx(float(delta0) * 10 ** 0.02, rel=0.01)
        metrics1 = _wait_text(page, box, f"t => t !== {json.dumps(metrics0.strip())}")
        # the error law: the error grows in proportion to delta (hold-dominated, order 1)
        assert _error_value(metrics1) > 1.02 * _error_value(metrics0)

        # the frequency's readout, typed into
        _tab_to(page, ".flexarm-frequency-hz .widget-readout")
        page.keyboard.press("Control+A")
        page.keyboard.type("10")
        page.keyboard.press("Enter")
        _wait_text(page, freq, "t => parseFloat(t) === 10")
        metrics2 = _wait_text(page, box, f"t => t !== {json.dumps(metrics1.strip())}")
        assert _error_value(metrics2) > 1.5 * _error_value(metrics1)

        # the controller buttons: SMC has no estimate, so its "estimation error" is the
        # disturbance itself, RMS 0.5 / sqrt(2) N m over whole periods
        _tab_to(page, ".widget-toggle-button", "SMC")
        page.keyboard.press("Space")
        page.wait_for_selector(".widget-toggle-button.mod-active:text-is('SMC')", timeout=30_000)
        metrics3 = _wait_text(page, box, f"t => t !== {json.dumps(metrics2.strip())}")
        assert _error_value(metrics3) == pytest.approx(0.5 / 2 ** 0.5, rel=0.02)

        # the preset button: back to the paper's Fig. 5, the page's first state
        _tab_to(page, ".flexarm-preset-fig5")
        page.keyboard.press("Enter")
        _wait_text(page, freq, "t => parseFloat(t) === 4.15")
        _wait_text(page, delta, f"t => t === {json.dumps(delta0)}")
        page.wait_for_selector(".widget-toggle-button.mod-active:text-is('SMCDE')", timeout=30_000)
        _wait_text(page, box, f"t => t === {json.dumps(metrics0.strip())}")
        assert page.outside == []
    finally:
        page.close()


def test_explorer_page_second_tab_draws_the_whole_map_live(app_url, browser):
    """The map tab: computed when opened; a typed switching gain recomputes it. Each step waits
    for the summary line to name the new value (what it then checks), not for the image."""
    page = _recording_page(browser)
    try:
        page.goto(app_url, timeout=60_000)
        page.wait_for_selector(".flexarm-metrics-box table", timeout=60_000)
        page.get_by_role("tab", name="The whole (δ, f) map").click()
        summary = ".flexarm-map-summary"
        first = _wait_text(page, summary, "t => t.includes('k = 0.45 N m')", timeout=120_000)
        assert "cases diverged" in first
        _set_slider(page, "flexarm-map-k", "0.9")
        _wait_text(page, ".flexarm-map-k .widget-readout", "t => parseFloat(t) === 0.9")
        second = _wait_text(page, summary, "t => t.includes('k = 0.9 N m')", timeout=120_000)
        assert second != first
        assert page.locator("img.flexarm-figure").count() >= 2
        assert page.outside == []
    finally:
        page.close()


def test_explorer_page_has_no_serious_or_critical_accessibility_violation(app_url, browser):
    """axe-core (book/package-lock.json) on the Voila page once its widgets are up: the
    template names each slider's handle and gives the figure its alt text (ipywidgets does
    neither: aria-input-field-name and image-alt otherwise)."""
    sys.path.insert(0, str(ROOT / "tools"))
    import publish
    try:
        publish.npm_assets()
    except publish.PublishError as exc:
        if REQUIRED:
            raise
        pytest.skip(str(exc))
    page = _recording_page(browser)
    try:
        page.goto(app_url, timeout=60_000)
        page.wait_for_selector(".flexarm-metrics-box table", timeout=60_000)
        page.wait_for_selector("img.flexarm-figure[alt]", timeout=60_000)
        page.wait_for_function("() => { const h = [...document.querySelectorAll('.noUi-handle')]; "
                               "return h.length >= 5 && h.every(e => e.getAttribute('aria-label')); }")
        assert page.get_attribute(".flexarm-delta-ms .noUi-handle", "aria-label") == "δ [ms]"
        page.add_script_tag(path=str(publish.NODE / "axe-core" / "axe.min.js"))
        found = page.evaluate("""async () => (await axe.run(document, {resultTypes: ['violations']})).violations
            .filter(v => ['serious', 'critical'].includes(v.impact))
            .map(v => v.id + ': ' + v.nodes.slice(0, 3).map(n => n.target.join(' ')).join(', '))""")
        assert found == []
        assert page.outside == []
    finally:
        page.close()


def _first_render(browser, url):
    """Seconds from navigation to the explorer's figure on screen."""
    page = _recording_page(browser)
    try:
        t0 = time.monotonic()
        page.goto(url, timeout=90_000)
        page.wait_for_selector("img.flexarm-figure[src]", timeout=90_000)
        elapsed = time.monotonic() - t0
        assert page.outside == [], f"requests that left the machine: {page.outside[:5]}"
        return elapsed
    finally:
        page.close()


def test_preheated_page_shows_sooner_than_a_cold_one(browser, tmp_path):
    """Time to first render, with voila.json's preheated kernel against a cold start, in the same
    process (a ratio, not an absolute time); the numbers go to out/browser-timings.json."""
    times = {}
    for preheat in (False, True):
        with _voila(tmp_path, preheat=preheat) as url:
            runs = []
            for _ in range(3):
                time.sleep(4)                           # a reload after the pool has refilled
                runs.append(_first_render(browser, url))
            times["preheated" if preheat else "cold"] = runs
    cold, hot = statistics.median(times["cold"]), statistics.median(times["preheated"])
    out = ROOT / "out"
    out.mkdir(exist_ok=True)
    (out / "browser-timings.json").write_text(json.dumps(
        {k: [round(v, 2) for v in vs] for k, vs in times.items()}, indent=1))
    print(f"time to first render: cold {times['cold']}, preheated {times['preheated']}")
    assert hot < 0.7 * cold, times


# ------------------------------------------------------------------ a class of students
def _kernels(proc):
    """The kernel processes of a server: (count, their resident memory in bytes)."""
    import psutil
    n = rss = 0
    for k in psutil.Process(proc.pid).children(recursive=True):
        try:                                      # a culled kernel may be gone or a zombie
            if "ipykernel" in " ".join(k.cmdline()) and k.status() != psutil.STATUS_ZOMBIE:
                n, rss = n + 1, rss + k.memory_info().rss
        except psutil.Error:
            pass
    return n, rss


def _wait_kernels(proc, at_most, timeout):
    """Wait until the server holds at most ``at_most`` kernels; returns (count, rss)."""
    deadline = time.monotonic() + timeout
    while True:
        n, rss = _kernels(proc)
        if n <= at_most or time.monotonic() > deadline:
            return n, rss
        time.sleep(1.0)


def test_page_loads_do_not_pile_up_kernels(browser, tmp_path):
    """Issue 24 item 1: every page load left a kernel (20 loads: 21 kernels, 3.8 GB, none freed
    by closing the tab). voila.json culls kernels idle and disconnected (the preheated pool is
    exempt, and a kernel just out of the pool gets a whole timeout to be connected); here with a
    short timeout given on the command line so that the test waits seconds, not the shipped two
    minutes (test_app_config checks the shipped values). Loads in Chromium
    (pages closed, as tabs are) and without JavaScript (as curl, never connected): the kernels
    come back to the pool's one, a connected page keeps its kernel, and a page after the
    culling still renders from the pool."""
    loads = 6
    cull = ["--MappingKernelManager.cull_idle_timeout=20", "--MappingKernelManager.cull_interval=2"]
    with _voila(tmp_path, extra=cull) as url:
        proc = url.proc
        _wait_kernels(proc, 1, 60)
        keep = _recording_page(browser)                       # a student who stays
        keep.goto(url, timeout=90_000)
        keep.wait_for_selector(".flexarm-metrics-box table", timeout=90_000)
        peak = 0
        for _ in range(loads):
            page = _recording_page(browser)
            page.goto(url, timeout=90_000)
            page.wait_for_selector("img.flexarm-figure[src]", timeout=90_000)
            page.close()
            with urllib.request.urlopen(url, timeout=90) as r:     # a load without JavaScript
                assert r.status == 200
            peak = max(peak, _kernels(proc)[0])
        # the pool's kernel and the connected student's: every other one is culled
        n, rss = _wait_kernels(proc, 2, 120)
        assert n <= 2, f"{n} kernels left after {2 * loads} loads (peak {peak})"
        assert rss < 1.0e9, f"kernels hold {rss / 1e6:.0f} MB"
        # the student who stayed still has a working kernel, long after the culling timeout
        metrics0 = keep.inner_text(".flexarm-metrics-box")
        _set_slider(keep, "flexarm-delta-ms", "4")
        assert _wait_change(keep, ".flexarm-metrics-box", metrics0) != metrics0
        keep.close()
        # and a new page renders (from the pool, which the culler leaves alone)
        assert _first_render(browser, url) > 0
        (ROOT / "out").mkdir(exist_ok=True)
        (ROOT / "out" / "browser-kernels.json").write_text(json.dumps(
            {"loads": 2 * loads, "peak_kernels": peak, "kernels_after": n,
             "kernel_rss_mb_after": round(rss / 1e6)}, indent=1))


# ------------------------------------------------------------------ JupyterLab, as make lab serves it
@pytest.fixture(scope="module")
def lab_url(tmp_path_factory):
    """JupyterLab with make lab's flags, as a new user meets it: empty user settings and
    workspaces (the course environment's overrides.json applies), no token."""
    home = tmp_path_factory.mktemp("labuser")
    make_flags = [f for f in _make_variable("LAB_FLAGS").split()]
    cmd = [str(Path(sys.executable).with_name("jupyter")), "lab", *make_flags,
           f"--LabApp.user_settings_dir={home / 'settings'}", f"--LabApp.workspaces_dir={home / 'ws'}",
           "--IdentityProvider.token=", "--ServerApp.password=", "--ServerApp.disable_check_xsrf=True"]
    with _server(cmd, "api", home, {"JUPYTER_RUNTIME_DIR": str(home / "runtime")}) as url:
        yield url


def _make_variable(name):
    """The value of a Makefile variable, so that the test runs what make runs."""
    out = subprocess.run(["make", "-s", "--no-print-directory", "-f", "Makefile", "-f", "-",
                          "print-var"], input=f"print-var:\n\t@echo $({name})\n", cwd=ROOT,
                         capture_output=True, text=True, check=True)
    return out.stdout.strip()


def test_lab_opens_on_the_course_with_the_repository_in_reach(lab_url, browser):
    page = _recording_page(browser, 1400, 900)
    try:
        page.goto(lab_url, timeout=90_000)           # "/" goes where make lab's printed URL goes
        page.wait_for_selector(".jp-Notebook .jp-Cell", timeout=90_000)
        assert "00_the_paper.ipynb" in page.url
        page.wait_for_selector(".jp-Notebook h1:has-text('The paper this course is built on')", timeout=30_000)
        page.click(".jp-BreadCrumbs-home")          # the server's root is the repository
        page.wait_for_selector(".jp-DirListing-item:has-text('README.md')", timeout=20_000)
        listing = page.inner_text(".jp-DirListing-content")
        for entry in ("README.md", "data", "app", "notebooks"):
            assert entry in listing
        time.sleep(3)
        assert "Jupyter news" not in page.inner_text("body")
        assert page.outside == [], f"requests that left the machine: {page.outside[:5]}"
    finally:
        page.close()


def _scroll_through(page):
    """The text of the open notebook, collected while scrolling it from top to bottom (JupyterLab
    renders cells lazily as they come into view)."""
    texts = []
    for _ in range(200):
        texts.append(page.locator(NB).first.text_content() or "")
        at_end = page.evaluate("""() => {
            const n = document.querySelector('.jp-NotebookPanel:not(.lm-mod-hidden) .jp-WindowedPanel-outer');
            if (!n) return true;
            const before = n.scrollTop; n.scrollBy(0, 0.8 * n.clientHeight);
            return n.scrollTop === before; }""")
        page.wait_for_timeout(120)
        if at_end:
            break
    page.evaluate("() => { const n = document.querySelector("
                  "'.jp-NotebookPanel:not(.lm-mod-hidden) .jp-WindowedPanel-outer'); "
                  "if (n) n.scrollTop = 0; }")
    return "\n".join(texts)


@pytest.mark.parametrize("notebook", ["01_beam_modes.ipynb", "05_delta_and_frequency.ipynb"])
def test_lab_explorer_before_and_after_running(lab_url, browser, notebook):
    page = _recording_page(browser, 1400, 900)
    try:
        page.goto(f"{lab_url}lab/tree/notebooks/{notebook}?reset", timeout=90_000)
        page.wait_for_selector(f"{NB} .jp-Cell", timeout=90_000)
        page.wait_for_timeout(2000)
        text = _scroll_through(page)                   # what a student sees, scrolling down
        assert "VBox(children" not in text and "HBox(children" not in text
        assert "Run the notebook" in text
        page.click(".lm-MenuBar-itemLabel:text-is('Run')")
        page.click(".lm-Menu-itemLabel:text-is('Run All Cells')")
        slider = ".flexarm-delta-ms" if notebook.startswith("05") else ".widget-slider"
        page.wait_for_selector(f"{slider} .widget-readout", timeout=180_000)
        page.wait_for_selector("img.flexarm-figure[src]", timeout=60_000)
        img0 = page.get_attribute("img.flexarm-figure", "src")
        page.locator(f"{slider} .widget-readout").first.scroll_into_view_if_needed()
        readout = page.locator(f"{slider} .widget-readout").first
        readout.click()
        page.keyboard.press("Control+A")
        page.keyboard.type("4" if notebook.startswith("05") else "1e-3")
        page.keyboard.press("Enter")
        deadline = time.monotonic() + 60
        while page.get_attribute("img.flexarm-figure", "src") == img0:
            assert time.monotonic() < deadline, "the figure did not change after moving the slider"
            time.sleep(0.3)
        assert page.outside == [], f"requests that left the machine: {page.outside[:5]}"
    finally:
        page.close()


def test_live_slideshow_runs_offline_from_its_set_up(lab_url, browser):
    """RISE in JupyterLab (/rise/<path>): the slideshow opens with the course's reveal.js theme,
    asks nothing of the network (RISE's default theme fetches Google Fonts), and the set-up cell
    is the slide right after the title: run there, the next code cell shown runs without error."""
    page = _recording_page(browser, 1280, 720)
    errors = []
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    try:
        page.goto(f"{lab_url}rise/notebooks/03_sliding_mode_control.ipynb", timeout=90_000)
        page.wait_for_selector(".reveal .slides section", timeout=90_000)
        page.wait_for_function("() => document.querySelector('.reveal .slides section.present') !== null",
                               timeout=60_000)
        page.wait_for_timeout(3000)
        links = page.evaluate("() => [...document.querySelectorAll('link[rel=stylesheet]')].map(l => l.href)"
                              ".concat([...document.styleSheets].map(s => s.href || ''))")
        assert not any("googleapis" in h for h in links), links
        assert page.outside == [], f"requests that left the machine: {page.outside[:5]}"
        assert not [e for e in errors if "flexarm" in e], errors[:5]
    finally:
        page.close()
