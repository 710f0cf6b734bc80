"""Where many missions fly: in this process, or on Dask (``dask.distributed``).

:func:`run_missions` flies a list of scenarios and hands each result to a callback the moment
it finishes (so a campaign can write it at once). With one job and no scheduler it flies them
here, one after the other. Otherwise it starts a ``LocalCluster`` of ``jobs`` single-threaded
worker processes, or connects to the running cluster at ``scheduler`` (``tcp://host:8786``),
with no other difference. Local workers are told to give up 5 s after they lose their
scheduler, so none outlives a campaign whose process is killed.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from tetherlift.errors import ConfigError
from tetherlift.scenarios.config import Scenario

WORKER_DEATH_TIMEOUT_S = 5.0


def fly_point(scenario: Scenario) -> dict:
    """Fly one mission and return its metrics (``completed`` False if it diverged)."""
    from tetherlift.analysis.metrics import compute_metrics
    from tetherlift.scenarios.mission import fly

    flight = fly(scenario)
    if len(flight.log.time) == 0:
        return {"completed": False, "diverged": str(flight.diverged)}
    metrics = compute_metrics(flight.log, scenario, flight.wall_time_s, flight.waypoints)
    metrics["completed"] = flight.diverged is None
    metrics["notices"] = list(flight.loop.notices)
    if flight.diverged is not None:
        metrics["diverged"] = str(flight.diverged)
    return metrics


def _client(jobs: int, scheduler: str | None):
    from dask.distributed import Client, LocalCluster

    if scheduler is not None:
        try:
            return Client(scheduler, timeout=10), None
        except OSError as err:
            raise ConfigError(f"--scheduler: cannot reach {scheduler!r}: {err}") from None
    cluster = LocalCluster(
        n_workers=jobs,
        threads_per_worker=1,
        processes=True,
        dashboard_address=None,
        death_timeout=WORKER_DEATH_TIMEOUT_S,
    )
    return Client(cluster), cluster


def run_missions(
    scenarios: Sequence[Scenario],
    on_result: Callable[[int, dict], None],
    jobs: int = 1,
    scheduler: str | None = None,
) -> None:
    """Fly every scenario; ``on_result(index, metrics)`` as each finishes (any order)."""
    if jobs < 1:
        raise ConfigError(f"--jobs: must be >= 1, got {jobs}")
    if not scenarios:
        return
    if jobs == 1 and scheduler is None:
        for index, scenario in enumerate(scenarios):
            on_result(index, fly_point(scenario))
        return
    from dask.distributed import as_completed

    client, cluster = _client(jobs, scheduler)
    try:
        futures = {client.submit(fly_point, s, pure=False): k for k, s in enumerate(scenarios)}
        for future in as_completed(futures):
            on_result(futures[future], future.result())
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def fly_many(
    scenarios: Sequence[Scenario], jobs: int = 1, scheduler: str | None = None
) -> list[dict]:
    """The metrics of each scenario, in order (:func:`run_missions`)."""
    results: list[dict | None] = [None] * len(scenarios)

    def keep(index: int, metrics: dict) -> None:
        results[index] = metrics

    run_missions(scenarios, keep, jobs, scheduler)
    return results
