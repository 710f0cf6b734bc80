"""One closed loop, specialised per pair of plug-in step functions.

The loop body is written once, as ordinary Python, in :mod:`tetherlift.loop.template`.
Every box in it is one function ``step(params, state, signals) -> status``: fixed
``params``, its own mutable ``state``, the ``signals`` it reads and writes as a named tuple
of :mod:`tetherlift.contracts` (:class:`~tetherlift.contracts.PlannerSignals`, ...), and a
:class:`~tetherlift.contracts.LoopStatus` as an int (0: carry on). Each step of ``dt``:

1. the sensors measure the true state (:func:`~tetherlift.sim.sensors.observe`) and the
   team's state estimator turns their readings into the observation
   (:func:`~tetherlift.estimation.state_estimator.estimate_states`; ideal sensors write the
   observation themselves);
2. a planner phase writes the reference of the step: the scripted one
   (:func:`~tetherlift.plan.scripted.scripted_step`, a take-off or a hold) until the planner
   starts, then the planner's step (it reads the cables' tension estimates of the step
   before), on the crew's rows once the team lost UAVs (:mod:`tetherlift.loop.crew`);
3. the controller's step estimates the tensions and computes the commands, and the air's
   push is told from the cables' pull
   (:func:`~tetherlift.estimation.air_separation.separate_air`); the loss monitor looks
   (:func:`~tetherlift.estimation.loss_monitor.watch_losses`);
4. the simulator advances one step under them (:func:`~tetherlift.sim.kernel.step_kernel`);
5. every ``log_every`` steps a row of the log is written (:func:`~tetherlift.runlog.
   write_log_row`).

A box's status other than 0 ends the batch after the step (REPLAN, UAV_LOST: the stack
answers them, :meth:`~tetherlift.loop.ClosedLoop.respond`, and goes on) or at once (the
controller's CONTROL_NONFINITE, the simulator's); :mod:`tetherlift.loop.status` names each.

numba cannot cache a function that takes another function as an argument, nor a closure, and
a loop recompiled on every run would cost seconds per mission. So :func:`loop_runner` writes
a copy of the template naming the planner's and the controller's step functions (its
``FLOWN`` block) as a module in the cache directory (``$TETHERLIFT_CACHE_DIR``, default
``~/.cache/tetherlift/loops``) and imports it: numba then specialises the loop per pair of
step functions (no dispatch cost in the loop) and caches it on disk like any kernel. The
module's name carries a hash of the package's and the plug-ins' source files, so an edit to
any of them gives a new module (a stale loop is never loaded from the cache).

The same body runs as plain Python (``compiled=False``, or a step function that numba did not
compile): a copy whose ``FLOWN`` block says ``PYTHON = True``, stages still compiled, the
plug-ins' steps called from Python.
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.util
import os
import re
import sys
import tempfile
import types
from collections.abc import Callable
from pathlib import Path
from typing import NamedTuple

from numba import njit
from numba.core.registry import CPUDispatcher

import tetherlift

_runners: dict[tuple, tuple] = {}


def resolve(module: str, qualname: str, python: bool):
    """The step function ``module:qualname`` for the loop: with ``python``, a numba
    function's pure-Python ``py_func``; else a numba function compiled afresh from it (same
    options, not read from numba's cache: that cache does not notice an edit to a function
    it calls in another module, numba issue #1833; the loop around it, cached under a hash
    of all the plug-in's code, is what is read back)."""
    target = importlib.import_module(module)
    for part in qualname.split("."):
        target = getattr(target, part)
    if not isinstance(target, CPUDispatcher):
        return target
    if python:
        return target.py_func
    options = {k: v for k, v in target.targetoptions.items() if k != "nopython"}  # njit's own
    return njit(**options)(target.py_func)


def is_compiled(step) -> bool:
    """Whether ``step`` is a numba-compiled function."""
    return isinstance(step, CPUDispatcher)


def _address(step) -> tuple[str, str]:
    func = step.py_func if is_compiled(step) else step
    module, qualname = func.__module__, func.__qualname__
    if "<locals>" in qualname or module == "__main__":
        raise TypeError(
            f"step function {qualname!r} of module {module!r}: a plug-in's step must be defined "
            "at the top level of an importable module (the loop imports it by name)"
        )
    return module, qualname


# top-level packages a plug-in's code is not in: the standard library's and those the loop
# itself runs on (an upgrade of them recompiles the loop through numba's own cache checks)
NOT_PLUGIN_CODE = frozenset(
    [*sys.stdlib_module_names, "tetherlift", "numpy", "numba", "llvmlite", "scipy", "pydantic"]
)


def plugin_sources(modules: list[str]) -> list[Path]:
    """The source files of the plug-ins' modules and of every module they import, directly
    or through another (found from the modules, functions and classes in their namespaces),
    outside NOT_PLUGIN_CODE: the code a compiled plug-in step may call."""
    seen: set[str] = set()
    files = []
    stack = [sys.modules[m] for m in modules if m in sys.modules]
    while stack:
        module = stack.pop()
        if module.__name__ in seen or module.__name__.partition(".")[0] in NOT_PLUGIN_CODE:
            continue
        seen.add(module.__name__)
        path = getattr(module, "__file__", None)
        if path is not None and path.endswith(".py"):
            files.append(Path(path))
        parent = module.__name__.rpartition(".")[0]
        for value in [sys.modules.get(parent), *vars(module).values()]:  # a package's init too
            if not isinstance(value, types.ModuleType):
                value = sys.modules.get(getattr(value, "__module__", None) or "")
            if value is not None and value.__name__ not in seen:
                stack.append(value)
    return sorted(set(files))


def _source_digest(modules: list[str]) -> str:
    """A hash of the package's source files and of the plug-ins' code (plugin_sources)."""
    digest = hashlib.sha1()
    root = Path(tetherlift.__file__).parent
    for path in [*sorted(root.rglob("*.py")), *plugin_sources(modules)]:
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def cache_dir() -> Path:
    """Where generated loops and their compiled code live (``$TETHERLIFT_CACHE_DIR``,
    default ``~/.cache/tetherlift/loops``; a temporary directory if that is not writable)."""
    configured = os.environ.get("TETHERLIFT_CACHE_DIR")
    path = Path(configured) if configured else Path.home() / ".cache" / "tetherlift" / "loops"
    try:
        path.mkdir(parents=True, exist_ok=True)
        probe = path / ".write-probe"
        probe.touch()
        probe.unlink()
    except OSError:
        path = Path(tempfile.gettempdir()) / "tetherlift-loops"
        path.mkdir(parents=True, exist_ok=True)
    return path


class LoopRunner(NamedTuple):
    """The generated loop's entry points (all but ``run_steps`` and ``run_team`` None when
    it runs in Python)."""

    run_steps: Callable  # the loop on its arguments
    run_team: Callable  # one step of the team's side alone (tetherlift.loop.team)
    run_bound: Callable | None  # the loop on arguments bound by tetherlift.binding.bind
    run_part_bound: Callable | None  # one box alone (a tetherlift.loop.stack.Part), bound
    run_batch: Callable | None  # many loops of one type, bound, in parallel
    run_team_bound: Callable | None  # run_team on bound team arguments


def loop_runner(plan_step, control_step, compiled: bool) -> LoopRunner:
    """The loop flying these step functions: compiled (and cached on disk) when
    ``compiled``, else the same body in Python. Each returns the loop status
    (:class:`~tetherlift.contracts.LoopStatus`, or a simulator status)."""
    plan_module, plan_name = _address(plan_step)
    control_module, control_name = _address(control_step)
    key = (plan_module, plan_name, control_module, control_name, compiled)
    if key in _runners:
        return _runners[key]
    source = loop_source((plan_module, plan_name), (control_module, control_name), not compiled)
    digest = hashlib.sha1(source.encode())
    digest.update(_source_digest([plan_module, control_module]).encode())
    name = f"tetherlift_loop_{digest.hexdigest()[:20]}"
    path = cache_dir() / f"{name}.py"
    if not path.is_file() or path.read_text() != source:
        path.write_text(source)
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # numba's cache re-imports the module by name
    spec.loader.exec_module(module)
    if compiled:
        runner = LoopRunner(
            module.run_steps,
            module.run_team,
            module.run_bound,
            module.run_part_bound,
            module.run_batch,
            module.run_team_bound,
        )
    else:
        runner = LoopRunner(module.run_steps, module.run_team, None, None, None, None)
    _runners[key] = runner
    return runner


TEMPLATE = Path(__file__).with_name("template.py")
FLOWN = re.compile(r"^# FLOWN: .*?^# FLOWN ends\n", re.MULTILINE | re.DOTALL)


def loop_source(plan: tuple[str, str], control: tuple[str, str], python: bool) -> str:
    """The source of the loop module flying ``plan`` and ``control`` (each (module,
    qualified name)), in Python when ``python``: :mod:`tetherlift.loop.template` with its
    ``FLOWN`` block naming them."""
    flown = (
        "# FLOWN: generated from tetherlift/loop/template.py by tetherlift.loop.compiled; "
        "do not edit\n"
        f"PLAN_STEP = {plan!r}\n"
        f"CONTROL_STEP = {control!r}\n"
        f"PYTHON = {python!r}\n"
        "# FLOWN ends\n"
    )
    source, count = FLOWN.subn(lambda _: flown, TEMPLATE.read_text(), count=1)
    if count != 1:
        raise RuntimeError(f"{TEMPLATE}: no FLOWN block to name the loop's steps in")
    return source
