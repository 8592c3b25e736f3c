"""A self-contained index.html: sections of text, tables and PNG figures embedded as base64."""

from __future__ import annotations

import base64
from html import escape
from pathlib import Path

STYLE = """
body{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}
table{border-collapse:collapse;margin:0.6em 0;font-size:0.85em}
td,th{border:1px solid #bbb;padding:2px 6px;text-align:right}
th{background:#eee}td:first-child{text-align:left}
img{max-width:100%;margin:0.4em 0}
.fail{color:#b00;font-weight:bold}.pass{color:#070}
"""


def embed_png(path: Path, alt: str = "", scene: str = "") -> str:
    """An <img> with the PNG inline; `scene` tags a scene's figure (data-scene)."""
    data = base64.b64encode(Path(path).read_bytes()).decode("ascii")
    tag = f' data-scene="{escape(scene)}"' if scene else ""
    return f'<img alt="{escape(alt)}"{tag} src="data:image/png;base64,{data}"/>'


def render_page(title: str, sections: list[tuple[str, list[str]]]) -> str:
    """sections: [(heading, [html fragments])]; a table of contents links them."""
    toc = "".join(
        f'<li><a href="#s{i}">{escape(h)}</a></li>' for i, (h, _) in enumerate(sections)
    )
    body = "".join(
        f'<h2 id="s{i}">{escape(h)}</h2>' + "".join(parts)
        for i, (h, parts) in enumerate(sections)
    )
    return (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{escape(title)}</title>"
            f"<style>{STYLE}</style></head><body><h1>{escape(title)}</h1><ul>{toc}</ul>"
            f"{body}</body></html>")


def paragraph(text: str) -> str:
    """One escaped html paragraph."""
    return f"<p>{escape(text)}</p>"
