"""report.html: markdown-it-py rendering (tables, images), raw HTML not passed through."""

from __future__ import annotations

from bench.report.html import to_html


def test_tables_images_and_escaped_html():
    md = (
        "# t\n\n| a | b |\n|---|---|\n| 1 | x \\| y |\n\n"
        "![cap](figures/p.png)\n\n<script>x</script>\n"
    )
    page = to_html(md, "t")
    assert page.startswith("<!doctype html>")
    assert "<td>x | y</td>" in page and '<img src="figures/p.png" alt="cap"' in page
    assert "<script>" not in page and "&lt;script&gt;" in page
