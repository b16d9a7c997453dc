"""The command line: ``python -m lifter_lib COMMAND ...`` (``--help`` lists the commands).

Every user mistake (bad option, bad file, bad parameter) ends in one line on stderr and exit
code 2; nothing is written except files the user named, and no file is overwritten without
``--force``.
"""

from __future__ import annotations

import argparse
import json
import os
import sys

from .errors import LifterError


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are a single line (no usage dump)."""

    def error(self, message):  # noqa: D401 - argparse API
        raise LifterError(f"{self.prog}: {message} (see --help)")


def _cmd_reproduce(args) -> int:
    from .report import collect_claims, format_table

    claims = collect_claims()
    if args.json:
        print(json.dumps({"claims": [c.as_dict() for c in claims]}, indent=2))
    else:
        print(format_table(claims))
    return 0


# ----- Chapters 5-6: the lifting simulator ----------------------------------------------------
def _cmd_simulate(args) -> int:
    import math

    from .simulator import PRESETS, phase_peak_errors, preset, simulate

    if args.preset not in PRESETS:
        raise LifterError(f"unknown preset {args.preset!r}; choose one of {', '.join(PRESETS)}")
    over = {}
    if args.duration is not None:
        if not (math.isfinite(args.duration) and 0 < args.duration <= 600):
            raise LifterError(f"--duration must be in (0, 600] s, got {args.duration:g}")
        over["duration"] = args.duration
    if args.hr is not None:
        if not math.isfinite(args.hr):
            raise LifterError(f"--hr must be a finite height in metres, got {args.hr}")
        over["hr"] = ((0.0, args.hr),)
    if args.plot:
        check_output_path(args.plot, args.force)
    result = simulate(preset(args.preset, **over))
    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        from .plots.lifting import plot_run

        fig = plot_run(result)
        fig.savefig(args.plot, dpi=120)
    if args.json:
        d = result.as_dict()
        d["preset"] = args.preset
        if result.setup.controller == "controller1":
            d["phases"] = [{"Hr": h, "mean_apex_last_2s": m if m == m else None, "peak_error": e if e == e else None}
                           for h, m, e in phase_peak_errors(result)]
        print(json.dumps(d))
    else:
        c = result.collisions
        print(f"preset {args.preset}: {result.status}"
              + (f" at {result.lost_time:.3f} s ({result.lost_reason})" if result.status == "lost" else "")
              + f", {len(c)} hits in {result.setup.duration:g} s")
        print(f"{'time [s]':>9} {'hit [mm]':>9} {'apex [m]':>9}")
        for t, y, a in zip(c.time, c.hit_height, c.apex, strict=True):
            print(f"{t:9.4f} {y * 1e3:9.2f} {a:9.4f}")
        if result.setup.controller == "controller1":
            for h, m, e in phase_peak_errors(result):
                print(f"Hr {h:g} m: mean apex over the phase's last 2 s {m:.4f} m, error {e * 1e3:+.1f} mm")
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="python -m lifter_lib",
                description="The lifter course: receding horizon control for lifting a ping-pong ball.")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    r = sub.add_parser("reproduce", help="recompute every paper claim the course reproduces")
    r.add_argument("--json", action="store_true", help="print one JSON object instead of a table")
    r.set_defaults(func=_cmd_reproduce)

    # ----- Chapters 5-6
    sim = sub.add_parser("simulate", help="simulate lifting the ball (presets fig9, fig10, fig11, open-loop)")
    sim.add_argument("--preset", required=True, help="fig9, fig10, fig11 or open-loop")
    sim.add_argument("--duration", type=float, help="simulated time [s] (preset's default otherwise)")
    sim.add_argument("--hr", type=float, help="a constant desired height Hr [m] instead of Section 5's 0.25/0.4 m")
    sim.add_argument("--json", action="store_true", help="print one JSON object")
    sim.add_argument("--plot", metavar="OUT.png", help="save a figure of the run")
    sim.add_argument("--force", action="store_true", help="overwrite the --plot file")
    sim.set_defaults(func=_cmd_simulate)

    return p


def check_output_path(path: str, force: bool) -> str:
    """Refuse to overwrite ``path`` unless ``force``; refuse a missing parent folder."""
    path = os.fspath(path)
    if os.path.exists(path) and not force:
        raise LifterError(f"{path} exists; pass --force to overwrite it")
    parent = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(parent):
        raise LifterError(f"folder {os.path.dirname(path) or '.'} does not exist")
    return path


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        if not getattr(args, "func", None):
            parser.print_help()
            return 0
        return int(args.func(args) or 0)
    except LifterError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except (OSError, RuntimeError, ArithmeticError, ValueError, TypeError) as exc:
        if os.environ.get("LIFTER_DEBUG"):
            raise
        print(f"error: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 2
