"""Scenario files: validation errors name the field; the built-ins meet the paper's claims;
random feasible layouts the planner was not tuned for."""

import numpy as np
import pytest

from tetherlift.analysis.contacts import system_clearances
from tetherlift.analysis.metrics import compute_metrics
from tetherlift.errors import ConfigError
from tetherlift.estimation.loss_monitor import LossMonitor
from tetherlift.scenarios.config import builtin_names, load_scenario, validate_scenario
from tetherlift.scenarios.generate import random_scenario
from tetherlift.scenarios.mission import build_loop, fly
from tetherlift.scenarios.parts import IdealSensorSpec
from tetherlift.vehicles import GRAVITY_M_S2

BUILTINS = [
    "crazyflie-4uav",
    "heavy-lift-6uav",
    "paper-experiment-3uav",
    "paper-sim-4uav",
    "paper-sim-8uav",
    "rigid-beam-4uav",
    "slim-cylinder-4uav",
]


def minimal():
    return {
        "name": "t",
        "duration": 5.0,
        "uav": {"mass": 4.0},
        "uavs": [[3, 0, 5], [-1.5, 2.6, 5], [-1.5, -2.6, 5]],
        "payload": {"mass": 2.0},
        "cables": {"lengths": [5.0, 5.0, 5.0]},
        "target": [0, 10, 5],
    }


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda d: d.pop("target"), "target: give either target"),
        (lambda d: d["uav"].update(mass=-1.0), "uav.mass: Input should be greater than 0"),
        (
            lambda d: d.update(obstacles=[{"center": [0, 5], "radius": float("nan")}]),
            "obstacles[0].radius",
        ),
        (lambda d: d["cables"].update(lengths=[5.0, 5.0]), "cables.lengths: 2 cables for 3 UAVs"),
        (lambda d: d.update(colour="red"), "colour: unknown field"),
        (lambda d: d.update(uavs=[[0, 0, 5], [1, 0, 5]]), "uavs: need at least 3 UAVs"),
        (
            lambda d: d.update(sensors={"kind": "lab", "delay_steps": 3}),
            "sensors.delay_steps: a field of sensors kind: ideal, not of kind lab",
        ),
        (  # no kind: the lab's, the default
            lambda d: d.update(sensors={"velocity_noise_m_s": 0.01}),
            "sensors.velocity_noise_m_s: a field of sensors kind: ideal, not of kind lab "
            "(the default): write kind: ideal",
        ),
        (
            lambda d: d.update(sensors={"kind": "ideal", "mocap_rate_hz": 120.0}),
            "sensors.mocap_rate_hz: a field of sensors kind: lab, not of kind ideal",
        ),
        (
            lambda d: d.update(sensors={"kind": "lab", "mocap_rate_hz": 0.0}),
            "sensors.mocap_rate_hz: Input should be greater than or equal to 1",
        ),
        (
            lambda d: d.update(faults={"cable_snap": [{"cable": 1, "at_s": 1000.0}]}),
            "faults.cable_snap[0].at_s: 1000 s is not before the mission ends (duration 5 s)",
        ),
        (
            lambda d: d.update(
                faults={"uav_lost": [{"uav": 2, "at_s": 1.0}, {"uav": 2, "at_s": 2.0}]}
            ),
            "faults.uav_lost[1].uav: UAV 2 is lost already, in faults.uav_lost[0]",
        ),
        (
            lambda d: d.update(
                faults={
                    "uav_lost": [{"uav": 3, "at_s": 1.0, "mode": "cable"}],
                    "cable_snap": [{"cable": 1, "at_s": 1.0}, {"cable": 3, "at_s": 2.0}],
                }
            ),
            "faults.cable_snap[1].cable: cable 3 is released already, in faults.uav_lost[0]",
        ),
        (
            lambda d: d.update(faults={"cable_snap": [{"cable": 1, "at_s": 1.0}] * 2}),
            "faults.cable_snap[1].cable: cable 1 is released already, in faults.cable_snap[0]",
        ),
        # a name names the output folder: never a path out of results/
        (lambda d: d.update(name="../../escape"), "name: a name, not a path"),
        (lambda d: d.update(name="/abs/path"), "got '/abs/path'"),
        (lambda d: d.update(log_every=10**9), "log_every: 1000000000 steps between logged"),
        (
            lambda d: d.update(planner={"spacing_min_m": -1.0}),
            "planner.spacing_min_m: must be > 0 m, got -1.0",
        ),
        (
            lambda d: d["payload"].update(size=[1.0, 1.0, 1.0]),
            "payload.size: only a rigid payload has it (model: rigid)",
        ),
        (
            lambda d: d["payload"].update(model="rigid", size=[1.0, 1.0, 1.0]),
            "payload.attachments: a rigid payload needs it",
        ),
        (
            lambda d: d["payload"].update(model="rigid", size=[1, 1, 1], attachments=[[0, 0, 0]]),
            "payload.attachments: 1 attachment points for 3 UAVs; need one per cable",
        ),
    ],
)
def test_bad_fields_are_named_with_the_reason(change, message):
    data = minimal()
    change(data)
    with pytest.raises(ConfigError, match=None) as err:
        validate_scenario(data, "bad.yaml")
    assert str(err.value).startswith("bad.yaml: ")
    assert message in str(err.value)
    assert "\n" not in str(err.value)


def test_bad_gains_are_named_when_the_loop_is_built():
    data = minimal()
    data["planner"] = {"c": 1.5}
    with pytest.raises(ConfigError, match=r"planner\.c: must be in \(0, 1\)"):
        build_loop(validate_scenario(data))
    data["planner"] = {"speed": 1.0}
    with pytest.raises(ConfigError, match=r"planner\.speed: unknown field"):
        build_loop(validate_scenario(data))


def test_unknown_scenario_names_the_built_ins():
    with pytest.raises(ConfigError, match="paper-sim-4uav"):
        load_scenario("no-such-scenario")


def test_the_built_ins_ship():
    assert builtin_names() == BUILTINS


@pytest.mark.parametrize("name", BUILTINS)
def test_built_in_scenarios_meet_the_papers_claims(name):
    scenario = load_scenario(name)
    flight = fly(scenario)
    assert flight.diverged is None
    m = compute_metrics(flight.log, scenario, flight.wall_time_s, flight.waypoints)
    assert m["reached_target"]
    assert m["collisions"] == 0 and m["min_obstacle_clearance_m"] > 0.0
    assert m["min_cable_clearance_m"] > 0.0 and m["min_payload_clearance_m"] > 0.0
    assert m["obstacle_in_polygon_s"] == 0.0
    assert m["payload_in_hull_fraction"] >= 0.99
    assert m["tension_spread_final"] < 0.05
    assert m["J1_final"] <= 0.1 * m["J1_initial"]
    assert m["estimator_rms_N"] < 0.02 * scenario.payload.mass * GRAVITY_M_S2


def test_the_paper_layout_forces_the_formation_to_shrink_and_dodge_a_moving_obstacle():
    scenario = load_scenario("paper-sim-4uav")
    flight = fly(scenario)
    from tetherlift.analysis.geometry import pair_distances

    d, _ = pair_distances(flight.log.uav_pos)
    assert d.max(axis=1).min() < 0.85 * d[0].max()  # the widest pair closes in the gap
    clearance = system_clearances(flight.log, scenario)["uav_obstacle"]
    moving = [k for k, o in enumerate(scenario.obstacles) if o.velocity != (0.0, 0.0)]
    assert len(moving) >= 2
    reach = flight.loop.planner_gains.obstacle_range_m
    assert min(clearance[:, :, k].min() for k in moving) < reach  # they come within range


def test_the_scales_fly_on_derived_defaults_alone():
    """No planner or control section: the Crazyflie and heavy-lift built-ins (above) fly on
    defaults derived from the team; the experiment keeps only the paper's k1, k2, k3, c."""
    for name in ("crazyflie-4uav", "heavy-lift-6uav"):
        scenario = load_scenario(name)
        assert not {"planner", "controller"} & scenario.model_fields_set
    experiment = load_scenario("paper-experiment-3uav")
    assert experiment.planner.model_fields_set == {"k1", "k2", "k3", "c"}
    small = build_loop(load_scenario("crazyflie-4uav"))
    big = build_loop(load_scenario("heavy-lift-6uav"))
    assert small.planner_gains.approach_speed_m_s < 0.4 < 1.0 < big.planner_gains.approach_speed_m_s
    assert any("(19)" in notice for notice in small.notices)  # warned, not grounded


def test_a_lab_layout_whose_band_cannot_fit_is_adapted_and_said():
    data = minimal()
    data["uav"] = {"mass": 1.2}  # default body radius 0.3 m: contact at 0.6 m
    data["uavs"] = [[0.475, 0.0, 2.0], [-0.2375, 0.411, 2.0], [-0.2375, -0.411, 2.0]]
    data["cables"] = {"lengths": [1.0, 1.0, 1.0]}
    data["payload"] = {"mass": 0.3}
    data["target"] = [0.0, 2.0, 2.0]
    loop = build_loop(validate_scenario(data))
    adapted = [n for n in loop.notices if "spacing band" in n]
    assert len(adapted) == 3
    lo = loop.planner.params.spacing_min
    assert np.all(lo[~np.eye(3, dtype=bool)] > 0.6)


def test_random_scenarios_are_reproducible_and_cover_every_class_and_layout():
    a, b = random_scenario(4), random_scenario(4)
    assert a == b
    assert random_scenario(5) != a
    seen = set()
    for seed in range(12):
        s = random_scenario(seed)
        assert 3 <= len(s.uavs) <= 16
        seen.add(s.description.split(",")[0].split()[1] + "/" + s.description.split()[3])
        cables = np.array(s.cables.lengths)
        assert np.all(np.linalg.norm(np.array(s.uavs)[:, :2], axis=1) < cables)
    assert len(seen) == 12  # 3 classes x 4 layouts


def test_a_loss_fault_gets_the_team_it_needs_or_the_given_size_is_refused():
    # a drawn team is raised to the loss's minimum; a given one is kept or refused, never changed
    assert min(len(random_scenario(s, fault="rotor_loss").uavs) for s in range(6)) >= 5
    assert len(random_scenario(0, fault="cable_release", uav_count=4).uavs) == 4
    with pytest.raises(ConfigError, match="uav_count: fault 'rotor_loss' needs 5 UAVs or more"):
        random_scenario(0, fault="rotor_loss", uav_count=4)


# A fixed sample from every class (lab, field, heavy) and layout (clear, slim, cup, traffic).
# Of seeds 0-199 the planner passes 198 (README); these are among them.
SAMPLE = list(range(12))  # every class x layout (seed % 3, seed // 3 % 4)


@pytest.mark.parametrize("seed", SAMPLE)
def test_the_planner_flies_random_teams_at_every_scale_with_no_contact(seed):
    # the planner's claim, on the paper's full-state feedback (the generator's lab sensors
    # are flown by the fault-class missions below)
    scenario = random_scenario(seed).model_copy(update={"sensors": IdealSensorSpec()})
    flight = fly(scenario)
    assert flight.diverged is None
    m = compute_metrics(flight.log, scenario, flight.wall_time_s, flight.waypoints)
    assert m["reached_target"]
    assert m["collisions"] == 0, m["collisions_by_kind"]
    assert m["payload_in_hull_fraction"] >= 0.99
    assert m["tension_spread_final"] <= 0.05


def _flown(scenario) -> dict:
    flight = fly(scenario)
    return compute_metrics(flight.log, scenario, flight.wall_time_s, flight.waypoints)


def _without_route_ahead(scenario):
    data = scenario.model_dump(mode="json", exclude_none=True)
    data["planner"] = {"kind": "tension-balance", "route_ahead": False}
    return validate_scenario(data)


def test_a_team_trapped_in_a_cup_notices_the_stall_and_routes_round_it():
    scenario = random_scenario(7)  # field team, cup layout
    assert "cup" in scenario.description
    m = _flown(_without_route_ahead(scenario))  # the potentials alone walk into the cup
    assert m["stalled"] and len(m["waypoints"]) >= 1
    assert m["reached_target"] and m["collisions"] == 0


def test_the_route_ahead_takes_a_team_round_a_cup_it_would_squeeze_out_of():
    """A lab team of 7 in front of a cup: routed round it from the start, it never stalls
    and touches nothing; left to the potentials it walks in, stalls and touches its way out
    (seeds 0-199 with the route ahead: 198 pass, 190 without)."""
    scenario = random_scenario(54)
    assert "lab team, cup" in scenario.description
    ahead = _flown(scenario)
    assert not ahead["stalled"] and len(ahead["waypoints"]) >= 1
    assert ahead["reached_target"] and ahead["collisions"] == 0
    assert ahead["payload_in_hull_fraction"] >= 0.99
    trapped = _flown(_without_route_ahead(scenario))
    assert trapped["stalled"] and trapped["collisions"] > 0


def test_a_small_team_holds_its_start_without_closing_on_itself():
    """Three 0.12 kg UAVs 0.4 m apart lifting 0.26 kg: in the hold, before the observer has
    found the tensions, the payload pulls them together. On the paper's rates two bodies
    touch (measured gap -0.035 m); on the rates scaled for the team's size (x1.5) they stay
    0.07 m apart."""
    data = random_scenario(27).model_dump(mode="json", exclude_none=True)
    data["duration"] = data["hold"] + 0.1  # the hold, and the planner's first step
    gaps = []
    for controller in ({"kind": "smc"}, {"kind": "smc", "rate_scale": 1.0}):
        scenario = validate_scenario({**data, "controller": controller})
        gaps.append(system_clearances(fly(scenario).log, scenario)["uav_uav"].min())
    scaled, paper = gaps
    assert scaled > 0.05 and paper < 0.0


def test_a_team_whose_cables_outweigh_it_settles_at_the_target():
    """Three 5.2 kg UAVs carrying 21 kg (each cable 1.5 UAV weights): F1 scaled per UAV
    weight alone kept the payload swinging at the target (0.12 m/s at the end, never
    settled); scaled per cable tension it settles with the tensions shared."""
    scenario = random_scenario(157)
    assert len(scenario.uavs) == 3 and scenario.payload.mass > 3 * scenario.uav.mass
    m = _flown(scenario)
    assert m["reached_target"] and m["collisions"] == 0
    assert m["tension_spread_final"] <= 0.05


def test_targets_are_flown_in_order():
    data = minimal()
    data.pop("target")
    data["duration"] = 60.0
    data["targets"] = [[8.0, 4.0, 5.0], [0.0, 10.0, 5.0]]
    scenario = validate_scenario(data)
    flight = fly(scenario)
    m = compute_metrics(flight.log, scenario, flight.wall_time_s, flight.waypoints)
    assert m["reached_target"] and m["waypoints"] == [[8.0, 4.0, 5.0]]
    centroid = flight.log.uav_pos.mean(axis=1)
    passed = np.linalg.norm(centroid - [8.0, 4.0, 5.0], axis=1).argmin()
    assert np.linalg.norm(centroid[passed] - [8.0, 4.0, 5.0]) < 3.0
    assert flight.log.route_index[passed:].min() == 1 and flight.log.route_index[0] == 0


def test_the_paper_mission_holds_up_under_motion_capture_noise_and_delay():
    """1 mm, 5 mm/s, 1 mrad, 5 mrad/s white noise and a 5 ms delay (measured: spread 0.044,
    estimator RMS 0.63 N; 0.16 and 1.36 N without the planner's tension filter, before the
    air separation)."""
    data = load_scenario("paper-sim-4uav").model_dump()
    data["sensors"] = {
        "kind": "ideal",
        "position_noise_m": 0.001,
        "velocity_noise_m_s": 0.005,
        "attitude_noise_rad": 0.001,
        "rate_noise_rad_s": 0.005,
        "delay_steps": 5,
        "seed": 3,
    }
    scenario = validate_scenario(data)
    flight = fly(scenario)
    m = compute_metrics(flight.log, scenario, flight.wall_time_s, flight.waypoints)
    assert m["reached_target"] and m["collisions"] == 0
    assert m["payload_in_hull_fraction"] >= 0.99
    assert m["tension_spread_final"] < 0.05
    assert m["J1_final"] <= 0.1 * m["J1_initial"]
    assert m["estimator_rms_N"] < 0.02 * scenario.payload.mass * GRAVITY_M_S2


def test_fig4_c_keeps_the_team_whole_only_if_the_centroid_term_reaches_past_its_edge(tmp_path):
    """The split metric sees the failure it is named after. The printed (3) keeps only the
    centroid off the cylinder: with a range short of the formation's edge (half its reach)
    the cylinder passes between the UAVs, over the cables, even at the paper's c; at the
    default range (the formation's reach added) a small c splits and a large one does not
    (the paper's Fig. 4). The footprint form never splits."""
    from tetherlift.studies.split_study import split_study, write_split_study

    rows = split_study(
        c_values=(0.1, 0.9), offsets_m=(0.4,), range_fractions=(0.5, 1.5), range_c_values=(0.5,)
    )
    split = {(r["sweep"], r["team_term"], r["c"], r["range_over_reach"]): r for r in rows}
    centroid = {k[2:]: r["split_share"] for k, r in split.items() if k[1] == "centroid (paper)"}
    default = rows[0]["range_over_reach"]
    assert default > 1.0
    assert centroid == {(0.1, default): 1.0, (0.9, default): 0.0, (0.5, 0.5): 1.0, (0.5, 1.5): 0.0}
    assert split[("c", "centroid (paper)", 0.1, default)]["collision_share"] == 1.0
    footprint = [r for r in rows if r["team_term"] == "footprint"]
    assert len(footprint) == 4
    assert all(r["split_share"] == r["collision_share"] == 0.0 for r in footprint)
    assert all(r["reached_share"] == 1.0 for r in footprint)
    for path in write_split_study(rows, tmp_path):
        assert path.stat().st_size > 100


@pytest.mark.parametrize(("seed", "fault"), [(4, "cable_release"), (5, "dropout"), (7, "outliers")])
def test_a_fault_class_mission_rides_through_and_says_what_happened(seed, fault):
    scenario = random_scenario(seed, fault=fault)
    flight = fly(scenario)
    m = compute_metrics(flight.log, scenario, flight.wall_time_s, flight.waypoints)
    assert m["reached_target"] and m["collisions"] == 0
    assert m["tension_spread_final"] < 0.05  # over the cables left
    assert scenario.sensors.kind == "lab" and scenario.sensors.seed == seed
    if fault == "cable_release":
        (released,) = m["faults"]
        assert released["kind"] == "uav_lost" and released["mode"] == "cable"
        assert m["cables_cut"] == 1 and flight.log.cable_cut[-1, released["uav"] - 1]
        # the team noticed, once the UAV was slack and beyond its cable's reach, within 2 s
        (lost,) = m["uavs_lost"]
        assert lost["uav"] == released["uav"] and lost["cause"] == "cable"
        assert LossMonitor().confirm_s <= lost["detected_at_s"] - released["at_s"] <= 2.0
        # the crew re-forms without a kick: each keeps to its reference (a jerk from the
        # new planner's first backward difference sent them 0.9 m off)
        k, log = released["uav"] - 1, flight.log
        after = (log.time > lost["detected_at_s"]) & (log.time < lost["detected_at_s"] + 5.0)
        crew_error = np.linalg.norm(log.uav_pos[after] - log.ref_pos[after], axis=2)
        assert np.delete(crew_error, k, axis=1).max() < 0.2
        # it is sent clear at the clearance's speed, to above the crew, and holds there
        sent = log.time > lost["detected_at_s"] + 0.1
        speed = LossMonitor().clear_speed_m_s
        assert np.linalg.norm(log.ref_vel[sent, k], axis=1).max() == pytest.approx(speed)
        step_m = np.linalg.norm(np.diff(log.ref_pos[sent, k], axis=0), axis=1)
        assert step_m.max() <= speed * np.diff(log.time).max() * (1.0 + 1e-9)
        crew = np.delete(log.uav_pos[-1], k, axis=0)
        assert log.uav_pos[-1, k, 2] > crew[:, 2].max() + 0.9 * LossMonitor().clear_climb_m
        assert np.linalg.norm(log.ref_vel[-1, k]) == 0.0
    else:
        assert m["faults"] == [] and m["uavs_lost"] == []
        health = m["state_estimator"]
        if fault == "dropout":
            assert scenario.sensors.dropout_rate == 0.1 and max(health["fix_age_max_s"]) > 0.02
        else:
            assert scenario.sensors.outlier_rate == 0.01 and min(health["frames_rejected"]) > 0


def test_without_the_loss_monitor_a_released_uav_is_still_flown_as_one_of_the_team():
    # seed 11 reaches its target once the team flies on without the released UAV (the
    # campaign below); without the monitor it stops short, reserving the freed UAV's place
    scenario = random_scenario(11, fault="cable_release")
    loop = build_loop(scenario)
    loop.stack.monitor = loop.monitor._replace(params=loop.monitor.params._replace(enabled=False))
    flight = fly(scenario, loop)
    m = compute_metrics(flight.log, scenario, flight.wall_time_s, flight.waypoints)
    assert m["uavs_lost"] == [] and not flight.log.lost.any()
    assert not (m["reached_target"] and m["collisions"] == 0)


def test_a_payload_mass_change_in_the_file_happens_at_its_time_and_the_estimates_follow():
    base = load_scenario("paper-sim-4uav").model_dump(mode="json", exclude_unset=True)
    base["duration"] = 30.0
    base["faults"] = {"payload_mass": [{"at_s": 15.0, "mass": 9.0}]}
    scenario = validate_scenario(base)
    flight = fly(scenario)
    log = flight.log
    lift = log.tension[:, :, 2].sum(axis=1)
    before = (log.time > 10.0) & (log.time < 15.0)
    after = log.time > 25.0
    g = GRAVITY_M_S2
    assert np.mean(lift[before]) == pytest.approx(6.0 * g, rel=0.03)
    assert np.mean(lift[after]) == pytest.approx(9.0 * g, rel=0.03)
    assert np.mean(log.tension_est[after][:, :, 2].sum(axis=1)) == pytest.approx(9.0 * g, rel=0.03)
    m = compute_metrics(log, scenario, flight.wall_time_s)
    assert m["faults"] == [{"kind": "payload_mass", "at_s": 15.0, "mass": 9.0}]


def test_cargo_dropped_is_still_carried_and_a_team_with_no_cable_left_never_arrives():
    # the payload's mass falls to 40 %: the cables hold all of what is left, which is carried
    base = minimal() | {"duration": 12.0, "target": [0.0, 0.0, 5.0]}
    dropped = validate_scenario(base | {"faults": {"payload_mass": [{"at_s": 4.0, "mass": 0.8}]}})
    flight = fly(dropped)
    m = compute_metrics(flight.log, dropped, flight.wall_time_s)
    assert m["payload_carried_final"] == pytest.approx(1.0, abs=0.05)
    assert m["reached_target"] and m["arrival_time_s"] is not None
    # every cable snaps: the team hovers over the target with nothing, and has not arrived
    snaps = [{"cable": k, "at_s": 4.0} for k in (1, 2, 3)]
    lost = validate_scenario(base | {"faults": {"cable_snap": snaps}})
    flight = fly(lost)
    m = compute_metrics(flight.log, lost, flight.wall_time_s)
    assert m["final_distance_to_target_m"] < lost.target_tolerance
    assert m["payload_carried_final"] < 0.01
    assert not m["reached_target"] and m["arrival_time_s"] is None


def test_a_lab_team_with_outlier_bursts_flies_on_its_estimates_and_reports_their_health():
    # the lab team: 1 % of the frames start a burst 5 cm off, 10 % of frames lost
    base = minimal() | {"duration": 10.0, "target": [0.0, 1.0, 5.0]}
    sensors = {"kind": "lab", "outlier_rate": 0.01, "outlier_m": 0.05, "dropout_rate": 0.1}
    scenario = validate_scenario(base | {"sensors": sensors})
    flight = fly(scenario)
    m = compute_metrics(flight.log, scenario, flight.wall_time_s)
    health = m["state_estimator"]
    assert all(r >= 5 for r in health["frames_rejected"])  # ~20 bursts of ~3 frames each
    assert max(health["position_rms_m"]) < 0.002
    assert max(health["fix_age_max_s"]) > 0.01  # frames were lost, and coasted through
    assert m["reached_target"] and m["collisions"] == 0
    assert m["estimator_rms_N"] < 0.05 * m["payload_weight_N"]


def test_a_team_that_loses_a_uavs_rotors_sets_the_payload_down_on_its_floor():
    scenario = random_scenario(3, team_class="lab", fault="rotor_loss", uav_count=5)
    floor = scenario.ground.height
    flight = fly(scenario)
    m = compute_metrics(flight.log, scenario, flight.wall_time_s, flight.waypoints)
    ((fault,), (lost,)) = m["faults"], m["uavs_lost"]
    assert fault["mode"] == "rotors" and lost["uav"] == fault["uav"]
    # called by the thrust-loss CUSUM within a tenth of a second (from the team's own
    # acceleration, commands and tension estimates), not by the not-following rule's 0.5 s
    assert lost["cause"] == "thrust_lost" and 0.0 < lost["detected_at_s"] - fault["at_s"] <= 0.1
    assert m["outcome"] == "landed_safely" and not m["reached_target"]
    # the target came down at the set-down's speed, and the payload met the floor about as
    # slowly (0.39 m/s with the target dropped at once: the planner's cruise)
    assert m["touchdown_speed_m_s"] <= 1.25 * LossMonitor().set_down_speed_m_s
    log = flight.log
    crew = np.delete(np.arange(len(scenario.uavs)), lost["uav"] - 1)
    assert log.payload_pos[-1, 2] - floor <= 0.05  # resting on the floor
    assert np.all(log.uav_pos[-1, crew, 2] - floor > 2.0 * scenario.uav.body_radius)
    assert not log.taut[-1, crew].all()  # set down: the cables no longer all carry it
    # a team that knows no floor flies on with the load (and this one does not make it)
    loop = build_loop(scenario)
    loop.stack.floor_height_m = None
    flown_on = fly(scenario, loop)
    m = compute_metrics(flown_on.log, scenario, flown_on.wall_time_s, flown_on.waypoints)
    assert m["outcome"] != "landed_safely" and m["final_distance_to_target_m"] < 2.1


def test_the_rigid_beam_flies_near_level_and_the_tilt_metric_sees_an_uneven_hang():
    """The built-in beam: the paper's planner, knowing nothing of the body, keeps it within
    10 degrees of level. The same beam on cables of two lengths hangs tilted, and the tilt
    metric says so; a point mass has no tilt."""
    scenario = load_scenario("rigid-beam-4uav")
    flight = fly(scenario)
    m = compute_metrics(flight.log, scenario, flight.wall_time_s, flight.waypoints)
    assert m["outcome"] == "reached"
    assert m["payload_tilt_max_deg"] < 10.0 and m["payload_tilt_rms_deg"] < 5.0
    assert m["payload_rate_rms_deg_s"] > 0.0
    data = scenario.model_dump()
    data["cables"]["lengths"] = [3.0, 2.4, 2.4, 3.0]  # the -x end hangs higher
    data["duration"] = 12.0
    uneven = validate_scenario(data)
    flight = fly(uneven)
    tilted = compute_metrics(flight.log, uneven, flight.wall_time_s, flight.waypoints)
    beam = flight.log.payload_quat[0]
    assert tilted["payload_tilt_max_deg"] > 8.0
    assert np.degrees(2 * np.arcsin(np.hypot(beam[1], beam[2]))) > 8.0  # from the start
    point = load_scenario("paper-sim-4uav")
    flight = fly(point.model_copy(update={"duration": 2.0}))
    plain = compute_metrics(flight.log, point, flight.wall_time_s, flight.waypoints)
    assert plain["payload_tilt_max_deg"] is None


def test_generated_rigid_missions_start_taut_and_level_and_fly():
    """A rigid plate under a generated team: reproducible, each cable tied at the edge of
    its top towards its UAV, every cable taut at the level start; one such mission flies."""
    scenario = random_scenario(0, payload="rigid")
    assert scenario == random_scenario(0, payload="rigid")
    assert scenario.cables == random_scenario(0).cables  # drawn as for the point mass
    spec = scenario.payload
    attach = np.array(spec.attachments)
    assert np.allclose(np.max(np.abs(attach[:, :2]), axis=1), 0.5 * spec.size[0])
    from tetherlift.scenarios.mission import build_simulator

    state = build_simulator(scenario).state
    span = np.linalg.norm(np.array(scenario.uavs) - state.cable_anchor, axis=1)
    np.testing.assert_allclose(span, scenario.cables.lengths, atol=1e-9)
    assert np.allclose(state.payload_quat, [1.0, 0.0, 0.0, 0.0])
    flight = fly(scenario)
    m = compute_metrics(flight.log, scenario, flight.wall_time_s, flight.waypoints)
    assert m["outcome"] == "reached" and m["payload_tilt_max_deg"] < 10.0
    with pytest.raises(ConfigError, match="payload: one of point, rigid"):
        random_scenario(0, payload="box")


def test_a_scenario_that_names_no_sensor_kind_flies_them_through_the_state_estimator():
    # the fields a user reaches for first, with no kind: the lab's, estimator and all
    sensors = {"dropout_rate": 0.1, "outlier_rate": 0.01, "outlier_m": 0.05}
    scenario = validate_scenario(minimal() | {"sensors": sensors})
    assert scenario.sensors.kind == "lab" and validate_scenario(minimal()).sensors.kind == "lab"
    loop = build_loop(scenario)
    assert loop.estimator.params.enabled  # the loop fuses the frames, it does not pass them on
    with pytest.raises(ConfigError) as refused:
        validate_scenario(minimal() | {"sensors": {"kind": "ideal", **sensors}})
    message = str(refused.value)
    assert message.startswith("scenario: sensors.dropout_rate: ") and "kind: lab" in message
    assert "\n" not in message
    # the paper's scenarios keep its full-state feedback
    for name in ("paper-sim-4uav", "paper-sim-8uav", "paper-experiment-3uav"):
        assert load_scenario(name).sensors.kind == "ideal"
