"""A notebook made into a lecture deck: what is on each slide, sized for a projector.

``tools/slides.py`` writes the course's slide structure into the notebooks (a section is a slide,
an exercise or a figure a sub-slide); that is what RISE shows live. A reveal.js deck built from
it as it stands poured whole sections onto one slide: 66 of 83 slides ran below or right of
the screen. :func:`lecture` takes the notebook (in memory, for the deck only) and decides per cell
what is on screen, from an estimate of its height on reveal.js's 960 x 700 slide:

* a long markdown cell is split at its paragraphs, and the paragraphs packed onto slides;
  a display equation, a list or a closed solution stays whole;
* a code cell longer than :data:`MAX_CODE_LINES` shows only its output (the notebook has the
  code); a wide printed table is set in a smaller type (tag ``deck-small``) so that each row
  stays on one line; printed text too long for one slide continues on sub-slides; a figure is
  scaled to the slide, shorter under printed text;
* a cell that no longer fits on the slide it would continue starts a sub-slide;
* verdicts are shown (they were speaker notes).

:data:`DECK_CSS` is the type and figure sizing the estimates assume; ``tests/test_publish.py``
steps through every slide of every deck in Chromium at 1280 x 720 and finds none overflowing.
"""
from __future__ import annotations

import base64
import copy
import re
import struct

#: reveal.js's slide, as nbconvert's template sets it, and the height a slide's content may take
WIDTH, HEIGHT = 960, 700
BUDGET = 600
TEXT_PX, TEXT_LINE, TEXT_CHARS = 24, 33, 78          # body type: size, line height, characters a line
CODE_LINE, CODE_CHARS = 19, 88                        # code and output type (15 px)
IMAGE_MAX = 460                                       # a figure's largest height on a slide
MAX_CODE_LINES = 8
HIDE_INPUT = "deck-hide-input"
SMALL = {"deck-small": 0.75}                          # output type of a wide printed table
SHORT_FIGURE, SHORT_MAX = "deck-short-figure", 280    # a figure under printed text: a shorter figure

DECK_CSS = f"""
<style>
.reveal {{ font-size: {TEXT_PX}px; }}
.reveal .slides section {{ text-align: left; }}
.reveal h1 {{ font-size: 1.6em; }} .reveal h2 {{ font-size: 1.3em; }} .reveal h3 {{ font-size: 1.1em; }}
.reveal p, .reveal li {{ line-height: 1.35; }}
.reveal pre, .reveal .jp-OutputArea-output pre, .reveal .jp-RenderedText pre, .reveal .highlight pre {{
  font-size: 15px !important; line-height: 1.25 !important; white-space: pre-wrap;
  overflow-wrap: anywhere; max-width: 100%; box-shadow: none; margin: 4px 0; }}
.reveal .jp-OutputArea-output img {{ max-height: {IMAGE_MAX}px; max-width: 100%; width: auto; height: auto; }}
.reveal .celltag_deck-small .jp-OutputArea-output pre {{ font-size: {15 * SMALL['deck-small']:.1f}px !important; }}
.reveal .celltag_deck-short-figure .jp-OutputArea-output img {{ max-height: {SHORT_MAX}px; }}
.reveal table {{ font-size: 0.6em; }}
.reveal .jp-InputPrompt, .reveal .jp-OutputPrompt {{ display: none; }}
.reveal .jp-Cell, .reveal .jp-InputArea, .reveal .jp-InputArea-editor, .reveal .jp-OutputArea,
.reveal .jp-OutputArea-output, .reveal .jp-Cell pre {{ max-width: 100%; min-width: 0; box-sizing: border-box; }}
.reveal .jp-Cell pre {{ width: auto; margin: 4px 0; }}
.reveal .MathJax_Display {{ margin: 0.4em 0 !important; }}
</style>
"""

BLOCK = re.compile(r"(<details>.*?</details>|\$\$.*?\$\$)", re.S)


def _text_height(text: str) -> int:
    """Estimated height in px of a markdown block on a slide."""
    text = text.strip()
    if not text:
        return 0
    if text.startswith("<details>"):
        return TEXT_LINE + 8                                   # closed: its summary line
    if text.startswith("$$"):
        rows = text.count("\\\\") + 1
        tall = 1.6 if re.search(r"\\(frac|sum|int|Bigl|underbrace|begin\{[pb]matrix)", text) else 1.0
        return int(rows * TEXT_LINE * 1.4 * tall) + 16
    height = 0
    for line in text.split("\n"):
        m = re.match(r"(#+)\s", line)
        if m:
            height += {1: 70, 2: 56, 3: 46}.get(len(m.group(1)), 40)
            continue
        plain = re.sub(r"\$[^$]*\$", "xxxxx", line)           # inline math: about five characters
        if line.startswith("|"):                              # a table row, in the table's type
            if not re.fullmatch(r"[|\s:-]+", line):
                height += _row_height(plain)
            continue
        height += TEXT_LINE * max(1, -(-len(plain) // TEXT_CHARS))
    return height + 12


ROW_LINE, ROW_CHARS, TABLE_ROWS = 22, 70, 8           # a table row's line, its text a line, rows a slide


def _row_height(row: str) -> int:
    """Estimated height in px of one table row: its widest cell wraps in a column about a
    third of the slide wide."""
    cells = [c.strip() for c in row.strip().strip("|").split("|")]
    widest = max((len(c) for c in cells), default=0)
    return ROW_LINE * max(1, -(-widest * len(cells) // (ROW_CHARS * 2))) + 14


def _split_table(block: str) -> list[str]:
    """A markdown table of more than :data:`TABLE_ROWS` rows as several tables, each with the
    header repeated (one per slide); any other block as itself."""
    lines = block.split("\n")
    rows = [i for i, ln in enumerate(lines) if ln.startswith("|")]
    if len(rows) <= TABLE_ROWS + 2 or rows != list(range(rows[0], rows[-1] + 1)):
        return [block]
    before, head, body, after = lines[:rows[0]], lines[rows[0]:rows[0] + 2], lines[rows[0] + 2:rows[-1] + 1], \
        lines[rows[-1] + 1:]
    parts = [head + body[i:i + TABLE_ROWS] for i in range(0, len(body), TABLE_ROWS)]
    parts[0], parts[-1] = before + parts[0], parts[-1] + after
    return ["\n".join(part) for part in parts]


def _blocks(text: str) -> list[str]:
    """A markdown cell's blocks: paragraphs, with display math and <details> kept whole."""
    out, pending = [], ""
    for piece in BLOCK.split(text):
        if BLOCK.fullmatch(piece or ""):
            pending += piece
            continue
        parts = re.split(r"\n\s*\n", piece)
        for k, part in enumerate(parts):
            if k == 0:
                pending += part
                continue
            if pending.strip():
                out.append(pending.strip("\n"))
            pending = part
    if pending.strip():
        out.append(pending.strip("\n"))
    merged: list[str] = []
    for block in out:               # a block that only continues a list or an equation joins the last
        if merged and (block.lstrip().startswith(("$$", "<details>")) is False and
                       re.match(r"\s+\S", block) and not re.match(r"\s*[-*+] |\s*\d+\. ", block)):
            merged[-1] += "\n\n" + block
        else:
            merged.append(block)
    return [piece for block in merged for piece in _split_table(block)]


def _png_height(data: str, largest: int) -> int:
    raw = base64.b64decode("".join(data)[:64])
    width, height = struct.unpack(">II", raw[16:24])
    return int(min(largest, height * min(1.0, WIDTH / width)))


def _printed(cell: dict) -> list[str]:
    return [ln for out in cell.get("outputs", []) for ln in "".join(out.get("text", "")).split("\n")
            if out.get("output_type") == "stream"]


def _output_lines(cell: dict) -> tuple[int, int]:
    """(lines of printed text, px of figures) of a code cell's outputs."""
    lines, images = 0, 0
    tags = cell["metadata"].get("tags", [])
    scale = next((s for t, s in SMALL.items() if t in tags), 1.0)
    chars = int(CODE_CHARS / scale)
    for out in cell.get("outputs", []):
        data = out.get("data", {})
        if "image/png" in data:
            images += _png_height(data["image/png"], SHORT_MAX if SHORT_FIGURE in tags else IMAGE_MAX) + 10
            continue
        text = "".join(out.get("text", "")) or "".join(data.get("text/plain", "")) if "text/html" not in data else ""
        if "text/markdown" in data:
            images += sum(_row_height(r) for r in "".join(data["text/markdown"]).split("\n")
                          if r.startswith("|") and not re.fullmatch(r"[|\s:-]+", r))
            continue
        if "text/html" in data:
            lines += min(25, "".join(data["text/html"]).count("<tr") + 2)
        lines += sum(max(1, -(-len(ln) // chars)) for ln in text.split("\n") if text)
    return lines, images


def _code_height(cell: dict) -> int:
    src = "".join(cell["source"])
    tags = cell["metadata"].get("tags", [])
    shown = 0 if HIDE_INPUT in tags else sum(max(1, -(-len(ln) // CODE_CHARS)) for ln in src.split("\n"))
    lines, images = _output_lines(cell)
    scale = next((s for t, s in SMALL.items() if t in tags), 1.0)
    return int((shown + lines * scale) * CODE_LINE) + images + (16 if shown else 0) + (12 if lines else 0)


def _table_like(lines: list[str]) -> bool:
    """Printed output in columns (runs of spaces between fields): wrapping would scramble it."""
    return sum(1 for ln in lines if re.search(r"\S {2,}\S", ln)) >= max(2, len(lines) // 2)


def _fit_code(cell: dict) -> list[dict]:
    """Hide long code, set wide tables in a smaller type, shorten a figure under printed text,
    and carry printed text that is still too long onto continuation sub-slides. Returns the
    cell and its continuations."""
    tags = cell["metadata"].setdefault("tags", [])
    src_lines = len("".join(cell["source"]).split("\n"))
    if cell.get("outputs") and (src_lines > MAX_CODE_LINES or _code_height(cell) > BUDGET):
        tags.append(HIDE_INPUT)
    printed = _printed(cell)
    if _table_like(printed) and max((len(ln) for ln in printed), default=0) > CODE_CHARS:
        tags.append("deck-small")                 # a table keeps each row on one line
    lines, images = _output_lines(cell)
    if images and lines and _code_height(cell) > BUDGET:
        tags.append(SHORT_FIGURE)
    tables = [o for o in cell.get("outputs", []) if "text/markdown" in o.get("data", {})]
    if tables and _code_height(cell) > BUDGET:   # a long printed table: one slide per part
        parts = _split_table("".join(tables[0]["data"]["text/markdown"]).strip())
        tables[0]["data"] = {"text/markdown": parts[0]}
        return [cell] + [{"cell_type": "code", "id": f"{cell.get('id', 'cell')}-part{k}", "execution_count": None,
                          "source": "", "metadata": {"tags": [HIDE_INPUT], "slideshow": {"slide_type": "subslide"}},
                          "outputs": [{"output_type": "display_data", "metadata": {},
                                       "data": {"text/markdown": part}}]} for k, part in enumerate(parts[1:], 1)]
    if _code_height(cell) <= BUDGET or images:
        return [cell]
    scale = SMALL["deck-small"] if "deck-small" in tags else 1.0
    room = int(BUDGET / (CODE_LINE * scale)) - 2  # lines of printed text a sub-slide holds
    chunks, chunk, used = [], [], 0
    chars = int(CODE_CHARS / scale)
    for ln in "\n".join(printed).split("\n"):
        need = max(1, -(-len(ln) // chars))
        if used + need > room and chunk:
            chunks.append(chunk)
            chunk, used = [], 0
        chunk.append(ln)
        used += need
    chunks.append(chunk)
    others = [o for o in cell["outputs"] if o.get("output_type") != "stream"]
    cell["outputs"] = [{"output_type": "stream", "name": "stdout", "text": "\n".join(chunks[0]) + "\n"}] + others
    more = []
    for k, chunk in enumerate(chunks[1:], 1):
        more.append({"cell_type": "code", "id": f"{cell.get('id', 'cell')}-more{k}", "execution_count": None,
                     "source": "", "metadata": {"tags": [HIDE_INPUT] + [t for t in tags if t in SMALL],
                                                "slideshow": {"slide_type": "subslide"}},
                     "outputs": [{"output_type": "stream", "name": "stdout", "text": "\n".join(chunk) + "\n"}]})
    return [cell] + more


def _kind(cell: dict) -> str:
    return cell["metadata"].get("slideshow", {}).get("slide_type", "-")


def lecture(nb: dict) -> dict:
    """The deck version of a course notebook (see the module docstring); ``nb`` is not changed."""
    nb = copy.deepcopy(nb)
    cells: list[dict] = []
    first_code = next((c for c in nb["cells"] if c["cell_type"] == "code"), None)
    if first_code is not None:                       # the set-up runs in RISE; a static deck skips it
        first_code["metadata"]["slideshow"] = {"slide_type": "skip"}
    for cell in nb["cells"]:
        kind = _kind(cell)
        if kind == "notes" and "**Verdict" in "".join(cell["source"]):
            kind = "subslide"
            cell["metadata"]["slideshow"] = {"slide_type": kind}
        if cell["cell_type"] == "markdown" and kind not in ("skip", "notes"):
            for k, block in enumerate(_blocks("".join(cell["source"]))):
                part = copy.deepcopy(cell)
                part["source"] = block
                part["id"] = f"{cell.get('id', 'cell')}-{k}"
                part["metadata"]["slideshow"] = {"slide_type": kind if k == 0 else "-"}
                cells.append(part)
            continue
        if cell["cell_type"] == "code" and kind not in ("skip", "notes"):
            cells += _fit_code(cell)
            continue
        cells.append(cell)
    height = 0
    for cell in cells:
        kind = _kind(cell)
        if kind in ("skip", "notes"):
            continue
        h = _text_height("".join(cell["source"])) if cell["cell_type"] == "markdown" else _code_height(cell)
        if kind in ("slide", "subslide"):
            height = h
        elif kind == "fragment":
            height += h
        elif height + h > BUDGET:
            cell["metadata"]["slideshow"] = {"slide_type": "subslide"}
            height = h
        else:
            height += h
    nb["cells"] = cells
    return nb


def finish(body: str) -> str:
    """The exported deck with :data:`DECK_CSS` in its head."""
    if "</head>" not in body:
        raise ValueError("the deck has no </head>")
    return body.replace("</head>", DECK_CSS + "</head>", 1)
