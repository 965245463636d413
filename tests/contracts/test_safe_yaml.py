"""The one YAML reader for user files: size, alias, node and depth limits (issue 13.3)."""

from __future__ import annotations

import os
import time
from pathlib import Path

import pytest
import yaml

from contracts import safe_yaml
from contracts.errors import VigilError
from contracts.safe_yaml import (
    MAX_YAML_ALIASES,
    MAX_YAML_BYTES,
    MAX_YAML_DEPTH,
    MAX_YAML_NODES,
    LimitedLoader,
    expanded_size,
    load_yaml_text,
    read_yaml_file,
)


def laughs(levels: int, width: int = 9) -> str:
    """A "billion laughs" document: level 0 is ``width`` strings, every further level
    ``width`` aliases of the one below; expands to ``width**levels`` strings at the top."""
    lines = ["a0: &a0 [" + ", ".join(['"lol"'] * width) + "]"]
    for i in range(1, levels):
        lines.append(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * width) + "]")
    return "\n".join(lines) + "\n"


def compose(text: str) -> yaml.Node:
    loader = LimitedLoader(text)
    try:
        return loader.get_single_node()
    finally:
        loader.dispose()


def test_expanded_size_is_closed_form() -> None:
    # level i (a sequence) expands to S_i = 1 + 9 S_{i-1}, S_0 = 1 + 9 scalars = 10;
    # the root mapping adds 1 and one key scalar per level
    for levels in (1, 2, 3, 4):
        s = [10]
        for _ in range(1, levels):
            s.append(1 + 9 * s[-1])
        assert expanded_size(compose(laughs(levels))) == 1 + levels + sum(s)


def test_billion_laughs_is_refused_quickly(tmp_path: Path) -> None:
    p = tmp_path / "bomb.yaml"
    p.write_text(laughs(9))
    assert p.stat().st_size < 600
    t0 = time.process_time()
    with pytest.raises(VigilError, match=f"more than {MAX_YAML_NODES} nodes once aliases"):
        read_yaml_file(p)
    assert time.process_time() - t0 < 1.0


def test_a_document_just_under_the_node_limit_loads() -> None:
    # 5 levels: 1 + 5 + (10 + 91 + 820 + 7381 + 66430) = 74,738 nodes, under 100,000
    data = load_yaml_text(laughs(5))
    assert len(data["a4"]) == 9 and data["a4"][0][0][0][0] == ["lol"] * 9


def test_alias_uses_are_capped() -> None:
    text = "a: &a 1\nb: [" + ", ".join(["*a"] * (MAX_YAML_ALIASES + 1)) + "]\n"
    with pytest.raises(safe_yaml.YamlLimitError, match=f"more than {MAX_YAML_ALIASES} alias"):
        load_yaml_text(text)
    ok = "a: &a 1\nb: [" + ", ".join(["*a"] * MAX_YAML_ALIASES) + "]\n"
    assert len(load_yaml_text(ok)["b"]) == MAX_YAML_ALIASES


def test_depth_is_capped_with_the_line() -> None:
    deep = "[" * (MAX_YAML_DEPTH + 1) + "]" * (MAX_YAML_DEPTH + 1)
    with pytest.raises(safe_yaml.YamlLimitError, match="nested more than 64") as info:
        load_yaml_text(deep)
    assert info.value.line == 1
    assert load_yaml_text("[" * (MAX_YAML_DEPTH - 1) + "]" * (MAX_YAML_DEPTH - 1)) is not None


def test_recursive_alias_is_refused() -> None:
    with pytest.raises(safe_yaml.YamlLimitError, match="recursive alias"):
        load_yaml_text("a: &a [1, *a]\n")


def test_merge_keys_still_work() -> None:
    assert load_yaml_text("base: &b {x: 1}\nc: {<<: *b, y: 2}\n")["c"] == {"x": 1, "y": 2}


def test_size_limit_reads_no_further(tmp_path: Path) -> None:
    p = tmp_path / "big.yaml"
    p.write_bytes(b"a: " + b"x" * MAX_YAML_BYTES + b"\n")
    with pytest.raises(VigilError, match=f"may have at most {MAX_YAML_BYTES}"):
        read_yaml_file(p, what="spec file")


def test_special_files_are_refused(tmp_path: Path) -> None:
    fifo = tmp_path / "fifo.yaml"
    os.mkfifo(fifo)  # opening it would block until a writer comes
    with pytest.raises(VigilError, match="not a regular file"):
        read_yaml_file(fifo, what="suite file")
    with pytest.raises(VigilError, match="is a directory, not a suite file"):
        read_yaml_file(tmp_path, what="suite file")
    with pytest.raises(VigilError, match="file not found"):
        read_yaml_file(tmp_path / "missing.yaml")


@pytest.mark.parametrize(
    ("text", "problem"),
    [
        ("a: " + "1" * 5000 + "\n", "invalid YAML: Exceeds the limit"),  # int() refuses it
        (b"a: \xff\n", "not UTF-8 text (byte 0xff at offset 3)"),
        ("a: [1, 2\n", "invalid YAML"),
        ("--- 1\n--- 2\n", "invalid YAML"),
    ],
)
def test_bad_documents_are_one_error(tmp_path: Path, text: str | bytes, problem: str) -> None:
    p = tmp_path / "bad.yaml"
    p.write_bytes(text if isinstance(text, bytes) else text.encode())
    with pytest.raises(VigilError) as info:
        read_yaml_file(p)
    assert problem in info.value.message and "\n" not in info.value.message
