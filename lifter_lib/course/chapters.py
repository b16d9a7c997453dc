"""The course's table of contents and its navigation lines (each chapter ends with its own)."""

from __future__ import annotations

import warnings
from pathlib import Path

from ..errors import LifterError

#: The checkout the library runs from (an editable install) and its ``data/`` and ``notebooks/``.
REPO_ROOT = Path(__file__).resolve().parents[2]
DATA_DIR = REPO_ROOT / "data"
NOTEBOOKS_DIR = REPO_ROOT / "notebooks"

#: (notebook file, title, paper sections / equations) in reading order.
CHAPTERS: list[tuple[str, str, str]] = [
    ("00-start-here.ipynb", "Start here", "the whole paper"),
    ("01-the-lifting-machine.ipynb", "The lifting machine", "paper §2.1, Eq. 1"),
    ("02-minimum-energy-control.ipynb", "Minimum-energy control with a fixed terminal state",
     "paper §3.1, Eqs. 2-8, Eq. 9 (second)"),
    ("03-receding-horizon.ipynb", "The shrinking-horizon receding horizon control",
     "paper §§3.1-3.3, Eq. 9 (both), Figs. 5-7"),
    ("04-listening-to-the-ball.ipynb", "Listening to the ball", "paper §2.1, Fig. 2 (e = 0.65)"),
    ("05-ball-and-plate.ipynb", "Ball and plate: bouncing and open control",
     "paper §§2.2 and 4, Eqs. 11-16, Figs. 3-4"),
    ("06-controller-1-and-lifting.ipynb", "Controller 1 and lifting the ball",
     "paper §§4-5, Eqs. 10-21, Figs. 9-11"),
    # ----- beyond the paper
    ("07-stability.ipynb", "Stability: why the runs work",
     "paper §§2.2, 4-5; Eqs. 1, 10-21; Figs. 3-4, 9-11"),
    ("08-robustness.ipynb", "Robustness: model errors and the errata table",
     "paper §§3.3, 4-5; Eqs. 9 (motor), 12-13, 20-21"),
    # ----- the capstone: the student's own parts lift the ball
    ("09-your-lifter.ipynb", "Your lifter", "paper §5, Fig. 11, on Eqs. 1-21 of your own parts"),
]


def navigation(notebook: str) -> str:
    """The markdown navigation line ``previous | contents | next`` for a chapter's file name.

    >>> navigation("00-start-here.ipynb")
    '← (first chapter) | [Contents](00-start-here.ipynb) | [The lifting machine](01-the-lifting-machine.ipynb) →'
    """
    names = [c[0] for c in CHAPTERS]
    if not isinstance(notebook, str) or notebook not in names:
        raise LifterError(f"{notebook!r} is not a chapter; chapters are {', '.join(names)}"[:300])
    i = names.index(notebook)

    def link(j: int) -> str:
        return f"[{CHAPTERS[j][1]}]({CHAPTERS[j][0]})"

    prev = f"← {link(i - 1)}" if i > 0 else "← (first chapter)"
    nxt = f"{link(i + 1)} →" if i + 1 < len(names) else "(last chapter) →"
    return f"{prev} | [Contents]({CHAPTERS[0][0]}) | {nxt}"


def read_notebook(path):
    """The notebook at ``path`` (nbformat 4), or a one-line LifterError saying why it cannot be read."""
    import nbformat

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return nbformat.read(path, as_version=4)
    except Exception as exc:  # nbformat raises several types for a broken file
        msg = str(exc).strip().splitlines()
        raise LifterError(f"{Path(path).name} is not a readable notebook: {msg[0] if msg else type(exc).__name__}") from None
