"""phyphox Acoustic Stopwatch exports: Excel and CSV, built here in phyphox's layout
(one table per export set, quoted headers, NaN padding, metadata sheets), read by the library
and by ``analyze``, which give e with its interval from the event times alone."""

from __future__ import annotations

import io
import json

import numpy as np
import pytest
from cli_support import run_cli
from sound_support import phyphox_csv_table, phyphox_csv_zip, phyphox_xlsx, stopwatch_sets

from lifter_lib import LifterError
from lifter_lib import sound as A
from lifter_lib.sound import synth as S
from lifter_lib.sound.analysis import _analyze_times
from lifter_lib.sound.phyphox import read_phyphox

TIMES, _ = S.drop_impacts(0.4, 0.8, release_time=1.3, min_interval=0.03)


def test_times_alone_give_e_with_interval():
    a = _analyze_times(TIMES)
    r = a.restitution
    assert a.ok and r.ci95[0] <= r.estimate <= r.ci95[1]
    assert r.drag_corrected == pytest.approx(0.8, abs=1e-6)  # rendered with drag, e = 0.8
    assert np.isnan(a.impacts.confidence).all() and a.info.kind == "events"


@pytest.mark.parametrize("how", ["xlsx", "csv-zip-comma", "csv-zip-tab", "csv-zip-semicolon",
                                 "csv-zip-tab-decimal-comma", "csv-zip-semicolon-decimal-comma", "single-csv"])
def test_export_is_read(tmp_path, how):
    sets = stopwatch_sets(TIMES)
    if how == "xlsx":
        data, name = phyphox_xlsx(sets), "Acoustic Stopwatch 2026-12-14 10-00-00.xlsx"
    elif how == "single-csv":
        data, name = phyphox_csv_table(sets["Event list"]).encode(), "Event list.csv"
    else:
        parts = how.split("-")
        sep = {"comma": ",", "tab": "\t", "semicolon": ";"}[parts[2]]
        dec = "," if how.endswith("decimal-comma") else "."
        data, name = phyphox_csv_zip(sets, sep, dec), "Acoustic Stopwatch 2026-12-14 10-00-00.zip"
    path = tmp_path / name
    path.write_bytes(data)
    ev = read_phyphox(path)
    assert ev.table == "Event list"
    assert np.allclose(ev.times, TIMES, rtol=1e-8, atol=1e-9)
    for a in (A.analyze(path), A.analyze(data, name=name)):
        assert a.ok and a.restitution.estimate == pytest.approx(_analyze_times(TIMES).restitution.estimate, abs=1e-7)


def test_excel_resaved_by_a_spreadsheet_program(tmp_path):
    """A student may open the export and save it again (shared strings, cell references)."""
    from openpyxl import Workbook

    wb = Workbook()
    ws = wb.active
    ws.title = "Event list"
    ws.append(["Event time (s)", "Interval (s)"])
    for t in TIMES:
        ws.append([float(t), None])
    wb.create_sheet("Metadata Device").append(["property", "value"])
    wb.save(tmp_path / "resaved.xlsx")
    assert np.allclose(read_phyphox(tmp_path / "resaved.xlsx").times, TIMES)


def test_cli_on_phyphox_files(tmp_path):
    (tmp_path / "run.xlsx").write_bytes(phyphox_xlsx(stopwatch_sets(TIMES)))
    p = run_cli("analyze", str(tmp_path / "run.xlsx"), "--json")
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    assert d["kind"] == "events" and d["restitution"]["ci95"][0] < d["restitution"]["estimate"]
    assert len(d["impacts"]) == TIMES.size and d["impacts"][0]["confidence"] is None
    t = run_cli("analyze", str(tmp_path / "run.xlsx"))
    assert t.returncode == 0 and "event times" in t.stdout and "restitution e =" in t.stdout
    # a click track exported by phyphox is not a bouncing ball: no e, exit code 1
    clicks = 0.5 + 0.25 * np.arange(12)
    (tmp_path / "clicks.zip").write_bytes(phyphox_csv_zip(stopwatch_sets(clicks)))
    c = run_cli("analyze", str(tmp_path / "clicks.zip"))
    assert c.returncode == 1 and "not a bouncing ball" in c.stdout


def test_bad_exports_give_one_line(tmp_path):
    only_simple = {"Simple": stopwatch_sets(TIMES)["Simple"]}
    cases = {
        "simple.xlsx": (phyphox_xlsx(only_simple), "no 'Event time (s)' column (found Simple: Start (s), Stop (s)"),
        "empty.csv": (b"", "empty"),
        "header.csv": (b'"Event time (s)"\n', "is empty"),
        "words.csv": (b'"Event time (s)"\n0.1\nhello\n', "row 3"),
        "back.csv": (b'"Event time (s)"\n0.5\n0.2\n0.9\n', "must increase"),
        "broken.xlsx": (b"PK\x03\x04" + bytes(100), "not a readable Excel file"),
        "binary.csv": (bytes(range(256)), "not a phyphox export"),
    }
    for name, (data, msg) in cases.items():
        (tmp_path / name).write_bytes(data)
        with pytest.raises(LifterError, match=msg.replace("(", r"\(").replace(")", r"\)")) as info:
            A.analyze(tmp_path / name)
        assert "\n" not in str(info.value), name
    # NaN padding and too few events: a clear result, no e
    few = A.analyze(io.BytesIO(b'"Event time (s)","Interval (s)"\n1.0E0,NaN\n1.5E0,5.0E-1\nNaN,NaN\n'),
                    name="few.csv")
    assert few.status == "few-impacts" and few.restitution is None
