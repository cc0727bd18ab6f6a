"""Reading registry YAML safely: bounded in size, strict about keys, and unable to hang or recurse.

PyYAML's SafeLoader constructs no objects, but still accepts what a registry should not: duplicate
keys (the last silently wins), non-string keys (`on:` is the boolean True in YAML 1.1), anchors that
contain themselves (every later walk recurses forever) and alias bombs (nine aliases of nine aliases
expand to 9^9 nodes once the data is copied or validated). `load_yaml_file` refuses all of these
with a ConfigError naming the file, line and column.
"""

from __future__ import annotations

import stat
from pathlib import Path
from typing import Any

import yaml
from yaml.composer import ComposerError
from yaml.constructor import ConstructorError

from ltlx.config.strict import ConfigError

MAX_FILE_BYTES = 2_000_000
"""A registry file's size limit; the largest shipped file (suites/zones.yaml) is 12 kB."""
MAX_ALIASES = 200
"""Aliases (`*name`, including merge keys `<<: *base`) per file; the shipped files use none."""
MAX_NODES = 200_000
"""YAML nodes per file with every alias expanded, which is what validation walks."""

_MERGE_TAG = "tag:yaml.org,2002:merge"


class StrictLoader(yaml.SafeLoader):
    """SafeLoader that refuses duplicate and non-string keys, recursive anchors and alias bombs."""

    def __init__(self, stream: str) -> None:
        super().__init__(stream)
        self._aliases = 0
        self._open_anchors: set[str] = set()

    def compose_node(self, parent: Any, index: Any) -> Any:
        event = self.peek_event()
        if isinstance(event, yaml.AliasEvent):
            self._aliases += 1
            if self._aliases > MAX_ALIASES:
                raise ComposerError(None, None, f"more than {MAX_ALIASES} aliases in one file", event.start_mark)
            if event.anchor in self._open_anchors:
                raise ComposerError(None, None, f"alias *{event.anchor} refers to a node that contains it", event.start_mark)
            return super().compose_node(parent, index)
        anchor = getattr(event, "anchor", None)
        if anchor is None:
            return super().compose_node(parent, index)
        self._open_anchors.add(anchor)
        try:
            return super().compose_node(parent, index)
        finally:
            self._open_anchors.discard(anchor)

    def compose_document(self) -> Any:
        node = super().compose_document()
        if node is not None:
            _check_expanded_size(node)
        return node

    def construct_mapping(self, node: Any, deep: bool = False) -> Any:
        if isinstance(node, yaml.MappingNode):
            seen: dict[Any, Any] = {}
            for key_node, _ in node.value:
                if key_node.tag == _MERGE_TAG:
                    continue
                key = self.construct_object(key_node, deep=True)
                if not isinstance(key, str):
                    raise ConstructorError(
                        None, None, f"key {key!r} is not a string (quote it: '{key}')", key_node.start_mark
                    )
                if key in seen:
                    first = seen[key]
                    raise ConstructorError(
                        None, None, f"duplicate key {key!r} (first at line {first.line + 1})", key_node.start_mark
                    )
                seen[key] = key_node.start_mark
        return super().construct_mapping(node, deep=deep)




def _check_expanded_size(root: Any) -> None:
    """Count nodes as if every alias were copied, in one pass over the distinct nodes."""
    size: dict[int, int] = {}
    stack = [(root, False)]
    while stack:
        node, children_done = stack.pop()
        if id(node) in size:
            continue
        children = _children(node)
        if children_done or not children:
            size[id(node)] = 1 + sum(size[id(c)] for c in children)
            if size[id(node)] > MAX_NODES:
                raise ComposerError(
                    None, None, f"the document expands to more than {MAX_NODES:,} nodes (aliases included)", node.start_mark
                )
        else:
            stack.append((node, True))
            stack.extend((c, False) for c in children if id(c) not in size)


def _children(node: Any) -> list[Any]:
    if isinstance(node, yaml.MappingNode):
        return [n for pair in node.value for n in pair]
    if isinstance(node, yaml.SequenceNode):
        return list(node.value)
    return []


def load_yaml_file(path: Path) -> Any:
    """The data of one registry file, or a ConfigError saying `path:line:column: what is wrong`."""
    try:
        info = path.stat()
    except FileNotFoundError:
        kind = "a dangling symbolic link" if path.is_symlink() else "missing"
        raise ConfigError(f"{path}: cannot read: {kind}") from None
    except OSError as err:
        raise ConfigError(f"{path}: cannot read: {err.strerror}") from None
    if stat.S_ISDIR(info.st_mode):
        raise ConfigError(f"{path}: is a directory, not a YAML file (rename it)")
    if not stat.S_ISREG(info.st_mode):
        raise ConfigError(f"{path}: not a regular file")
    if info.st_size > MAX_FILE_BYTES:
        raise ConfigError(f"{path}: {info.st_size:,} bytes; a registry file may have at most {MAX_FILE_BYTES:,}")
    try:
        data = path.read_bytes()
    except OSError as err:
        raise ConfigError(f"{path}: cannot read: {err.strerror}") from None
    return load_yaml_text(data, str(path))


def load_yaml_text(data: bytes | str, where: str) -> Any:
    """Parse YAML text (bytes must be UTF-8) with StrictLoader; `where` names it in errors."""
    if isinstance(data, bytes):
        try:
            text = data.decode("utf-8")
        except UnicodeDecodeError as err:
            line = data[: err.start].count(b"\n") + 1
            raise ConfigError(f"{where}:{line}: not UTF-8 text (byte {data[err.start]:#04x}); save the file as UTF-8") from None
    else:
        text = data
    if text.startswith("\ufeff"):
        text = text[1:]
    if len(text) > MAX_FILE_BYTES:
        raise ConfigError(f"{where}: {len(text):,} characters; at most {MAX_FILE_BYTES:,}")
    try:
        return yaml.load(text, Loader=StrictLoader)  # noqa: S506 - StrictLoader is a SafeLoader
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        at = f"{where}:{mark.line + 1}:{mark.column + 1}" if mark else where
        problem = getattr(err, "problem", None) or str(err).splitlines()[0]
        raise ConfigError(f"{at}: invalid YAML: {problem}") from None
    except RecursionError:  # nesting thousands of levels deep: PyYAML's parser recurses per level
        raise ConfigError(f"{where}: invalid YAML: nested too deeply") from None
