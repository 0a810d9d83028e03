"""The course as published: the static site, the slide decks and the PDF handout build from the
committed notebooks, and in headless Chromium every page works offline.

Needs npm (for the pinned JavaScript, once), Chromium and, for the handout's first page,
poppler's pdftoppm; each missing tool skips the tests that need it, and says so, unless
FLEXARM_REQUIRE_BROWSER=1 (CI), where a missing tool is a failure.
"""
import html
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path
from urllib.parse import parse_qs, urlparse

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
import publish  # noqa: E402

REQUIRED = os.environ.get("FLEXARM_REQUIRE_BROWSER") == "1"
NOTEBOOKS = [p.stem for p in publish.NOTEBOOKS]
#: the guides the site publishes after the notebooks (docs/*.md, book/_toc.yml)
GUIDES = sorted(p.stem for p in (publish.ROOT / "docs").glob("*.md"))
# the site is built as `make site REPO_URL=... HUB_URL=...` builds it: with launch buttons
REPO_URL, HUB_URL = "https://github.com/OWNER/REPO", "https://hub.example.edu"


def _need(ok, why):
    if ok:
        return
    if REQUIRED:
        pytest.fail(f"required in CI (FLEXARM_REQUIRE_BROWSER=1): {why}")
    pytest.skip(why)


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    _need(shutil.which("npm") is not None or (publish.NODE / ".package-lock.json").exists(),
          "npm is not installed (needed once for the pinned MathJax and reveal.js)")
    _need(Path(publish.CHROMIUM).exists(), f"no Chromium at {publish.CHROMIUM}")
    out = tmp_path_factory.mktemp("published")
    site = publish.site(out / "site", repo_url=REPO_URL, hub_url=HUB_URL)
    slides = publish.slides(out / "slides")
    handout = publish.handout(out / "handout", site_dir=site)
    return {"site": site, "slides": slides, "handout": handout}


@pytest.fixture(scope="module")
def page():
    from playwright.sync_api import sync_playwright
    _need(Path(publish.CHROMIUM).exists(), f"no Chromium at {publish.CHROMIUM}")
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=publish.CHROMIUM, headless=True,
                                    args=["--no-sandbox", "--allow-file-access-from-files"])
        pg = browser.new_page(viewport={"width": 1280, "height": 900})
        pg.outside, pg.failed = [], []
        pg.on("request", lambda r: pg.outside.append(r.url)
              if urlparse(r.url).scheme in ("http", "https", "ws", "wss") else None)
        pg.on("requestfailed", lambda r: pg.failed.append(r.url))
        yield pg
        browser.close()


def _open(page, path):
    page.outside.clear()
    page.failed.clear()
    page.goto(path.as_uri())
    page.wait_for_load_state("load")


def test_site_pages_work_offline(built, page):
    site = built["site"]
    for stem in NOTEBOOKS:
        _open(page, site / "notebooks" / f"{stem}.html")
        page.wait_for_function("() => window.MathJax && MathJax.startup && MathJax.startup.promise")
        page.evaluate("() => MathJax.startup.promise")
        assert page.outside == [], f"{stem}: requests that left the site: {page.outside[:3]}"
        assert page.failed == [], f"{stem}: requests that failed: {page.failed[:3]}"
        text = page.inner_text("main")
        assert page.locator("mjx-container").count() > 0, f"{stem}: no typeset math"
        assert "$$" not in text and "\\begin{" not in text, f"{stem}: raw TeX on the page"
        broken = page.evaluate("() => [...document.images].filter(i => !i.complete || i.naturalWidth === 0)"
                               ".map(i => i.src.slice(0, 60))")
        assert broken == [], f"{stem}: images that did not load: {broken}"
        if stem != "00_the_paper":
            assert page.locator("main img").count() >= 2, f"{stem}: figures missing"


#: TeX that shows as text when a formula was not typeset: a dollar, a backslash command, a
#: braced sub- or superscript.
RAW_TEX = re.compile(r"\$|\\(frac|begin|end|mathrm|left|right|omega|delta|phi|zeta|sum|tfrac|bigl|Bigl)\b|[_^]\{")
#: Text nodes outside math, code and scripts, with every <details> opened first.
PROSE_JS = """(mathSel) => {
  document.querySelectorAll('details').forEach(d => { d.open = true; });
  const skip = 'script, style, pre, code, textarea, ' + mathSel;
  const walker = document.createTreeWalker(document.body, NodeFilter.SHOW_TEXT);
  const out = [];
  while (walker.nextNode()) {
    const n = walker.currentNode;
    if (n.parentElement && !n.parentElement.closest(skip) && n.textContent.trim()) out.push(n.textContent);
  }
  return out.join(' ');
}"""


def _prose_pages(site):
    """The landing page, every notebook's page and every guide's."""
    return ([site / "book" / "index.html"] + [site / "notebooks" / f"{s}.html" for s in NOTEBOOKS]
            + [site / "docs" / f"{s}.html" for s in GUIDES])


def _raw_tex(text):
    return sorted({text[max(0, m.start() - 30):m.end() + 30].replace("\n", " ") for m in RAW_TEX.finditer(text)})


def test_no_raw_tex_on_any_site_page(built, page):
    """Every formula of every page (solutions opened) is typeset: no TeX left in the prose, and no
    MathJax error. Sphinx loads MathJax only on a page with math (a guide may have none): there
    the prose must hold no TeX at all, with nothing to wait for."""
    pages = _prose_pages(built["site"])
    for path in pages:
        _open(page, path)
        page.evaluate("() => { document.querySelectorAll('details').forEach(d => { d.open = true; }); }")
        if page.locator("script[src*='mathjax']").count():
            page.wait_for_function("() => window.MathJax && MathJax.startup && MathJax.startup.promise")
            page.evaluate("() => MathJax.typesetPromise ? MathJax.typesetPromise() : MathJax.startup.promise")
        prose = page.evaluate(PROSE_JS, "mjx-container")
        assert _raw_tex(prose) == [], path.name
        assert page.locator("mjx-merror").count() == 0, f"{path.name}: a MathJax error"


def test_no_raw_tex_on_any_slide(built, page):
    for deck in sorted(built["slides"].glob("*.slides.html")):
        _open(page, deck)
        page.wait_for_function("() => window.MathJax && MathJax.Hub && MathJax.Hub.queue.running === 0"
                               " && MathJax.Hub.queue.pending === 0", timeout=30_000)
        prose = page.evaluate(PROSE_JS, ".MathJax_CHTML, .MathJax_Preview, .MathJax_CHTML_Display, "
                                        "[class^=MathJax], .reveal .notes, aside.notes")
        assert _raw_tex(prose) == [], deck.name
        assert page.locator(".MathJax_Error, merror").count() == 0, f"{deck.name}: a MathJax error"


def test_raw_tex_pattern_finds_what_it_is_for():
    assert _raw_tex("an equation $x$ here") and _raw_tex("the \\frac{a}{b} stays") and _raw_tex("x_{12}")
    assert _raw_tex("a price of 12 euros, a file name_with underscore") == []


def test_site_pages_are_clean_and_fit_1280(built, page):
    """No console error on any page (the thebe snippet was included twice), no test marker shown
    to readers, and no code block or printed output scrolling sideways at 1280 px."""
    errors = []
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    pages = _prose_pages(built["site"])
    for path in pages:
        errors.clear()
        _open(page, path)
        page.wait_for_timeout(300)
        assert errors == [], f"{path.name}: console errors {errors[:3]}"
        assert "NBVAL_IGNORE_OUTPUT" not in page.inner_text("main"), path.name
        wide = page.evaluate("() => [...document.querySelectorAll('main pre')]"
                             ".filter(e => e.scrollWidth > e.clientWidth + 1).map(e => e.textContent.slice(0, 50))")
        assert wide == [], f"{path.name}: {len(wide)} code blocks scroll sideways, e.g. {wide[:2]}"


def test_landing_page_links_every_deck_and_both_handouts(built, page):
    _open(page, built["site"] / "index.html")
    page.wait_for_url("**/book/index.html")
    page.wait_for_load_state("load")
    hrefs = page.evaluate("() => [...document.querySelectorAll('main a')].map(a => a.href)")
    for stem in NOTEBOOKS:
        for target in (built["slides"] / f"{stem}.slides.html", built["handout"] / "student" / f"{stem}.pdf",
                       built["handout"] / "instructor" / f"{stem}.pdf"):
            assert target.as_uri() in hrefs, target
            assert target.exists()


def test_solutions_are_closed_until_opened(built, page):
    _open(page, built["site"] / "notebooks" / "03_sliding_mode_control.html")
    details = page.locator("main details")
    assert details.count() >= 4
    assert page.evaluate("() => [...document.querySelectorAll('main details')].some(d => d.open)") is False
    first = details.first
    first.locator("summary").click()
    assert first.evaluate("d => d.open") is True
    # the math inside a solution is typeset too
    page.evaluate("() => MathJax.startup.promise")
    assert first.locator("mjx-container").count() > 0


def test_landing_page_reaches_every_notebook(built, page):
    _open(page, built["site"] / "index.html")
    # index.html is a meta refresh to book/index.html: read the page it leads to once that has
    # loaded (under load the redirect's own "load" came first and main was half parsed)
    page.wait_for_url("**/book/index.html")
    page.wait_for_load_state("load")
    text = page.inner_text("main")
    for phrase in ("The notebooks", "verdict scoreboard", "85 min", "contradicted"):
        assert phrase in text
    hrefs = page.evaluate("() => [...document.querySelectorAll('nav a, main a')].map(a => a.href)")
    reached = {stem for stem in NOTEBOOKS if any(f"notebooks/{stem}.html" in h for h in hrefs)}
    assert reached == set(NOTEBOOKS), set(NOTEBOOKS) - reached
    # and the "next" link of each page leads on, in order
    for here, there in zip(NOTEBOOKS, NOTEBOOKS[1:]):
        _open(page, built["site"] / "notebooks" / f"{here}.html")
        assert there in page.locator("a.right-next").get_attribute("href")
    assert page.outside == []


def test_every_guide_is_a_page_reached_from_the_landing_page(built, page):
    """The README's detail lives in docs/: each guide is built, linked from the landing page and
    its sidebar, shows its tables and code, and its images load (docs/site-landing.png, slide.png)."""
    assert len(GUIDES) >= 5
    _open(page, built["site"] / "index.html")
    page.wait_for_url("**/book/index.html")
    page.wait_for_load_state("load")
    hrefs = page.evaluate("() => [...document.querySelectorAll('main a')].map(a => a.href)")
    navs = page.evaluate("() => [...document.querySelectorAll('nav a')].map(a => a.href)")
    for stem in GUIDES:
        target = (built["site"] / "docs" / f"{stem}.html").as_uri()
        assert target in hrefs and target in navs, stem
    for stem, phrase in (("extending", "register_controller"), ("limits", "FLEXARM_MEMORY_LIMIT_GB"),
                         ("library", "run_batch"), ("teaching", "nbgrader"), ("maintaining", "make bench")):
        _open(page, built["site"] / "docs" / f"{stem}.html")
        assert phrase in page.inner_text("main"), (stem, phrase)
        assert page.outside == [] and page.failed == [], stem
    _open(page, built["site"] / "docs" / "teaching.html")
    sizes = page.evaluate("() => [...document.querySelectorAll('main img')].map(i => i.complete && i.naturalWidth)")
    assert len(sizes) == 2 and all(sizes), sizes


def test_the_animation_plays_without_a_kernel(built, page):
    """Notebook 06b's canvas animation runs on the static page: two frames apart differ."""
    _open(page, built["site"] / "notebooks" / "06b_steps_and_torque_limits.html")
    canvas = page.locator("main canvas").first
    canvas.scroll_into_view_if_needed()
    first = canvas.evaluate("c => c.toDataURL()")
    page.wait_for_timeout(600)
    assert canvas.evaluate("c => c.toDataURL()") != first, "the animation does not move"
    assert page.outside == []


def test_explorer_cells_show_a_still_and_how_to_run_it(built, page):
    _open(page, built["site"] / "notebooks" / "05_delta_and_frequency.html")
    text = page.inner_text("main")
    assert "Run the notebook" in text and "VBox(children" not in text
    assert (built["site"] / "search.html").exists() and (built["site"] / "searchindex.js").exists()


def test_slides_have_slides_and_typeset_math(built, page):
    decks = sorted(built["slides"].glob("*.slides.html"))
    assert [d.name.split(".")[0] for d in decks] == NOTEBOOKS
    for deck in decks:
        _open(page, deck)
        page.wait_for_selector(".reveal.ready", timeout=30_000)
        n = page.locator(".reveal .slides > section").count()
        assert n > 1, f"{deck.name}: {n} slide(s)"
        page.wait_for_function("() => window.MathJax && MathJax.Hub && MathJax.Hub.queue.running === 0"
                               " && MathJax.Hub.queue.pending === 0", timeout=30_000)
        assert page.locator(".MathJax_CHTML").count() > 0, f"{deck.name}: no typeset math"
        assert page.outside == [], f"{deck.name}: requests that left the deck: {page.outside[:3]}"
        assert page.failed == [], f"{deck.name}: failed requests: {page.failed[:3]}"


DECK_MEASURE = """() => { const R = require('reveal.js/dist/reveal.js'); const s = R.getCurrentSlide();
  const c = R.getConfig(), box = s.getBoundingClientRect(), scale = R.getScale();
  const wide = [...s.querySelectorAll('pre, img, table, .MathJax_Display, .jp-OutputArea-output')]
    .filter(e => e.scrollWidth > e.clientWidth + 2
                 || e.getBoundingClientRect().right > box.left + c.width * scale + 2)
    .map(e => e.tagName + ': ' + e.textContent.slice(0, 40));
  return {where: R.getIndices(), tall: s.scrollHeight > c.height + 2, wide, last: R.isLastSlide()}; }"""


@pytest.mark.parametrize("size", [(1280, 720), (1920, 1080)])
def test_every_slide_fits_the_screen(built, page, size):
    """Step through every slide of every deck (reveal.js's next, as a lecturer's key press) and
    find no content below or right of the slide."""
    page.set_viewport_size({"width": size[0], "height": size[1]})
    overflowing, slides = [], 0
    for deck in sorted(built["slides"].glob("*.slides.html")):
        _open(page, deck)
        page.wait_for_function("() => window.require && require.defined && require.defined('reveal.js/dist/reveal.js')"
                               " && require('reveal.js/dist/reveal.js').isReady()")
        page.wait_for_function("() => MathJax.Hub.queue.running === 0 && MathJax.Hub.queue.pending === 0",
                               timeout=30_000)
        for _ in range(500):
            page.wait_for_timeout(60)
            r = page.evaluate(DECK_MEASURE)
            slides += 1
            if r["tall"] or r["wide"]:
                overflowing.append((deck.name.split(".")[0], r["where"], r["wide"][:2]))
            if r["last"]:
                break
            page.evaluate("() => require('reveal.js/dist/reveal.js').next()")
    page.set_viewport_size({"width": 1280, "height": 900})
    assert slides > 8 * len(NOTEBOOKS)
    assert overflowing == []


def test_every_section_is_on_a_visible_slide(built, page):
    """Each section heading and each "Key takeaways" of a notebook is in its deck, on a slide
    (not only in the speaker notes)."""
    import json
    for stem in NOTEBOOKS:
        cells = json.loads((ROOT / "notebooks" / f"{stem}.ipynb").read_text())["cells"]
        headings = [re.sub(r"\$[^$]*\$", "", ln.lstrip("# ")) for c in cells if c["cell_type"] == "markdown"
                    for ln in "".join(c["source"]).splitlines() if re.match(r"#{1,2} |\*\*Key takeaways", ln)]
        _open(page, built["slides"] / f"{stem}.slides.html")
        shown = page.evaluate("() => { const d = document.querySelector('.reveal .slides').cloneNode(true);"
                              " d.querySelectorAll('aside.notes').forEach(n => n.remove()); return d.textContent; }")
        missing = [h for h in headings if _letters(h.split("(")[0])[:30] not in _letters(shown)]
        assert headings and missing == [], (stem, missing)


def test_handout_pdfs(built, tmp_path):
    for edition in publish.EDITIONS:
        pdfs = sorted((built["handout"] / edition).glob("*.pdf"))
        assert [p.stem for p in pdfs] == NOTEBOOKS, edition
        for pdf in pdfs:
            data = pdf.read_bytes()
            assert data.startswith(b"%PDF")
            pages = len(re.findall(rb"/Type\s*/Page(?![s\w])", data))
            assert 2 <= pages <= 60, f"{edition}/{pdf.name}: {pages} pages"
    _need(shutil.which("pdftoppm") is not None, "pdftoppm (poppler-utils) is not installed")
    first = sorted((built["handout"] / "student").glob("*.pdf"))[3]
    subprocess.run(["pdftoppm", "-png", "-r", "40", "-f", "1", "-l", "1", str(first), str(tmp_path / "p")],
                   check=True)
    png = next(tmp_path.glob("p*.png"))
    import numpy as np
    from PIL import Image
    pixels = np.asarray(Image.open(png).convert("L"))
    assert pixels.shape[0] > pixels.shape[1] > 200          # an A4 page, portrait
    assert (pixels < 128).mean() > 0.01, "the first page is blank"


def _launch_links(page_html):
    """The href of every link of the page, unescaped."""
    return [html.unescape(h) for h in re.findall(r'<a [^>]*href="([^"]+)"', page_html)]


def test_every_notebook_page_has_binder_and_jupyterhub_launch_buttons(built):
    """The URLs follow the documented patterns: Binder's /v2/gh/OWNER/REPO/BRANCH?urlpath=...
    (mybinder.org docs) and nbgitpuller's /hub/user-redirect/git-pull?repo=&branch=&urlpath=
    with the repository pulled into a folder named after it (nbgitpuller docs)."""
    for stem in NOTEBOOKS:
        page = (built["site"] / "notebooks" / f"{stem}.html").read_text(encoding="utf-8")
        assert "dropdown-launch-buttons" in page, f"{stem}: no launch menu"
        links = _launch_links(page)
        binder = f"https://mybinder.org/v2/gh/OWNER/REPO/main?urlpath=lab/tree/notebooks/{stem}.ipynb"
        assert binder in links, f"{stem}: no Binder button to {binder}"
        hub = [urlparse(h) for h in links if h.startswith(HUB_URL)]
        assert len(hub) == 1, f"{stem}: JupyterHub buttons {hub}"
        assert hub[0].path == "/hub/user-redirect/git-pull"
        assert parse_qs(hub[0].query) == {"repo": [REPO_URL], "branch": ["main"],
                                          "urlpath": [f"lab/tree/REPO/notebooks/{stem}.ipynb"]}
    # the landing page links to the course, to the explorer page (Voila) and to the hub
    landing = _launch_links((built["site"] / "book" / "index.html").read_text(encoding="utf-8"))
    binder = "https://mybinder.org/v2/gh/OWNER/REPO/main?urlpath="
    assert binder + "lab/tree/student/00_the_paper.ipynb" in landing
    assert binder + "voila/render/app/explorer.ipynb" in landing
    hub = [urlparse(h) for h in landing if h.startswith(HUB_URL)]
    assert [parse_qs(h.query)["urlpath"] for h in hub] == [["lab/tree/REPO/notebooks/00_the_paper.ipynb"]]
    # the footer names both licences on every page
    for page in [built["site"] / "book" / "index.html"] + sorted((built["site"] / "notebooks").glob("*.html")):
        text = page.read_text(encoding="utf-8")
        assert "CC BY 4.0" in text and "BSD-3-Clause" in text, f"{page.name}: no licence in the footer"


def test_launch_settings_without_a_repository_put_no_button(tmp_path, monkeypatch):
    import yaml
    for var in ("REPO_URL", "HUB_URL", "BINDER_URL", "REPO_BRANCH"):
        monkeypatch.delenv(var, raising=False)
    cfg = yaml.safe_load(publish.site_config(tmp_path / "c.yml").read_text())
    assert cfg["launch_buttons"]["binderhub_url"] == "" and "repository" not in cfg
    assert "REPO_URL" in cfg["parse"]["myst_substitutions"]["launch"]
    monkeypatch.setenv("REPO_URL", REPO_URL)
    monkeypatch.setenv("HUB_URL", HUB_URL + "/")
    cfg = yaml.safe_load(publish.site_config(tmp_path / "c.yml").read_text())
    assert cfg["launch_buttons"]["binderhub_url"] == "https://mybinder.org"
    assert cfg["launch_buttons"]["jupyterhub_url"] == HUB_URL
    assert cfg["repository"]["url"] == REPO_URL and cfg["sphinx"]["recursive_update"] is True


@pytest.mark.parametrize("repo, hub, says", [
    ("github.com/OWNER/REPO", "", "REPO_URL must be a GitHub repository"),
    ("https://gitlab.example/OWNER", "", "REPO_URL must be a GitHub repository"),
    ("", "https://hub.example.edu", "HUB_URL needs REPO_URL"),
    (REPO_URL, "hub.example.edu", "HUB_URL must be a JupyterHub address"),
])
def test_launch_settings_refuse_what_makes_no_working_link(repo, hub, says):
    with pytest.raises(publish.PublishError, match=says):
        publish.launch_settings(repo, hub)


# --------------------------------------------------------------------------------- alt text
import json  # noqa: E402

import alt_text  # noqa: E402

ALL_NOTEBOOKS = sorted((publish.ROOT / "notebooks").glob("*.ipynb")) + sorted((publish.ROOT / "app").glob("*.ipynb"))


@pytest.mark.parametrize("path", ALL_NOTEBOOKS, ids=lambda p: p.stem)
def test_every_figure_of_every_notebook_has_an_alt_text(path):
    """A new figure without a text in book/alt_text.yml fails here (and stops the site build);
    a text whose cell no longer draws a figure fails too."""
    nb = json.loads(path.read_text(encoding="utf-8"))
    table = alt_text.load_table()
    assert alt_text.problems(nb, path.stem, table) == []
    for cid in alt_text.figure_cells(nb):
        text = table[path.stem][cid]
        assert len(text) >= 80, f"{path.stem} {cid}: say what the figure shows, not only what it is"
        assert not re.search(r"\.(png|svg|jpe?g)\b|^figure$", text, re.I), f"{path.stem} {cid}: {text!r}"


def test_alt_text_table_names_only_notebooks_that_exist():
    assert set(alt_text.load_table()) <= {p.stem for p in ALL_NOTEBOOKS}


def test_a_figure_without_text_is_reported_and_apply_writes_myst_nb_metadata():
    nb = {"cells": [{"cell_type": "code", "id": "abc", "metadata": {}, "source": "",
                     "outputs": [{"output_type": "display_data", "metadata": {},
                                  "data": {"image/png": "iVBOR", "text/plain": "<Figure>"}}]}]}
    assert alt_text.problems(nb, "99_x", {}) == [
        "99_x: cell abc shows a figure but book/alt_text.yml has no text for it"]
    assert "shows no figure" in alt_text.problems({"cells": []}, "99_x", {"99_x": {"abc": "t"}})[0]
    done = alt_text.apply(nb, "99_x", {"99_x": {"abc": "a sine"}})
    assert done["cells"][0]["metadata"]["mystnb"] == {"image": {"alt": "a sine"}}
    assert done["cells"][0]["outputs"][0]["metadata"]["image/png"] == {"alt": "a sine"}
    assert nb["cells"][0]["metadata"] == {}, "the notebook itself is not changed"


def test_site_and_decks_give_every_figure_its_alt_text(built):
    table = alt_text.load_table()
    for stem in NOTEBOOKS:
        page = (built["site"] / "notebooks" / f"{stem}.html").read_text(encoding="utf-8")
        # the notebook's figures (Sphinx copies them to _images/; the theme's logos are elsewhere)
        figures = [tag for tag in re.findall(r"<img [^>]*>", page) if 'src="../_images/' in tag]
        alts = [html.unescape(a) for tag in figures for a in re.findall(r'alt="([^"]*)"', tag)]
        assert len(alts) == len(figures), f"{stem}: {len(figures) - len(alts)} figure(s) without alt"
        assert sorted(alts) == sorted(table.get(stem, {}).values()), stem
        deck = (built["slides"] / f"{stem}.slides.html").read_text(encoding="utf-8")
        deck_alts = {html.unescape(a) for a in re.findall(r'<img [^>]*alt="([^"]*)"', deck)}
        assert deck_alts <= set(table.get(stem, {}).values())
        assert len(re.findall(r"<img ", deck)) == len(re.findall(r'<img [^>]*alt="[^"]+"', deck)), stem
        assert publish.NBCONVERT_NO_ALT not in deck


# ------------------------------------------------------------------------------ axe-core
_AXE_RUN = """async () => (await axe.run(document, {resultTypes: ['violations']})).violations
    .filter(v => ['serious', 'critical'].includes(v.impact))
    .map(v => v.id + ' (' + v.impact + '): ' + v.nodes.slice(0, 3).map(n => n.target.join(' ')).join(', '))"""


def _axe(page, path):
    _open(page, path)
    page.evaluate("() => window.MathJax && MathJax.startup ? MathJax.startup.promise.then(() => true) : true")
    page.add_script_tag(path=str(publish.NODE / "axe-core" / "axe.min.js"))
    return page.evaluate(_AXE_RUN)


def test_every_site_page_has_no_serious_or_critical_accessibility_violation(built, page):
    """axe-core (book/package-lock.json) on every page of the site, launch buttons included
    (WCAG 2.1 A and AA rules and axe's best practices). The root index.html is only a redirect
    to book/index.html, which is checked."""
    site = built["site"]
    pages = sorted(p for p in site.rglob("*.html")
                   if "_static" not in p.relative_to(site).parts and p != site / "index.html")
    assert len(pages) >= len(NOTEBOOKS) + len(GUIDES) + 3     # notebooks, guides, landing, search, index
    found = {str(p.relative_to(site)): v for p in pages if (v := _axe(page, p))}
    assert found == {}


def test_the_accessibility_check_can_fail(built, page):
    """The same check on a page given an unlabelled slider reports it (axe rule 'label')."""
    target = built["site"] / "notebooks" / "00_the_paper.html"
    broken = target.with_name("axe_control.html")
    text = target.read_text(encoding="utf-8")
    broken.write_text(text.replace("<main", '<input type="range"><main', 1), encoding="utf-8")
    try:
        assert any(v.startswith("label (critical)") for v in _axe(page, broken))
    finally:
        broken.unlink()

def _letters(text):
    return re.sub(r"[^A-Za-z0-9]", "", text)


def _solution_outputs(stem):
    """The first telling line printed by each solution cell of a notebook (from its stored outputs)."""
    import json
    cells = json.loads((ROOT / "notebooks" / f"{stem}.ipynb").read_text())["cells"]
    printed = lambda c: [ln for o in c.get("outputs", []) if o.get("output_type") == "stream"  # noqa: E731
                         for ln in "".join(o["text"]).splitlines()]
    elsewhere = {_letters(ln) for c in cells if "solution" not in c["metadata"].get("tags", [])
                 for ln in printed(c) + "".join(c["source"]).splitlines()}
    for cell in cells:
        if "solution" in cell["metadata"].get("tags", []):
            lines = [ln for ln in printed(cell) if len(_letters(ln)) >= 15 and _letters(ln) not in elsewhere]
            if lines:
                yield lines[0]


def test_student_handout_gives_no_answer_away(built):
    """Every solution cell's printed output is absent from the student's PDF and present in the
    instructor's; the student's has no empty "Solution" or "Show code cell" stub."""
    _need(shutil.which("pdftotext") is not None, "pdftotext (poppler-utils) is not installed")
    probes = 0
    for stem in NOTEBOOKS:
        text = {e: subprocess.run(["pdftotext", str(built["handout"] / e / f"{stem}.pdf"), "-"],
                                  capture_output=True, text=True, check=True).stdout for e in publish.EDITIONS}
        assert not re.search(r"^Solution\s*$|Show code cell", text["student"], re.M), stem
        for line in _solution_outputs(stem):
            probes += 1
            assert _letters(line) not in _letters(text["student"]), (stem, line)
            assert _letters(line) in _letters(text["instructor"]), (stem, line)
    assert probes >= 4            # the solution cells that print something (not a vacuous test)


def _code_and_output_letters(stem):
    """The letters of every code cell's source and printed output of a notebook, joined: text a
    PDF prints verbatim (TeX in a matplotlib label is code, not a formula)."""
    import json
    cells = json.loads((ROOT / "notebooks" / f"{stem}.ipynb").read_text())["cells"]
    return "".join(_letters("".join(c["source"])) + "".join(_letters("".join(o.get("text", "")))
                                                             for o in c.get("outputs", []))
                   for c in cells if c["cell_type"] == "code")


def test_no_raw_tex_in_the_handouts(built):
    """pdftotext of every PDF of both editions: no TeX outside code, i.e. every formula typeset."""
    _need(shutil.which("pdftotext") is not None, "pdftotext (poppler-utils) is not installed")
    for stem in NOTEBOOKS:
        code = _code_and_output_letters(stem)
        for edition in publish.EDITIONS:
            text = subprocess.run(["pdftotext", str(built["handout"] / edition / f"{stem}.pdf"), "-"],
                                  capture_output=True, text=True, check=True).stdout
            prose = [ln for ln in text.splitlines() if _letters(ln) and _letters(ln) not in code]
            assert _raw_tex("\n".join(prose)) == [], (edition, stem)


def test_printed_code_and_tables_fit_the_page(built, page):
    """In print media (the handout's rules) no code block, output or table is wider than its box."""
    page.set_viewport_size({"width": 794, "height": 1123})        # A4 at 96 dpi
    for stem in NOTEBOOKS:
        page.goto((built["site"] / "notebooks" / f"{stem}.html").as_uri())
        page.add_style_tag(content=publish.PRINT_CSS)
        page.emulate_media(media="print")
        cut = page.evaluate("""() => [...document.querySelectorAll('pre, table')]
            .filter(e => e.offsetParent !== null && e.scrollWidth > e.clientWidth + 1)
            .map(e => e.textContent.slice(0, 60))""")
        page.emulate_media(media="screen")
        assert cut == [], f"{stem}: {len(cut)} cut, e.g. {cut[:2]}"
    page.set_viewport_size({"width": 1280, "height": 900})
