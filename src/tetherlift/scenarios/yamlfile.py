"""Reading a YAML file someone wrote: every way it can be wrong is one clear message.

:func:`read_yaml` decodes the bytes as UTF-8 (a latin-1, UTF-16 or binary file is named as
such, with the offending byte), refuses duplicate keys (YAML keeps the last one silently),
bounds what anchors and aliases expand to (an "alias bomb" of a few lines expands to
billions of values) and how deep the nesting goes, and reports a syntax error with its line.
No YAML tag runs code: the loader is PyYAML's safe one.
"""

from __future__ import annotations

from pathlib import Path

import yaml

from tetherlift.errors import ConfigError

MAX_VALUES = 100_000  # values a document may expand to, aliases included
MAX_DEPTH = 64  # nesting of mappings and lists


class _Loader(yaml.SafeLoader):
    """The safe loader, refusing duplicate keys."""

    def construct_mapping(self, node, deep=False):
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            if key in seen:
                line = key_node.start_mark.line + 1
                raise ConfigError(f"line {line}: duplicate key {key!r}")
            seen.add(key)
        return super().construct_mapping(node, deep)


def _measure(node, sizes: dict, depth: int) -> int:
    """Values under ``node`` counting every alias at its full size (memoised per node)."""
    if depth > MAX_DEPTH:
        raise ConfigError(f"nested more than {MAX_DEPTH} levels deep")
    key = id(node)
    if key in sizes:
        return sizes[key]
    total = 1
    if isinstance(node, yaml.SequenceNode):
        total += sum(_measure(child, sizes, depth + 1) for child in node.value)
    elif isinstance(node, yaml.MappingNode):
        for k, v in node.value:
            total += _measure(k, sizes, depth + 1) + _measure(v, sizes, depth + 1)
    if total > MAX_VALUES:
        raise ConfigError(f"expands to more than {MAX_VALUES:,} values (anchors and aliases)")
    sizes[key] = total
    return total


def read_yaml(path: Path):
    """The document in ``path``; a ConfigError (prefixed with the file's name) otherwise."""
    name = path.name
    try:
        raw = path.read_bytes()
    except OSError as err:
        raise ConfigError(f"{name}: cannot read: {err.strerror}") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as err:
        byte = raw[err.start]
        raise ConfigError(
            f"{name}: not UTF-8 text (byte 0x{byte:02x} at offset {err.start}; save it as UTF-8)"
        ) from None
    if "\x00" in text:
        raise ConfigError(f"{name}: not a text file (it contains NUL bytes)")
    loader = _Loader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        _measure(node, {}, 0)
        return loader.construct_document(node)
    except ConfigError as err:
        raise ConfigError(f"{name}: {err}") from None
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f" line {mark.line + 1}" if mark is not None else ""
        problem = getattr(err, "problem", None) or type(err).__name__
        raise ConfigError(f"{name}:{where}: not valid YAML ({problem})") from None
    except RecursionError:
        raise ConfigError(f"{name}: nested too deeply to read") from None
    finally:
        loader.dispose()
