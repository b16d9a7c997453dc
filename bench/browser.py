"""Slider move to redrawn figure, in a real browser, for every interactive view of the course.

    python bench/browser.py [--moves N] [NOTEBOOK ...]

Serves a temporary copy of notebooks/ (or the notebooks named) with JupyterLab on 127.0.0.1,
opens each chapter in headless Chromium, runs all cells, moves the first slider of each
interactive view and measures, inside the page, the time from the key press on the slider to the
decoded new figure image. Each view's first slider is moved N times (default 5, alternating
directions); a view's latency_ms is the slowest of its moves. Screenshots go to a temporary folder (its path is in the output).
The budget is 300 ms per view. A baseline view (one small line plot) runs on the same server,
to separate the pipeline's share from the chapter's drawing. The last line printed is one JSON object:
{"views": [{"notebook", "cell", "slider", "from", "to", "changed", "latency_ms", "median_ms",
            "moves_ms", "ratio_to_budget", "ratio_to_baseline", ...}, ...], "max_ratio_to_budget",
 "baseline": {...},
 "max_latency_ms", "budget_ms", "within_budget", "chapters": [...], "screenshots": [...]}.
The driver is shared with tests/test_browser.py (tests/browser_support.py).
"""

from __future__ import annotations

import json
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "tests"))

from browser_support import missing_requirements, run_chapters, summary  # noqa: E402
from instructor_support import FIXTURE_NAME, fixture_chapter  # noqa: E402


def main(argv: list[str]) -> int:
    import argparse

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--moves", type=int, default=5, help="slider moves per view (default 5)")
    ap.add_argument("notebooks", nargs="*", type=Path)
    args = ap.parse_args(argv)
    why = missing_requirements()
    if why:
        print(json.dumps({"error": why}))
        return 2
    paths = args.notebooks or sorted((REPO / "notebooks").glob("*.ipynb"))
    if not paths:
        print(json.dumps({"error": "no notebooks to run"}))
        return 2
    work = Path(tempfile.mkdtemp(prefix="lifter-browser-"))
    # baseline: a one-axis figure (tests' fixture chapter), run last, to show how much of each
    # latency is the Jupyter/widget/browser pipeline rather than the chapter's own drawing
    (work / "baseline-src").mkdir()
    base = fixture_chapter(work / "baseline-src")
    results = run_chapters([*paths, base], work, moves=max(1, args.moves))
    out = summary([r for r in results if r.notebook != FIXTURE_NAME])
    bl = summary([r for r in results if r.notebook == FIXTURE_NAME])["views"]
    out["baseline"] = {"what": "one small line plot, same pipeline", **bl[0]} if bl else None
    if bl and bl[0]["median_ms"]:
        for v in out["views"]:  # how many times the pipeline's own cost each view takes
            v["ratio_to_baseline"] = round(v["median_ms"] / bl[0]["median_ms"], 2) if v["median_ms"] else None
    for v in out["views"]:
        print(f"{v['notebook']:32s} cell {v['cell']:3d}  {v['slider']:24s} "
              f"max {v['latency_ms']} ms, median {v['median_ms']} ms, moves {v['moves_ms']}",
              file=sys.stderr)
    print(json.dumps(out))
    return 0 if all(v["changed"] for v in out["views"]) and not any(
        c["errors"] for c in out["chapters"]) else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
