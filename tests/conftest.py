"""Session fixtures shared by the tests, and where nbval's kernels run.

``notebook_runs`` hands out the one execution of each solution notebook per test session (see
``instructor_support.NotebookRuns``): nbval's run when nbval executed that notebook, otherwise a
recorded run made here once. ``_claims_once`` computes each chapter's reproduce rows once per
session (several tests and the CLI's in-process runs read them; the rows are frozen records).

``worker_lab`` is the one JupyterLab (and Chromium) of this test process
(``browser_support.WorkerLab``). When a chapter's browser test is selected and can run, nbval
runs that chapter in a kernel of this JupyterLab (``browser_support.LabKernel``), collecting
each cell's outputs; the browser test then opens that run instead of executing the chapter
again. The two share the chapter's pytest-xdist group (``notebook-NN``), so one process runs
both, nbval first.
"""

from __future__ import annotations

import copy
import functools
import os

import pytest
from browser_support import LabKernel, NbvalRun, WorkerLab, missing_requirements
from instructor_support import NotebookRuns, repo_notebooks

from lifter_lib.course import testing


@pytest.fixture(scope="session", autouse=True)
def _claims_once():
    from lifter_lib import report

    saved = dict(report.PROVIDERS)
    report.PROVIDERS.update({k: functools.cache(f) for k, f in saved.items()})
    yield
    report.PROVIDERS.update(saved)


@pytest.fixture(scope="session")
def notebook_runs(tmp_path_factory, request):
    runs = NotebookRuns(tmp_path_factory.mktemp("notebook-runs"))
    request.config.stash[_RUNS] = runs
    return runs


_RUNS = pytest.StashKey[NotebookRuns]()


def pytest_terminal_summary(terminalreporter, config):
    """Say which notebooks the tests executed themselves (none when nbval ran them all)."""
    runs = config.stash.get(_RUNS, None)
    if runs is None:
        return
    if runs.own_runs:
        terminalreporter.write_line("notebooks executed by the tests, not by nbval: "
                                    + ", ".join(runs.own_runs))
    if runs.student_executions:
        terminalreporter.write_line("student versions executed (not taken from the shared run): "
                                    + ", ".join(runs.student_executions))


# ----- nbval's runs in this process's JupyterLab, for the browser test ---------------------------
_LAB = pytest.StashKey[WorkerLab]()
_IN_LAB = pytest.StashKey[set]()   # the notebooks (names) nbval runs in the JupyterLab


def _worker_lab(config) -> WorkerLab:
    # config._tmp_path_factory is what the tmp_path_factory fixture returns: hooks cannot ask
    # for fixtures, and nbval's cells (a hook starts their kernel) may need the lab first
    if _LAB not in config.stash:
        config.stash[_LAB] = WorkerLab(config._tmp_path_factory.mktemp("browser"), repo_notebooks(),
                                       config.stash.get(_IN_LAB, set()))
    return config.stash[_LAB]


@pytest.fixture(scope="session")
def worker_lab(request) -> WorkerLab:
    """This test process's JupyterLab and Chromium (each started when first used)."""
    return _worker_lab(request.config)


def pytest_configure(config):
    # registered as a plugin: a conftest's test hooks reach only the tests under its folder, and
    # nbval's cells are in notebooks/
    config.pluginmanager.register(_LabRuns(), "lifter-lab-runs")


class _LabRuns:
    """The hooks that run chosen notebooks' nbval kernels in the JupyterLab (module docstring)."""

    @pytest.hookimpl(trylast=True)
    def pytest_collection_modifyitems(self, config, items):
        """nbval runs in the JupyterLab each notebook whose browser test is selected and can run."""
        chapters = set()
        for item in items:
            name = getattr(getattr(item, "callspec", None), "params", {}).get("name")
            if item.get_closest_marker("browser") and str(name).endswith(".ipynb"):
                chapters.add(name)
        in_lab = {p.name for p in testing.nbval_scheduled()} & chapters
        config.stash[_IN_LAB] = in_lab if in_lab and missing_requirements() is None else set()

    @pytest.hookimpl(hookwrapper=True)
    def pytest_runtest_setup(self, item):
        """At a lab notebook's first cell, nbval's kernel is started in the JupyterLab."""
        name = _lab_notebook(item)
        if name is None or item.parent.kernel is not None:
            yield
            return
        import nbval.plugin

        server = _worker_lab(item.config).server

        def lab_kernel(kernel_name, cwd=None, startup_timeout=60):  # noqa: ARG001 - nbval's call
            # the recorder's variables, which the course's plugin has just set for this kernel
            env = {k: os.environ[k] for k in ("IPYTHONDIR", testing.RUN_ENV) if k in os.environ}
            return LabKernel(server, name, env, startup_timeout)

        saved, nbval.plugin.RunningKernel = nbval.plugin.RunningKernel, lab_kernel
        try:
            yield
        finally:
            nbval.plugin.RunningKernel = saved

    @pytest.hookimpl(hookwrapper=True)
    def pytest_runtest_call(self, item):
        """Keep what nbval saw of a lab notebook's cell: its outputs, and whether it passed."""
        outcome = yield
        name = _lab_notebook(item)
        if name is None:
            return
        runs = _worker_lab(item.config).runs
        if name not in runs:
            nb = copy.deepcopy(item.parent.nb)
            for cell in nb.cells:
                if cell.cell_type == "code":
                    cell.outputs, cell.execution_count = [], None
            runs[name] = NbvalRun(nb)
        run = runs[name]
        i = next(i for i, c in enumerate(item.parent.nb.cells) if c is item.cell)
        run.nb.cells[i].outputs = copy.deepcopy(getattr(item, "test_outputs", []))
        run.ran.add(i)
        if outcome.excinfo is not None:
            run.failed.append(f"cell {i + 1}")

    def pytest_unconfigure(self, config):
        lab = config.stash.get(_LAB, None)
        if lab is not None:
            lab.close()


def _lab_notebook(item) -> str | None:
    """The notebook of an nbval cell that runs in the JupyterLab (else None)."""
    from nbval.plugin import IPyNbCell

    name = item.path.name
    return name if isinstance(item, IPyNbCell) and name in item.config.stash.get(_IN_LAB, ()) else None
