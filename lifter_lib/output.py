"""Writing files safely: checked before any work, written whole, never through a link.

Each file goes to a temporary file in its folder and is then renamed into place, so a failure
leaves nothing half-written.
"""

from __future__ import annotations

import errno
import math
import os
import tempfile
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import LifterError, require

#: figure formats accepted for ``--plot`` (those of matplotlib's that need no LaTeX)
FIGURE_FORMATS = ("png", "pdf", "svg", "svgz", "eps", "ps", "jpg", "jpeg", "tif", "tiff", "webp")
DEFAULT_FIGURE_FORMAT = "png"


@dataclass(frozen=True)
class OutputTarget:
    """A checked destination."""

    path: Path
    format: str = ""
    force: bool = False
    note: str = ""

    def written(self) -> str:
        """``"PATH"``, or ``"PATH (NOTE)"`` when the name given was changed."""
        return f"{self.path} ({self.note})" if self.note else str(self.path)


def _json_safe(v):
    """``v`` with every NaN or infinite number as None (JSON has neither), tuples as lists."""
    if isinstance(v, (float, np.floating)):
        return float(v) if math.isfinite(v) else None
    if isinstance(v, dict):
        return {k: _json_safe(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_json_safe(x) for x in v]
    return v


def _default_mode() -> int:
    """Permissions of a new file under the current umask (mkstemp creates 0600 files)."""
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


def _name_max(folder: str) -> int:
    try:
        return os.pathconf(folder, "PC_NAME_MAX")
    except (OSError, ValueError, AttributeError):  # not on every platform or file system
        return 255


def _check_name(raw, what: str) -> str:
    name = os.fspath(raw) if isinstance(raw, (str, os.PathLike)) else None
    if not isinstance(name, str):  # not a name, or a bytes one
        raise LifterError(f"{what} must be a file name, got {raw!r}")
    if not name.strip():
        raise LifterError(f"{what} needs a file name, got {name!r}")
    if "\0" in name:
        raise LifterError(f"{what} {name!r} contains a NUL character")
    return name


def file_target(path, force: bool = False, *, what: str = "output", fmt: str = "",
                note: str = "") -> OutputTarget:
    """Check that a regular file may be written at ``path`` (refused: an empty name, a folder, a
    missing or read-only parent, a name too long, an existing file without ``force``)."""
    name = _check_name(path, what)
    if name.endswith(("/", os.sep)) or os.path.basename(name) in ("", ".", ".."):
        raise LifterError(f"{what} {name} names a folder; give a file name")
    p = Path(name)
    parent = p.parent
    if not os.path.isdir(parent):  # os.path's tests never raise (a too long name is just False)
        raise LifterError(f"{what} {name}: folder {parent} does not exist")
    if len(os.fsencode(p.name)) > _name_max(str(parent)):
        raise LifterError(f"{what} {name}: the file name is longer than the folder allows")
    if os.path.isdir(p):
        raise LifterError(f"{what} {name} is a folder; give a file name, e.g. {p / ('plot.' + (fmt or 'png'))}")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise LifterError(f"{what} {name}: folder {parent} is not writable")
    if os.path.lexists(p):
        if not (os.path.isfile(p) or os.path.islink(p)):
            raise LifterError(f"{what} {name} exists and is not a regular file")
        if not force:
            raise LifterError(f"{p} exists; pass --force to overwrite it")
    return OutputTarget(p, fmt, bool(force), note)


def figure_target(path, force: bool = False) -> OutputTarget:
    """Check a figure destination before any work starts; its format is the extension's.

    Parameters
    ----------
    path : str or os.PathLike
        The name given (e.g. the ``--plot`` value).
    force : bool
        Allow replacing an existing file.

    Returns
    -------
    OutputTarget
    """
    name = _check_name(path, "--plot")
    if os.path.exists(name) and not os.path.isdir(name) and not os.path.isfile(name):
        raise LifterError(f"--plot {name} is not a regular file (a device or a pipe); give the name of a new "
                          f"or existing file, e.g. plot.{DEFAULT_FIGURE_FORMAT}")
    if name.endswith(("/", os.sep)) or os.path.isdir(name):
        raise LifterError(f"--plot {name} is a folder; give a file name, e.g. "
                          f"{os.path.join(name, 'plot.' + DEFAULT_FIGURE_FORMAT)}")
    suffix = Path(name).suffix
    note = ""
    if not suffix:
        note = f"no extension given: .{DEFAULT_FIGURE_FORMAT} appended"
        name, fmt = f"{name}.{DEFAULT_FIGURE_FORMAT}", DEFAULT_FIGURE_FORMAT
    else:
        fmt = suffix[1:].lower()
        if fmt not in FIGURE_FORMATS:
            raise LifterError(f"--plot {name}: unknown figure format {suffix!r}; use one of "
                              + ", ".join("." + f for f in FIGURE_FORMATS))
    return file_target(name, force, what="--plot", fmt=fmt, note=note)


def _commit(tmp: str, final: Path, force: bool) -> None:
    """Put the finished temporary file ``tmp`` in place at ``final`` (same folder)."""
    if force:
        os.replace(tmp, final)  # replaces the entry (a link is replaced, not written through)
        return
    appeared = LifterError(f"{final} appeared while this command ran (another command wrote it?); "
                           f"it is left as it is; pass --force to overwrite it")
    try:
        os.link(tmp, final, follow_symlinks=False)  # refuses an existing name, atomically
    except FileExistsError:
        raise appeared from None
    except OSError as exc:
        if exc.errno not in (errno.EPERM, errno.EOPNOTSUPP, errno.ENOTSUP, errno.EMLINK, errno.ENOSYS,
                             errno.EACCES):
            raise
        try:  # no hard links here: reserve the name with an exclusive create, then replace it
            os.close(os.open(final, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600))
        except FileExistsError:
            raise appeared from None
        os.replace(tmp, final)


def write_files(items: Sequence[tuple[OutputTarget, Callable]]) -> list[Path]:
    """Write several files safely: every temporary file first (flushed to disk), then each is put in place."""
    staged: list[tuple[str, OutputTarget]] = []
    mode = _default_mode()
    try:
        for target, write in items:
            fd, tmp = tempfile.mkstemp(prefix=".lifter-", suffix=".tmp", dir=target.path.parent)
            staged.append((tmp, target))
            with os.fdopen(fd, "wb") as f:
                write(f)
                f.flush()
                os.fsync(f.fileno())
            os.chmod(tmp, mode)
        for tmp, target in staged:
            _commit(tmp, target.path, target.force)
    except OSError as exc:
        raise LifterError(f"could not write {exc.filename or 'the output'}: {exc.strerror or exc}") from None
    finally:
        for tmp, _ in staged:
            if os.path.lexists(tmp):
                os.unlink(tmp)
    return [t.path for _, t in staged]


def save_figure(fig, target: OutputTarget, **savefig_kwargs) -> Path:
    """Save the matplotlib figure ``fig`` to the checked ``target`` in its format, safely.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    target : OutputTarget
        From :func:`figure_target`.
    **savefig_kwargs
        Passed to ``fig.savefig`` (e.g. ``dpi``); one it refuses is a LifterError.

    Returns
    -------
    pathlib.Path
    """
    require(isinstance(target, OutputTarget), f"target must be an OutputTarget (from figure_target), got {type(target).__name__}")
    require(hasattr(fig, "savefig"), f"fig must be a matplotlib figure, got {type(fig).__name__}")
    fmt = target.format or DEFAULT_FIGURE_FORMAT

    def write(f):
        try:
            fig.savefig(f, format=fmt, **savefig_kwargs)
        except (TypeError, ValueError, OverflowError, RuntimeError) as exc:  # a bad savefig option (dpi=nan, an unknown keyword, ...)
            raise LifterError(f"could not draw the figure into {target.path}: {str(exc).splitlines()[0]}") from None

    return write_files([(target, write)])[0]


__all__ = ["figure_target", "save_figure"]
