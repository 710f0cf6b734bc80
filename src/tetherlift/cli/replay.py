"""``tetherlift replay DIR [--web] [--port P]``: open a run's ``replay.rrd`` in Rerun.

Without ``--web`` the native viewer opens (it needs a display). With ``--web`` the command
serves Rerun's web viewer on ``P`` (and the recording over gRPC on ``P + 1``), prints the
address and opens it in a browser when there is one (``--no-open``: never); it runs until
interrupted.
"""

from __future__ import annotations

import os
import subprocess
import sys
import webbrowser
from pathlib import Path
from urllib.parse import quote

from tetherlift.analysis.replay import require_rerun
from tetherlift.errors import ConfigError


def viewer_url(port: int) -> str:
    """The web viewer's address for a viewer on ``port`` and its gRPC server on port + 1."""
    source = quote(f"rerun+http://127.0.0.1:{port + 1}/proxy", safe="")
    return f"http://127.0.0.1:{port}/?url={source}"


def recording_path(run_dir: str) -> Path:
    """``run_dir/replay.rrd``, or ``run_dir`` itself when it is a .rrd file."""
    path = Path(run_dir)
    path = path if path.suffix == ".rrd" else path / "replay.rrd"
    if not path.is_file():
        raise ConfigError(
            f"replay: no recording at {str(path)!r} (write one with tetherlift run ... --rerun)"
        )
    return path


def _can_open_browser() -> bool:
    """A browser can be shown: not a Linux machine without a display."""
    return not sys.platform.startswith("linux") or bool(
        os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
    )


def run(run_dir: str, web: bool, port: int, open_browser: bool = True) -> int:
    """Open the viewer; returns its exit code."""
    require_rerun()
    path = recording_path(run_dir)
    if not 1024 <= port <= 65534:
        raise ConfigError(f"--port: must be in [1024, 65534], got {port}")
    command = [sys.executable, "-m", "rerun", str(path)]
    if web:
        command += ["--serve-web", "--web-viewer-port", str(port), "--port", str(port + 1)]
    viewer = subprocess.Popen(command)
    if web:
        print(f"tetherlift: the replay is at {viewer_url(port)} (Ctrl+C stops it)", flush=True)
        if open_browser and _can_open_browser():
            webbrowser.open(viewer_url(port))
    try:
        return viewer.wait()
    except KeyboardInterrupt:
        viewer.terminate()
        return 0
