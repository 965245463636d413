"""Figure plumbing: deterministic PNG bytes, relative markdown links, shortfall sentences."""

from __future__ import annotations

from pathlib import Path

from bench.report.figures import Shortfall, markdown, pyplot, save


def _draw(d: Path, name: str):
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(3, 2))
    ax.plot([0, 1, 2], [1, 0, 2], "o-")
    ax.set_title("same inputs, same bytes")
    return save(fig, d, name, "a caption")


def test_same_inputs_give_the_same_png_bytes(tmp_path):
    a, b = _draw(tmp_path / "a", "f"), _draw(tmp_path / "b", "f")
    data = a.path.read_bytes()
    assert data == b.path.read_bytes()
    assert data.startswith(b"\x89PNG") and b"Software" not in data and b"matplotlib" not in data


def test_markdown_links_relative_and_shortfall_is_a_sentence(tmp_path):
    f = _draw(tmp_path / "figures", "plot")
    lines = markdown(f, tmp_path)
    assert lines[0] == "![a caption](figures/plot.png)"
    s = markdown(Shortfall("Fig. 6", "3 instances; it needs 5."), tmp_path)
    assert s[0] == "*Fig. 6*: 3 instances; it needs 5."
