"""The command line: ``python -m lifter_lib COMMAND ...`` (``--help`` lists the commands).

A user mistake ends in one line on stderr and exit code 2; no file is overwritten without ``--force``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys

from .errors import LifterError
from .output import _json_safe, figure_target, save_figure


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are a single line (no usage dump)."""

    def error(self, message):  # noqa: D401 - argparse API
        if "expected one argument" in message:  # argparse takes "-inf" or "-1e400" for an option
            message += "; write a value that starts with '-' as --option=VALUE"
        raise LifterError(f"{self.prog}: {message} (see --help)")


def _cmd_reproduce(args) -> int:
    """The ``reproduce`` subcommand: every claim, as a table or JSON."""
    from .report import collect_claims, format_table

    claims = collect_claims()
    if args.json:
        print(json.dumps({"claims": [c.as_dict() for c in claims]}, indent=2))
    else:
        print(format_table(claims))
    return 0


def _plural(n: int, word: str) -> str:
    """``n word`` or ``n words``."""
    return f"{n} {word}{'s' if n != 1 else ''}"


def _cmd_student_version(args) -> int:
    """The ``student-version`` subcommand: one line per file written."""
    from .course.student import build_student_versions

    for w in build_student_versions(args.src, args.out, force=args.force, nbgrader=args.nbgrader):
        if w.path.suffix == ".ipynb" and args.nbgrader:
            print(f"wrote {w.path} (nbgrader source: {_plural(w.stubs, 'solution region')}, "
                  f"{_plural(w.discussions, 'discussion cell')} in answer cells)")
        elif w.path.suffix == ".ipynb":
            gone = f", {_plural(w.discussions, 'discussion cell')} removed" if w.discussions else ""
            print(f"wrote {w.path} ({_plural(w.stubs, 'solution')} replaced by stubs{gone})")
        else:
            print(f"copied {w.path}")
    return 0


def _parse_channel(text):
    """``--channel``: a channel number, or None for 'auto'."""
    if text is None or text.strip().lower() == "auto":
        return None
    try:
        ch = int(text)
    except ValueError:
        raise LifterError(f"--channel must be a channel number (0 = first) or 'auto', got {text!r}") from None
    if ch < 0:
        raise LifterError(f"--channel must be >= 0, got {ch}")
    return ch


def _save_plot(plot, draw, dpi: int) -> None:
    """Draw ``draw()`` without a display (matplotlib's Agg backend) into the checked ``plot``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = draw()
    save_figure(fig, plot, dpi=dpi)
    plt.close(fig)


def _cmd_analyze(args) -> int:
    """The ``analyze`` subcommand (Chapter 4); exit code 1 when no e was estimated."""
    from .sound import analyze
    from .sound.analysis import _text

    channel = _parse_channel(args.channel)
    plot = figure_target(args.plot, args.force) if args.plot is not None else None
    try:
        a = analyze(args.file, channel=channel)
    except LifterError:
        raise
    except Exception as exc:  # whatever the file holds, the user sees one line, never a traceback
        if os.environ.get("LIFTER_DEBUG"):
            raise
        raise LifterError(f"{args.file}: could not analyse it ({type(exc).__name__}: {exc})".split("\n")[0]) from None
    if plot is not None:
        from .plots.acoustics import plot_analysis

        _save_plot(plot, lambda: plot_analysis(a), dpi=110)
    if args.json:
        print(json.dumps(a.as_dict(), indent=1, allow_nan=False))
    else:
        print(_text(a, table=True))
        if plot is not None:
            print(f"plot written to {plot.written()}")
    return 0 if a.ok else 1


def _simulate_overrides(args) -> dict:
    """Check simulate's options before any work; return the preset overrides they ask for."""
    from .sim.simulator import MAX_DURATION

    over = {}
    if args.duration is not None:
        if not (math.isfinite(args.duration) and 0 < args.duration <= MAX_DURATION):
            raise LifterError(f"--duration must be in (0, {MAX_DURATION:g}] s, got {args.duration!r}")
        over["duration"] = args.duration
    if args.hr is not None:
        if args.preset == "open-loop":
            raise LifterError("--hr does not apply to preset open-loop: open control (Section 2.2) holds the "
                              "crank at a constant speed and ignores the desired height Hr")
        if not math.isfinite(args.hr):
            raise LifterError(f"--hr must be a finite height in metres, got {args.hr!r}")
        over["hr"] = ((0.0, args.hr),)
    return over


def _print_run(name: str, result, phases) -> None:
    """The run's status, its collision table and its phases, as ``simulate`` prints them."""
    c = result.collisions
    print(f"preset {name}: {result.describe()}, {len(c)} hits in {result.setup.duration:g} s")
    print(f"{'time [s]':>9} {'hit [mm]':>9} {'apex [m]':>9}")
    for t, y, a in zip(c.time, c.hit_height, c.apex, strict=True):
        print(f"{t:9.4f} {y * 1e3:9.2f} {a:9.4f}")
    for ph in phases:
        print(ph.describe())


def _cmd_simulate(args) -> int:
    """The ``simulate`` subcommand: a preset run, as a table or JSON, and its plot."""
    from .sim.presets import preset
    from .sim.simulator import simulate
    from .sim.summaries import phase_summaries

    over = _simulate_overrides(args)
    setup = preset(args.preset, **over)  # validates the overrides (e.g. --hr against the ceiling)
    plot = figure_target(args.plot, args.force) if args.plot is not None else None
    result = simulate(setup)
    phases = phase_summaries(result) if result.setup.controller == "controller1" else []
    if plot is not None:
        from .plots.lifting import plot_run

        _save_plot(plot, lambda: plot_run(result), dpi=120)
    if args.json:
        d = result.as_dict()
        d["preset"] = args.preset
        if result.setup.controller == "controller1":
            d["phases"] = [p.as_dict() for p in phases]
        if plot is not None:
            d["plot"] = str(plot.path)
        print(json.dumps(_json_safe(d), allow_nan=False))
    else:
        _print_run(args.preset, result, phases)
        if plot is not None:
            print(f"plot written to {plot.written()}")
    return 0


def _cmd_book(args):
    """The ``book`` subcommand."""
    from .course.book import build_book

    print(f"wrote {build_book(args.out, force=args.force, binder=args.binder)}")


def _build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``python -m lifter_lib`` and its subcommands."""
    p = _Parser(prog="python -m lifter_lib",
                description="The lifter course: receding horizon control for lifting a ping-pong ball.")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    r = sub.add_parser("reproduce", help="recompute every paper claim the course reproduces")
    r.add_argument("--json", action="store_true", help="print one JSON object instead of a table")
    r.set_defaults(func=_cmd_reproduce)

    s = sub.add_parser("student-version",
                       help="write student versions (solutions stubbed, discussion cells removed, outputs cleared)")
    s.add_argument("src", metavar="SRC", help="folder of solution notebooks, or one .ipynb file")
    s.add_argument("out", metavar="OUT",
                   help="folder to write into (not SRC or the repository's notebooks/ folder)")
    s.add_argument("--force", action="store_true",
                   help="reuse an existing OUT, replacing only the files generated now")
    s.add_argument("--nbgrader", action="store_true",
                   help="write nbgrader source notebooks (solution, locked test and manually graded cells)")
    s.set_defaults(func=_cmd_student_version)

    a = sub.add_parser(
        "analyze", help="impacts, restitution e and heights from a recording or a phyphox export (Chapter 4)",
        description="Find the impacts of a bouncing ball and estimate e with its 95 % interval.",
        epilog="exit codes: 0 = e estimated; 1 = analysed, but no e (not a bouncing ball, or fewer than 5 "
               "impacts in a row); 2 = bad input (file, option). Lossy codecs (m4a/AAC, MP3, Opus) may shift every "
               "time by their priming delay; intervals and e are unaffected.")
    a.add_argument("file", help="a recording (WAV, FLAC, OGG/Vorbis/Opus, MP3, m4a/AAC, WebM/Opus, ...) or a "
                                "phyphox Acoustic Stopwatch export (.xlsx, or the CSV export: .zip or .csv)")
    a.add_argument("--channel", default=None, metavar="N",
                   help="channel to analyse (0 = first; default 'auto': the one whose impacts decay like a bounce)")
    a.add_argument("--json", action="store_true", help="print one JSON object instead of a table")
    a.add_argument("--plot", metavar="OUT.png",
                   help="also draw the signal, impacts and intervals (.png, .pdf, .svg, ...; no extension: .png)")
    a.add_argument("--force", action="store_true", help="overwrite the --plot file if it exists")
    a.set_defaults(func=_cmd_analyze)

    sim = sub.add_parser("simulate", help="simulate lifting the ball (presets fig9, fig10, fig11, open-loop)")
    sim.add_argument("--preset", required=True, help="fig9, fig10, fig11 or open-loop")
    sim.add_argument("--duration", type=float, help="simulated time [s] (preset's default otherwise)")
    sim.add_argument("--hr", type=float, help="a constant desired height Hr [m] instead of Section 5's 0.25/0.4 m")
    sim.add_argument("--json", action="store_true", help="print one JSON object")
    sim.add_argument("--plot", metavar="OUT.png", help="save a figure of the run (.png, .pdf, .svg, ...; no extension: .png)")
    sim.add_argument("--force", action="store_true", help="overwrite the --plot file")
    sim.set_defaults(func=_cmd_simulate)

    b = sub.add_parser("book", help="build the static HTML site of the executed chapters (needs the book extra)")
    b.add_argument("out", metavar="OUT", help="folder to write the site into (OUT/index.html)")
    b.add_argument("--binder", metavar="OWNER/REPO", help="GitHub repository for the Binder links")
    b.add_argument("--force", action="store_true", help="replace an earlier book build in OUT")
    b.set_defaults(func=_cmd_book)
    return p


def main(argv: list[str] | None = None) -> int:
    """Run the command line: one subcommand, its output on stdout, one error line on stderr.

    Parameters
    ----------
    argv : list of str, optional
        The arguments (default: ``sys.argv[1:]``).

    Returns
    -------
    int
        The exit code: 0 for success, 2 for a user's mistake (bad option, file or value).
    """
    parser = _build_parser()
    try:
        if argv is not None and not (isinstance(argv, (list, tuple)) and all(isinstance(a, str) for a in argv)):
            raise LifterError(f"argv must be a list of strings, got {argv!r}"[:200])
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


__all__ = ["main"]
