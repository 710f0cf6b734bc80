"""``tetherlift report CAMPAIGN_DIR``: print a campaign's report and write ``report.md``
(:mod:`tetherlift.studies.report`)."""

from __future__ import annotations

from pathlib import Path

from tetherlift.outputs import write_text_atomic
from tetherlift.studies.report import campaign_report


def run(out_dir: str) -> int:
    """Write and print the report. Returns the exit code (0)."""
    out = Path(out_dir)
    text = campaign_report(out)
    write_text_atomic(out / "report.md", text)
    print(text, end="")
    return 0
