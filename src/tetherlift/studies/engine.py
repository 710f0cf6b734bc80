"""Where many missions fly: in this process, or on Dask (``dask.distributed``).

:func:`run_missions` flies a list of scenarios and hands each result to a callback the moment
it finishes (so a campaign can write it at once). With one job and no scheduler it flies them
here, one after the other. Otherwise it starts a ``LocalCluster`` of ``jobs`` single-threaded
worker processes, or connects to the running cluster at ``scheduler`` (``tcp://host:8786``),
with no other difference. Local workers are told to give up 5 s after they lose their
scheduler, so none outlives a campaign whose process is killed.

A mission that raises gives metrics ``{"completed": False, "outcome": "failed", "error":
...}`` instead of stopping the others; so does one whose worker dies twice under it (Dask
retries a task once on another worker, then gives up on it). A result is let go as soon as
the callback has it: a worker lost later does not make Dask fly finished missions again.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from tetherlift.errors import ConfigError
from tetherlift.scenarios.config import Scenario

WORKER_DEATH_TIMEOUT_S = 5.0


WORKER_RETRIES = 1  # a task whose worker died is tried once more elsewhere


def failed_metrics(error: str) -> dict:
    """The metrics of a mission that could not be flown to its end: ``error`` says why."""
    return {"completed": False, "outcome": "failed", "error": error}


def fly_point(scenario: Scenario) -> dict:
    """Fly one mission and return its metrics (``completed`` False if it diverged, or if
    flying it raised: :func:`failed_metrics`)."""
    try:
        return _fly_point(scenario)
    except Exception as err:  # one mission's failure, whatever it is, is that mission's
        return failed_metrics(f"{type(err).__name__}: {err}"[:500])


def _fly_point(scenario: Scenario) -> dict:
    from tetherlift.analysis.metrics import compute_metrics
    from tetherlift.scenarios.mission import fly

    flight = fly(scenario)
    if len(flight.log.time) == 0:
        return {"completed": False, "diverged": str(flight.diverged)}
    metrics = compute_metrics(
        flight.log, scenario, flight.wall_time_s, flight.waypoints, flight.loop.controller.margins
    )
    metrics["completed"] = flight.diverged is None
    metrics["notices"] = list(flight.loop.notices)
    if flight.diverged is not None:
        metrics["diverged"] = str(flight.diverged)
    return metrics


def _client(jobs: int, scheduler: str | None):
    import dask
    from dask.distributed import Client, LocalCluster

    dask.config.set({"distributed.scheduler.allowed-failures": WORKER_RETRIES})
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
        for future in as_completed(list(futures)):
            index = futures.pop(future)  # released below: written missions are not kept
            if future.status == "error":
                error = future.exception()
                metrics = failed_metrics(f"its worker died: {type(error).__name__}: {error}"[:500])
            else:
                metrics = future.result()
            future.release()
            on_result(index, metrics)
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
