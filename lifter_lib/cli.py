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


def _cmd_student_version(args) -> int:
    from .student import build_student_versions

    written = build_student_versions(args.src, args.out, force=args.force)
    for path, stubs in written:
        if path.suffix == ".ipynb":
            print(f"wrote {path} ({stubs} solution{'s' if stubs != 1 else ''} replaced by stubs)")
        else:
            print(f"copied {path}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="python -m lifter_lib",
                description="The lifter course: receding horizon control for lifting a ping-pong ball.")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    r = sub.add_parser("reproduce", help="recompute every paper claim the course reproduces")
    r.add_argument("--json", action="store_true", help="print one JSON object instead of a table")
    r.set_defaults(func=_cmd_reproduce)

    # ----- instructor: student versions (issue 7)
    s = sub.add_parser("student-version",
                       help="write student versions (solutions stubbed, outputs cleared) of notebooks")
    s.add_argument("src", metavar="SRC", help="folder of solution notebooks, or one .ipynb file")
    s.add_argument("out", metavar="OUT",
                   help="folder to write into (not SRC or the repository's notebooks/ folder)")
    s.add_argument("--force", action="store_true",
                   help="reuse an existing OUT, replacing only the notebooks generated now")
    s.set_defaults(func=_cmd_student_version)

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
