"""A scenario from scratch in Python: a three-UAV lab team carries 0.3 kg past one cylinder.

The dict has the fields of a scenario YAML file (``tetherlift schema`` lists them all);
``validate_scenario`` checks it as a file is checked (a wrong field is named). The run's
results go where ``tetherlift run`` puts them: metrics, the log tables and the figures.

    python examples/scenario_from_scratch.py [OUT_DIR]
"""

import json
import sys
from pathlib import Path

from tetherlift.analysis.figures import write_figures
from tetherlift.analysis.logfile import write_log
from tetherlift.analysis.metrics import compute_metrics
from tetherlift.scenarios.config import validate_scenario
from tetherlift.scenarios.mission import fly

scenario = validate_scenario(
    {
        "name": "lab-3uav-from-scratch",
        "duration": 30.0,
        "uav": {"mass": 1.2, "body_radius": 0.2, "thrust_to_weight": 2.5},
        "uavs": [[0.9, 0.0, 1.9], [-0.45, 0.78, 1.9], [-0.45, -0.78, 1.9]],
        "payload": {"mass": 0.3, "position": [0.0, 0.0, 1.0]},
        "cables": {"lengths": [1.3, 1.3, 1.3]},
        "obstacles": [{"center": [4.0, 0.8], "radius": 0.3}],
        "target": [8.0, 0.0, 2.0],
        "target_tolerance": 0.15,
        "hold": 2.0,
    },
    source="examples/scenario_from_scratch.py",
)
flight = fly(scenario)
metrics = compute_metrics(flight.log, scenario, flight.wall_time_s, flight.waypoints)
out = Path(sys.argv[1] if len(sys.argv) > 1 else "results/lab-3uav-from-scratch")
out.mkdir(parents=True, exist_ok=True)
(out / "metrics.json").write_text(json.dumps(metrics, indent=2))
write_log(out, flight.log, scenario)
write_figures(flight.log, scenario, out)
print(f"reached the target: {metrics['reached_target']}, collisions: {metrics['collisions']}")
print(f"final tension spread {metrics['tension_spread_final']:.4f}; results in {out}/")
