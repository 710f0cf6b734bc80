"""Reading a YAML file someone wrote: every way it can be wrong is one clear message.

:func:`read_yaml` refuses a file over MAX_BYTES before reading it, decodes the bytes as
UTF-8 (a latin-1, UTF-16 or binary file is named as such, with the offending byte), counts
the values while parsing and stops at MAX_VALUES (a long list is refused in a fraction of a
second, before any of it is built), refuses duplicate keys (YAML keeps the last one
silently), bounds what anchors and aliases expand to (an "alias bomb" of a few lines expands
to billions of values) and how deep the nesting goes, and reports a syntax error with its
line. No YAML tag runs code: the loader is PyYAML's safe one (its C parser when libyaml is
there).
"""

from __future__ import annotations

from pathlib import Path

import yaml

from tetherlift.errors import ConfigError

MAX_BYTES = 8 * 2**20  # a 4,096-UAV scenario with one airframe per UAV is about 2 MiB
MAX_VALUES = 100_000  # values a document may expand to, aliases included
MAX_DEPTH = 64  # nesting of mappings and lists
SAFE_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class _Loader(SAFE_LOADER):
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


def _count_values(text: str) -> None:
    """Refuse a document of more than MAX_VALUES values, or nested deeper than MAX_DEPTH, as
    soon as the parser has seen it (its events only: nothing is built)."""
    count = depth = 0
    for event in yaml.parse(text, Loader=SAFE_LOADER):
        if isinstance(event, yaml.CollectionStartEvent):
            depth += 1
            if depth > MAX_DEPTH:
                raise ConfigError(f"nested more than {MAX_DEPTH} levels deep")
        elif isinstance(event, yaml.CollectionEndEvent):
            depth -= 1
        elif isinstance(event, yaml.ScalarEvent | yaml.AliasEvent):
            count += 1
            if count > MAX_VALUES:
                line = event.start_mark.line + 1
                raise ConfigError(f"line {line}: more than {MAX_VALUES:,} values")


def read_yaml(path: Path):
    """The document in ``path``; a ConfigError (prefixed with the file's name) otherwise."""
    name = path.name
    try:
        size = path.stat().st_size
        if size > MAX_BYTES:
            raise ConfigError(
                f"{name}: {size / 2**20:.1f} MiB; a scenario or campaign file is at most "
                f"{MAX_BYTES / 2**20:.0f} MiB"
            )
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
        _count_values(text)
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
        if "nesting depth" in problem:  # libyaml's own limit, met while it scans ahead
            raise ConfigError(f"{name}: nested more than {MAX_DEPTH} levels deep") from None
        raise ConfigError(f"{name}:{where}: not valid YAML ({problem})") from None
    except RecursionError:
        raise ConfigError(f"{name}: nested too deeply to read") from None
    finally:
        loader.dispose()


def scenario_yaml(scenario) -> str:
    """A validated scenario (or any scenario part) as the YAML a scenario file holds: the
    fields it was given, in their order (loading the text gives the same scenario)."""
    return yaml.safe_dump(scenario.model_dump(mode="json", exclude_unset=True), sort_keys=False)
