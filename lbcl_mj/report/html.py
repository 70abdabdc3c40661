"""report.html: a report's markdown as one self-contained page — the figures embedded (base64
PNG), so the file alone can be mailed, archived or opened anywhere.

The reports use a small subset of markdown, and this renders exactly that subset: headings
(``#`` … ``####``), paragraphs, ``- `` lists, pipe tables, images ``![alt](file)``, and inline
``**bold**``, ``*italic*`` and ```code```. Anything else is shown as text, escaped — never
interpreted. (A markdown library would be a dependency for these seven rules.)
"""

from __future__ import annotations

import base64
import html
import re
from pathlib import Path

STYLE = """body{font-family:system-ui,sans-serif;max-width:70rem;margin:2rem auto;padding:0 1rem;
line-height:1.45;color:#222}table{border-collapse:collapse;margin:1rem 0;font-size:.85rem}
td,th{border:1px solid #ccc;padding:.2rem .5rem;text-align:left}th{background:#f3f3f3}
img{max-width:100%;height:auto;display:block;margin:1rem 0}code{background:#f3f3f3;
padding:0 .2rem}figcaption{font-style:italic;color:#444}"""

_IMAGE = re.compile(r"^!\[([^\]]*)\]\(([^)]+)\)$")
_INLINE = [
    (re.compile(r"`([^`]+)`"), r"<code>\1</code>"),
    (re.compile(r"\*\*(.+?)\*\*"), r"<strong>\1</strong>"),
    (re.compile(r"(?<![\w*])\*(?!\s)(.+?)(?<!\s)\*(?![\w*])"), r"<em>\1</em>"),
]


def inline(text: str) -> str:
    """Escaped text with the inline rules applied (code spans first: nothing inside them is
    read as emphasis)."""
    out, codes = html.escape(text, quote=False), []

    def keep(m: re.Match) -> str:
        codes.append(m.group(1))
        return f"\0{len(codes) - 1}\0"

    out = _INLINE[0][0].sub(keep, out)
    for pattern, repl in _INLINE[1:]:
        out = pattern.sub(repl, out)
    return re.sub(r"\0(\d+)\0", lambda m: f"<code>{codes[int(m.group(1))]}</code>", out)


def _cells(line: str) -> list[str]:
    return [c.strip() for c in line.strip().strip("|").split("|")]


def _image(alt: str, src: str, folder: Path) -> str:
    path = folder / src
    if path.suffix.lower() == ".png" and path.is_file():
        data = base64.b64encode(path.read_bytes()).decode("ascii")
        src_attr = f"data:image/png;base64,{data}"
    else:  # not there: the link, as the markdown has it
        src_attr = html.escape(src)
    return f'<img alt="{html.escape(alt)}" src="{src_attr}">'


def to_html(markdown: str, folder: str | Path, title: str = "report") -> str:
    """``markdown`` (the reports' subset, module docstring) as a page; images are read from
    ``folder`` and embedded."""
    folder, out, lines = Path(folder), [], markdown.splitlines()
    i, para = 0, []

    def flush() -> None:
        if para:
            out.append("<p>" + inline(" ".join(para)) + "</p>")
            para.clear()

    while i < len(lines):
        line = lines[i].rstrip()
        if not line.strip():
            flush()
            i += 1
        elif m := re.match(r"^(#{1,4}) (.*)$", line):
            flush()
            level = len(m.group(1))
            out.append(f"<h{level}>{inline(m.group(2))}</h{level}>")
            i += 1
        elif m := _IMAGE.match(line.strip()):
            flush()
            out.append(_image(m.group(1), m.group(2), folder))
            i += 1
        elif line.startswith("|"):
            flush()
            rows = []
            while i < len(lines) and lines[i].startswith("|"):
                rows.append(_cells(lines[i]))
                i += 1
            body = [r for r in rows[1:] if not all(re.fullmatch(r":?-+:?", c) for c in r)]
            head = "".join(f"<th>{inline(c)}</th>" for c in rows[0])
            cells = ["<tr>" + "".join(f"<td>{inline(c)}</td>" for c in r) + "</tr>" for r in body]
            out.append(f"<table><tr>{head}</tr>{''.join(cells)}</table>")
        elif line.startswith("- "):
            flush()
            items = []
            while i < len(lines) and lines[i].startswith(("- ", "  ")) and lines[i].strip():
                if lines[i].startswith("- "):
                    items.append(lines[i][2:].strip())
                else:
                    items[-1] += " " + lines[i].strip()
                i += 1
            out.append("<ul>" + "".join(f"<li>{inline(x)}</li>" for x in items) + "</ul>")
        else:
            para.append(line.strip())
            i += 1
    flush()
    return (
        f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        f"<title>{html.escape(title)}</title><style>{STYLE}</style></head><body>\n"
        + "\n".join(out)
        + "\n</body></html>\n"
    )
