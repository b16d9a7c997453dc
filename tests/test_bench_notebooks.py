"""bench/notebooks.py: full mode (no test flag), its JSON last line, and how it reports a failing
or stalled cell. (It measures time; the tests only check what it reports, never how long.)"""

from __future__ import annotations

import importlib.util
import json
import os
from pathlib import Path

import nbformat
import pytest

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def bench():
    spec = importlib.util.spec_from_file_location("bench_notebooks", REPO / "bench" / "notebooks.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _notebook(tmp_path, *sources) -> Path:
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(s) for s in sources], metadata={
        "kernelspec": {"display_name": "Python 3 (ipykernel)", "language": "python", "name": "python3"}})
    path = tmp_path / "99-bench-fixture.ipynb"
    nbformat.write(nb, path)
    return path


def test_full_mode_and_the_json_report_on_the_last_line(bench, tmp_path, monkeypatch, capsys):
    """main() on a fixture notebook (a chapter would be executed a second time in the suite):
    its kernel sees no test flag, and the last line printed is the JSON report."""
    monkeypatch.setenv("LIFTER_UNDER_TEST", "1")  # the bench must remove it (restored afterwards)
    monkeypatch.setenv("MPLBACKEND", "module://no-such-backend")
    monkeypatch.setenv("PYTHONPATH", os.environ.get("PYTHONPATH", ""))
    path = _notebook(tmp_path, "import os\nassert os.environ.get('LIFTER_UNDER_TEST') is None\n"
                               "assert os.environ['MPLBACKEND'] == 'Agg'")
    monkeypatch.setattr(bench, "chapters", lambda prefixes: [path] if prefixes == ["99"] else [])
    assert bench.main(["99"]) == 0
    assert "LIFTER_UNDER_TEST" not in os.environ and os.environ["MPLBACKEND"] == "Agg"
    out = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert set(out) >= {"notebooks", "total_s", "total_cpu_s", "limit_s", "total_limit_s", "load_avg", "cpus"}
    (row,) = out["notebooks"]
    assert row["name"] == path.name and row["ok"] is True and row["seconds"] > 0
    assert out["total_s"] == row["seconds"] and out["limit_s"] == 30 and out["total_limit_s"] == 150
    assert row["ratio_to_limit"] == pytest.approx(row["seconds"] / 30, abs=1e-2)


def test_chapters_follow_the_course_order(bench):
    names = [p.name for p in bench.chapters([])]
    assert names[:2] == ["00-start-here.ipynb", "01-the-lifting-machine.ipynb"]
    assert [p.name for p in bench.chapters(["05", "07"])] == [n for n in names if n[:2] in ("05", "07")]
    assert all(p.is_file() for p in bench.chapters([]))


def test_a_failing_cell_and_a_stall_are_reported(bench, tmp_path):
    r = bench.run_one(_notebook(tmp_path, "x = 1", "1 / 0"), timeout=120)
    assert not r["ok"] and "ZeroDivisionError" in r["error"]
    r = bench.run_one(_notebook(tmp_path, "import time\ntime.sleep(30)"), timeout=2)
    assert not r["ok"] and r["error"].startswith("stalled")


def test_no_chapter_matches(bench):
    with pytest.raises(SystemExit):
        bench.main(["99-no-such-chapter"])
