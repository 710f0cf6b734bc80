"""A run's loss calls judged against the faults its scenario injected: a call on a UAV the
scenario broke before it is true (with its delay), any other is false, and a broken UAV
never called is missed; the campaign report counts them and gives the delays per fault."""

import pyarrow as pa
import pyarrow.parquet as pq

from tetherlift.analysis.metrics import judged_loss_calls, loss_call_metrics
from tetherlift.estimation.loss_monitor import LossCause, loss_call
from tetherlift.scenarios.config import load_scenario
from tetherlift.scenarios.parts import CableSnapSpec, FaultSpec, UavLostSpec
from tetherlift.studies.report import campaign_report


def _scenario(**faults):
    base = load_scenario("paper-sim-8uav")
    return base.model_copy(update={"faults": FaultSpec(**faults)})


def test_a_call_after_its_uavs_fault_is_true_and_any_other_is_false():
    scenario = _scenario(
        uav_lost=[UavLostSpec(uav=2, at_s=5.0), UavLostSpec(uav=6, at_s=30.0)],
        cable_snap=[CableSnapSpec(cable=4, at_s=12.0), CableSnapSpec(cable=7, at_s=40.0)],
    )
    calls = [
        loss_call(1, LossCause.THRUST_LOST, 5.06),  # UAV 2, 0.06 s after its rotors stopped
        loss_call(2, LossCause.CABLE, 9.0),  # UAV 3: nothing broke it
        loss_call(3, LossCause.CABLE, 13.5),  # UAV 4, 1.5 s after its cable snapped
        loss_call(5, LossCause.NOT_FOLLOWING, 20.0),  # UAV 6, before its fault: false
    ]
    judged = judged_loss_calls(calls, scenario)
    assert [c["fault_at_s"] for c in judged] == [5.0, None, 12.0, None]
    assert judged[0]["delay_s"] == 5.06 - 5.0 and judged[2]["delay_s"] == 13.5 - 12.0
    assert judged[1]["delay_s"] is None and judged[3]["delay_s"] is None
    assert loss_call_metrics(judged, scenario) == {
        "false_loss_calls": 2,
        "missed_faults": 2,  # UAV 6's call came before its fault; UAV 7 was never called
        "loss_call_delay_max_s": 13.5 - 12.0,
    }
    clean = _scenario()
    assert loss_call_metrics(judged_loss_calls([], clean), clean) == {
        "false_loss_calls": 0,
        "missed_faults": 0,
        "loss_call_delay_max_s": None,
    }


def test_the_report_counts_false_calls_and_missed_faults_and_gives_the_delays(tmp_path):
    def row(k, fault, false, missed, delay):
        return {
            "mission": f"{k:06d}",
            "set.fault": fault,
            "completed": True,
            "outcome": "reached",
            "false_loss_calls": false,
            "missed_faults": missed,
            "loss_call_delay_max_s": delay,
        }

    rows = [row(0, "none", 0, 0, None), row(1, "none", 1, 0, None)]
    rows += [row(2, "rotor_loss", 0, 0, 0.05), row(3, "rotor_loss", 0, 0, 0.07)]
    rows += [row(4, "cable_release", 0, 1, None), row(5, "cable_release", 2, 0, 1.5)]
    pq.write_table(pa.Table.from_pylist(rows), tmp_path / "campaign.parquet")
    text = campaign_report(tmp_path).split("## Loss calls")[1]
    assert "- missions with a false call: 2 of 6" in text
    assert "- of those without a fault: 1 of 2" in text
    assert "- missions with a fault never called: 1" in text
    assert "false call: 000001 (none)" in text and "false call: 000005" in text
    assert "| rotor_loss | 2 | 0.060 |" in text and "| 0.070 |" in text
    assert "| cable_release | 1 | 1.500 |" in text
