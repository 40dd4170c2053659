"""Small HTML builders for the report: one self-describing page, no scripts, no network."""

from __future__ import annotations

import base64
import re
from html import escape

_NUMBER = re.compile(r"^[-+]?[\d.,]+( ± [\d.,]+)?(/h| %)?$|^-$")

CSS = """
body { font-family: system-ui, -apple-system, "Segoe UI", sans-serif; margin: 0 auto;
       max-width: 1180px; padding: 0 24px 48px; color: #1d1d1f; line-height: 1.45; }
header { border-bottom: 2px solid #ddd; margin-bottom: 8px; }
h1 { font-size: 1.7em; margin: 24px 0 4px; }
h2 { font-size: 1.3em; margin-top: 36px; border-bottom: 1px solid #e5e5e5; padding-bottom: 4px; }
h3 { font-size: 1.05em; margin: 18px 0 6px; }
nav a { margin-right: 14px; font-size: 0.92em; }
table { border-collapse: collapse; margin: 8px 0 14px; font-size: 0.9em; }
th, td { border: 1px solid #d9d9d9; padding: 4px 9px; text-align: left; }
th { background: #f4f5f7; }
td.n { text-align: right; font-variant-numeric: tabular-nums; }
tr.total td { font-weight: 600; background: #fafafa; }
td.paper, th.paper { background: #fff8e6; }
.badge { display: inline-block; padding: 2px 9px; border-radius: 10px; font-size: 0.8em;
         font-weight: 600; vertical-align: middle; }
.leaky { background: #fde2e1; color: #a4161a; border: 1px solid #f5a3a0; }
.clean { background: #e3f5e1; color: #1b6b20; border: 1px solid #9fd69a; }
.note { color: #555; font-size: 0.9em; }
figure { margin: 10px 0 18px; }
figure img { max-width: 100%; height: auto; border: 1px solid #eee; }
figcaption { color: #555; font-size: 0.88em; margin-top: 4px; }
details { margin: 6px 0; } summary { cursor: pointer; font-weight: 600; }
code { background: #f4f5f7; padding: 1px 4px; border-radius: 3px; }
"""


def table(
    header: list[str],
    rows: list[list],
    *,
    paper_cols: set[int] = frozenset(),
    total_last: bool = False,
) -> str:
    """A table; ``paper_cols`` (column indices) are shaded as the paper's numbers."""

    def cell(tag, i, v):
        classes = (["paper"] if i in paper_cols else []) + (["n"] if _NUMBER.match(str(v)) else [])
        cls = f' class="{" ".join(classes)}"' if classes else ""
        return f"<{tag}{cls}>{escape(str(v))}</{tag}>"

    head = "".join(cell("th", i, h) for i, h in enumerate(header))
    body = []
    for k, r in enumerate(rows):
        attr = ' class="total"' if total_last and k == len(rows) - 1 else ""
        body.append(f"<tr{attr}>" + "".join(cell("td", i, v) for i, v in enumerate(r)) + "</tr>")
    return f"<table><thead><tr>{head}</tr></thead><tbody>{''.join(body)}</tbody></table>"


def figure(png: bytes, file: str, caption: str, alt: str) -> str:
    """The PNG inline (the page stands alone), with a link to its file for reuse."""
    data = base64.b64encode(png).decode("ascii")
    return (
        f'<figure><img src="data:image/png;base64,{data}" alt="{escape(alt)}">'
        f'<figcaption>{escape(caption)} <a href="{escape(file)}">PNG</a></figcaption></figure>'
    )


def section(anchor: str, title: str, body: str) -> str:
    return f'<section id="{escape(anchor)}"><h2>{escape(title)}</h2>{body}</section>'


def para(text: str, cls: str = "") -> str:
    attr = f' class="{cls}"' if cls else ""
    return f"<p{attr}>{escape(text)}</p>"


def badge(leaky: bool) -> str:
    if leaky:
        return '<span class="badge leaky">LEAKY: windows of one run in train and test</span>'
    return '<span class="badge clean">grouped by run: no run in both train and test</span>'


def page(title: str, subtitle: str, sections: list[tuple[str, str, str]]) -> str:
    """The whole document; ``sections`` are (anchor, title, body html)."""
    nav = "".join(f'<a href="#{escape(a)}">{escape(t)}</a>' for a, t, _ in sections)
    body = "".join(section(a, t, b) for a, t, b in sections)
    return (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        f"<title>{escape(title)}</title><style>{CSS}</style></head><body>"
        f"<header><h1>{escape(title)}</h1>{subtitle}<nav>{nav}</nav></header>"
        f"{body}</body></html>\n"
    )
