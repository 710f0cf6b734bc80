"""One contract for every box of the loop: ``step(params, state, signals) -> status``, the
signals named, the status a LoopStatus that the loop acts on."""

import inspect

import numpy as np
import pytest

from tetherlift.contracts import STATUS_CONTROL_NONFINITE, STATUS_REPLAN, LoopStatus
from tetherlift.control.geometric import geometric_step
from tetherlift.control.stack import FlightStack, smc_step
from tetherlift.env.corrected import corrected_step
from tetherlift.errors import SimulationDiverged
from tetherlift.estimation.air_separation import separate_air
from tetherlift.estimation.loss_monitor import watch_losses
from tetherlift.estimation.state_estimator import estimate_states
from tetherlift.loop import ClosedLoop
from tetherlift.loop.stack import ANSWERED, STACK
from tetherlift.loop.status import status_message
from tetherlift.plan.decentralized import decentralized_step
from tetherlift.plan.fixed import fixed_step
from tetherlift.plan.planner import plan_step
from tetherlift.plan.scripted import HoldPlanner, hold_step, scripted_step
from tetherlift.scenarios.config import load_scenario
from tetherlift.scenarios.mission import build_simulator
from tetherlift.sim.kernel import step_kernel
from tetherlift.sim.sensors import observe

BOXES = [
    observe,
    estimate_states,
    scripted_step,
    hold_step,
    plan_step,
    fixed_step,
    decentralized_step,
    corrected_step,
    smc_step,
    geometric_step,
    separate_air,
    watch_losses,
    step_kernel,
]


@pytest.mark.parametrize("box", BOXES, ids=lambda f: f.py_func.__name__)
def test_every_box_takes_params_state_and_named_signals(box):
    parameters = list(inspect.signature(box.py_func).parameters)
    assert len(parameters) == 3
    assert parameters[-1] == "signals"


class _ReplanOnce(HoldPlanner):
    """Holds, asking for a route on its fifth step (Python step: the loop's body in Python)."""

    def __init__(self, context):
        self.state = np.zeros(1, dtype=np.int64)  # steps taken
        self.replans = []

    @staticmethod
    def step(params, state, signals):
        state[0] += 1
        return STATUS_REPLAN if state[0] == 5 else 0

    def replan(self, observation):
        self.replans.append(int(self.state[0]))


def test_a_planners_replan_status_reaches_the_host_once_after_its_step():
    sim = build_simulator(load_scenario("paper-sim-4uav"))
    loop = ClosedLoop(sim, planner=_ReplanOnce)
    loop.run(0.02)
    assert loop.planner.replans == [5]


class _FailsAtStep(FlightStack):
    """The paper's stack, whose step reports its command non-finite from the 8th call."""

    calls = 0

    @staticmethod
    def step(params, state, signals):
        _FailsAtStep.calls += 1
        if _FailsAtStep.calls >= 8:
            return STATUS_CONTROL_NONFINITE
        return smc_step(params, state, signals)


def test_a_controllers_nonfinite_status_stops_the_loop_at_that_step():
    sim = build_simulator(load_scenario("paper-sim-4uav"))
    _FailsAtStep.calls = 0
    loop = ClosedLoop(sim, controller=lambda context: _FailsAtStep.from_context(context))
    with pytest.raises(SimulationDiverged, match="control command") as caught:
        loop.run(0.05)
    assert caught.value.step == 7  # seven steps flown, the eighth refused


DECLARED = [(box.name, status) for box in STACK for status in box.statuses]


@pytest.mark.parametrize(("box", "status"), DECLARED, ids=[f"{b}-{s.name}" for b, s in DECLARED])
def test_every_declared_status_is_named_and_answered_as_the_stack_declares(box, status):
    message = status_message(int(status), 12.5)
    what, _, when = message.rpartition(" at t = ")
    assert when == "12.500 s" and not any(c.isdigit() for c in what)  # words, not codes
    assert "status" not in what and status.name not in what
    sim = build_simulator(load_scenario("paper-experiment-3uav"))
    loop = ClosedLoop(sim, planner=_ReplanOnce)
    goes_on = int(status) in ANSWERED
    assert loop.respond(int(status)) is goes_on
    assert goes_on == (status in (LoopStatus.REPLAN, LoopStatus.UAV_LOST))
    if status == LoopStatus.REPLAN:
        assert loop.planner.replans == [0]  # the planner was asked to route


def test_the_environment_answers_a_route_and_reports_a_divergence_by_name():
    pytest.importorskip("gymnasium")
    from tetherlift.env import TransportEnv

    env = TransportEnv("paper-experiment-3uav")
    env.reset(seed=0)
    asked = []
    env.planner.replan = asked.append
    assert env.route_on(STATUS_REPLAN) == 0 and len(asked) == 1  # routed, then flew on
    status = int(LoopStatus.PAYLOAD_VELOCITY_NONFINITE)
    assert env.route_on(status) == status  # a divergence is not answered: it ends the episode
    _, reward, terminated, _, info = env.conclude(status)
    assert terminated and reward == -env.contact_penalty
    assert info["diverged"].startswith("the simulator's payload velocity is not finite")


def _bare(value, path: str) -> list[str]:
    """The places in ``value`` (a box's arguments) that are neither an array, a number nor a
    named tuple (recursively): a bare tuple or list is read by position."""
    if isinstance(value, np.ndarray | bool | int | float | np.number | np.bool_):
        return []
    if hasattr(value, "_fields"):
        return [p for f in value._fields for p in _bare(getattr(value, f), f"{path}.{f}")]
    return [f"{path}: {type(value).__name__}"]


@pytest.mark.parametrize("planner", ["tension-balance", "fixed-formation", "decentralized"])
@pytest.mark.parametrize("controller", ["smc", "geometric"])
def test_every_box_argument_is_named_down_to_its_arrays(planner, controller):
    from tetherlift.runlog import make_log
    from tetherlift.scenarios.config import validate_scenario
    from tetherlift.scenarios.mission import build_loop

    data = load_scenario("rigid-beam-4uav").model_dump(mode="json", exclude_unset=True)
    data |= {"planner": {"kind": planner}, "controller": {"kind": controller}}
    loop = build_loop(validate_scenario(data | {"sensors": {"kind": "lab"}}))
    arguments = loop._arguments(10, make_log(1, loop.sim.n, len(loop.sim.obstacles)))
    assert _bare(arguments, "arguments") == []
    assert _bare((1, 2), "pair") == ["pair: tuple"]  # the check sees a positional pair
