"""The "under test" flag, and the pytest plugin behind the test command (``-p lifter_lib.course.testing``).

When pytest starts, :func:`pytest_configure` sets two variables that every notebook kernel
started by the tests inherits:

* ``MPLBACKEND=Agg``: no window ever opens, in CI or on a laptop;
* ``LIFTER_UNDER_TEST=1``: notebooks read it through :func:`under_test` and shorten their longest
  batches (and say so in the text).

Each notebook is executed once per test run, by nbval, and that one run is shared with the
exercise and student-version tests (``tests/instructor_support.py`` reads it) and, in the full
suite, with the browser test (``tests/conftest.py`` has nbval run the chapter in a kernel of
JupyterLab, which the browser then opens):

* the plugin moves nbval's notebook cells to the front of the run, so they run before the tests
  that read their records;
* every kernel nbval starts gets a fresh IPython profile whose startup file calls
  :func:`install_kernel_recorder`. Inside the kernel that records, as JSON lines, each executed
  notebook cell (recognised by the digest of its source; whether it raised) and each
  ``checks.ex...`` call (arguments and result);
* just before the first cell whose student version holds a stub runs, the kernel forks: the copy,
  whose state is exactly that of a student kernel at that cell, runs the student versions of the
  remaining cells until one raises, records which and what, and exits. The real kernel then runs
  the solution cell as usual. So the student version is tested without executing the chapter a
  second time.

Importing this module changes nothing; only pytest's hooks and a kernel started with
:data:`RUN_ENV` set do.
"""

from __future__ import annotations

import ast
import base64
import contextlib
import functools
import hashlib
import importlib
import inspect
import io
import json
import os
import pickle
import random
import shutil
import signal
import sys
import tempfile
import textwrap
import time
import types
from pathlib import Path

from ..errors import LifterError
from . import checks
from .student import CODE_STUB, student_notebook

# nbformat, nbval and IPython are imported where they are used: the course imports this module
# for under_test(), and a plain install of lifter_lib need not have them.

FLAG = "LIFTER_UNDER_TEST"
#: names the JSON file that tells a test kernel what to record and where (see :func:`recording_env`)
RUN_ENV = "LIFTER_NOTEBOOK_RUN"
#: seconds the forked student probe may take, as nbval's ``--nbval-cell-timeout``
PROBE_TIMEOUT = 300.0

_STARTUP = ("from lifter_lib.course.testing import install_kernel_recorder\n"
            "install_kernel_recorder()\n")


def under_test() -> bool:
    """True when the notebook runs under the test command.

    Returns
    -------
    bool
        Whether the environment variable ``LIFTER_UNDER_TEST`` is ``"1"``.
    """
    return os.environ.get(FLAG) == "1"


def source_digest(source: str) -> str:
    """A short digest of a cell's source, used to match executed cells with notebook cells.

    Parameters
    ----------
    source : str
        The cell source exactly as sent to the kernel.

    Returns
    -------
    str
        The first 16 hex digits of its SHA-1.
    """
    if not isinstance(source, str):
        raise LifterError(f"source_digest: source must be text, got {type(source).__name__}")
    return hashlib.sha1(source.encode("utf-8")).hexdigest()[:16]


def executed_cells(nb) -> list[int]:
    """Indices of the cells of ``nb`` that a kernel executes: code cells that are not blank.

    Parameters
    ----------
    nb : nbformat.NotebookNode
        A notebook.

    Returns
    -------
    list of int
        Cell indices, in order (IPython runs a blank cell without any event, so it is not counted).
    """
    cells = getattr(nb, "cells", None) if not isinstance(nb, dict) else nb.get("cells")
    if not isinstance(cells, list) or not all(isinstance(c, dict) for c in cells):
        raise LifterError(f"executed_cells: nb must be a notebook (nbformat.read), got {type(nb).__name__}")
    return [i for i, c in enumerate(cells)
            if c.get("cell_type") == "code" and isinstance(c.get("source"), str) and c["source"].strip()]


# ----- inside the kernel ------------------------------------------------------------------------
class _NotebookPickler(pickle.Pickler):
    """Pickles a function defined in the notebook (a check may take the student's function) as its
    source and the notebook globals the source names: modules by name, other notebook functions in
    the same way, any other value as itself (a value that cannot be pickled is left out). The test
    process rebuilds it by ``exec``."""

    def reducer_override(self, obj):
        if isinstance(obj, types.ModuleType):
            return (importlib.import_module, (obj.__name__,))
        if not (isinstance(obj, types.FunctionType) and obj.__module__ == "__main__"):
            return NotImplemented
        src = textwrap.dedent(inspect.getsource(obj))
        names = {n.id for n in ast.walk(ast.parse(src)) if isinstance(n, ast.Name)} - {obj.__name__}
        env = {}
        for n in sorted(names & set(obj.__globals__)):
            try:
                _dumps(obj.__globals__[n])
            except Exception:  # noqa: BLE001 - a value that cannot be pickled is left out
                continue
            env[n] = obj.__globals__[n]
        return (eval, (f"exec(compile({src!r}, '<notebook>', 'exec')) or {obj.__name__}", env))


def _dumps(obj) -> bytes:
    buf = io.BytesIO()
    _NotebookPickler(buf).dump(obj)
    return buf.getvalue()


class _KernelRecorder:
    """Records cells and check calls of one kernel and runs the student probe (see the module doc)."""

    def __init__(self, shell, spec: dict):
        self.shell = shell
        self.spec = spec
        self.events = Path(spec["events"])
        self.cell = -1  # index of the cell being executed, counting code cells from 0
        self.stack: list[bool] = []  # per run_cell in progress: is it a notebook cell?
        self.in_probe = False

    def write(self, event: dict) -> None:
        if self.in_probe:
            return
        with self.events.open("a", encoding="utf-8") as f:
            f.write(json.dumps(event) + "\n")

    def wrap_checks(self) -> None:
        for name, fn in checks.exercise_checks().items():
            setattr(checks, name, self._wrap(name, fn, checks.CheckResult))

    def _wrap(self, name, fn, result_type):
        @functools.wraps(fn)
        def recorded(*args, **kwargs):
            res = fn(*args, **kwargs)
            try:
                payload = base64.b64encode(_dumps((args, kwargs))).decode()
            except Exception:  # an argument that cannot be pickled: record the result only
                payload = None
            self.write({"event": "check", "cell": self.cell, "check": name, "ok": bool(res),
                        "is_result": isinstance(res, result_type),
                        "message": str(getattr(res, "message", res)), "args": payload})
            return res

        return recorded

    def pre_run_cell(self, info) -> None:
        # A notebook cell is a later cell's exact source (nbval and nbclient send each code cell
        # as it is, in order); anything else (a silent request, a nested run_cell) is not counted.
        digest = source_digest(info.raw_cell)
        expected = self.spec["digests"]
        nxt = next((j for j in range(self.cell + 1, len(expected)) if expected[j] == digest), None)
        counted = not info.silent and nxt is not None
        self.stack.append(counted)
        if not counted:
            return
        self.cell = nxt
        probe = self.spec.get("probe")
        if probe and probe["cell"] == self.cell:
            self.write(self.run_probe(probe, digest))

    def post_run_cell(self, result) -> None:
        if not (self.stack and self.stack.pop()):
            return
        err = result.error_before_exec or result.error_in_exec
        self.write({"event": "cell", "cell": self.cell, "digest": self.spec["digests"][self.cell],
                    "ok": bool(result.success), "error": type(err).__name__ if err else None})

    def run_probe(self, probe: dict, digest: str) -> dict:
        """Fork; the child runs the student cells from ``probe['cell']`` on until one raises."""
        event = {"event": "probe", "cell": probe["cell"],
                 "digests": [source_digest(s) for s in probe["sources"]]}
        if digest != probe["at_digest"]:
            return {**event, "failure": "the cell to probe at is not the expected solution cell"}
        if not hasattr(os, "fork"):
            return {**event, "failure": "os.fork is not available on this platform"}
        out = self.events.with_name("probe-result.json")
        state = random.getstate()  # the random module reseeds itself in a forked child
        try:
            pid = os.fork()
        except OSError as exc:
            return {**event, "failure": f"os.fork failed: {exc}"}
        if pid == 0:  # the child: never returns into the kernel's loop
            try:
                self.in_probe = True
                random.setstate(state)
                _probe_child(self.shell, probe, out)
            finally:
                os._exit(0)
        status = _wait_child(pid, float(self.spec.get("timeout", PROBE_TIMEOUT)))
        if status is not None:
            return {**event, "failure": status}
        if not out.is_file():
            return {**event, "failure": "the probe wrote no result"}
        return {**event, **json.loads(out.read_text(encoding="utf-8"))}


def _probe_child(shell, probe: dict, out: Path) -> None:
    """In the forked child: silence every channel to the client, run the cells, write the verdict."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    os.dup2(devnull, 2)
    sys.stdout = sys.stderr = io.StringIO()
    kernel = getattr(shell, "kernel", None)
    if kernel is not None:  # comms and display data go out through the session: drop them
        kernel.session.send = lambda *a, **k: None
    shell.display_pub.publish = lambda *a, **k: None
    verdict = {"first_error": None, "ename": None, "evalue": None}
    for i, source in enumerate(probe["sources"], start=probe["cell"]):
        try:
            code = compile(shell.transform_cell(source), f"<student cell {i}>", "exec")
            exec(code, shell.user_global_ns, shell.user_ns)  # noqa: S102 - the course's own cell
        except BaseException as exc:  # noqa: BLE001 - what the student would see, whatever it is
            verdict = {"first_error": i, "ename": type(exc).__name__, "evalue": str(exc)[:500]}
            break
    tmp = out.with_suffix(".tmp")
    tmp.write_text(json.dumps(verdict), encoding="utf-8")
    tmp.replace(out)


def _wait_child(pid: int, timeout: float) -> str | None:
    """Wait for the probe child; None when it exited normally, else what went wrong.

    On a timeout, or when the wait itself is interrupted (nbval interrupts a cell that runs too
    long), the child is killed, so it never outlives the probe.
    """
    deadline = time.monotonic() + timeout
    try:
        while True:
            done, status = os.waitpid(pid, os.WNOHANG)
            if done:
                return None if os.WIFEXITED(status) else f"the probe died (wait status {status})"
            if time.monotonic() > deadline:
                break
            time.sleep(0.01)
    except BaseException:
        os.kill(pid, signal.SIGKILL)
        os.waitpid(pid, 0)
        raise
    os.kill(pid, signal.SIGKILL)
    os.waitpid(pid, 0)
    return f"the probe took longer than {timeout:g} s and was stopped"


def install_kernel_recorder() -> None:
    """Start recording in this IPython kernel; called by the test profile's startup file.

    Does nothing unless the environment variable :data:`RUN_ENV` names a run description
    (written by :func:`recording_env`). Then it wraps every ``lifter_lib.course.checks.ex...``
    function so that its calls are recorded, and records each executed cell.
    """
    spec_path = os.environ.get(RUN_ENV)
    if not spec_path:
        return
    spec = json.loads(Path(spec_path).read_text(encoding="utf-8"))
    try:
        from IPython import get_ipython

        shell = get_ipython()
        rec = _KernelRecorder(shell, spec)
        rec.wrap_checks()
        shell.events.register("pre_run_cell", rec.pre_run_cell)
        shell.events.register("post_run_cell", rec.post_run_cell)
    except Exception as exc:  # tell the tests instead of leaving them with no records
        with Path(spec["events"]).open("a", encoding="utf-8") as f:
            f.write(json.dumps({"event": "hook-error", "error": f"{type(exc).__name__}: {exc}"}) + "\n")


# ----- the run description, written before a kernel starts ---------------------------------------
def probe_plan(nb) -> dict | None:
    """Where the student probe of notebook ``nb`` starts, and the student cells it runs.

    Parameters
    ----------
    nb : nbformat.NotebookNode
        A solution notebook.

    Returns
    -------
    dict or None
        ``{"cell", "at_digest", "sources"}``: the position (among the :func:`executed_cells` of
        the student version) of its first cell holding a stub, the digest of the solution cell at
        that position, and the student sources from there on. None when the student version has
        no code stub, cannot be made (its own tests say why), or its cells before the stub are
        not the solution's own.
    """
    try:
        student, _ = student_notebook(nb, "notebook")
    except LifterError:
        return None
    sol = [nb.cells[i].source for i in executed_cells(nb)]
    stu = [student.cells[i].source for i in executed_cells(student)]
    first = next((i for i, s in enumerate(stu) if CODE_STUB[1] in s), None)
    # the student's cells before the stub must be the solution's own, in order (a removed
    # discussion cell there would change the state): else there is no exact probe
    if first is None or first >= len(sol) or stu[:first] != sol[:first]:
        return None
    return {"cell": first, "at_digest": source_digest(sol[first]), "sources": stu[first:]}


def recording_env(notebook: Path, run_dir: Path):
    """Within the block, kernels started by this process record into ``run_dir``.

    Writes ``run_dir/run.json`` (what to record, where, and the student probe of ``notebook``),
    and an IPython profile whose startup file calls :func:`install_kernel_recorder`; sets
    ``IPYTHONDIR`` and :data:`RUN_ENV` for the block and restores them after it.

    Parameters
    ----------
    notebook : pathlib.Path
        The solution notebook the kernel will run.
    run_dir : pathlib.Path
        An empty folder for this one run; the kernel appends its records to ``events.jsonl``.

    Returns
    -------
    contextlib.AbstractContextManager
        The block (``with recording_env(...):``); it yields ``run_dir``.

    Raises
    ------
    LifterError
        When ``notebook`` is not an existing file or ``run_dir`` is not a path.
    """
    if not (isinstance(notebook, Path) and notebook.is_file()):
        raise LifterError(f"recording_env: notebook must be the path of a notebook file, got {notebook!r}"[:200])
    if not isinstance(run_dir, Path):
        raise LifterError(f"recording_env: run_dir must be a pathlib.Path, got {run_dir!r}"[:200])
    return _recording_env(notebook, run_dir)


@contextlib.contextmanager
def _recording_env(notebook: Path, run_dir: Path):
    """:func:`recording_env` once its arguments are checked."""
    import nbformat

    run_dir.mkdir(parents=True, exist_ok=True)
    startup = run_dir / "ipython" / "profile_default" / "startup"
    startup.mkdir(parents=True, exist_ok=True)
    (startup / "00-lifter-recorder.py").write_text(_STARTUP, encoding="utf-8")
    events = run_dir / "events.jsonl"
    events.touch()
    nb = nbformat.read(notebook, as_version=4)
    spec = {"notebook": notebook.name, "events": str(events), "timeout": PROBE_TIMEOUT,
            "digests": [source_digest(nb.cells[i].source) for i in executed_cells(nb)],
            "probe": probe_plan(nb)}
    (run_dir / "run.json").write_text(json.dumps(spec), encoding="utf-8")
    saved = {k: os.environ.get(k) for k in ("IPYTHONDIR", RUN_ENV)}
    os.environ["IPYTHONDIR"] = str(run_dir / "ipython")
    os.environ[RUN_ENV] = str(run_dir / "run.json")
    try:
        yield run_dir
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


# ----- the pytest hooks ---------------------------------------------------------------------------
_SESSION: dict = {"root": None, "runs": {}, "open": None, "scheduled": set()}


def _is_nbval_cell(item) -> bool:
    try:
        from nbval.plugin import IPyNbCell
    except ImportError:
        return False
    return isinstance(item, IPyNbCell)


def nbval_runs() -> dict:
    """``{notebook path: run folder}`` for every notebook whose nbval kernel started in this run.

    Returns
    -------
    dict
        Resolved notebook paths to the folders their kernels record into (see :func:`recording_env`).
    """
    return dict(_SESSION["runs"])


def nbval_scheduled() -> set:
    """Notebooks whose every code cell nbval runs in this session (so nbval executes them in full).

    Returns
    -------
    set of pathlib.Path
        Resolved notebook paths, known once collection has finished.
    """
    return set(_SESSION["scheduled"])


def _close_env() -> None:
    if _SESSION["open"] is not None:
        _SESSION["open"].close()
        _SESSION["open"] = None


def pytest_configure(config) -> None:  # noqa: ARG001 - pytest hook signature
    """Set the Agg backend and the under-test flag before any notebook kernel starts."""
    os.environ["MPLBACKEND"] = "Agg"
    os.environ[FLAG] = "1"
    _SESSION.update(root=None, runs={}, open=None, scheduled=set())


def pytest_collection_modifyitems(session, config, items) -> None:  # noqa: ARG001
    """Run nbval's notebook cells first (in their order), then every other test (in its order)."""
    import nbformat

    items[:] = sorted(items, key=lambda item: not _is_nbval_cell(item))
    _group_for_workers(items)
    if hasattr(config, "workerinput"):  # a pytest-xdist worker: the longest groups go first
        items[:] = sorted(items, key=_schedule_rank)
    cells: dict = {}
    for item in items:
        if _is_nbval_cell(item):
            cells.setdefault(Path(item.path).resolve(), set()).add(item.name)
    for path, names in cells.items():
        nb = nbformat.read(path, as_version=4)
        if len(names) == sum(c.cell_type == "code" for c in nb.cells):
            _SESSION["scheduled"].add(path)


def _group_for_workers(items) -> None:
    """Tell pytest-xdist (``-n``, ``--dist loadgroup``) what must run in one worker process.

    A chapter's nbval cells and the tests that read its shared run (those using the
    ``notebook_runs`` fixture with that chapter, or a check of that chapter, as a parameter) form
    one group, so the run is made once and read where it was made. A test marked with its own
    ``xdist_group`` keeps it (a chapter's browser test names its chapter's group). The property
    tests (``test_api_fuzz.py``, ``test_docstrings.py``: no module fixtures) are spread test by
    test; every other file is one group, so its module fixtures are built once. Without xdist
    the marks change nothing.
    """
    import pytest

    for item in items:
        if item.get_closest_marker("xdist_group"):
            continue  # the test chose its group (the browser tests)
        if _is_nbval_cell(item):
            name = "notebook-" + Path(item.path).name[:2]
        elif "notebook_runs" in getattr(item, "fixturenames", ()):
            name = "notebook-" + (_chapter_of(item) or "runs")
        elif Path(item.path).name in _SPREAD:
            continue
        else:
            name = Path(item.path).name
        item.add_marker(pytest.mark.xdist_group(name))


_SPREAD = ("test_api_fuzz.py", "test_docstrings.py")


def _schedule_rank(item) -> int:
    """Where a test's group stands in the workers' queue (``--no-loadscope-reorder``).

    Longest first, so no long group starts last: each chapter's group (its nbval run, the tests
    that read it, and its browser test, which opens that run), then the other browser tests,
    then whole files, then the property tests, one by one, which fill the gaps at the end. All
    the tests of a group share its rank, so the sort keeps nbval's cells before the others.
    """
    mark = item.get_closest_marker("xdist_group")
    if mark is None:
        return 3
    if str(mark.args[0]).startswith("notebook-"):
        return 0
    return 1 if item.get_closest_marker("browser") else 2


def _chapter_of(item) -> str | None:
    """The two-digit chapter a test's parameters name (a notebook ``NN-...ipynb``, a check ``exN_...``)."""
    import re

    for value in getattr(getattr(item, "callspec", None), "params", {}).values():
        text = value.name if isinstance(value, Path) else value if isinstance(value, str) else ""
        m = re.match(r"(\d\d)-.*\.ipynb$", text) or re.match(r"ex(\d)_", text)
        if m:
            return m.group(1).zfill(2)
    return None


def pytest_runtest_setup(item) -> None:
    """Before nbval starts a notebook's kernel (at its first cell), make that kernel record."""
    _close_env()
    if not _is_nbval_cell(item):
        return
    path = Path(item.path).resolve()
    if path in _SESSION["runs"]:
        return
    if _SESSION["root"] is None:
        _SESSION["root"] = Path(tempfile.mkdtemp(prefix="lifter-runs-"))
    run_dir = _SESSION["root"] / f"{len(_SESSION['runs']):02d}-{path.stem}"
    stack = contextlib.ExitStack()
    stack.enter_context(recording_env(path, run_dir))
    _SESSION["open"] = stack
    _SESSION["runs"][path] = run_dir


def pytest_runtest_call(item) -> None:  # noqa: ARG001 - the kernel has started: stop recording others
    """Restore the environment once the kernel is up, so no other kernel records."""
    _close_env()


def pytest_unconfigure(config) -> None:  # noqa: ARG001 - pytest hook signature
    """Remove the run records."""
    _close_env()
    if _SESSION["root"] is not None:
        shutil.rmtree(_SESSION["root"], ignore_errors=True)
    _SESSION.update(root=None, runs={}, scheduled=set())


__all__ = ["FLAG", "RUN_ENV", "executed_cells", "install_kernel_recorder", "nbval_runs",
           "nbval_scheduled", "probe_plan", "recording_env", "source_digest", "under_test"]
