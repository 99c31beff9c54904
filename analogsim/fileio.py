"""The guarded file layer every input file is read through: patches, machine descriptions,
realism profiles and study files.

``read_input(path, error, what)`` reads a file's bytes: a regular file only (a FIFO or a device
would block or never end), at most ``defaults.MAX_INPUT_BYTES``. ``read_yaml(data, file,
error)`` parses one YAML document into line-recording containers (``LineDict``/``LineList``:
every mapping and list remembers the line of each key and item, so every later error can point
at its line). Before anything is built, one pass over the parser's events (libyaml's parser is
a state machine, it does not recurse) refuses

* nesting deeper than ``defaults.MAX_YAML_DEPTH`` (libyaml's composer recurses and crashes the
  interpreter on a few hundred thousand levels),
* a document larger than ``defaults.MAX_YAML_NODES`` nodes or ``defaults.MAX_YAML_CHARS``
  characters of scalars once its aliases (``*name``) are expanded - every node counted,
  scalars too, so an alias bomb of scalars is refused as one of lists is,
* an alias to a node that contains it (a cyclic document).

Duplicate keys, non-text keys, bytes that are not UTF-8, binary files, bad syntax and values
PyYAML cannot build are each one ``error`` (an ``AnalogsimError`` subclass) naming the file and
the line.
"""
from __future__ import annotations

import os
import re
import stat
from pathlib import Path

import yaml

from . import defaults
from .errors import AnalogsimError, PatchError

__all__ = ["LineDict", "LineList", "cache_dir", "cache_get", "cache_put", "read_input",
           "read_yaml", "read_yaml_file", "line_at", "plain"]


class LineDict(dict):
    """A mapping read from YAML: ``line`` is where it starts, ``key_lines[key]`` each key's line."""

    line: int | None = None

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.key_lines = {}


class LineList(list):
    """A list read from YAML: ``line`` is where it starts, ``item_lines[i]`` each item's line."""

    line: int | None = None

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.item_lines = {}


def cache_dir(name) -> Path:
    """The folder ``name`` of analogsim's disk caches: under ``ANALOGSIM_CACHE``, default
    ``~/.cache/analogsim`` (not created here)."""
    root = os.environ.get("ANALOGSIM_CACHE") or os.path.join(os.path.expanduser("~"), ".cache",
                                                             "analogsim")
    return Path(root) / name


def cache_get(name, key):
    """The bytes kept under ``key`` in the cache folder ``name``, or None."""
    try:
        return (cache_dir(name) / key).read_bytes()
    except OSError:
        return None


def cache_put(name, key, data, limit):
    """Keep ``data`` (bytes) under ``key`` in the cache folder ``name``, written whole or not at
    all (several processes may race here); a folder holding ``limit`` entries is emptied first,
    so the cache stays bounded. Best effort: a cache that cannot be written is only slower."""
    folder = cache_dir(name)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        names = os.listdir(folder)
        if len(names) >= limit:
            for old in names:
                try:
                    os.unlink(folder / old)
                except OSError:
                    pass
        tmp = folder / f".{key}.{os.getpid()}.tmp"
        tmp.write_bytes(data)
        os.replace(tmp, folder / key)
    except OSError:
        pass


# =============================================================================================
# Reading a file
# =============================================================================================
def read_input(path, error=PatchError, what="file"):
    """The bytes of the input file ``path`` (``what`` names it in messages: "patch file").

    Refuses, as one ``error`` line: a missing or unreadable file, a folder, anything that is
    not a regular file (a FIFO, a device), a file larger than ``defaults.MAX_INPUT_BYTES``."""
    name = str(path)
    limit = defaults.MAX_INPUT_BYTES
    try:
        st = os.stat(path)
        if stat.S_ISDIR(st.st_mode):
            raise error(f"the {what} is a folder, not a file", file=name)
        if not stat.S_ISREG(st.st_mode):
            raise error(f"the {what} is not a regular file (a FIFO, a device or a socket); "
                        f"give a file", file=name)
        if st.st_size > limit:
            raise error(f"the {what} is {st.st_size:,} bytes, more than the "
                        f"{limit:,} an input file may have", file=name)
        with open(path, "rb") as fh:
            data = fh.read(limit + 1)
    except AnalogsimError:
        raise
    except OSError as exc:
        raise error(f"cannot read the {what}: {exc.strerror or exc}", file=name) from None
    if len(data) > limit:  # grew while we looked
        raise error(f"the {what} is more than the {limit:,} bytes an input file may have",
                    file=name)
    return data


def read_yaml_file(path, error=PatchError, what="file"):
    """``read_yaml(read_input(path))``: the parsed document of a YAML input file."""
    return read_yaml(read_input(path, error, what), file=str(path), error=error)


# =============================================================================================
# YAML with line numbers
# =============================================================================================
#: libyaml's parser where PyYAML has it (8x faster on the generated mooring patches), else
#: the pure-Python one; the constructors below are the same Python code on both
_BaseLoader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class _LineLoader(_BaseLoader):
    """SafeLoader recording lines; refuses duplicate and non-text keys; reads 1e3 as a float."""

    error_cls = PatchError
    source_name = None


# YAML 1.1 wants a dot and a signed exponent (1.0e+7); people write 1e7 and 1.0e7.
_LineLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?[0-9][0-9_]*(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"))

_MERGE_TAG = "tag:yaml.org,2002:merge"


def _key_error(loader, node, message):
    return loader.error_cls(message, file=loader.source_name, line=node.start_mark.line + 1)


def _construct_line_mapping(loader, node):
    data = LineDict()
    data.line = node.start_mark.line + 1
    yield data
    if not isinstance(node, yaml.MappingNode):
        raise _key_error(loader, node, "expected a mapping")
    own = sum(1 for key_node, _ in node.value if key_node.tag != _MERGE_TAG)
    loader.flatten_mapping(node)
    merged = len(node.value) - own
    own_lines = {}
    for i, (key_node, value_node) in enumerate(node.value):
        key = loader.construct_object(key_node, deep=False)
        line = key_node.start_mark.line + 1
        if not isinstance(key, str):
            if isinstance(key_node, yaml.ScalarNode):
                raise _key_error(loader, key_node, f"a key must be text; {key_node.value!r} "
                                 f"reads as {key!r} (write it in quotes)")
            raise _key_error(loader, key_node, "a key must be text, not a list or mapping")
        if i >= merged:
            if key in own_lines:
                raise _key_error(loader, key_node, f"duplicate key {key!r} (also at line "
                                 f"{own_lines[key]})")
            own_lines[key] = line
        data[key] = loader.construct_object(value_node, deep=False)
        data.key_lines[key] = line


def _construct_line_sequence(loader, node):
    data = LineList()
    data.line = node.start_mark.line + 1
    yield data
    if not isinstance(node, yaml.SequenceNode):
        raise _key_error(loader, node, "expected a list")
    for i, child in enumerate(node.value):
        data.append(loader.construct_object(child, deep=False))
        data.item_lines[i] = child.start_mark.line + 1


_LineLoader.add_constructor("tag:yaml.org,2002:map", _construct_line_mapping)
_LineLoader.add_constructor("tag:yaml.org,2002:seq", _construct_line_sequence)


def _decode(data, file, error):
    """YAML text from str or bytes: UTF-8, no NUL bytes (a binary file), BOM dropped."""
    if isinstance(data, (bytes, bytearray, memoryview)):
        raw = bytes(data)
        nul = raw.find(b"\x00")
        if nul >= 0:
            raise error(f"a NUL byte (offset {nul}) is not allowed: a binary file, not YAML "
                        f"text",
                        file=file, line=raw[:nul].count(b"\n") + 1)
        try:
            data = raw.decode("utf-8")
        except UnicodeDecodeError as exc:
            line = raw[:exc.start].count(b"\n") + 1
            raise error(f"not UTF-8 text (byte 0x{raw[exc.start]:02x} at offset {exc.start})",
                        file=file, line=line) from None
    if not isinstance(data, str):
        raise error(f"expected YAML text, got {type(data).__name__}", file=file)
    if "\x00" in data:
        nul = data.index("\x00")
        raise error("a NUL character is not allowed: a binary file, not YAML text", file=file,
                    line=data[:nul].count("\n") + 1)
    return data[1:] if data.startswith("\ufeff") else data


def _check_events(text, file, error):
    """One pass over the parser's events: depth, expanded size (aliases counted as what they
    stand for, every node and every scalar character), aliases to an open node."""
    max_depth, max_nodes = defaults.MAX_YAML_DEPTH, defaults.MAX_YAML_NODES
    max_chars = defaults.MAX_YAML_CHARS
    stack = []  # [nodes, chars, anchor] of each open collection: its subtree so far
    sizes = {}  # anchor -> (nodes, chars) of its finished node
    open_anchors = set()
    total = [0, 0]

    def add(nodes, chars, line, into_parent=True):
        total[0] += nodes
        total[1] += chars
        if into_parent and stack:
            stack[-1][0] += nodes
            stack[-1][1] += chars
        if total[0] > max_nodes or total[1] > max_chars:
            raise error(f"bad YAML: too large once its aliases (*name) are expanded (more "
                        f"than {max_nodes:,} nodes or {max_chars:,} characters)", file=file,
                        line=line)

    for ev in yaml.parse(text, Loader=_BaseLoader):
        line = ev.start_mark.line + 1 if ev.start_mark is not None else None
        if isinstance(ev, yaml.CollectionStartEvent):
            if len(stack) >= max_depth:
                raise error(f"bad YAML: nested more than {max_depth} levels deep", file=file,
                            line=line)
            add(1, 0, line, into_parent=False)
            stack.append([1, 0, ev.anchor])
            if ev.anchor is not None:
                open_anchors.add(ev.anchor)
        elif isinstance(ev, yaml.CollectionEndEvent):
            nodes, chars, anchor = stack.pop()
            if anchor is not None:
                sizes[anchor] = (nodes, chars)
                open_anchors.discard(anchor)
            if stack:
                stack[-1][0] += nodes
                stack[-1][1] += chars
        elif isinstance(ev, yaml.ScalarEvent):
            if ev.anchor is not None:
                sizes[ev.anchor] = (1, len(ev.value))
            add(1, len(ev.value), line)
        elif isinstance(ev, yaml.AliasEvent):
            if ev.anchor in open_anchors:
                raise error("bad YAML: an alias (*name) refers to a mapping or list that "
                            "contains it", file=file, line=line)
            nodes, chars = sizes.get(ev.anchor, (1, 0))
            add(nodes, chars, line)
        elif isinstance(ev, yaml.DocumentStartEvent):
            sizes.clear()


def read_yaml(text, file=None, error=PatchError):
    """Parse one YAML document (str or bytes) into LineDict/LineList/scalars.

    Every failure (bad syntax, binary or non-UTF-8 bytes, unknown tags, duplicate keys, too
    deep, too large once expanded, values PyYAML cannot build) raises ``error`` (a PatchError
    by default) with file and line. Returns None for an empty document.
    """
    text = _decode(text, file, error)
    loader = None
    try:
        _check_events(text, file, error)
        loader = _LineLoader(text)
        loader.error_cls = error
        loader.source_name = file
        return loader.get_single_data()
    except AnalogsimError:
        raise
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark is not None else None
        problem = exc.problem or "unreadable"
        if exc.context:
            ctx_mark = exc.context_mark
            where = f" at line {ctx_mark.line + 1}" if ctx_mark is not None else ""
            problem = f"{problem} ({exc.context}{where})"
        raise error(f"bad YAML: {problem}", file=file, line=line) from None
    except yaml.reader.ReaderError as exc:
        line = text[:exc.position].count("\n") + 1 if isinstance(exc.position, int) else None
        raise error(f"bad YAML: character {exc.character!r} is not allowed ({exc.reason})",
                    file=file, line=line) from None
    except yaml.YAMLError as exc:
        raise error(f"bad YAML: {' '.join(str(exc).split())}", file=file) from None
    except RecursionError:
        raise error("bad YAML: nested too deeply", file=file) from None
    except MemoryError:
        raise error("bad YAML: too large to read", file=file) from None
    except Exception as exc:  # noqa: BLE001 - PyYAML building a value it cannot (2001-02-30)
        raise error(f"bad YAML value: {exc}", file=file) from None
    finally:
        if loader is not None:
            loader.dispose()


def line_at(root, path):
    """Line of the deepest key/item of ``path`` that exists under ``root`` (or None)."""
    line = getattr(root, "line", None)
    node = root
    for key in path:
        if isinstance(node, dict) and key in node:
            line = getattr(node, "key_lines", {}).get(key, line)
            node = node[key]
        elif isinstance(node, list) and isinstance(key, int) and 0 <= key < len(node):
            line = getattr(node, "item_lines", {}).get(key, line)
            node = node[key]
        else:
            break
    return line


def plain(obj):
    """LineDict/LineList -> dict/list, recursively."""
    if isinstance(obj, dict):
        return {k: plain(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [plain(v) for v in obj]
    return obj
