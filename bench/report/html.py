"""``report.html`` from the report's markdown, rendered by markdown-it-py (CommonMark + tables).

Raw HTML in the markdown is not passed through (``html: False``): suite descriptions and
failure messages are shown as text. Images stay relative links to the PNGs beside the
report (``figures/…``), so the HTML opens from disk with no server.
"""

from __future__ import annotations

STYLE = (
    "body{font-family:sans-serif;max-width:1250px;margin:2em auto;padding:0 1em;color:#222}"
    "table{border-collapse:collapse;font-size:13px;margin:1em 0}"
    "td,th{border:1px solid #ccc;padding:3px 7px;text-align:right}"
    "th{background:#f0f0f0}img{max-width:100%;display:block;margin:0.5em 0}"
    "h2{border-bottom:1px solid #ddd;margin-top:2em}em{color:#555}"
)


def to_html(markdown: str, title: str = "vigil report") -> str:
    """A complete HTML page of ``markdown``."""
    import html

    from markdown_it import MarkdownIt

    body = MarkdownIt("commonmark", {"html": False}).enable("table").render(markdown)
    return (
        "<!doctype html>\n<html lang='en'><head><meta charset='utf-8'>"
        f"<title>{html.escape(title)}</title><style>{STYLE}</style></head>\n<body>\n"
        f"{body}</body></html>\n"
    )
