"""Slider move to redrawn figure, in a real browser, for every interactive view of the course.

    python bench/browser.py [--moves N] [--quick] [CHAPTER ...]

Runs the browser test (``tests/test_browser.py``: JupyterLab on 127.0.0.1, headless Chromium) in
one process, without the microphone test, and reads the latencies it records. Each chapter (or
those whose names start with a CHAPTER argument) runs in full mode, as a student runs it (the test
flag is 0; ``--quick`` keeps it at 1, which shortens the chapters' long batches and leaves the
views as they are). In each view every slider is moved until its figure changes, then the first
slider N - 1 more times (default N = 8, alternating directions). Each move is timed inside the
page, from the key press on the slider to the decoded new figure. A view's ``median_ms`` and
``latency_ms`` (slowest move) are over all its timed moves; the budgets are 100 ms and 200 ms.

Baselines, measured on the same server in the same run (notebooks the test writes), once before
the chapters and once after them (the machine's load drifts during a run); each baseline's median
and slowest move are over the moves of both runs:

* ``baseline``: a one-line plot through the course's own pipeline (:class:`lifter_lib.widgets.LiveApp`),
  the floor under every view; each view's ``ratio_to_baseline`` is its median over this one's;
* ``transports``: the same precomputed PNG (Chapter 5's figure) sent three ways, so only the
  transport differs: an Output widget re-displaying it, an ``ipywidgets.Image`` whose value is
  replaced, and a display update of a plain PNG output (what LiveApp does);
* ``interact``: a small figure through ``ipywidgets.interact`` and ``plt.show`` (the tests'
  fixture chapter), the classic way.

The last line printed is one JSON object:
{"views": [{"notebook", "cell", "slider", "changed", "moves", "median_ms", "latency_ms", "moves_ms",
            "median_ratio_to_budget", "worst_ratio_to_budget", "ratio_to_baseline", "sliders", ...}],
 "baseline": {...}, "transports": {name: {...}}, "interact": {...}, "budget_ms": {"median", "worst"},
 "max_median_ms", "max_latency_ms", "within_budget", "chapters": [...], "screenshots": [...]}.
Run it alone: the machine's other work shows up in the numbers.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
FIXTURE = "99-fixture-chapter.ipynb"
BASELINE = "98-baseline-views.ipynb"
#: the views of the baseline notebook by cell number (tests/test_browser.py, BASELINE_VIEWS)
BASELINE_CELLS = {2: "baseline", 3: "output widget", 4: "image widget", 5: "display update"}


def run_browser_test(moves: int, quick: bool, chapters: list[str], summary: Path) -> int:
    """Run tests/test_browser.py (no microphone) with ``moves`` timed moves per view; its exit code."""
    select = "not microphone"
    if chapters:
        select += " and (" + " or ".join([*chapters, "fixture", "baseline"]) + ")"
    env = {**os.environ, "LIFTER_BROWSER_MOVES": str(moves), "LIFTER_BROWSER_SUMMARY": str(summary),
           "LIFTER_UNDER_TEST": "1" if quick else "0",
           "PYTHONPATH": os.pathsep.join(filter(None, [str(REPO), os.environ.get("PYTHONPATH")]))}
    cmd = [sys.executable, "-m", "pytest", "tests/test_browser.py", "-m", "browser", "-n", "0",
           "-p", "no:cacheprovider", "-q", "-k", select]
    return subprocess.run(cmd, cwd=REPO, env=env, stdout=sys.stderr, check=False).returncode


def _merged(runs: list[dict]) -> dict:
    """One baseline view timed in several runs: its first run's record, with the median and the
    slowest move over the moves of all runs, and each run's median (``run_medians_ms``)."""
    if not runs:
        return {}
    moves = [ms for v in runs for ms in v["moves_ms"]]
    first = {k: v for k, v in runs[0].items() if not k.endswith("ratio_to_budget")}
    return {**first, "moves": len(moves), "moves_ms": moves, "median_ms": round(statistics.median(moves), 1),
            "latency_ms": max(moves), "run_medians_ms": [v["median_ms"] for v in runs]}


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--moves", type=int, default=8, help="timed moves of each view's first slider (default 8)")
    ap.add_argument("--quick", action="store_true", help="run the chapters under the test flag (shorter batches)")
    ap.add_argument("chapters", nargs="*", help="only chapters whose file name starts with one of these")
    args = ap.parse_args(argv)
    summary = Path(tempfile.mkdtemp(prefix="lifter-browser-")) / "summary.json"
    code = run_browser_test(max(1, args.moves), args.quick, args.chapters, summary)
    if not summary.is_file():
        print(json.dumps({"error": f"the browser test wrote no summary (pytest exit code {code})"}))
        return 2
    out = json.loads(summary.read_text())
    views = out.pop("views")
    out["views"] = [v for v in views if v["notebook"] not in (FIXTURE, BASELINE)]
    extra = {}  # the baselines run before the chapters and again after them: each view's moves of both runs
    for v in views:
        if v["notebook"] == BASELINE:
            extra.setdefault(v["cell"], []).append(v)
    out["baseline"] = {"what": "one-line plot through LiveApp", **_merged(extra.get(2, []))}
    out["transports"] = {BASELINE_CELLS[c]: _merged(v) for c, v in extra.items() if c != 2}
    interact = [v for v in views if v["notebook"] == FIXTURE]
    out["interact"] = {"what": "small figure through ipywidgets.interact and plt.show", **interact[0]} if interact else None
    timed = [v for v in out["views"] if v["moves"]]
    out["max_median_ms"] = max((v["median_ms"] for v in timed), default=None)
    out["max_latency_ms"] = max((v["latency_ms"] for v in timed), default=None)
    out["within_budget"] = bool(timed) and all(v["median_ratio_to_budget"] <= 1 and v["worst_ratio_to_budget"] <= 1
                                               for v in timed)
    bl = out["baseline"].get("median_ms")
    for v in out["views"]:  # how many times the pipeline's floor each view takes
        v["ratio_to_baseline"] = round(v["median_ms"] / bl, 2) if bl and v["median_ms"] else None
    rows = [(f"{v['notebook'][:30]} cell {v['cell']}", v) for v in out["views"]]
    rows += [(f"baseline: {k}", v) for k, v in [("LiveApp one line", out["baseline"]), *out["transports"].items(),
                                               ("interact", out["interact"] or {})]]
    for label, v in rows:
        runs = f" (runs: {v['run_medians_ms']} ms)" if len(v.get("run_medians_ms", [])) > 1 else ""
        print(f"{label:42s} median {v.get('median_ms')} ms, worst {v.get('latency_ms')} ms "
              f"over {v.get('moves')} moves{runs}", file=sys.stderr)
    print(json.dumps(out))
    return code


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
