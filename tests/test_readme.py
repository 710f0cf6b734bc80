"""The README's snippets work as written: every Python block runs, in order, in one
namespace (as a reader pastes them into one session); every ``tetherlift`` command line of a
shell block parses with the real command-line parser; every YAML block reads."""

import re
import shlex
from pathlib import Path

import pytest

from tetherlift.cli.main import _parser
from tetherlift.scenarios.yamlfile import read_yaml

README = Path(__file__).resolve().parents[1] / "README.md"
BLOCK = re.compile(r"^```(\w+)\n(.*?)^```", re.S | re.M)


def _blocks(language: str) -> list[str]:
    return [body for lang, body in BLOCK.findall(README.read_text()) if lang == language]


def test_the_readme_has_snippets_of_each_kind():
    assert len(_blocks("python")) >= 5 and _blocks("bash") and _blocks("yaml")


def test_python_snippets_run_in_order(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    namespace: dict = {"__name__": "readme"}
    for k, block in enumerate(_blocks("python")):
        try:
            exec(compile(block, f"README.md python block {k + 1}", "exec"), namespace)
        except Exception as err:
            pytest.fail(f"README python block {k + 1} fails: {type(err).__name__}: {err}")


def _command_lines() -> list[str]:
    lines = []
    for block in _blocks("bash"):
        joined = block.replace("\\\n", " ")
        for line in joined.splitlines():
            line = line.split("#")[0].strip()
            for part in line.split("&&"):
                part = part.strip()
                if part.startswith("tetherlift "):
                    lines.append(part)
    return lines


def test_command_lines_parse():
    lines = _command_lines()
    assert len(lines) >= 7
    parser = _parser()
    for line in lines:
        try:
            parser.parse_args(shlex.split(line)[1:])
        except SystemExit:
            pytest.fail(f"README command does not parse: {line}")


def test_yaml_snippets_read(tmp_path):
    for k, block in enumerate(_blocks("yaml")):
        path = tmp_path / f"block{k + 1}.yaml"
        path.write_text(block)
        assert isinstance(read_yaml(path), dict)
