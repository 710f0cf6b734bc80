"""``tetherlift campaign FILE [--out DIR] [--jobs N] [--scheduler ADDRESS]``: a Monte Carlo
campaign (:mod:`tetherlift.studies.campaign`), resumable: run the same command again after an
interruption and it flies only the missions not yet written."""

from __future__ import annotations

from pathlib import Path

from tetherlift.studies.campaign import load_campaign, run_campaign


def run(path: str, out_dir: str | None, jobs: int, scheduler: str | None, progress: bool) -> int:
    """Fly the campaign. Returns the exit code (0)."""
    spec = load_campaign(path)
    out = Path(out_dir) if out_dir else Path("results") / spec.name
    summary = run_campaign(spec, out, jobs, scheduler, progress)
    print(
        f"{summary['campaign']}: {summary['missions']} missions, {summary['flown_now']} flown "
        f"now ({summary['failures_now']} failed) in {summary['seconds']:.1f} s; "
        f"results in {out}/ (campaign.parquet, missions/)"
    )
    return 0
