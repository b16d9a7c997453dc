"""The course as a static site that works offline: ``python -m lifter_lib book OUT [--binder OWNER/REPO]``.

Every chapter runs with its solutions (nbclient); the book shows a copy with the solutions stubbed,
the discussions removed and each slider view's first figure, rendered by Jupyter Book 1 with a
local MathJax 3 copy. Heading ids follow JupyterLab's anchors, so links work in both.
"""

from __future__ import annotations

import copy
import json
import os
import re
import shutil
import subprocess
import sys
import tarfile
import tempfile
from pathlib import Path

from ..errors import LifterError
from .chapters import NOTEBOOKS_DIR
from .student import DISCUSSION_TAG, SOLUTION_TAG, student_notebook, tags

VIEW = "application/vnd.jupyter.widget-view+json"
#: a style sheet or script that an output's HTML loads from another host
_EXTERNAL = re.compile(r"<(link|script)\b[^>]*\b(href|src)\s*=\s*[\"']?(https?:)?//[^>]*>(\s*</script>)?", re.I)
MATHJAX = "3.2.2"
#: the parts of MathJax's ``es5/`` folder that the combined ``tex-mml-chtml.js`` loads
_MATHJAX_PARTS = ("tex-mml-chtml.js", "output/chtml/", "input/tex/extensions/", "ui/", "a11y/")
CACHE = Path(os.environ.get("LIFTER_BOOK_CACHE", Path.home() / ".cache" / "lifter-book"))


def jupyter_anchor(title: str) -> str:
    """JupyterLab's anchor of a heading: its text with spaces replaced by ``-`` (myst's slug function)."""
    return title.strip().replace(" ", "-")


def _execute(nb, workdir: Path, name: str):
    """A copy of ``nb`` run with its solutions in ``workdir`` under the test flag."""
    from nbclient import NotebookClient
    from nbclient.exceptions import CellExecutionError

    env = dict(os.environ, LIFTER_UNDER_TEST="1", MPLBACKEND="module://matplotlib_inline.backend_inline")
    nb = copy.deepcopy(nb)
    try:
        NotebookClient(nb, timeout=600, kernel_name="python3",
                       resources={"metadata": {"path": str(workdir)}}).execute(env=env)
    except CellExecutionError as exc:
        raise LifterError(f"{name} failed to execute: {str(exc).strip().splitlines()[-1]}") from None
    return nb


def book_notebook(executed, source, name: str, binder: str | None = None):
    """The page of one chapter: the ``executed`` run with the stubs of ``source`` instead of its
    solutions, without discussions, and a note where a widget view was."""
    import nbformat

    stubs = {c.id: c.source for c in student_notebook(source, name)[0].cells}
    if binder:
        url = f"https://mybinder.org/v2/gh/{binder}/HEAD?urlpath=lab/tree/notebooks/{name}"
        where = f"[on Binder]({url})"
    else:
        where = "on Binder (see the course's README)"
    live = f"live in JupyterLab (`jupyter lab notebooks/{name}`) or {where}"
    notes = {True: f"*Above: this view's first figure, from the executed chapter. Its sliders are {live}.*",
             False: f"*This widget needs a running kernel: it is {live}.*"}
    executed, cells = copy.deepcopy(executed), []
    for cell in executed.cells:
        cell_tags = tags(cell)
        if DISCUSSION_TAG in cell_tags:
            continue
        cells.append(cell)
        if cell.cell_type != "code":
            continue
        if SOLUTION_TAG in cell_tags:
            cell.source, cell.outputs = stubs[cell.id], []
        views = [o for o in cell.outputs if VIEW in o.get("data", {})]
        cell.outputs = [o for o in cell.outputs if o not in views]
        for o in cell.outputs:  # e.g. matplotlib's animation HTML links a CDN's icon font
            if "text/html" in o.get("data", {}):
                o.data["text/html"] = _EXTERNAL.sub("", o.data["text/html"])
        if any("Progress" not in o.data.get("text/plain", "") for o in views):
            figure = any("image/png" in o.get("data", {}) for o in cell.outputs)
            cells.append(nbformat.v4.new_markdown_cell(notes[figure]))
    executed.cells = cells
    executed.metadata.pop("widgets", None)
    return executed


def _mathjax(dest: Path) -> None:
    """Copy MathJax's browser files into ``dest`` from the npm registry's package (cached)."""
    tgz = CACHE / f"mathjax-{MATHJAX}.tgz"
    if not tgz.is_file():
        CACHE.mkdir(parents=True, exist_ok=True)
        npm = shutil.which("npm")
        if npm is None:
            raise LifterError(f"the book needs MathJax {MATHJAX}: install npm, or put mathjax-{MATHJAX}.tgz "
                              f"(npm pack mathjax@{MATHJAX}) into {CACHE}")
        run = subprocess.run([npm, "pack", f"mathjax@{MATHJAX}", "--pack-destination", str(CACHE)],
                             capture_output=True, text=True)
        if run.returncode or not tgz.is_file():
            raise LifterError(f"npm pack mathjax@{MATHJAX} failed: {(run.stderr or run.stdout).strip()[-300:]}")
    with tarfile.open(tgz) as tar:
        for m in tar.getmembers():
            rel = m.name.removeprefix("package/es5/")
            if m.isfile() and (m.name == "package/LICENSE" or rel.startswith(_MATHJAX_PARTS)):
                target = dest / (rel if rel != m.name else "LICENSE")
                target.parent.mkdir(parents=True, exist_ok=True)
                target.write_bytes(tar.extractfile(m).read())


def _config(binder: str | None) -> dict:
    """Jupyter Book's ``_config.yml``, as a dict."""
    cfg = {"title": "lifter: lifting a ping-pong ball", "author": "The lifter course authors",
           "only_build_toc_files": True, "execute": {"execute_notebooks": "off"},
           "parse": {"myst_enable_extensions": ["dollarmath", "amsmath", "colon_fence", "html_image"]},
           "html": {"use_repository_button": bool(binder)},
           "sphinx": {"config": {"mathjax_path": "../_vendor/mathjax/tex-mml-chtml.js",
                                 "myst_heading_anchors": 6, "nb_ipywidgets_js": {},
                                 "myst_heading_slug_func": f"{__name__}.jupyter_anchor"}}}
    if binder:
        cfg["repository"] = {"url": f"https://github.com/{binder}", "path_to_book": "notebooks", "branch": "HEAD"}
        cfg["launch_buttons"] = {"notebook_interface": "jupyterlab", "binderhub_url": "https://mybinder.org"}
    return cfg


def build_book(out, force: bool = False, binder: str | None = None, src: Path = NOTEBOOKS_DIR) -> Path:
    """Execute the chapters of ``src`` and build the site into the folder ``out`` (empty, or with
    ``force`` an earlier build); ``binder`` is ``OWNER/REPO`` for the Binder links. Returns
    ``out/index.html``."""
    import nbformat

    out = Path(out)
    if out.exists() and not (out.is_dir() and not any(out.iterdir())):
        if not force:
            raise LifterError(f"{out} exists; pass --force to replace an earlier book build there")
        if not (out / ".buildinfo").is_file():
            raise LifterError(f"refusing to replace {out}: it is not an earlier book build (no .buildinfo)")
    if binder is not None and (binder.count("/") != 1 or not all(binder.split("/"))):
        raise LifterError(f"--binder must be OWNER/REPO (a GitHub repository), got {binder!r}")
    paths = sorted(Path(src).glob("*.ipynb"))
    if not paths:
        raise LifterError(f"{src} holds no notebooks")
    with tempfile.TemporaryDirectory(prefix="lifter-book-") as tmp:
        book = Path(tmp) / "notebooks"
        if (Path(src) / "figures").is_dir():
            shutil.copytree(Path(src) / "figures", book / "figures")
        book.mkdir(exist_ok=True)
        for p in paths:  # run in the source folder: the capstone reads the chapters' solutions there
            nb = nbformat.read(p, as_version=4)
            nbformat.write(book_notebook(_execute(nb, p.parent, p.name), nb, p.name, binder), book / p.name)
        (book / "_config.yml").write_text(json.dumps(_config(binder), indent=1))
        (book / "_toc.yml").write_text(json.dumps({"format": "jb-book", "root": paths[0].stem,
                                                  "chapters": [{"file": p.stem} for p in paths[1:]]}))
        run = subprocess.run([sys.executable, "-c", "from jupyter_book.cli.main import main; main()",
                              "build", str(book), "--path-output", tmp, "--builder", "html"],
                             capture_output=True, text=True)
        html = Path(tmp) / "_build" / "html"
        if run.returncode or not (html / "index.html").is_file():
            raise LifterError("jupyter-book build failed: " + (run.stderr or run.stdout).strip()[-800:])
        _mathjax(html / "_vendor" / "mathjax")
        if out.exists():
            shutil.rmtree(out)
        shutil.copytree(html, out)
    return out / "index.html"

