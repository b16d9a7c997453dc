"""The command line: help, the reproduction report, one-line errors."""

import json
import subprocess
import sys

import pytest

from lifter_lib.cli import main


def run(*args):
    return subprocess.run([sys.executable, "-m", "lifter_lib", *args], capture_output=True, text=True, timeout=600)


def test_help_lists_commands():
    r = run("--help")
    assert r.returncode == 0
    assert "reproduce" in r.stdout


def test_reproduce_json_has_stroke():
    r = run("reproduce", "--json")
    assert r.returncode == 0, r.stderr
    claims = {c["id"]: c for c in json.loads(r.stdout)["claims"]}
    stroke = claims["stroke_m"]
    assert stroke["paper"] == 0.0579
    assert abs(stroke["reproduced"] - 0.0579) <= 1e-4
    assert stroke["holds"] is True
    for c in claims.values():
        assert set(c) >= {"id", "paper", "reproduced", "holds", "note"}
        assert isinstance(c["holds"], bool)


def test_reproduce_table(capsys):
    assert main(["reproduce"]) == 0
    out = capsys.readouterr().out
    assert "stroke_m" in out and "claims hold" in out


@pytest.mark.parametrize("argv", [["no-such-command"], ["reproduce", "--bogus"]])
def test_bad_options_give_one_line(argv):
    r = run(*argv)
    assert r.returncode != 0
    assert r.stdout == ""
    assert len(r.stderr.strip().splitlines()) == 1
    assert "Traceback" not in r.stderr
