"""The report as one self-contained HTML file: figures as data URIs, no network, no script
libraries; readable in any browser without leaffab."""

from __future__ import annotations

import base64
import html
import re
from dataclasses import dataclass, field

CSS = """
body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,sans-serif;max-width:1040px;margin:2em auto;padding:0 1em;color:#222;line-height:1.45;overflow-wrap:break-word}
h1{margin-bottom:.2em} h2{border-bottom:1px solid #ddd;padding-bottom:.2em;margin-top:2em}
.table{max-width:100%;overflow-x:auto;margin:.6em 0}
table{border-collapse:collapse} td,th{border:1px solid #ccc;padding:.25em .6em;text-align:left;font-size:.92em;vertical-align:top}
th{background:#f4f4f4} td.num{text-align:right;font-variant-numeric:tabular-nums}
td.hash{font-family:ui-monospace,monospace;font-size:.8em;overflow-wrap:anywhere;word-break:break-all;min-width:12em}
.headline{font-size:1.25em;background:#f3f8ff;border:1px solid #b8d4f5;padding:.8em 1em;border-radius:6px}
figure{margin:1em 0;min-width:0} figure img{max-width:100%;height:auto;border:1px solid #eee;background:#fff}
figcaption{font-size:.88em;color:#555}
.layers{display:grid;grid-template-columns:repeat(auto-fill,minmax(min(300px,100%),1fr));gap:1em}
.layer-detail{display:grid;grid-template-columns:1fr 1fr;gap:.4em;align-items:start}
.layer-detail img{width:100%}
details.zoom>summary{cursor:pointer;font-size:.88em;color:#1f6f8b}
details.zoom .canvas{overflow:auto;max-height:80vh;border:1px solid #eee}
details.zoom .canvas img{max-width:none;width:var(--zoom-width)}
.note{color:#666;font-size:.9em} tr.current td{background:#fff6d6} code,pre{font-size:.88em}
code{overflow-wrap:anywhere}
pre{background:#f7f7f7;padding:.8em;overflow:auto;max-width:100%}
nav ol{padding-left:1.4em}
@media (max-width:600px){body{margin:1em auto;padding:0 .6em} .headline{font-size:1.05em} .layer-detail{grid-template-columns:1fr}}
"""

_CHECK_SCRIPT = """
window.addEventListener('load',function(){var imgs=document.querySelectorAll('figure img');var ok=0;
for(var i=0;i<imgs.length;i++){if(imgs[i].complete&&imgs[i].naturalWidth>0){ok++;}}
document.body.setAttribute('data-figures-loaded',ok+'/'+imgs.length);});
"""


def esc(x) -> str:
    return html.escape(str(x), quote=True)


def data_uri(svg: bytes, mime: str = "image/svg+xml") -> str:
    return f"data:{mime};base64," + base64.b64encode(svg).decode("ascii")


def figure(svg: bytes, caption: str, *, alt: str | None = None, mime: str = "image/svg+xml") -> str:
    return (f'<figure><img src="{data_uri(svg, mime)}" alt="{esc(alt or caption)}">'
            f"<figcaption>{esc(caption)}</figcaption></figure>")


def table(header: list[str], rows: list[list], *, classes: list[str] | None = None, hash_columns: tuple[int, ...] = ()
          ) -> str:
    """An HTML table in a box that scrolls sideways when it is wider than the page (so a phone's
    page never widens); ``hash_columns`` are cells of long unbroken text (SHA-256 digests), allowed
    to wrap anywhere."""
    out = ['<div class="table"><table><thead><tr>' + "".join(f"<th>{esc(h)}</th>" for h in header)
           + "</tr></thead><tbody>"]
    for i, row in enumerate(rows):
        cls = f' class="{classes[i]}"' if classes and classes[i] else ""
        cells = "".join(
            f'<td class="hash">{esc(c)}</td>' if j in hash_columns else
            f'<td class="num">{esc(c)}</td>' if isinstance(c, (int, float)) or _numeric(c) else f"<td>{esc(c)}</td>"
            for j, c in enumerate(row)
        )
        out.append(f"<tr{cls}>{cells}</tr>")
    out.append("</tbody></table></div>")
    return "".join(out)


def _numeric(c) -> bool:
    return isinstance(c, str) and re.fullmatch(r"[-+]?[0-9.]+(e[-+]?\d+)?( ?[a-zA-Z%/*]+)?", c) is not None


_TABLE_ROW = re.compile(r"^\s*\|(.*)\|\s*$")
_TABLE_RULE = re.compile(r"^\s*\|?\s*:?-{3,}:?\s*(\|\s*:?-{3,}:?\s*)*\|?\s*$")


def _cells(line: str) -> list[str]:
    return [c.strip() for c in _TABLE_ROW.match(line).group(1).split("|")]


def markdown_lite(text: str) -> str:
    r"""The small Markdown subset leaffab writes (headings, numbered and bulleted lists, paragraphs,
    pipe tables, `code`, **bold**), as HTML.

    >>> print(markdown_lite("| a | b |\n| --- | --- |\n| `x` | 2 |"))
    <div class="table"><table><thead><tr><th>a</th><th>b</th></tr></thead><tbody><tr><td><code>x</code></td><td>2</td></tr></tbody></table></div>
    """
    out: list[str] = []
    open_list = None
    lines = text.splitlines()

    def close():
        nonlocal open_list
        if open_list:
            out.append(f"</{open_list}>")
            open_list = None

    def inline(s: str) -> str:
        s = esc(s)
        s = re.sub(r"`([^`]+)`", r"<code>\1</code>", s)
        return re.sub(r"\*\*([^*]+)\*\*", r"<strong>\1</strong>", s)

    i = 0
    while i < len(lines):
        line = lines[i]
        if _TABLE_ROW.match(line) and i + 1 < len(lines) and _TABLE_RULE.match(lines[i + 1]):
            close()
            head = _cells(line)
            rows = []
            i += 2
            while i < len(lines) and _TABLE_ROW.match(lines[i]):
                rows.append(_cells(lines[i]))
                i += 1
            body = "".join("<tr>" + "".join(f"<td>{inline(c)}</td>" for c in r) + "</tr>" for r in rows)
            out.append('<div class="table"><table><thead><tr>' + "".join(f"<th>{inline(h)}</th>" for h in head)
                       + f"</tr></thead><tbody>{body}</tbody></table></div>")
            continue
        if m := re.match(r"^(#{1,4})\s+(.*)", line):
            close()
            level = min(len(m.group(1)) + 2, 6)
            out.append(f"<h{level}>{inline(m.group(2))}</h{level}>")
        elif m := re.match(r"^\s*(?:(\d+\.)|[-*])\s+(.*)", line):
            kind = "ol" if m.group(1) else "ul"
            if open_list != kind:
                close()
                out.append(f"<{kind}>")
                open_list = kind
            out.append(f"<li>{inline(m.group(2))}</li>")
        elif line.strip():
            if open_list and line.startswith("   "):
                out[-1] = out[-1][:-5] + " " + inline(line.strip()) + "</li>"
                i += 1
                continue
            close()
            out.append(f"<p>{inline(line)}</p>")
        else:
            close()
        i += 1
    close()
    return "\n".join(out)


@dataclass(frozen=True)
class Section:
    anchor: str
    title: str
    body: str


@dataclass(frozen=True)
class Page:
    title: str
    subtitle: str
    headline: str
    sections: tuple[Section, ...] = field(default=())


def render(page: Page) -> str:
    """The whole HTML document."""
    toc = "".join(f'<li><a href="#{s.anchor}">{esc(s.title)}</a></li>' for s in page.sections)
    body = "\n".join(f'<h2 id="{s.anchor}">{esc(s.title)}</h2>\n{s.body}' for s in page.sections)
    return (
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
        f"<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"><title>{esc(page.title)}</title>"
        f"<style>{CSS}</style><script>{_CHECK_SCRIPT}</script></head>\n<body>\n"
        f"<h1>{esc(page.title)}</h1><p class=\"note\">{esc(page.subtitle)}</p>\n"
        f"<div class=\"headline\">{page.headline}</div>\n<nav><ol>{toc}</ol></nav>\n{body}\n</body></html>\n"
    )
