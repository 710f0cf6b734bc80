"""``tetherlift replay DIR [--web] [--port P]``: open a run's ``replay.rrd`` in Rerun.

Without ``--web`` the native viewer opens (it needs a display). With ``--web`` the command
serves Rerun's web viewer on ``P`` (and the recording over gRPC on ``P + 1``), bound to
``--host`` (127.0.0.1 by default: this machine only), prints the address and opens it in a
browser when there is one (``--no-open``: never); it runs until interrupted. Ctrl+C or
SIGTERM ends the viewer and every process it started (it runs in its own process group),
and the command returns.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import webbrowser
from pathlib import Path
from urllib.parse import quote

from tetherlift.analysis.replay import require_rerun
from tetherlift.errors import ConfigError

LOCAL_HOST = "127.0.0.1"
STOP_WAIT_S = 5.0  # a viewer asked to end is killed after this


def viewer_url(port: int, host: str = LOCAL_HOST) -> str:
    """The web viewer's address for a viewer on ``port`` and its gRPC server on port + 1,
    bound to ``host`` (all interfaces: reached here at 127.0.0.1)."""
    shown = LOCAL_HOST if host in ("0.0.0.0", "::", "") else host
    shown = f"[{shown}]" if ":" in shown else shown
    source = quote(f"rerun+http://{shown}:{port + 1}/proxy", safe="")
    return f"http://{shown}:{port}/?url={source}"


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


def _end(viewer: subprocess.Popen) -> None:
    """End the viewer's process group: SIGTERM, then SIGKILL after STOP_WAIT_S."""
    for sig in (signal.SIGTERM, signal.SIGKILL):
        try:
            os.killpg(viewer.pid, sig)
        except ProcessLookupError:
            return
        try:
            viewer.wait(timeout=STOP_WAIT_S)
            return
        except subprocess.TimeoutExpired:
            continue


def _interrupt(signum, frame) -> None:
    raise KeyboardInterrupt


def run(
    run_dir: str, web: bool, port: int, open_browser: bool = True, host: str = LOCAL_HOST
) -> int:
    """Open the viewer; returns its exit code (0 when interrupted)."""
    require_rerun()
    path = recording_path(run_dir)
    if not 1024 <= port <= 65534:
        raise ConfigError(f"--port: must be in [1024, 65534], got {port}")
    command = [sys.executable, "-m", "rerun", str(path)]
    if web:
        command += ["--serve-web", "--web-viewer-port", str(port), "--port", str(port + 1)]
        command += ["--bind", host]
    previous = signal.signal(signal.SIGTERM, _interrupt)
    viewer = subprocess.Popen(command, start_new_session=True)
    try:
        if web:
            url = viewer_url(port, host)
            print(f"tetherlift: the replay is at {url} (Ctrl+C stops it)", flush=True)
            if open_browser and _can_open_browser():
                webbrowser.open(url)
        return viewer.wait()
    except KeyboardInterrupt:
        return 0
    finally:
        _end(viewer)
        signal.signal(signal.SIGTERM, previous)
