"""The course's table of contents, its navigation lines, and the "under test" flag.

The chapter order lives here once. Each notebook ends with the line that
:func:`navigation` generates for it, and a test checks that they agree.
"""

from __future__ import annotations

import os

#: (notebook file, title, paper sections / equations) in reading order.
CHAPTERS: list[tuple[str, str, str]] = [
    ("00-start-here.ipynb", "Start here", "the whole paper"),
    ("01-the-lifting-machine.ipynb", "The lifting machine", "Section 2.1, Eq. 1"),
    ("04-listening-to-the-ball.ipynb", "Listening to the ball", "Section 2.1, Fig. 2 (e = 0.65)"),
]


def under_test() -> bool:
    """True when the notebook runs under the test command (set by :mod:`lifter_lib.testing`).

    Notebooks use it to shorten long batches; each notebook says so where it does.
    """
    return os.environ.get("LIFTER_UNDER_TEST") == "1"


def navigation(notebook: str) -> str:
    """The markdown navigation line ``previous | contents | next`` for ``notebook``."""
    names = [c[0] for c in CHAPTERS]
    if notebook not in names:
        raise ValueError(f"{notebook} is not a chapter; chapters are {names}")
    i = names.index(notebook)

    def link(j: int) -> str:
        return f"[{CHAPTERS[j][1]}]({CHAPTERS[j][0]})"

    prev = f"← {link(i - 1)}" if i > 0 else "← (first chapter)"
    nxt = f"{link(i + 1)} →" if i + 1 < len(names) else "(last chapter) →"
    return f"{prev} | [Contents]({CHAPTERS[0][0]}) | {nxt}"
