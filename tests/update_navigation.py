"""Maintainers' tool: rewrite the last cell of every chapter to its navigation line.

Run ``python tests/update_navigation.py`` from the repository's root after editing the chapter list
(``lifter_lib/course/chapters.py``); tests/test_notebook_hygiene.py checks the lines.
"""

from __future__ import annotations

from pathlib import Path

import nbformat

from lifter_lib.course.chapters import CHAPTERS, NOTEBOOKS_DIR, navigation, read_notebook


def update_navigation(folder: Path = NOTEBOOKS_DIR) -> list[str]:
    """Rewrite the last cell of every chapter in ``folder``; return the names of those that changed."""
    changed = []
    for name, _, _ in CHAPTERS:
        path = Path(folder) / name
        if not path.exists():
            continue
        nb = read_notebook(path)
        line = navigation(name)
        last = nb.cells[-1] if nb.cells else None
        text = last.source if last is not None and last.cell_type == "markdown" else ""
        if "[Contents](" in text and text.count("|") == 2 and "\n" not in text.strip():  # a navigation line
            if last.source == line:
                continue
            last.source = line
        else:
            cell = nbformat.v4.new_markdown_cell(line)
            cell["id"] = f"nav-{len(nb.cells):03d}"
            nb.cells.append(cell)
        nbformat.write(nb, path)
        changed.append(name)
    return changed


if __name__ == "__main__":
    print("\n".join(update_navigation()) or "every navigation line is up to date")
