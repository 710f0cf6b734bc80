"""Importing a plug-in class that a scenario names by ``module:Class``: code, run only when
the user allows it.

Allowed inside :func:`allow_code` (what ``validate_scenario(..., allow_code=True)`` opens) or
with ``TETHERLIFT_ALLOW_CODE=1`` (what ``--allow-code`` sets, so that a campaign's and a
sweep's workers inherit it). The module is looked for beside the scenario file and on the
import path, never in the current directory (which ``python -m`` puts first), and the
object named must be a class.
"""

from __future__ import annotations

import contextlib
import importlib
import os
import sys
from contextvars import ContextVar
from pathlib import Path

ALLOW_CODE_ENV = "TETHERLIFT_ALLOW_CODE"

_code_allowed: ContextVar[bool] = ContextVar("tetherlift_allow_code", default=False)
_code_dir: ContextVar[Path | None] = ContextVar("tetherlift_code_dir", default=None)


def code_allowed() -> bool:
    """Whether a scenario may name Python code (``module:Class``) to import: inside
    :func:`allow_code`, or with ``TETHERLIFT_ALLOW_CODE=1`` (what ``--allow-code`` sets, so
    that a campaign's workers inherit it)."""
    flag = os.environ.get(ALLOW_CODE_ENV, "").strip().lower()
    return _code_allowed.get() or flag in ("1", "true", "yes")


@contextlib.contextmanager
def allow_code(allowed: bool = True, folder: Path | None = None):
    """Within the block, scenarios validated may (``allowed``) import the ``module:Class``
    they name, searching ``folder`` (a scenario file's own) besides the import path."""
    tokens = _code_allowed.set(_code_allowed.get() or allowed), _code_dir.set(folder)
    try:
        yield
    finally:
        _code_allowed.reset(tokens[0])
        _code_dir.reset(tokens[1])


def _import_path() -> list[str]:
    """The import path a plug-in is found on: ``sys.path`` without the current directory
    (which ``python -m`` puts first), with the scenario file's folder first when known."""
    cwd = os.getcwd()
    given = os.environ.get("PYTHONPATH", "").split(os.pathsep)
    explicit = {os.path.abspath(p) for p in given if p}  # PYTHONPATH=. is a choice
    path = [p for p in sys.path if (p and os.path.abspath(p) != cwd) or p in explicit]
    folder = _code_dir.get()
    return path if folder is None else [str(folder), *path]


def load_plugin(address: str):
    """The class at ``"package.module:ClassName"``, when code is allowed (see
    :func:`code_allowed`); a ValueError saying why not otherwise."""
    if not code_allowed():
        raise ValueError(
            f"{address!r} names Python code to import, and a scenario runs code only when "
            f"you allow it: add --allow-code (or set {ALLOW_CODE_ENV}=1; from Python, "
            "validate_scenario(..., allow_code=True)), or install it as a registered kind"
        )
    module_name, _, qualname = address.partition(":")
    saved = sys.path[:]
    sys.path[:] = _import_path()
    try:
        target = importlib.import_module(module_name)
        for part in qualname.split("."):
            target = getattr(target, part)
    except (ImportError, AttributeError) as err:
        raise ValueError(f"cannot load {address!r}: {err}") from None
    finally:
        sys.path[:] = saved
    if not isinstance(target, type):
        raise ValueError(
            f"{address!r} is a {type(target).__name__}, not a class: a plug-in is a class "
            "called as ClassName(context, **fields)"
        )
    return target
