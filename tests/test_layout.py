"""The package's layout: no import cycle, no code run from a string."""

import ast
from pathlib import Path

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components

import tetherlift
from tetherlift.loop.stack import stack_table

ROOT = Path(tetherlift.__file__).parent


def modules() -> dict[str, Path]:
    """Every module of the package by its dotted name."""
    found = {}
    for path in sorted(ROOT.rglob("*.py")):
        parts = path.relative_to(ROOT.parent).with_suffix("").parts
        found[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return found


def imported(tree: ast.AST, known: dict[str, Path]) -> set[str]:
    """The package's modules a module imports anywhere, in a function too (an import there
    hides a cycle from Python, not from the layering)."""
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            for alias in node.names:
                sub = f"{node.module}.{alias.name}"
                names.add(sub if sub in known else node.module)
        elif isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
    return {name for name in names if name in known}


def import_cycles(known: dict[str, Path]) -> list[list[str]]:
    """The groups of modules that import each other, directly or through others."""
    order = list(known)
    rows, cols = [], []
    for k, name in enumerate(order):
        for other in imported(ast.parse(known[name].read_text()), known) - {name}:
            rows.append(k)
            cols.append(order.index(other))
    graph = csr_matrix((np.ones(len(rows)), (rows, cols)), shape=(len(order), len(order)))
    _, labels = connected_components(graph, directed=True, connection="strong")
    groups = [[order[k] for k in np.flatnonzero(labels == g)] for g in np.unique(labels)]
    return [group for group in groups if len(group) > 1]


def test_no_module_imports_one_that_imports_it_back():
    assert import_cycles(modules()) == []


def test_the_cycle_check_sees_a_cycle_hidden_in_a_function(tmp_path):
    (tmp_path / "a.py").write_text("import tetherlift.b\n")
    (tmp_path / "b.py").write_text("def f():\n    from tetherlift import a\n")
    (tmp_path / "c.py").write_text("import tetherlift.a\n")
    known = {f"tetherlift.{m}": tmp_path / f"{m}.py" for m in "abc"}
    assert import_cycles(known) == [["tetherlift.a", "tetherlift.b"]]


def test_no_source_is_run_from_a_string():
    for name, path in modules().items():
        calls = [
            node.func.id
            for node in ast.walk(ast.parse(path.read_text()))
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
        ]
        assert "exec" not in calls and "eval" not in calls, name


def test_the_truth_side_and_the_team_import_nothing_of_each_other():
    known = modules()
    team = ("tetherlift.plan", "tetherlift.control", "tetherlift.estimation")
    for name, path in known.items():
        used = imported(ast.parse(path.read_text()), known)
        if name.startswith("tetherlift.sim"):  # the truth runs no team code
            assert not {u for u in used if u.startswith((*team, "tetherlift.loop"))}, name
        if name.startswith(team):  # the team reads no truth
            assert not {u for u in used if u.startswith("tetherlift.sim")}, name


def test_the_layout_page_shows_the_stack_as_declared():
    page = (Path(__file__).parents[1] / "docs" / "layout.md").read_text()
    assert stack_table() in page
