"""Drive the course's notebooks in JupyterLab with headless Chromium (Playwright for Python).

Shared by tests/test_browser.py and bench/browser.py. Nothing in the repository is written:
JupyterLab serves a temporary copy of the notebooks, with its settings, workspaces and runtime
files in the same temporary folder.

* The server listens on 127.0.0.1, on a free port, with a random token.
* The browser is the system's Chromium (Debian package ``chromium``), launched through
  Playwright's ``executable_path``; Playwright's own browser download is never used.
* Settings switch off the news/update prompt, autosave and the notebook's windowing (so every
  cell is in the page). A kernel-selection dialog, should one appear, is answered with the
  notebook's own kernel; a news toast is declined.
"""

from __future__ import annotations

import json
import os
import secrets
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from dataclasses import dataclass, field
from pathlib import Path

CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync",
                 "--no-first-run", "--disable-quic", "--disable-extensions",
                 "--disable-default-apps", "--mute-audio"]

#: user settings written for the test server (JupyterLab 4 plugin ids)
LAB_SETTINGS = {
    "@jupyterlab/apputils-extension/notification.jupyterlab-settings":
        {"fetchNews": "false", "checkForUpdates": False},
    "@jupyterlab/docmanager-extension/plugin.jupyterlab-settings": {"autosave": False},
    "@jupyterlab/notebook-extension/tracker.jupyterlab-settings": {"windowingMode": "none"},
}

CELL_TIMEOUT_S = 300      # longest a single chapter may take to run all its cells
REDRAW_TIMEOUT_S = 30     # longest a slider move may take to redraw its figure
BUDGET_MS = 300           # issue 7: slider move to redrawn figure, per view
MAX_STEPS = 15            # key presses tried until a view's figure differs


def chromium_path() -> str | None:
    """The system Chromium, or None."""
    for name in ("chromium", "chromium-browser", "google-chrome"):
        p = shutil.which(name)
        if p:
            return p
    return None


def missing_requirements() -> str | None:
    """Why the browser test cannot run here, or None when it can."""
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        return "Playwright for Python is not installed (pip install playwright)"
    if chromium_path() is None:
        return "no Chromium on PATH (apt-get install chromium)"
    return None


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class LabServer:
    """JupyterLab serving ``root`` on 127.0.0.1 with a random port and token (context manager)."""

    def __init__(self, root: Path, work: Path, config_dir: Path | None = None):
        self.root, self.work = Path(root), Path(work)
        self.config_dir = Path(config_dir) if config_dir else self.work / "config"
        self.port = _free_port()
        self.token = secrets.token_hex(16)
        self.proc: subprocess.Popen | None = None
        self.log_path = self.work / "jupyterlab.log"

    @property
    def base(self) -> str:
        return f"http://127.0.0.1:{self.port}"

    def url(self, notebook: str) -> str:
        return f"{self.base}/lab/tree/{notebook}?token={self.token}&reset"

    def __enter__(self) -> LabServer:
        settings = self.work / "lab-settings"
        for rel, value in LAB_SETTINGS.items():
            p = settings / rel
            p.parent.mkdir(parents=True, exist_ok=True)
            p.write_text(json.dumps(value))
        env = dict(os.environ)
        env.update({
            "JUPYTERLAB_SETTINGS_DIR": str(settings),
            "JUPYTERLAB_WORKSPACES_DIR": str(self.work / "lab-workspaces"),
            "JUPYTER_RUNTIME_DIR": str(self.work / "runtime"),
            "JUPYTER_CONFIG_DIR": str(self.config_dir),
            "JUPYTER_DATA_DIR": str(self.work / "data"),
            "IPYTHONDIR": str(self.work / "ipython"),
        })
        # The kernels must draw with the inline backend, as a student's do: the test plugin's
        # MPLBACKEND=Agg would make plt.show() draw nothing in the browser.
        env.pop("MPLBACKEND", None)
        cmd = [sys.executable, "-m", "jupyterlab", "--no-browser",
               "--ServerApp.ip=127.0.0.1", f"--ServerApp.port={self.port}",
               "--ServerApp.port_retries=0", f"--IdentityProvider.token={self.token}",
               f"--ServerApp.root_dir={self.root}", "--ServerApp.allow_remote_access=False",
               "--LabApp.news_url=None",
               "--LabApp.check_for_updates_class=jupyterlab.NeverCheckForUpdate",
               "--LabApp.expose_app_in_browser=True"]
        if hasattr(os, "geteuid") and os.geteuid() == 0:
            cmd.append("--allow-root")  # CI and containers run as root
        self._log = open(self.log_path, "w")  # noqa: SIM115 - closed in __exit__
        self.proc = subprocess.Popen(cmd, cwd=self.work, env=env, stdout=self._log,
                                     stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
        deadline = time.monotonic() + 90
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError(f"JupyterLab exited ({self.proc.returncode}): {self.log_tail()}")
            try:
                with urllib.request.urlopen(f"{self.base}/api/status?token={self.token}", timeout=2):
                    return self
            except OSError:
                time.sleep(0.3)
        self.__exit__(None, None, None)
        raise RuntimeError(f"JupyterLab did not answer within 90 s: {self.log_tail()}")

    def log_tail(self, n: int = 2000) -> str:
        try:
            return self.log_path.read_text()[-n:]
        except OSError:
            return ""

    def __exit__(self, *exc):
        if self.proc and self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self._log.close()


# ----- in-page JavaScript (window.jupyterapp exists because of expose_app_in_browser) ------------
_JS_STATE = """() => {
  const w = window.jupyterapp && window.jupyterapp.shell.currentWidget;
  if (!w || !w.content || !w.content.model || !w.sessionContext) return null;
  const sc = w.sessionContext, kernel = sc.session && sc.session.kernel;
  const cells = [];
  const m = w.content.model.cells;
  for (let i = 0; i < m.length; i++) {
    const c = m.get(i);
    if (c.type !== 'code') { cells.push(null); continue; }
    const outs = [];
    for (let j = 0; j < c.outputs.length; j++) outs.push(c.outputs.get(j).toJSON());
    cells.push({count: c.executionCount, outputs: outs});
  }
  return {ready: sc.isReady, kernel: kernel ? kernel.name : null,
          status: kernel ? kernel.status : null, dirty: w.context.model.dirty, cells};
}"""

# Arms a one-shot timer on slider ``idx`` of cell ``cell``: t0 at the keydown on the handle, t1
# when the cell's output area shows a redrawn image (a new <img>, or a new src on one) and the
# image has been decoded. ``differs`` says whether the new image's data differs from every image
# shown before, i.e. whether the figure changed (a redraw can repeat the same picture).
_JS_ARM = """([cell, idx]) => {
  const cellEl = document.querySelectorAll('.jp-Notebook .jp-Cell')[cell];
  const handle = cellEl.querySelectorAll('.widget-slider')[idx].querySelector('.noUi-handle');
  const out = cellEl.querySelector('.jp-Cell-outputArea') || cellEl;
  const imgs = Array.from(out.querySelectorAll('img'));
  const oldSrc = new Map(imgs.map(i => [i, i.src]));
  const srcs = new Set(imgs.map(i => i.src));
  const rec = window.__lifterTimer = {t0: null, t1: null, differs: null, images: imgs.length};
  Object.defineProperty(rec, 'out', {value: out, enumerable: false});
  Object.defineProperty(rec, 'srcs', {value: srcs, enumerable: false});
  handle.addEventListener('keydown', () => { if (rec.t0 === null) rec.t0 = performance.now(); },
                          {capture: true, once: true});
  const check = () => {
    if (rec.differs !== null) return;
    for (const img of out.querySelectorAll('img')) {
      if (img.src && (!oldSrc.has(img) || oldSrc.get(img) !== img.src)) {
        rec.differs = !srcs.has(img.src);
        img.decode().catch(() => null).then(() => { rec.t1 = performance.now(); obs.disconnect(); });
        return;
      }
    }
  };
  const obs = new MutationObserver(check);
  obs.observe(out, {subtree: true, childList: true, attributes: true, attributeFilter: ['src']});
  return imgs.length;
}"""


# Once the kernel is idle again: do the images now shown differ from those before the move?
_JS_SETTLED = """() => {
  const rec = window.__lifterTimer;
  const now = Array.from(rec.out.querySelectorAll('img')).map(i => i.src);
  return {images: now.length, differs: now.some(s => !rec.srcs.has(s))};
}"""


@dataclass
class ViewResult:
    notebook: str
    cell: int
    slider: str
    value_before: str
    value_after: str
    changed: bool                                 # the figure's image differs after the moves
    latency_ms: float | None                      # key press to redrawn figure, first move
    latencies_ms: list[float] = field(default_factory=list)  # every timed move
    has_figure: bool = True                       # the view showed an image before the move
    steps: int = 1                                # key presses until the picture differed
    inert: list[str] = field(default_factory=list)  # sliders tried first that changed nothing


@dataclass
class ChapterResult:
    notebook: str
    run_s: float
    errors: list[str] = field(default_factory=list)
    stderr: list[str] = field(default_factory=list)
    views: list[ViewResult] = field(default_factory=list)
    screenshots: list[str] = field(default_factory=list)
    dialogs: list[str] = field(default_factory=list)


class LabDriver:
    """One headless Chromium on one :class:`LabServer`; open chapters one at a time."""

    def __init__(self, server: LabServer, shots: Path, moves: int = 1):
        self.server, self.shots, self.moves = server, Path(shots), moves
        self.shots.mkdir(parents=True, exist_ok=True)

    def __enter__(self) -> LabDriver:
        from playwright.sync_api import sync_playwright

        self._pw = sync_playwright().start()
        self.browser = self._pw.chromium.launch(executable_path=chromium_path(), headless=True,
                                                args=CHROMIUM_ARGS)
        self.context = self.browser.new_context(viewport={"width": 1400, "height": 1000})
        return self

    def __exit__(self, *exc):
        try:
            self.context.close()
            self.browser.close()
        finally:
            self._pw.stop()

    # -- dialogs ---------------------------------------------------------------------------
    def _answer_dialogs(self, page, seen: list[str]) -> None:
        """Accept a kernel-selection dialog (keeping the preselected python3) and decline news."""
        dlg = page.locator(".jp-Dialog")
        if dlg.count() and dlg.first.is_visible():
            title = dlg.first.locator(".jp-Dialog-header").inner_text().strip()
            seen.append(title)
            if "kernel" in title.lower():
                sel = dlg.first.locator("select")
                if sel.count():
                    options = sel.first.locator("option").all_inner_texts()
                    pick = next((o for o in options if "Python 3" in o), None)
                    if pick:
                        sel.first.select_option(label=pick)
            dlg.first.locator(".jp-Dialog-button.jp-mod-accept").first.click()
        toast = page.locator(".jp-Notification-Toast:has-text('news')")
        if toast.count():
            seen.append("news toast: " + toast.first.inner_text().strip()[:80])
            toast.first.locator("button:has-text('No')").first.click()

    def _state(self, page):
        return page.evaluate(_JS_STATE)

    def _wait(self, page, pred, what: str, timeout_s: float, dialogs: list[str]):
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            self._answer_dialogs(page, dialogs)
            st = self._state(page)
            if st is not None and pred(st):
                return st
            page.wait_for_timeout(200)
        raise TimeoutError(f"timed out after {timeout_s:.0f} s waiting for {what}; "
                           f"last state: {json.dumps(self._state(page))[:500]}")

    # -- one chapter -----------------------------------------------------------------------
    def run_chapter(self, notebook: str) -> ChapterResult:
        page = self.context.new_page()
        res = ChapterResult(notebook, 0.0)
        try:
            page.goto(self.server.url(notebook), wait_until="domcontentloaded", timeout=60_000)
            self._wait(page, lambda s: s["ready"] and s["status"] == "idle",
                       "the kernel to be idle", 120, res.dialogs)
            t0 = time.monotonic()
            self._run_all(page)
            st = self._wait(page, lambda s: s["status"] == "idle" and all(
                c is None or c["count"] is not None for c in s["cells"]),
                "every cell to finish", CELL_TIMEOUT_S, res.dialogs)
            res.run_s = time.monotonic() - t0
            for i, c in enumerate(st["cells"]):
                for o in (c or {}).get("outputs", []):
                    if o.get("output_type") == "error":
                        res.errors.append(f"cell {i + 1}: {o.get('ename')}: {o.get('evalue')}")
                    elif o.get("output_type") == "stream" and o.get("name") == "stderr":
                        res.stderr.append(f"cell {i + 1}: {str(o.get('text'))[:200]}")
            widget_cells = [i for i, c in enumerate(st["cells"]) if c and any(
                "application/vnd.jupyter.widget-view+json" in o.get("data", {})
                for o in c["outputs"])]
            self._wait_widgets(page, widget_cells)
            stem = Path(notebook).stem
            shot = self.shots / f"{stem}.png"
            page.screenshot(path=str(shot))
            res.screenshots.append(str(shot))
            for i in widget_cells:
                v = self._move_slider(page, notebook, i, self.moves)
                if v is not None:
                    res.views.append(v)
                    vshot = self.shots / f"{stem}-cell{i + 1:02d}.png"
                    self._cell_screenshot(page, i, vshot)
                    res.screenshots.append(str(vshot))
        finally:
            page.close()
        return res

    def _cell_screenshot(self, page, i: int, path: Path) -> None:
        """Screenshot one cell whole: a cell taller than the window gets a taller window."""
        cell = page.locator(".jp-Notebook .jp-Cell").nth(i)
        size = page.viewport_size
        box = cell.bounding_box()
        if box and box["height"] > size["height"] - 200:
            page.set_viewport_size({"width": size["width"],
                                    "height": min(6000, int(box["height"]) + 300)})
            page.wait_for_timeout(300)
        try:
            cell.scroll_into_view_if_needed()
            cell.screenshot(path=str(path))
        finally:
            page.set_viewport_size(size)

    def _run_all(self, page) -> None:
        """Run > Run All Cells, through the menu bar as a person would."""
        page.locator(".lm-MenuBar-itemLabel", has_text="Run").first.click()
        page.locator(".lm-Menu-itemLabel", has_text="Run All Cells").first.click()

    def _wait_widgets(self, page, cells: list[int]) -> None:
        """Wait until each widget output has been rendered (slider views in the DOM)."""
        deadline = time.monotonic() + 60
        for i in cells:
            cell = page.locator(".jp-Notebook .jp-Cell").nth(i)
            while cell.locator(".jupyter-widgets").count() == 0:
                if time.monotonic() > deadline:
                    raise TimeoutError(f"widgets of cell {i + 1} never rendered")
                page.wait_for_timeout(200)

    def _move_slider(self, page, notebook: str, i: int, moves: int = 1) -> ViewResult | None:
        """Move a slider of view (cell) ``i`` until its figure changes; time every redraw.

        The first slider is tried first. A small move may redraw the same picture (a detector
        threshold that finds the same impacts over 10 dB, say), so each slider is stepped three
        times one way, back past the start, then in bigger jumps (PageUp/PageDown are five
        steps); a slider that never changes the picture is reported in ``inert`` and the next
        slider of the view is tried.
        """
        cell = page.locator(".jp-Notebook .jp-Cell").nth(i)
        sliders = cell.locator(".widget-slider")
        if sliders.count() == 0:
            return None
        has_figure = cell.locator(".jp-Cell-outputArea img").count() > 0
        result = None
        inert: list[str] = []
        latencies: list[float] = []
        steps = 0
        for j in range(sliders.count() if has_figure else 1):
            slider = sliders.nth(j)
            slider.scroll_into_view_if_needed()
            lab = slider.locator(".widget-label")
            label = lab.first.inner_text().strip() if lab.count() else f"slider {j + 1}"
            readout = slider.locator(".widget-readout").first
            before = readout.inner_text().strip() if readout.count() else ""
            handle = slider.locator(".noUi-handle").first
            # noUiSlider rounds its aria values (0.025 shows as "0.0"): they can only tell "at the
            # maximum" when min < max there.
            lo, now, top = (handle.get_attribute(a) for a in
                            ("aria-valuemin", "aria-valuenow", "aria-valuemax"))
            at_max = None not in (lo, now, top) and float(lo) < float(top) and float(now) >= float(top)
            fwd, back = ("ArrowLeft", "ArrowRight") if at_max else ("ArrowRight", "ArrowLeft")
            big = {"ArrowRight": "PageUp", "ArrowLeft": "PageDown"}
            plan = [fwd] * 3 + [back] * 6 + [big[back]] * 2 + [big[fwd]] * 4
            changed, seen = False, [before]
            for key in plan[:MAX_STEPS] if has_figure else []:
                value = readout.inner_text().strip() if readout.count() else ""
                rec, _ = self._press_and_time(page, j, handle, readout, value, [key], cell=i)
                steps += 1
                if readout.count() and readout.inner_text().strip() == value:
                    continue  # at a limit: the key did not move the slider
                seen.append(readout.inner_text().strip() if readout.count() else "")
                if rec is None or rec["t1"] is None or rec["t0"] is None:
                    break  # moved, but no figure was redrawn within REDRAW_TIMEOUT_S
                latencies.append(round(rec["t1"] - rec["t0"], 1))
                if self._settled(page)["differs"]:
                    changed = True
                    break
            after = readout.inner_text().strip() if readout.count() else ""
            result = ViewResult(notebook, i + 1, label, before, after, changed,
                                latencies[0] if latencies else None, latencies, has_figure, steps)
            if changed or not has_figure:
                break
            inert.append(f"{label} (tried {', '.join(seen)})")
        result.inert = inert
        if result.changed:
            keys = ["ArrowRight", "ArrowLeft"]
            j = len(inert)  # sliders are tried in order; the one that changed the figure
            handle = sliders.nth(j).locator(".noUi-handle").first
            readout = sliders.nth(j).locator(".widget-readout").first
            for move in range(1, moves):  # further timed moves for the bench, alternating
                value = readout.inner_text().strip() if readout.count() else ""
                rec, _ = self._press_and_time(page, j, handle, readout, value,
                                              keys[::-1] if move % 2 else keys, cell=i)
                if rec is None or rec["t1"] is None or rec["t0"] is None:
                    break
                result.latencies_ms.append(round(rec["t1"] - rec["t0"], 1))
                self._settled(page)
        return result

    def _settled(self, page) -> dict:
        """Wait for the kernel to finish the redraw; compare the images with those before."""
        self._wait(page, lambda s: s["status"] == "idle", "the kernel after a redraw", 60, [])
        page.wait_for_timeout(150)
        return page.evaluate(_JS_SETTLED)

    def _press_and_time(self, page, j, handle, readout, value, keys, cell):
        """Press the first key that moves slider ``j`` of view ``cell``; return (timer, key used)."""
        used = keys[0]
        for key in keys:
            used = key
            page.evaluate(_JS_ARM, [cell, j])
            handle.focus()
            handle.press(key)
            t_moved = time.monotonic() + 2
            while time.monotonic() < t_moved and readout.count() and \
                    readout.inner_text().strip() == value:
                page.wait_for_timeout(20)
            if not readout.count() or readout.inner_text().strip() != value:
                break
        else:
            if readout.count():
                return None, used  # no key moved the slider: nothing to wait for
        t_end = time.monotonic() + REDRAW_TIMEOUT_S
        rec = None
        while time.monotonic() < t_end:
            rec = page.evaluate("() => window.__lifterTimer")
            if rec and rec["t1"] is not None:
                break
            page.wait_for_timeout(20)
        return rec, used


def copy_notebooks(paths, root: Path) -> list[str]:
    """Copy the notebooks into the server's temporary root; return their names."""
    root.mkdir(parents=True, exist_ok=True)
    names = []
    for p in paths:
        shutil.copy(p, root / Path(p).name)
        names.append(Path(p).name)
    return names


def run_chapters(paths, work: Path, moves: int = 1) -> list[ChapterResult]:
    """Serve copies of ``paths`` and run each chapter in the browser; return the results.

    ``moves``: how many times each view's first slider is moved (alternating directions).
    """
    work = Path(work)
    root = work / "root"
    names = copy_notebooks(paths, root)
    with LabServer(root, work) as server, LabDriver(server, work / "screenshots", moves) as driver:
        return [driver.run_chapter(n) for n in names]


def summary(results: list[ChapterResult]) -> dict:
    """The JSON object bench/browser.py prints."""
    import statistics

    views = [{"notebook": v.notebook, "cell": v.cell, "slider": v.slider,
              "from": v.value_before, "to": v.value_after, "changed": v.changed,
              "steps": v.steps, "has_figure": v.has_figure, "inert_sliders": v.inert,
              "latency_ms": max(v.latencies_ms) if v.latencies_ms else None,
              "median_ms": statistics.median(v.latencies_ms) if v.latencies_ms else None,
              "moves_ms": v.latencies_ms} for r in results for v in r.views]
    for v in views:  # the ratio bench scripts print: slowest redraw / the 300 ms budget
        v["ratio_to_budget"] = None if v["latency_ms"] is None else round(v["latency_ms"] / BUDGET_MS, 3)
    lat = [v["latency_ms"] for v in views if v["latency_ms"] is not None]
    return {"views": views, "max_latency_ms": max(lat) if lat else None,
            "budget_ms": BUDGET_MS, "within_budget": bool(lat) and max(lat) < BUDGET_MS,
            "max_ratio_to_budget": round(max(lat) / BUDGET_MS, 3) if lat else None,
            "chapters": [{"notebook": r.notebook, "run_all_s": round(r.run_s, 2),
                          "errors": r.errors, "dialogs": r.dialogs} for r in results],
            "screenshots": [s for r in results for s in r.screenshots]}
