"""Publish the course without a network: a static site, slide decks and a PDF handout.

    python tools/publish.py site      # out/site/index.html      (Jupyter Book 1, no execution)
    python tools/publish.py slides    # out/slides/index.html    (reveal.js decks, nbconvert)
    python tools/publish.py handout   # out/handout/{student,instructor}/*.pdf (Chromium prints the site)

Every JavaScript asset comes from npm packages pinned in book/package-lock.json (installed with
``npm ci`` into book/node_modules) and is copied next to the pages that use it; nothing is
fetched from a CDN when the pages are opened. The notebooks are published as committed:
executed, with the outputs nbval checks. ``make site``, ``make slides`` and ``make handout`` call
this script; set REPO_URL (a public repository URL) to put Binder launch buttons on the site.
"""
from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BOOK = ROOT / "book"
NODE = BOOK / "node_modules"
OUT = ROOT / "out"
NOTEBOOKS = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))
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


def _size(path: Path) -> str:
    total = sum(f.stat().st_size for f in path.rglob("*") if f.is_file())
    return f"{total / 1e6:.1f} MB"


# ------------------------------------------------------------------------------------- site
def site(out: Path = OUT / "site") -> Path:
    t0 = time.monotonic()
    npm_assets()
    assets = OUT / "site-assets"
    shutil.rmtree(assets, ignore_errors=True)
    mj = NODE / "mathjax" / "es5"                      # MathJax 3: one component and its fonts
    _copy(mj / "tex-chtml.js", assets / "mathjax" / "tex-chtml.js")
    _copy(mj / "output" / "chtml" / "fonts" / "woff-v2", assets / "mathjax" / "output" / "chtml" / "fonts" / "woff-v2")
    config = BOOK / "_config.yml"
    repo = os.environ.get("REPO_URL", "").strip()
    if repo:                                           # launch buttons only for a real repository
        text = config.read_text().replace('binderhub_url: ""', 'binderhub_url: "https://mybinder.org"')
        text += f"\nrepository:\n  url: {repo}\n  branch: main\n"
        config = OUT / "site-config.yml"
        config.write_text(text)
    build = OUT / "site-build"
    shutil.rmtree(build, ignore_errors=True)
    jb = Path(sys.executable).with_name("jupyter-book")
    subprocess.run([str(jb), "build", str(ROOT), "--config", str(config), "--toc",
                    str(BOOK / "_toc.yml"), "--path-output", str(build), "--warningiserror", "--quiet"],
                   cwd=ROOT, check=True)
    shutil.rmtree(out, ignore_errors=True)
    shutil.copytree(build / "_build" / "html", out)
    print(f"site: {out / 'index.html'} ({_size(out)}, {time.monotonic() - t0:.0f} s)")
    return out


# ----------------------------------------------------------------------------------- slides
def slides(out: Path = OUT / "slides") -> Path:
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
    exporter = SlidesExporter(config=c)
    links = []
    for nb in NOTEBOOKS:
        body, _ = exporter.from_filename(str(nb))
        # nbconvert's reveal template always imports mermaid.js from a CDN (the URL is not a
        # configurable trait); the course has no mermaid diagrams, so the import is removed
        body, n = re.subn(r"<script type=\"module\">\s*import mermaid from [^<]*</script>", "", body)
        if n != 1:
            raise PublishError(f"{nb.name}: expected one mermaid import in the deck, found {n}")
        name = f"{nb.stem}.slides.html"
        (out / name).write_text(body, encoding="utf-8")
        title = json.loads(nb.read_text())["cells"][0]["source"][0].lstrip("# ").strip()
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
                page.pdf(path=str(out / edition / f"{nb.stem}.pdf"), format="A4", print_background=True,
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
