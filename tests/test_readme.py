"""The README's and the docs' snippets work as written: every Python block runs, in order, in
one namespace per page (as a reader pastes them into one session); every ``tetherlift``
command line of a shell block parses with the real command-line parser; every YAML block is
what it says: a scenario, a fragment of one, or a campaign, each validated; the README is a
front page; the results pages name the command and the commit that wrote them."""

import re
import shlex
import subprocess
from pathlib import Path

import pytest
import yaml

from tetherlift.cli.main import _parser
from tetherlift.scenarios.config import Scenario, load_scenario, validate_scenario
from tetherlift.scenarios.yamlfile import read_yaml
from tetherlift.studies.campaign import load_campaign

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
DOCS = ROOT / "docs"
PAGES = [README, *sorted(DOCS.rglob("*.md"))]
BLOCK = re.compile(r"^```(\w+)\n(.*?)^```", re.S | re.M)
MAX_README_LINES = 250


def _blocks(language: str, pages=PAGES) -> list[tuple[Path, str]]:
    return [
        (page, body)
        for page in pages
        for lang, body in BLOCK.findall(page.read_text())
        if lang == language
    ]


def test_the_readme_is_a_front_page_with_snippets_of_each_kind():
    assert len(README.read_text().splitlines()) < MAX_README_LINES
    for language in ("python", "bash", "yaml"):
        assert _blocks(language, [README]), language
    assert len(_blocks("python")) >= 5


def _nav_pages() -> list[Path]:
    """The documentation's pages in the order of the site's navigation."""
    nav = yaml.safe_load((ROOT / "mkdocs.yml").read_text())["nav"]
    found: list[Path] = []

    def walk(node):
        if isinstance(node, str):
            found.append(DOCS / node)
        elif isinstance(node, list):
            for item in node:
                walk(item)
        elif isinstance(node, dict):
            for item in node.values():
                walk(item)

    walk(nav)
    return found


def test_every_page_is_in_the_navigation():
    assert set(_nav_pages()) == set(DOCS.rglob("*.md"))


@pytest.mark.parametrize("pages", [[README], _nav_pages()], ids=["README", "docs"])
def test_python_snippets_run_in_order(pages, tmp_path, monkeypatch):
    """The README's alone; the docs' in the order of their navigation, in one namespace (a
    reader following the guide)."""
    monkeypatch.chdir(tmp_path)
    namespace: dict = {"__name__": "readme"}
    for k, (page, block) in enumerate(_blocks("python", pages)):
        try:
            exec(compile(block, f"{page.name} python block {k + 1}", "exec"), namespace)
        except Exception as err:
            pytest.fail(f"{page.name} python block {k + 1} fails: {type(err).__name__}: {err}")


def _command_lines() -> list[str]:
    lines = []
    for _, block in _blocks("bash"):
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
            pytest.fail(f"command does not parse: {line}")


def test_yaml_snippets_are_valid_scenarios_fragments_or_campaigns(tmp_path):
    base = load_scenario("paper-sim-4uav").model_dump(mode="json")
    blocks = _blocks("yaml")
    assert len(blocks) >= 3
    for k, (page, block) in enumerate(blocks):
        path = tmp_path / f"block{k + 1}.yaml"
        path.write_text(block)
        data = read_yaml(path)
        where = f"{page.name} yaml block"
        if {"seed", "missions"} & set(data):
            load_campaign(path)
        elif {"name", "duration", "uavs"} <= set(data):
            validate_scenario(data, where)
        else:  # a fragment: one or more sections of a scenario, over a built-in
            assert set(data) <= set(Scenario.model_fields), f"{where}: {sorted(data)}"
            validate_scenario({**base, **data}, where, allow_code=True, folder=ROOT / "examples")


def test_the_results_pages_name_their_command_and_a_commit_of_this_history():
    pages = sorted((DOCS / "results").glob("*.md"))
    assert {p.stem for p in pages} >= {"index"}
    for page in pages:
        if page.stem == "index":
            continue
        text = page.read_text()
        found = re.search(r"Written by `make results` on \S+, at commit `([0-9a-f]{7,})", text)
        assert found, f"{page.name}: says nothing of what wrote it"
        commit = found[1]
        known = subprocess.run(["git", "cat-file", "-e", f"{commit}^{{commit}}"], cwd=ROOT)
        assert known.returncode == 0, f"{page.name}: commit {commit} is not in this history"
        for line in re.findall(r"^    (tetherlift .+)$", text, re.M):
            _parser().parse_args(shlex.split(line)[1:])
