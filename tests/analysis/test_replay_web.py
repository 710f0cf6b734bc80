"""`tetherlift replay DIR --web` serves Rerun's web viewer, and headless Chromium draws the
recording in it (the screenshot is kept in the test's folder)."""

import os
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.request

import numpy as np
import pytest

from tetherlift.scenarios.config import load_scenario
from tetherlift.scenarios.mission import fly
from tetherlift.studies.sweep import apply_settings

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
FLAGS = [  # what this machine's closed network and root user need (see the env notes)
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--enable-unsafe-swiftshader",
    "--use-angle=swiftshader",
]


def _free_port_pair() -> int:
    for _ in range(50):
        with socket.socket() as a:
            a.bind(("127.0.0.1", 0))
            port = a.getsockname()[1]
        if port < 65000:
            with socket.socket() as b:
                try:
                    b.bind(("127.0.0.1", port + 1))
                except OSError:
                    continue
            return port
    raise RuntimeError("no two free ports in a row")


def _drawn_fraction(png: bytes) -> float:
    """The share of pixels that differ from the most common colour (the page background)."""
    import io

    import matplotlib.image as mpimg

    rgb = (mpimg.imread(io.BytesIO(png))[..., :3] * 255).round().astype(int).reshape(-1, 3)
    _, counts = np.unique(rgb, axis=0, return_counts=True)
    return 1.0 - counts.max() / len(rgb)


def _serve(folder, port: int, **popen) -> subprocess.Popen:
    """``tetherlift replay FOLDER --web --port PORT --no-open``, once its viewer answers."""
    command = [sys.executable, "-m", "tetherlift", "replay", str(folder), "--web"]
    server = subprocess.Popen(
        [*command, "--port", str(port), "--no-open"], stderr=subprocess.DEVNULL, **popen
    )
    deadline = time.monotonic() + 60.0
    while True:
        try:
            urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=2.0)
            return server
        except OSError:
            if server.poll() is not None or time.monotonic() > deadline:
                server.kill()
                pytest.fail("the replay server exited or never answered")
            time.sleep(0.5)


@pytest.mark.skipif(CHROMIUM is None, reason="Chromium is not installed")
def test_web_viewer_draws_the_replay_in_headless_chromium(tmp_path):
    pytest.importorskip("rerun")
    sync_api = pytest.importorskip("playwright.sync_api")
    from tetherlift.analysis.replay import write_replay
    from tetherlift.cli.replay import viewer_url

    scenario = apply_settings(load_scenario("paper-sim-4uav"), ["duration=12"])
    write_replay(tmp_path / "replay.rrd", fly(scenario).log, scenario)
    port = _free_port_pair()
    server = _serve(tmp_path, port, stdout=subprocess.DEVNULL, start_new_session=True)
    try:
        with sync_api.sync_playwright() as play:
            browser = play.chromium.launch(executable_path=CHROMIUM, headless=True, args=FLAGS)
            page = browser.new_page(viewport={"width": 1280, "height": 800})
            page.goto(viewer_url(port))
            page.wait_for_selector("canvas", timeout=60_000)
            drawn, deadline = 0.0, time.monotonic() + 90.0
            while drawn < 0.1 and time.monotonic() < deadline:  # the loading screen: 0.005
                time.sleep(2.0)
                png = page.screenshot(path=str(tmp_path / "viewer.png"))
                drawn = _drawn_fraction(png)
            browser.close()
        assert drawn >= 0.1, f"the viewer drew {drawn:.1%} of the page"
    finally:
        os.killpg(server.pid, signal.SIGTERM)
        server.wait(timeout=10)


def test_the_web_viewer_binds_this_machine_only_and_ends_with_every_child_on_sigterm(tmp_path):
    pytest.importorskip("rerun")
    import psutil

    from tetherlift.analysis.replay import write_replay

    scenario = apply_settings(load_scenario("paper-sim-4uav"), ["duration=1"])
    write_replay(tmp_path / "replay.rrd", fly(scenario).log, scenario)
    port = _free_port_pair()
    server = _serve(tmp_path, port, stdout=subprocess.PIPE, text=True)
    try:
        family = psutil.Process(server.pid)
        children = family.children(recursive=True)
        assert children  # the viewer runs in processes of its own
        listening = {
            (c.laddr.ip, c.laddr.port)
            for p in children
            for c in p.net_connections(kind="inet")
            if c.status == psutil.CONN_LISTEN
        }
        assert {port, port + 1} <= {p for _, p in listening}
        assert {ip for ip, _ in listening} == {"127.0.0.1"}
        assert "http://127.0.0.1:" in server.stdout.readline()  # the address it prints
        server.send_signal(signal.SIGTERM)  # to the command alone, not its process group
        assert server.wait(timeout=20) == 0
        _, alive = psutil.wait_procs(children, timeout=10)
        assert not alive, f"left running: {[p.pid for p in alive]}"
    finally:
        if server.poll() is None:
            server.kill()
