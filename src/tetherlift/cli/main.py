"""Entry point of the ``tetherlift`` command.

Exit codes: 0 done, 2 bad input (one message naming the field), 3 the simulation diverged.
"""

from __future__ import annotations

import argparse
import logging
import os
import sys

from tetherlift import ConfigError, SimulationDiverged, __version__

EXIT_OK = 0
EXIT_BAD_INPUT = 2
EXIT_DIVERGED = 3


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="tetherlift",
        description="Multirotor teams carrying a cable-suspended payload of unknown mass.",
    )
    parser.add_argument("--version", action="version", version=f"tetherlift {__version__}")
    code = argparse.ArgumentParser(add_help=False)
    code.add_argument(
        "--allow-code",
        action="store_true",
        help="let scenario files import the planner or controller classes they name by "
        "module:Class (searched on the import path and beside the file; never run otherwise)",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    demo = sub.add_parser("demo", help="the paper's team flown by the flight stack")
    demo.add_argument(
        "--duration", type=float, default=None, help="simulated seconds (default: the mission)"
    )
    run = sub.add_parser(
        "run", help="fly a scenario (a YAML file or a built-in name)", parents=[code]
    )
    run.add_argument("scenario", help="path to a scenario file, or a built-in scenario name")
    run.add_argument("--out", default=None, help="output directory (default results/NAME)")
    run.add_argument("--no-figures", action="store_true", help="skip the figures")
    run.add_argument("--animate", action="store_true", help="also write animation.gif")
    run.add_argument(
        "--rerun", action="store_true", help="also write replay.rrd, a 3D replay (viz extra)"
    )
    run.add_argument("--mcap", action="store_true", help="also write log.mcap (Foxglove)")
    run.add_argument(
        "--set",
        dest="settings",
        action="append",
        default=[],
        metavar="FIELD=VALUE",
        help="override a field, e.g. planner.c=0.7 or target.1=40 (repeat for more)",
    )
    sweep = sub.add_parser(
        "sweep", help="fly a scenario over a grid of field values", parents=[code]
    )
    sweep.add_argument("scenario", help="path to a scenario file, or a built-in scenario name")
    sweep.add_argument(
        "--set",
        dest="settings",
        action="append",
        default=[],
        metavar="FIELD=V1,V2",
        help="a sweep axis, e.g. planner.c=0.3,0.5,0.7 (repeat for a grid)",
    )
    sweep.add_argument("--out", default=None, help="output directory (default results/NAME-sweep)")
    sweep.add_argument("--jobs", type=int, default=1, help="parallel processes")
    fig4 = sub.add_parser(
        "fig4",
        help="measure the paper's Fig. 4: how often a slim cylinder splits the team, against c "
        "and against the team term's range",
    )
    fig4.add_argument("--out", default="results/fig4", help="output directory")
    fig4.add_argument("--jobs", type=int, default=1, help="parallel processes")
    sub.add_parser(
        "experiment",
        help="the paper's lab transport (29.5 s) against the built-in experiment: its stages, "
        "and the cruise speed that flies the paper's timing",
    )
    comp = sub.add_parser(
        "compare",
        help="fly scenarios under several planners and controllers, tabulate them",
        parents=[code],
    )
    comp.add_argument("scenarios", nargs="*", help="scenario files or built-in names")
    comp.add_argument(
        "--planners",
        default="tension-balance,fixed-formation,position-only,decentralized",
        help="planner kinds, comma-separated",
    )
    comp.add_argument("--controllers", default="smc", help="controller kinds, comma-separated")
    comp.add_argument("--random", type=int, default=0, help="add N generated missions (seeds 0..)")
    comp.add_argument("--out", default="results/compare", help="output directory")
    comp.add_argument("--jobs", type=int, default=1, help="parallel processes")
    camp = sub.add_parser(
        "campaign", help="fly a Monte Carlo campaign file (resumable)", parents=[code]
    )
    camp.add_argument("campaign", help="path to a campaign YAML file")
    camp.add_argument("--out", default=None, help="output directory (default results/NAME)")
    camp.add_argument("--jobs", type=int, default=2, help="local worker processes")
    camp.add_argument("--scheduler", default=None, help="a running Dask scheduler's address")
    camp.add_argument("--no-progress", action="store_true", help="no progress bar")
    report = sub.add_parser("report", help="a campaign's success rates, metrics, worst missions")
    report.add_argument("campaign_dir", help="the campaign's output directory")
    replay = sub.add_parser("replay", help="open a run's 3D replay (replay.rrd) in Rerun")
    replay.add_argument("run_dir", help="a run's output directory (or a .rrd file)")
    replay.add_argument("--web", action="store_true", help="serve the web viewer, open a browser")
    replay.add_argument("--port", type=int, default=9090, help="the web viewer's port (--web)")
    replay.add_argument("--no-open", action="store_true", help="do not open a browser (--web)")
    replay.add_argument(
        "--host",
        default="127.0.0.1",
        help="the address the web viewer binds (--web; default 127.0.0.1, this machine only)",
    )
    sitl = sub.add_parser(
        "sitl", help="serve a scenario's simulator as MAVLink vehicles on UDP (PX4-like)"
    )
    sitl.add_argument("scenario", help="path to a scenario file, or a built-in scenario name")
    sitl.add_argument(
        "--base-port", type=int, default=14540, help="vehicle i listens on BASE_PORT + i - 1"
    )
    sitl.add_argument("--host", default="127.0.0.1", help="the address the vehicles listen on")
    sitl.add_argument("--duration", type=float, default=None, help="seconds (default: forever)")
    sitl.add_argument("--latency-ms", type=float, default=0.0, help="every message's delay")
    sitl.add_argument("--jitter-ms", type=float, default=0.0, help="plus up to this much")
    sitl.add_argument("--loss", type=float, default=0.0, help="share of messages lost")
    sitl.add_argument(
        "--out",
        default=None,
        help="write the truth's metrics.json here when it stops (the fields of tetherlift run)",
    )
    sitl.add_argument(
        "--vision-timeout",
        type=float,
        default=None,
        help="vehicles have a position only while external vision arrived within this many "
        "seconds (as PX4 indoors); default: they have their own",
    )
    fly = sub.add_parser(
        "fly",
        help="fly a scenario's team against MAVLink vehicles (PX4 offboard)",
        parents=[code],
    )
    fly.add_argument("scenario", help="path to a scenario file, or a built-in scenario name")
    fly.add_argument(
        "--base-port", type=int, default=14540, help="vehicle i is at BASE_PORT + i - 1"
    )
    fly.add_argument("--host", default="127.0.0.1", help="the vehicles' address")
    fly.add_argument("--rate", type=float, default=100.0, help="setpoints per second")
    fly.add_argument(
        "--link-timeout",
        type=float,
        default=0.5,
        help="seconds a vehicle (or its rigid body) may go unheard in flight before the team "
        "holds, then lands",
    )
    fly.add_argument(
        "--duration", type=float, default=None, help="seconds of flight (default the mission's)"
    )
    fly.add_argument("--out", default=None, help="output directory (default results/NAME-fly)")
    fly.add_argument("--no-figures", action="store_true", help="skip fly_tracks.png")
    fly.add_argument("--mcap", action="store_true", help="also write fly.mcap (Foxglove)")
    fly.add_argument(
        "--hover-thrust",
        default=None,
        help="normalised hover thrust without the payload (PX4's MPC_THR_HOVER), one for all "
        "or one per vehicle comma-separated: calibrates attitude setpoints' thrust",
    )
    fly.add_argument(
        "--mocap",
        default=None,
        metavar="SYSTEM",
        help="forward motion capture to the vehicles as external vision: vicon, optitrack, "
        "qualisys, vrpn, nokov, mock, ... (libmotioncapture)",
    )
    fly.add_argument(
        "--mocap-option",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="the motion-capture system's connection option (hostname=..., repeatable)",
    )
    fly.add_argument(
        "--mocap-bodies",
        default=None,
        help="each vehicle's rigid body, comma-separated (default uav1,uav2,...)",
    )
    fly.add_argument(
        "--setpoints",
        choices=("attitude", "position"),
        default="attitude",
        help="attitude: the team's own laws fly the vehicles (SET_ATTITUDE_TARGET); position: "
        "their autopilots' position loops do (SET_POSITION_TARGET_LOCAL_NED)",
    )
    export = sub.add_parser("export", help="write a run's log in another format")
    export.add_argument("run_dir", help="a run's output directory")
    export.add_argument("--csv", action="store_true", help="the log tables as CSV")
    sub.add_parser("schema", help="print the JSON Schema of scenario files")
    sub.add_parser("scenarios", help="list the built-in scenarios")
    bench = sub.add_parser("bench", help="print benchmark figures, one JSON object per line")
    bench.add_argument(
        "target",
        choices=["sim", "flight", "loop", "env", "campaign", "log"],
        help="sim: the simulator alone; flight: simulator + motion capture + flight stack; "
        "loop: the whole closed loop with the planner; env: the Gymnasium environment; "
        "campaign: missions on a LocalCluster; log: a 200-UAV run's log and figures",
    )
    bench.add_argument("--sizes", type=int, nargs="+", default=None, help="UAV counts")
    bench.add_argument("--steps", type=int, default=20_000, help="steps per timing")
    bench.add_argument(
        "--missions", type=int, default=64, help="campaign: missions per timing (64)"
    )
    bench.add_argument("--jobs", type=int, default=2, help="campaign: Dask workers (2)")
    bench.add_argument(
        "--parts", action="store_true", help="loop: also each box alone, per call (parts_us)"
    )
    bench.add_argument(
        "--num-envs",
        type=int,
        default=0,
        help="env: also the vector environment of this many missions, and Gymnasium's "
        "AsyncVectorEnv (one process per core)",
    )
    return parser


def _show_compile_notices() -> None:
    """Print the ``tetherlift.compile`` logger's notices (a slow first compilation) on
    stderr, once per process."""
    notices = logging.getLogger("tetherlift.compile")
    if not notices.handlers:
        handler = logging.StreamHandler(sys.stderr)
        handler.setFormatter(logging.Formatter("tetherlift: %(message)s"))
        notices.addHandler(handler)
        notices.setLevel(logging.INFO)


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit code."""
    args = _parser().parse_args(argv)
    _show_compile_notices()
    if not getattr(args, "allow_code", False):
        return _dispatch(args)
    from tetherlift.scenarios.plugin_code import ALLOW_CODE_ENV

    before = os.environ.get(ALLOW_CODE_ENV)
    os.environ[ALLOW_CODE_ENV] = "1"  # inherited by a campaign's and a sweep's workers
    try:
        return _dispatch(args)
    finally:
        if before is None:
            del os.environ[ALLOW_CODE_ENV]
        else:
            os.environ[ALLOW_CODE_ENV] = before


def _dispatch(args) -> int:
    """The command ``args`` names; a bad input or a diverged run is one line on stderr."""
    try:
        if args.command == "demo":
            from tetherlift.cli import demo

            return demo.run(args.duration)
        if args.command == "run":
            from tetherlift.cli import run

            return run.run(
                args.scenario,
                args.out,
                figures=not args.no_figures,
                animate=args.animate,
                settings=args.settings,
                rerun=args.rerun,
                mcap=args.mcap,
            )
        if args.command == "sweep":
            from tetherlift.cli import sweep

            return sweep.run(args.scenario, args.settings, args.out, args.jobs)
        if args.command == "fig4":
            from tetherlift.cli import fig4

            return fig4.run(args.out, args.jobs)
        if args.command == "experiment":
            from tetherlift.cli import experiment

            return experiment.run()
        if args.command == "compare":
            from tetherlift.cli import compare

            return compare.run(
                args.scenarios, args.planners, args.controllers, args.random, args.out, args.jobs
            )
        if args.command == "campaign":
            from tetherlift.cli import campaign

            return campaign.run(
                args.campaign, args.out, args.jobs, args.scheduler, not args.no_progress
            )
        if args.command == "report":
            from tetherlift.cli import report

            return report.run(args.campaign_dir)
        if args.command == "replay":
            from tetherlift.cli import replay

            return replay.run(args.run_dir, args.web, args.port, not args.no_open, args.host)
        if args.command == "fly":
            from tetherlift.cli import fly

            return fly.run(
                args.scenario,
                args.base_port,
                args.host,
                args.rate,
                args.duration,
                args.out,
                figures=not args.no_figures,
                mcap=args.mcap,
                setpoints=args.setpoints,
                mocap=args.mocap,
                mocap_options=args.mocap_option,
                mocap_bodies=args.mocap_bodies,
                hover_thrust=args.hover_thrust,
                link_timeout_s=args.link_timeout,
            )
        if args.command == "sitl":
            from tetherlift.cli import sitl

            return sitl.run(
                args.scenario,
                args.base_port,
                args.host,
                args.duration,
                args.latency_ms * 1e-3,
                args.jitter_ms * 1e-3,
                args.loss,
                args.vision_timeout,
                args.out,
            )
        if args.command == "export":
            from tetherlift.cli import export

            return export.run(args.run_dir, args.csv)
        if args.command == "schema":
            from tetherlift.cli import schema

            return schema.run()
        if args.command == "scenarios":
            from tetherlift.scenarios.config import builtin_names

            print("\n".join(builtin_names()))
            return EXIT_OK
        from tetherlift.cli import bench

        if not 1 <= args.steps <= 10**8:
            raise ConfigError(f"--steps: must be in [1, 1e8], got {args.steps}")
        default = (200,) if args.target == "log" else bench.DEFAULT_SIZES
        sizes = args.sizes if args.sizes else default
        if any(not 3 <= n <= 4096 for n in sizes):
            raise ConfigError(f"--sizes: every UAV count must be in [3, 4096], got {sizes}")
        return bench.run(
            args.target,
            sizes=sizes,
            steps=args.steps,
            missions=args.missions,
            jobs=args.jobs,
            parts=args.parts,
            num_envs=args.num_envs,
        )
    except ConfigError as err:
        print(f"tetherlift: error: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except SimulationDiverged as err:
        print(f"tetherlift: {err}", file=sys.stderr)
        return EXIT_DIVERGED
    except BrokenPipeError:  # the reader left (tetherlift schema | head): no traceback
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())  # Python's final flush must not fail again
        return EXIT_OK


if __name__ == "__main__":
    raise SystemExit(main())
