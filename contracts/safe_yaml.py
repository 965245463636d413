"""The one YAML reader for user-given files (scenario specs, benchmark suites).

:func:`read_yaml_file` reads a file with hard limits, so that a hostile file ends in one
:class:`~contracts.errors.VigilError` line within a fraction of a second:

* it must be a regular file of at most :data:`MAX_YAML_BYTES` bytes (read no further);
* UTF-8 text;
* at most :data:`MAX_YAML_ALIASES` alias uses (``*name``) and nesting of at most
  :data:`MAX_YAML_DEPTH` collections, both counted while the node graph is composed
  (:class:`LimitedLoader`, a :class:`yaml.SafeLoader`);
* at most :data:`MAX_YAML_NODES` nodes once every alias is expanded, counted on the
  composed graph before any Python object is built. PyYAML itself shares one object per
  anchor, but everything downstream (merging ``extends``, pydantic validation, error
  messages) walks the expanded tree: a 549-byte "billion laughs" file of nine nested
  aliases expands to 10⁹ nodes. A recursive alias (an anchor used inside itself) is
  refused too.

The registered specs and suites need a few hundred nodes and a handful of aliases.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path
from typing import Any

import yaml
from yaml.events import AliasEvent
from yaml.nodes import MappingNode, Node, SequenceNode

from contracts.errors import VigilError

#: largest YAML file read, bytes (the registered specs are under 5 kB)
MAX_YAML_BYTES = 512 * 1024
#: most nodes (scalars, sequences, mappings) of a document with every alias expanded
MAX_YAML_NODES = 100_000
#: most alias uses (``*name``) in one document
MAX_YAML_ALIASES = 1_000
#: deepest nesting of collections
MAX_YAML_DEPTH = 64


class YamlLimitError(yaml.YAMLError):
    """A document exceeds one of the limits; ``line`` is 1-based (0 when unknown)."""

    def __init__(self, problem: str, line: int = 0):
        super().__init__(problem)
        self.problem = problem
        self.line = line


class LimitedLoader(yaml.SafeLoader):
    """A :class:`yaml.SafeLoader` that counts alias uses and nesting while composing."""

    def __init__(self, stream: str) -> None:
        super().__init__(stream)
        self._aliases = 0
        self._depth = 0

    def compose_node(self, parent: Node | None, index: Any) -> Node | None:
        """Compose one node (PyYAML's method) after counting an alias or one level."""
        if self.check_event(AliasEvent):
            self._aliases += 1
            if self._aliases > MAX_YAML_ALIASES:
                mark = self.peek_event().start_mark
                raise YamlLimitError(
                    f"more than {MAX_YAML_ALIASES} alias uses (*name)", mark.line + 1
                )
            return super().compose_node(parent, index)
        self._depth += 1
        try:
            if self._depth > MAX_YAML_DEPTH:
                mark = self.peek_event().start_mark
                raise YamlLimitError(
                    f"nested more than {MAX_YAML_DEPTH} levels deep", mark.line + 1
                )
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1


def expanded_size(root: Node) -> int:
    """Number of nodes of the tree ``root`` stands for, with every alias expanded.

    Memoised per node, so a shared anchor is walked once: linear in the composed graph,
    whatever the expanded size. Counting stops (and the result exceeds
    :data:`MAX_YAML_NODES`) as soon as the limit is passed.

    Raises:
        YamlLimitError: for a recursive alias (a node that contains itself).
    """
    size: dict[int, int] = {}
    on_path: set[int] = set()
    stack: list[tuple[Node, bool]] = [(root, False)]
    while stack:
        node, children_done = stack.pop()
        key = id(node)
        if children_done:
            on_path.discard(key)
            size[key] = min(MAX_YAML_NODES + 1, 1 + sum(size[id(c)] for c in _children(node)))
            continue
        if key in size:
            continue
        if key in on_path:
            raise YamlLimitError(
                "recursive alias (an anchor used inside itself)", node.start_mark.line + 1
            )
        on_path.add(key)
        stack.append((node, True))
        stack.extend((c, False) for c in _children(node) if id(c) not in size)
    return size[id(root)]


def _children(node: Node) -> list[Node]:
    if isinstance(node, SequenceNode):
        return list(node.value)
    if isinstance(node, MappingNode):
        return [n for pair in node.value for n in pair]
    return []


def load_yaml_text(text: str) -> Any:
    """Parse one YAML document under the limits (None for an empty document).

    Raises:
        YamlLimitError: a limit is exceeded.
        yaml.YAMLError: not valid YAML.
    """
    loader = LimitedLoader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        if expanded_size(node) > MAX_YAML_NODES:
            raise YamlLimitError(
                f"more than {MAX_YAML_NODES} nodes once aliases are expanded (an alias bomb?)"
            )
        return loader.construct_document(node)
    finally:
        loader.dispose()


def read_text_file(path: Path, what: str = "file", max_bytes: int = MAX_YAML_BYTES) -> str:
    """The UTF-8 text of the regular file ``path``, read no further than ``max_bytes``.

    Raises:
        VigilError: missing, not a regular file (a directory, a FIFO, a device), larger
            than ``max_bytes``, unreadable or not UTF-8; ``what`` names the kind of file.
    """
    try:
        st = os.stat(path)
        if stat.S_ISDIR(st.st_mode):
            raise VigilError(f"is a directory, not a {what}", file=path)
        if not stat.S_ISREG(st.st_mode):
            raise VigilError(f"not a regular file (a {what} must be one)", file=path)
        if st.st_size > max_bytes:
            raise VigilError(
                f"{st.st_size} bytes; a {what} may have at most {max_bytes}", file=path
            )
        with open(path, "rb") as fh:
            data = fh.read(max_bytes + 1)
    except FileNotFoundError:
        raise VigilError("file not found", file=path) from None
    except (OSError, ValueError) as exc:  # ValueError: a NUL byte in the path
        reason = getattr(exc, "strerror", None) or str(exc)
        raise VigilError(f"cannot read file: {reason}", file=path) from None
    if len(data) > max_bytes:  # grew since stat
        raise VigilError(f"more than {max_bytes} bytes; a {what} may have at most that", file=path)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise VigilError(
            f"not UTF-8 text (byte 0x{exc.object[exc.start]:02x} at offset {exc.start})",
            file=path,
        ) from None


def read_yaml_file(path: Path, what: str = "file") -> Any:
    """Read and parse the YAML file ``path`` under every limit of this module.

    Returns:
        the document (any YAML value; None when empty).

    Raises:
        VigilError: one line naming the file, the line when known, and the problem.
    """
    text = read_text_file(path, what)
    try:
        return load_yaml_text(text)
    except YamlLimitError as exc:
        where = f"line {exc.line}" if exc.line else None
        raise VigilError(f"invalid YAML: {exc.problem}", file=path, field=where) from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}" if mark is not None else None
        problem = getattr(exc, "problem", None) or "not valid YAML"
        raise VigilError(f"invalid YAML: {problem}", file=path, field=where) from None
    except RecursionError:  # defensive: the depth limit stops nesting long before this
        raise VigilError("invalid YAML: nested too deeply", file=path) from None
    except ValueError as exc:  # e.g. an integer of more digits than Python converts
        raise VigilError(f"invalid YAML: {str(exc)[:80]}", file=path) from None
