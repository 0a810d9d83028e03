"""Publish the course without a network: a static site, slide decks and a PDF handout.

    python tools/publish.py site      # out/site/index.html      (Jupyter Book 1, no execution)
    python tools/publish.py slides    # out/slides/index.html    (reveal.js decks, nbconvert)
    python tools/publish.py handout   # out/handout/{student,instructor}/*.pdf (Chromium prints the site)

Every JavaScript asset comes from npm packages pinned in book/package-lock.json (installed with
``npm ci`` into book/node_modules) and is copied next to the pages that use it; nothing is
fetched from a CDN when the pages are opened. The notebooks are published as committed:
executed, with the outputs nbval checks. ``make site``, ``make slides`` and ``make handout`` call
this script; set REPO_URL (a public repository URL), and HUB_URL for a JupyterHub, to put launch buttons
on the site.
"""
from __future__ import annotations

import html
import json
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path
from urllib.parse import urlencode

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
import alt_text  # noqa: E402
from nbrules import course_notebooks  # noqa: E402

BOOK = ROOT / "book"
NODE = BOOK / "node_modules"
OUT = ROOT / "out"
NOTEBOOKS = course_notebooks(ROOT / "notebooks")
CHROMIUM = os.environ.get("CHROMIUM") or shutil.which("chromium") or "/usr/bin/chromium"


class PublishError(RuntimeError):
    """A missing tool or asset, said in one line."""


def npm_assets() -> None:
    """book/node_modules from book/package-lock.json (npm ci), unless already there and newer."""
    stamp = NODE / ".package-lock.json"
    if stamp.exists() and stamp.stat().st_mtime >= (BOOK / "package-lock.json").stat().st_mtime:
        return
    if shutil.which("npm") is None:
        raise PublishError("npm is needed once to fetch the pinned JavaScript (MathJax, reveal.js): "
                           "install Node.js (apt-get install npm)")
    subprocess.run(["npm", "ci", "--no-audit", "--no-fund", "--loglevel=error"], cwd=BOOK, check=True)


def _copy(src: Path, dst: Path) -> None:
    dst.parent.mkdir(parents=True, exist_ok=True)
    if src.is_dir():
        shutil.copytree(src, dst, dirs_exist_ok=True)
    else:
        shutil.copy2(src, dst)


def _title(nb: Path) -> str:
    """A notebook's title: the first line of its opening cell, without the heading mark."""
    return json.loads(nb.read_text(encoding="utf-8"))["cells"][0]["source"][0].lstrip("# ").strip()


def _size(path: Path) -> str:
    total = sum(f.stat().st_size for f in path.rglob("*") if f.is_file())
    return f"{total / 1e6:.1f} MB"


# ------------------------------------------------------------------------------------- site
#: markup of the theme (sphinx-book-theme 1.3, pydata-sphinx-theme) and myst-nb that axe-core
#: reports as serious (label-content-name-mismatch: a button's aria-label that does not contain
#: its visible text, so a speech-input user saying "Search Ctrl K" or "Show code cell source"
#: misses it), and a label the stored animation output of notebook 06b lacks (made before
#: flexarm_lib.animation labelled its slider). Each fix lets the visible text name the control.
ACCESSIBILITY_FIXES = (
    (r'(<button class="btn search-button-field search-button__button[^"]*"[^>]*?) aria-label="Search"', r"\1"),
    (r'(<button class="[^"]*theme-switch-button[^"]*"[^>]*?) aria-label="Color mode"', r"\1"),
    (r'<summary aria-label="Toggle hidden content">', "<summary>"),
    (r'<input type="range"(?![^>]*aria-label)', '<input type="range" aria-label="animation time"'),
)


#: what the site's pages carry that a reader does not need: sphinx-thebe's set-up (the course
#: runs no code in the browser, and the theme includes the snippet twice: a console error,
#: "Identifier 'THEBE_JS_URL' has already been declared"), and the test markers of nbval
#: (the cell is still checked: the marker is in the notebook)
CLEAN_UPS = (
    (r'\s*<script>const THEBE_JS_URL = [^<]*</script>', ""),
    (r'\s*<script async="async" src="[^"]*sphinx-thebe\.js[^"]*"></script>', ""),
    (r'<span class="c1"># NBVAL_IGNORE_OUTPUT</span>\n', ""),
)
#: long code lines and printed tables wrap inside the page instead of scrolling sideways
SITE_CSS = ("<style>div.highlight pre, div.cell_output pre { white-space: pre-wrap; "
            "overflow-wrap: anywhere; }</style>")


def polished(page: str) -> str:
    """A built page with :data:`CLEAN_UPS` applied and :data:`SITE_CSS` in its head."""
    for pattern, repl in CLEAN_UPS:
        page = re.sub(pattern, repl, page)
    return page.replace("</head>", SITE_CSS + "</head>", 1)


def deck_links() -> str:
    """The landing page's table of each notebook's deck and handouts (the folders that
    ``make slides`` and ``make handout`` write beside the site's)."""
    rows = ["| notebook | slides | handout |", "|---|---|---|"]
    for nb in NOTEBOOKS:
        title = _title(nb)
        rows.append(f"| {title} | <a href=\"../../slides/{nb.stem}.slides.html\">deck</a> | "
                    f"<a href=\"../../handout/student/{nb.stem}.pdf\">student</a>, "
                    f"<a href=\"../../handout/instructor/{nb.stem}.pdf\">instructor</a> |")
    return "\n".join(rows)


def accessible(page: str) -> str:
    """A built page with :data:`ACCESSIBILITY_FIXES` applied (tests/test_publish.py runs
    axe-core on every page)."""
    for pattern, repl in ACCESSIBILITY_FIXES:
        page = re.sub(pattern, repl, page)
    return page


def launch_settings(repo_url: str | None = None, hub_url: str | None = None) -> dict:
    """Where the launch buttons point: REPO_URL (a public GitHub repository), REPO_BRANCH
    (default main), BINDER_URL (default https://mybinder.org) and HUB_URL (a JupyterHub with
    nbgitpuller; no JupyterHub button without it), from the arguments or the environment."""
    env = os.environ
    repo = (repo_url if repo_url is not None else env.get("REPO_URL", "")).strip().rstrip("/")
    hub = (hub_url if hub_url is not None else env.get("HUB_URL", "")).strip().rstrip("/")
    if repo and not re.fullmatch(r"https://github\.com/[\w.-]+/[\w.-]+", repo):
        raise PublishError(f"REPO_URL must be a GitHub repository, https://github.com/OWNER/REPO; got {repo!r}")
    if hub and not re.fullmatch(r"https?://[^\s/]+(/[^\s]*)?", hub):
        raise PublishError(f"HUB_URL must be a JupyterHub address, https://hub.example.edu; got {hub!r}")
    if hub and not repo:
        raise PublishError("HUB_URL needs REPO_URL too: nbgitpuller pulls the course from that repository")
    return {"repo": repo, "hub": hub, "branch": env.get("REPO_BRANCH", "").strip() or "main",
            "binder": env.get("BINDER_URL", "").strip().rstrip("/") or "https://mybinder.org"}


def landing_links(launch: dict) -> str:
    """The landing page's sentence with the launch links: the course (the students' edition
    binder/postBuild writes) and the explorer page (Voila) on Binder, the course on the hub.
    Raw HTML anchors: a Markdown link in a MyST substitution comes out with its ``&`` escaped
    twice, which breaks nbgitpuller's query."""
    org_repo = launch["repo"].removeprefix("https://github.com/")
    binder = f"{launch['binder']}/v2/gh/{org_repo}/{launch['branch']}"

    def a(url, text):
        return f'<a href="{html.escape(url, quote=True)}">{text}</a>'
    links = [a(f"{binder}?urlpath=lab/tree/student/00_the_paper.ipynb", "the course on Binder"),
             a(f"{binder}?urlpath=voila/render/app/explorer.ipynb", "the explorer page alone")]
    if launch["hub"]:
        query = urlencode({"repo": launch["repo"], "branch": launch["branch"],
                           "urlpath": f"lab/tree/{org_repo.split('/')[1]}/notebooks/00_the_paper.ipynb"})
        links.append(a(f"{launch['hub']}/hub/user-redirect/git-pull?{query}", "the course on your JupyterHub"))
    return ("Or launch " + ", or ".join(links)
            + "; every notebook page has its own launch buttons (the rocket at the top).")


def site_config(path: Path, repo_url: str | None = None, hub_url: str | None = None) -> Path:
    """book/_config.yml with the launch settings of :func:`launch_settings` filled in, written to
    ``path``. The book's ``sphinx.config.html_theme_options`` are merged into the options Jupyter
    Book derives from ``launch_buttons``, ``repository`` and ``html`` because the book sets
    ``sphinx.recursive_update`` (without it they would replace them: no launch button, no footer).
    """
    import yaml

    cfg = yaml.safe_load((BOOK / "_config.yml").read_text(encoding="utf-8"))
    if cfg.get("sphinx", {}).get("recursive_update") is not True:
        raise PublishError("book/_config.yml: sphinx.recursive_update must be true, or its "
                           "html_theme_options replace the launch buttons and the footer")
    launch = launch_settings(repo_url, hub_url)
    cfg["parse"]["myst_substitutions"]["decks"] = deck_links()
    if launch["repo"]:
        cfg["launch_buttons"]["binderhub_url"] = launch["binder"]
        cfg["launch_buttons"]["jupyterhub_url"] = launch["hub"]
        cfg["repository"] = {"url": launch["repo"], "branch": launch["branch"], "path_to_book": ""}
        cfg["parse"]["myst_substitutions"]["launch"] = landing_links(launch)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml.safe_dump(cfg, sort_keys=False), encoding="utf-8")
    return path


def site(out: Path = OUT / "site", repo_url: str | None = None, hub_url: str | None = None) -> Path:
    """The static site in ``out``; launch buttons when a repository is given (see
    :func:`launch_settings`)."""
    t0 = time.monotonic()
    npm_assets()
    assets = OUT / "site-assets"
    shutil.rmtree(assets, ignore_errors=True)
    mj = NODE / "mathjax" / "es5"                      # MathJax 3: one component and its fonts
    _copy(mj / "tex-chtml.js", assets / "mathjax" / "tex-chtml.js")
    _copy(mj / "output" / "chtml" / "fonts" / "woff-v2", assets / "mathjax" / "output" / "chtml" / "fonts" / "woff-v2")
    config = site_config(OUT / "site-config.yml", repo_url, hub_url)
    build = OUT / "site-build"
    shutil.rmtree(build, ignore_errors=True)
    jb = Path(sys.executable).with_name("jupyter-book")
    subprocess.run([str(jb), "build", str(ROOT), "--config", str(config), "--toc",
                    str(BOOK / "_toc.yml"), "--path-output", str(build), "--warningiserror", "--quiet"],
                   cwd=ROOT, check=True)
    shutil.rmtree(out, ignore_errors=True)
    shutil.copytree(build / "_build" / "html", out)
    for page in out.rglob("*.html"):
        page.write_text(polished(accessible(page.read_text(encoding="utf-8"))), encoding="utf-8")
    print(f"site: {out / 'index.html'} ({_size(out)}, {time.monotonic() - t0:.0f} s)")
    return out


# ----------------------------------------------------------------------------------- slides
#: what nbconvert's template writes as every image's alt text when it has none
NBCONVERT_NO_ALT = "No description has been provided for this image"


def _deck_alt_text(body: str, nb: dict, stem: str, table: dict) -> str:
    """The deck with each figure's alt text on its <img>, in place of nbconvert's placeholder
    (nbconvert's HTML exporter gives every image without one :data:`NBCONVERT_NO_ALT`)."""
    texts, by_data = table.get(stem, {}), {}
    for cell in nb["cells"]:
        for out in cell.get("outputs", []):
            data = out.get("data", {}).get("image/png")
            if data is not None:
                by_data["".join(data).strip()[:200]] = texts[cell["id"]]

    def with_alt(match):
        tag = match.group(0)
        src = re.search(r'src="data:image/png;base64,([^"]{1,200})', tag)
        alt = by_data.get(src.group(1)[:200]) if src else None
        if alt is None:
            return tag
        tag = re.sub(r'\s+alt="[^"]*"', "", tag)
        return tag.replace("<img ", f'<img alt="{html.escape(alt, quote=True)}" ', 1)

    body = re.sub(r"<img [^>]*>", with_alt, body)
    tags = re.findall(r"<img [^>]{0,300}", body)
    bare = [t for t in tags if "alt=" not in t or NBCONVERT_NO_ALT in t]
    if bare:
        raise PublishError(f"{stem}: {len(bare)} image(s) in the deck without alt text: {bare[0][:80]}")
    return body


def slides(out: Path = OUT / "slides") -> Path:
    import deck
    import nbformat
    from nbconvert import SlidesExporter
    from traitlets.config import Config

    t0 = time.monotonic()
    npm_assets()
    shutil.rmtree(out, ignore_errors=True)
    reveal = NODE / "reveal.js"
    for part in ("dist", "plugin"):
        _copy(reveal / part, out / "reveal.js" / part)
    _copy(NODE / "jquery" / "dist" / "jquery.min.js", out / "assets" / "jquery.min.js")
    _copy(NODE / "requirejs" / "require.js", out / "assets" / "require.js")
    mj2, dst = NODE / "mathjax2", out / "assets" / "mathjax2"     # MathJax 2, as nbconvert's template wants
    for part in ("MathJax.js", "config/TeX-AMS_CHTML-full.js", "config/Safe.js", "extensions",
                 "jax/input/TeX", "jax/output/CommonHTML", "jax/element", "fonts/HTML-CSS/TeX/woff"):
        _copy(mj2 / part, dst / part)
    c = Config()
    c.SlidesExporter.reveal_url_prefix = "reveal.js"
    c.SlidesExporter.reveal_theme = "white"           # the default 'simple' theme loads web fonts
    c.SlidesExporter.reveal_scroll = True
    c.SlidesExporter.jquery_url = "assets/jquery.min.js"
    c.SlidesExporter.require_js_url = "assets/require.js"
    c.SlidesExporter.mathjax_url = "assets/mathjax2/MathJax.js?config=TeX-AMS_CHTML-full,Safe"
    c.TagRemovePreprocessor.enabled = True              # long code shows only its output (tools/deck.py)
    c.TagRemovePreprocessor.remove_input_tags = {deck.HIDE_INPUT}
    exporter = SlidesExporter(config=c)
    table = alt_text.load_table()
    links = []
    for nb in NOTEBOOKS:
        raw = json.loads(nb.read_text(encoding="utf-8"))
        missing = alt_text.problems(raw, nb.stem, table)
        if missing:
            raise PublishError("; ".join(missing))
        lecture = nbformat.reads(json.dumps(deck.lecture(alt_text.apply(raw, nb.stem, table))), as_version=4)
        body, _ = exporter.from_notebook_node(lecture)
        body = _deck_alt_text(deck.finish(body), raw, nb.stem, table)
        # nbconvert's reveal template always imports mermaid.js from a CDN (the URL is not a
        # configurable trait); the course has no mermaid diagrams, so the import is removed
        body, n = re.subn(r"<script type=\"module\">\s*import mermaid from [^<]*</script>", "", body)
        if n != 1:
            raise PublishError(f"{nb.name}: expected one mermaid import in the deck, found {n}")
        name = f"{nb.stem}.slides.html"
        (out / name).write_text(body, encoding="utf-8")
        title = _title(nb)
        links.append(f'<li><a href="{name}">{title}</a></li>')
    (out / "index.html").write_text(
        "<!doctype html><meta charset='utf-8'><title>Slides: flexible-arm vibration control</title>"
        "<h1>Slides</h1><p>One deck per notebook (arrow keys; <kbd>s</kbd> opens the speaker notes, "
        "<kbd>Esc</kbd> the overview).</p><ol>" + "".join(links) + "</ol>", encoding="utf-8")
    print(f"slides: {out / 'index.html'} ({len(links)} decks, {_size(out)}, {time.monotonic() - t0:.0f} s)")
    return out


# ---------------------------------------------------------------------------------- handout
#: Print rules of both editions: code and printed tables wrap inside the page instead of being
#: cut at the right margin, and the theme's toggles and buttons are not printed.
PRINT_CSS = """
@media print {
  pre, .highlight pre, .output pre { white-space: pre-wrap !important; overflow-wrap: anywhere;
                                     overflow: visible !important; }
  .cell_output, .cell_input, div.highlight { overflow: visible !important; max-width: 100% !important; }
  table { table-layout: fixed; width: 100% !important; overflow-wrap: anywhere; }
  .toggle-details__summary, .headerlink, .header-article__inner, .prev-next-area { display: none !important; }
}
"""
#: The students' edition leaves out every solution: the <details> blocks, the cells tagged
#: solution (source and output), and the folded outputs of the predictions (myst-nb's hidden
#: outputs), with their toggles: no empty "Solution" or "Show code cell output" stub on paper.
STUDENT_JS = """() => {
  document.querySelectorAll('.cell.tag_solution, details.hide.below-input, details.hide.above-output')
    .forEach(e => e.remove());
  document.querySelectorAll('details').forEach(d => {
    if (d.querySelector(':scope > summary')?.textContent.trim().startsWith('Solution')) d.remove(); });
}"""
#: The instructors' edition opens every solution and every folded output.
INSTRUCTOR_JS = """() => {
  document.querySelectorAll('details').forEach(d => { d.open = true; });
  document.querySelectorAll('details.hide > summary').forEach(s => s.remove());
}"""
EDITIONS = {"student": STUDENT_JS, "instructor": INSTRUCTOR_JS}


def handout(out: Path = OUT / "handout", site_dir: Path = OUT / "site") -> Path:
    """Two PDF editions per notebook, printed by Chromium from the site's pages:
    ``student/NN.pdf`` (no solution, no solution output, no empty stub) and ``instructor/NN.pdf``
    (every solution open)."""
    from playwright.sync_api import sync_playwright

    t0 = time.monotonic()
    if not (site_dir / "index.html").exists():
        site(site_dir)
    if not Path(CHROMIUM).exists():
        raise PublishError(f"the handout is printed by Chromium: none at {CHROMIUM} (apt-get install chromium)")
    shutil.rmtree(out, ignore_errors=True)
    for edition in EDITIONS:
        (out / edition).mkdir(parents=True)
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, headless=True, args=["--no-sandbox"])
        page = browser.new_page()
        for nb in NOTEBOOKS:
            for edition, script in EDITIONS.items():
                page.goto((site_dir / "notebooks" / f"{nb.stem}.html").as_uri())
                page.wait_for_function("() => window.MathJax && MathJax.startup && MathJax.startup.promise")
                page.evaluate("() => MathJax.startup.promise")
                page.add_style_tag(content=PRINT_CSS)
                page.evaluate(script)
                page.emulate_media(media="print")
                # tagged: the PDF keeps the page's structure, the figures' alt text with it
                page.pdf(path=str(out / edition / f"{nb.stem}.pdf"), format="A4", print_background=True,
                         tagged=True, outline=True,
                         margin={"top": "15mm", "bottom": "15mm", "left": "12mm", "right": "12mm"})
                page.emulate_media(media="screen")
        browser.close()
    print(f"handout: {out} ({len(NOTEBOOKS)} notebooks x {len(EDITIONS)} editions, {_size(out)}, "
          f"{time.monotonic() - t0:.0f} s)")
    return out


def main(argv: list[str]) -> int:
    targets = {"site": site, "slides": slides, "handout": handout}
    if len(argv) != 1 or argv[0] not in targets:
        print(f"usage: python tools/publish.py {{{','.join(targets)}}}", file=sys.stderr)
        return 2
    try:
        targets[argv[0]]()
    except (PublishError, subprocess.CalledProcessError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
