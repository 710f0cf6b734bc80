"""A parameter sweep from Python: the paper's mission at three values of the planner's c.

``apply_settings`` takes the same ``FIELD=VALUE`` strings as ``tetherlift run --set``;
``fly_many`` flies the missions here, or on Dask with ``jobs > 1`` (``tetherlift sweep`` is
the command-line form and writes sweep.csv).

    python examples/sweep.py
"""

from tetherlift.scenarios.config import load_scenario
from tetherlift.studies.engine import fly_many
from tetherlift.studies.sweep import apply_settings

base = load_scenario("paper-sim-4uav")
values = (0.3, 0.5, 0.7)
scenarios = [apply_settings(base, [f"planner.c={c}"]) for c in values]
for c, metrics in zip(values, fly_many(scenarios), strict=True):
    print(
        f"c = {c}: arrived at {metrics['arrival_time_s']} s, "
        f"final spread {metrics['tension_spread_final']:.4f}, "
        f"collisions {metrics['collisions']}"
    )
