"""Writing a report's sections as self-contained HTML and as Markdown with PNG files."""

from __future__ import annotations

import base64
import html
from dataclasses import dataclass, field
from pathlib import Path

from hri.eval.report.figures import Figure

__all__ = ["Section", "Table", "write_html", "write_markdown"]

_CSS = """
body { font-family: system-ui, sans-serif; max-width: 1100px; margin: 2em auto; padding: 0 1em;
       color: #222; line-height: 1.45; }
table { border-collapse: collapse; margin: 0.8em 0; font-size: 0.88em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: right; }
th { background: #f2f2f2; } td:first-child, th:first-child { text-align: left; }
figure { margin: 1em 0; } figcaption { font-size: 0.85em; color: #555; }
img { max-width: 100%; height: auto; }
pre { background: #f6f6f6; padding: 0.8em; white-space: pre-wrap; overflow-wrap: anywhere; }
.meta { color: #555; font-size: 0.9em; }
.warning { background: #fff4e5; border-left: 4px solid #e08a00; padding: 0.5em 0.8em; }
@media print { pre { font-size: 0.75em; } figure { break-inside: avoid; } }
"""


@dataclass
class Table:
    """A table of already formatted cells: ``header: (n_cols,)``, ``rows: (n_rows, n_cols)``."""

    header: list[str]
    rows: list[list[str]]
    caption: str = ""


@dataclass
class Section:
    """One report section: a title, then paragraphs, tables, figures and a code block."""

    title: str
    anchor: str
    paragraphs: list[str] = field(default_factory=list)
    tables: list[Table] = field(default_factory=list)
    figures: list[Figure] = field(default_factory=list)
    code: str | None = None
    #: shown before the paragraphs, marked as warnings (e.g. too few seeds)
    warnings: list[str] = field(default_factory=list)


def _html_table(t: Table) -> str:
    head = "".join(f"<th>{html.escape(h)}</th>" for h in t.header)
    body = "".join(
        "<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in row) + "</tr>" for row in t.rows
    )
    cap = f"<caption>{html.escape(t.caption)}</caption>" if t.caption else ""
    return f"<table>{cap}<thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def write_html(path: Path, title: str, meta: str, sections: list[Section]) -> None:
    """One self-contained HTML file: CSS inline, every figure a base64 ``data:`` PNG."""
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        f"<title>{html.escape(title)}</title><style>{_CSS}</style></head><body>",
        f"<h1>{html.escape(title)}</h1>",
        f'<p class="meta">{html.escape(meta)}</p>',
        "<nav><ul>"
        + "".join(f'<li><a href="#{s.anchor}">{html.escape(s.title)}</a></li>' for s in sections)
        + "</ul></nav>",
    ]
    for s in sections:
        parts.append(f'<section id="{s.anchor}"><h2>{html.escape(s.title)}</h2>')
        parts += [
            f'<p class="warning"><strong>Warning:</strong> {html.escape(w)}</p>' for w in s.warnings
        ]
        parts += [f"<p>{html.escape(p)}</p>" for p in s.paragraphs]
        parts += [_html_table(t) for t in s.tables]
        for fig in s.figures:
            data = base64.b64encode(fig.png).decode("ascii")
            # shown at 100 CSS px per inch of the figure (the PNG has 200 dpi: sharp on HiDPI
            # screens, and the fonts print at their point sizes)
            w, h = fig.css_size
            parts.append(
                f'<figure><img alt="{html.escape(fig.name)}" width="{w}" height="{h}" '
                f'src="data:image/png;base64,{data}">'
                f"<figcaption>{html.escape(fig.caption)}</figcaption></figure>"
            )
        if s.code is not None:
            parts.append(f"<pre><code>{html.escape(s.code)}</code></pre>")
        parts.append("</section>")
    parts.append("</body></html>\n")
    path.write_text("\n".join(parts), encoding="utf-8")


def _md_cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def _md_table(t: Table) -> str:
    lines = []
    if t.caption:
        lines += [f"*{t.caption}*", ""]
    lines.append("| " + " | ".join(_md_cell(h) for h in t.header) + " |")
    lines.append("|" + "|".join([":---"] + ["---:"] * (len(t.header) - 1)) + "|")
    lines += ["| " + " | ".join(_md_cell(c) for c in row) + " |" for row in t.rows]
    return "\n".join(lines)


def write_markdown(
    path: Path, figure_dir: Path, title: str, meta: str, sections: list[Section]
) -> None:
    """Markdown next to a folder of PNG files (``figure_dir``, relative links)."""
    figure_dir.mkdir(parents=True, exist_ok=True)
    for pattern in ("*.png", "*.svg"):
        for old in figure_dir.glob(pattern):
            old.unlink()
    out = [f"# {title}", "", meta, ""]
    for s in sections:
        out += [f"## {s.title}", ""]
        for w in s.warnings:
            out += [f"> **Warning:** {w}", ""]
        for p in s.paragraphs:
            out += [p, ""]
        for t in s.tables:
            out += [_md_table(t), ""]
        for fig in s.figures:
            (figure_dir / f"{fig.name}.png").write_bytes(fig.png)
            if fig.svg:  # vectors beside the PNG, for a paper
                (figure_dir / f"{fig.name}.svg").write_bytes(fig.svg)
            rel = f"{figure_dir.name}/{fig.name}.png"
            out += [f"![{fig.name}]({rel})", "", f"*{fig.caption}* ([SVG]({rel[:-4]}.svg))", ""]
        if s.code is not None:
            out += ["```toml", s.code.rstrip("\n"), "```", ""]
    path.write_text("\n".join(out), encoding="utf-8")
