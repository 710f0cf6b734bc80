"""The information boundary: the flight stack sees observations, never the payload or cables."""

import ast
import dataclasses
from pathlib import Path

import numpy as np
import pytest

import tetherlift
from tests.conftest import PAPER_CABLES, PAPER_UAVS, paper_simulator
from tetherlift.contracts import EstimatorHealth, ObservationArrays, SensorReadings
from tetherlift.control import FlightStack, hold_reference
from tetherlift.control.stack import ControlParams, ControlState
from tetherlift.estimation.air_separation import AirParams, AirSeparation, AirState
from tetherlift.estimation.state_estimator import EstimatorParams, EstimatorState, StateEstimator
from tetherlift.loop.sensing import Sensor
from tetherlift.observation import Observation
from tetherlift.plan.gains import PlannerGains, PlannerParams
from tetherlift.plan.planner import PlannerState
from tetherlift.sim import Cables, Payload, Simulator, UavTeam

PACKAGE = Path(tetherlift.__file__).parent
FORBIDDEN_WORDS = ("payload", "cable", "length", "tension", "taut")
TEAM_SIDE = [
    "control",
    "estimation",
    "plan",
    "observation.py",
    "vehicles.py",
    "rotations.py",
    "validation.py",
    "mavlink/frames.py",
    "mavlink/px4.py",
    "mavlink/team_link.py",
    "mavlink/bridge.py",
    "mavlink/reported_observer.py",
    "mavlink/mocap.py",
    "mavlink/flight_log.py",
    "mavlink/flight_mcap.py",
    "cylinders.py",
    "scenarios/phases.py",
    # the team's side of the loop, which every runner flies
    "loop/team.py",
    "loop/stack.py",
    "loop/status.py",
    "loop/crew.py",
    "loop/bound.py",
    "loop/compiled.py",
]
# the loop's modules that hold the truth: the simulator and the sensors under the team
TRUTH_LOOP = ("tetherlift.loop.closed_loop", "tetherlift.loop.sensing", "tetherlift.loop.template")


def imported_modules(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = "." * node.level + (node.module or "")
            names.add(base)
            names.update(f"{base}.{alias.name}" for alias in node.names)
    return names


@pytest.mark.parametrize("part", TEAM_SIDE)
def test_team_side_code_never_imports_the_simulator(part):
    files = (
        sorted((PACKAGE / part).rglob("*.py")) if (PACKAGE / part).is_dir() else [PACKAGE / part]
    )
    assert files
    for path in files:
        for name in imported_modules(path):
            truth = name.startswith(("tetherlift.sim", ".sim", "..sim", *TRUTH_LOOP))
            assert not truth and name not in ("tetherlift.loop", "tetherlift.loop.ClosedLoop"), (
                f"{path.relative_to(PACKAGE)} imports {name}"
            )


@pytest.mark.parametrize(
    "kind",
    [
        Observation,
        ObservationArrays,
        SensorReadings,
        EstimatorHealth,
        StateEstimator,
        EstimatorParams,
        EstimatorState,
        AirSeparation,
        AirParams,
        AirState,
        ControlParams,
        ControlState,
        PlannerGains,
        PlannerParams,
        PlannerState,
    ],
)
def test_the_team_side_types_have_no_payload_or_cable_fields(kind):
    fields = (
        [f.name for f in dataclasses.fields(kind)]
        if dataclasses.is_dataclass(kind)
        else list(kind._fields)
    )
    # the team's own estimates, and the planner's settings and filtered copies of them (the
    # payload position the planner estimates from the tension directions is one)
    allowed = {
        "payload_est",
        "payload_offset",
        "taut_floor",
        "tension_est",
        "tension_rate_est",
        "tension_f",
        "tension_f_rate",
        "tension_filter",
        "tension_filter_s",
        "tension_sharing_sign",
    }
    for name in fields:
        if name in allowed:
            continue
        assert not any(word in name for word in FORBIDDEN_WORDS), f"{kind.__name__}.{name}"


def fly(sim: Simulator, steps: int):
    """A Python-level loop: motion capture -> flight stack -> simulator."""
    sensor, stack = Sensor(sim), FlightStack(sim.team, dt=sim.dt)
    ref = hold_reference(PAPER_UAVS)
    observations, commands = [], []
    for _ in range(steps):
        obs = sensor.observe()
        thrust, torque = stack.update(obs, ref)
        sensor.record_commands(thrust, torque)
        sim.step(thrust, torque)
        observations.append(obs)
        commands.append(np.concatenate([thrust, torque.ravel()]))
    return observations, np.array(commands)


def test_commands_are_a_function_of_the_observations_alone():
    observations, commands = fly(paper_simulator(), 300)
    replay = FlightStack(UavTeam.build(4, mass=4.0))
    ref = hold_reference(PAPER_UAVS)
    again = np.array(
        [np.concatenate([t, q.ravel()]) for t, q in (replay.update(o, ref) for o in observations)]
    )
    np.testing.assert_array_equal(again, commands)


def test_different_payloads_reach_the_stack_only_through_uav_motion():
    """Same UAV start, different payload and cables: identical first command (nothing else
    to go on), then different commands once the UAVs have moved differently."""
    longer = [length + 1.5 for length in PAPER_CABLES]
    obs_a, cmd_a = fly(paper_simulator(), 200)
    obs_b, cmd_b = fly(paper_simulator(payload_kg=2.0, cables_m=longer), 200)
    np.testing.assert_array_equal(obs_a[0].uav_pos, obs_b[0].uav_pos)
    np.testing.assert_array_equal(cmd_a[0], cmd_b[0])
    assert np.abs(cmd_a[-1] - cmd_b[-1]).max() > 1.0


def test_the_stack_refuses_the_true_state():
    sim = paper_simulator()
    stack = FlightStack(sim.team)
    ref = hold_reference(PAPER_UAVS)
    with pytest.raises(TypeError, match="Observation"):
        stack.update(sim.state, ref)
    with pytest.raises(TypeError, match="Observation"):
        stack.update(Sensor(sim).obs, ref)
    with pytest.raises(TypeError, match="Observation"):
        stack.update(sim, ref)


def two_payloads() -> list[Simulator]:
    """The paper's team at its start with two payloads and two sets of cables."""
    return [
        Simulator(
            UavTeam.build(4, mass=4.0),
            Payload(payload_kg),
            Cables.build(cables),
            uav_positions=PAPER_UAVS,
            payload_position=None,
        )
        for payload_kg, cables in ((6.0, PAPER_CABLES), (2.0, [c + 0.5 for c in PAPER_CABLES]))
    ]


def test_the_planner_sees_different_payloads_only_through_the_estimates():
    """Same UAV start, different payload and cables: the same first desired motion."""
    from tetherlift.loop import ClosedLoop

    refs = []
    for sim in two_payloads():
        loop = ClosedLoop(sim, planner=PlannerGains(), target=(12.0, 70.0, 7.0))
        log = loop.run(0.001, log_every=1)
        refs.append((log.ref_pos[0].copy(), loop.planner.state.acc.copy()))
    np.testing.assert_array_equal(refs[0][0], refs[1][0])
    np.testing.assert_array_equal(refs[0][1], refs[1][1])


def test_the_plug_ins_are_built_from_what_the_team_knows_whatever_the_payload():
    """The contexts a planner and a controller are built from hold the UAVs' own airframes
    and start, the same for any payload or cables (a context carrying the airframe's mass
    plus a share of the payload's would fly the same team differently)."""
    from tetherlift.loop import ClosedLoop
    from tetherlift.plan.scripted import HoldPlanner

    built = []

    def planner(context):
        built.append(context)
        return HoldPlanner()

    def controller(context):
        built.append(context)
        return FlightStack.from_context(context, None)

    for sim in two_payloads():
        ClosedLoop(sim, planner=planner, controller=controller, target=(12.0, 70.0, 7.0))
    assert len(built) == 4
    for first, second in (built[0:3:2], built[1:4:2]):
        assert type(first) is type(second)
        for field in dataclasses.fields(first):
            a, b = getattr(first, field.name), getattr(second, field.name)
            if isinstance(a, UavTeam):
                for part in dataclasses.fields(UavTeam):
                    np.testing.assert_array_equal(getattr(a, part.name), getattr(b, part.name))
                np.testing.assert_array_equal(a.mass, np.full(4, 4.0))  # the airframe alone
            else:
                np.testing.assert_array_equal(a, b)
