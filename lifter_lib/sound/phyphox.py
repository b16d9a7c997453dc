"""Event times from phyphox's Acoustic Stopwatch exports (a phone as the microphone of Section 2.1).

phyphox writes each export set as a table whose header row names the columns: an Excel sheet per
set (``.xlsx``; short columns padded with the text ``NaN``), a ``.zip`` of ``<set>.csv`` files
(separator ``,``, tab or ``;``, decimal point or comma), or one plain ``.csv``. The times are the
column ``Event time (s)`` of the first table that has one, a set named like "event" first. Its
timestamps come a little after each onset; like a codec's delay, that leaves the intervals alone.
"""

from __future__ import annotations

import csv
import io
import os
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import LifterError, require
from .loading import existing_file, read_bytes

EVENT_COLUMN = "Event time (s)"  #: the column phyphox writes the event times into
PHYPHOX_SUFFIXES = (".xlsx", ".csv", ".zip")


@dataclass(frozen=True)
class PhyphoxEvents:
    """Event times read from a phyphox export (made by :func:`read_phyphox`)."""

    times: np.ndarray
    name: str
    table: str


def _norm(s) -> str:
    return " ".join(str(s).replace("\ufeff", "").strip().strip('"').split()).lower()


def _read_source(source, name: str | None) -> tuple[bytes, str]:
    require(name is None or isinstance(name, str), f"name must be text or None, got {type(name).__name__}")
    if isinstance(source, (str, os.PathLike)):
        path, label = existing_file(source, name)
        raw = path.read_bytes()
        require(len(raw) > 0, f"{label} is empty (0 bytes)")
        return raw, label
    return read_bytes(source, name, "a phyphox export")


def looks_like_phyphox(source, name: str | None = None) -> bool:
    """True when the name of ``source`` (or ``name``) ends in ``.xlsx``, ``.csv`` or ``.zip``."""
    require(name is None or isinstance(name, str), f"name must be text or None, got {type(name).__name__}")
    label = str(name if name is not None else source if isinstance(source, (str, os.PathLike)) else "")
    return label.lower().endswith(PHYPHOX_SUFFIXES)


def _tables_xlsx(raw: bytes, label: str):
    from openpyxl import load_workbook

    try:
        wb = load_workbook(io.BytesIO(raw), read_only=True, data_only=True)
    except Exception:  # openpyxl raises many kinds for a broken file
        raise LifterError(f"{label} is not a readable Excel file (damaged?); export it again from phyphox") from None
    try:
        for ws in wb.worksheets:
            rows = ws.iter_rows(values_only=True)
            yield ws.title, rows
    finally:
        wb.close()


def _csv_rows(text: str):
    lines = text.splitlines()
    head = lines[0] if lines else ""
    counts = {sep: head.count(sep) for sep in (",", ";", "\t")}
    sep = max(counts, key=counts.get) if any(counts.values()) else ","
    rows = csv.reader(lines, delimiter=sep, quotechar='"')
    decimal_comma = sep != ","
    for i, row in enumerate(rows):
        if i == 0 or not decimal_comma:
            yield row
        else:
            yield [c.replace(",", ".") for c in row]


def _decode_text(raw: bytes) -> str:
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        return raw.decode("latin-1")  # decodes any bytes


def _tables(raw: bytes, label: str):
    """(table name, rows) for every table in the export."""
    if raw[:4] == b"PK\x03\x04":
        try:
            z = zipfile.ZipFile(io.BytesIO(raw))
        except zipfile.BadZipFile:
            raise LifterError(f"{label} is not a readable "
                              f"{'Excel' if label.lower().endswith('.xlsx') else 'zip'} file (damaged?); "
                              "export it again from phyphox") from None
        names = z.namelist()
        if "xl/workbook.xml" in names:
            yield from _tables_xlsx(raw, label)
            return
        for n in names:
            if n.lower().endswith(".csv") and not n.startswith("meta/"):
                info = z.getinfo(n)
                require(info.file_size < 200_000_000, f"{label}: {n} is too large ({info.file_size} bytes)")
                yield Path(n).stem, _csv_rows(_decode_text(z.read(n)))
        return
    require(not label.lower().endswith(".xlsx"),
            f"{label} is not a readable Excel file (an .xlsx is a zip archive, this is not one); export it again "
            "from phyphox")
    require(b"\x00" not in raw[:4096], f"{label} is not a phyphox export (binary data, not CSV or Excel)")
    yield Path(label).stem, _csv_rows(_decode_text(raw))


def _column(rows, col: int, label: str, table: str) -> np.ndarray:
    vals = []
    for r, row in enumerate(rows, start=2):
        if row is None or col >= len(row) or row[col] is None:
            continue
        cell = row[col]
        if isinstance(cell, str):
            s = cell.strip()
            if s == "" or s.lower() == "nan":
                continue
            try:
                cell = float(s)
            except ValueError:
                raise LifterError(f"{label}: row {r} of {table!r} holds {s[:30]!r}, not a time") from None
        if isinstance(cell, bool) or not isinstance(cell, (int, float)):
            raise LifterError(f"{label}: row {r} of {table!r} holds {cell!r}, not a time")
        if np.isfinite(cell):
            vals.append(float(cell))
    return np.array(vals, dtype=float)


def read_phyphox(source, name: str | None = None) -> PhyphoxEvents:
    """Event times from a phyphox Acoustic Stopwatch export (``.xlsx``, CSV ``.zip`` or ``.csv``)."""
    raw, label = _read_source(source, name)
    want = _norm(EVENT_COLUMN)
    seen, hits = [], []
    for table, rows in _tables(raw, label):
        if table.lower().startswith("metadata"):
            continue
        header = next(rows, None)
        if not header:
            continue
        names = [_norm(h) for h in header]
        seen.append(f"{table}: " + ", ".join(str(h) for h in header if h is not None))
        if want in names:
            hits.append((table, _column(rows, names.index(want), label, table)))
    hits.sort(key=lambda h: "event" not in h[0].lower())
    found = hits[0] if hits else None
    if found is None:
        what = "; ".join(seen) if seen else "no tables"
        raise LifterError(f"{label} has no {EVENT_COLUMN!r} column (found {what}); export the Acoustic "
                          "Stopwatch's event list from phyphox")
    table, t = found
    require(t.size > 0, f"{label}: the {EVENT_COLUMN!r} column of {table!r} is empty")
    require(bool(np.all(np.diff(t) > 0)), f"{label}: the event times in {table!r} must increase")
    return PhyphoxEvents(t, label, table)

