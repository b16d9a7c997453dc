"""Slider view of Chapter 1: the crank angle and the rod length drive the mechanism and Y(θ)."""

from __future__ import annotations

import numpy as np

from ..errors import LifterError, require
from ..machine.linkage import Linkage
from ..plots.live import new_figure
from ..plots.machine import MechanismView
from . import LiveApp, slider

_GRID = np.linspace(-np.pi, np.pi, 721)  # one revolution in half-degree steps [rad]


def _mechanism_state(theta_deg, L2, base: Linkage | None = None, height=None) -> dict:
    """What :class:`~lifter_lib.plots.machine.MechanismView` draws for one crank angle and rod."""
    base = base or Linkage()
    k = Linkage(L=base.L, L1=base.L1, L2=L2)
    th = float(np.radians(theta_deg))
    if height is None:  # the library's Eq. 1: finite by construction
        return {"linkage": k, "theta": th, "grid": _GRID, "height": k.height(_GRID), "height_now": float(k.height(th))}
    return {"linkage": k, "theta": th, "grid": _GRID, "height": _heights(height(k, _GRID), _GRID.shape),
            "height_now": float(_heights(height(k, th), ()))}


def _heights(values, shape) -> np.ndarray:
    """A student's Eq. 1 result as finite heights of ``shape``, or a LifterError saying what it returned."""
    try:
        h = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise LifterError(f"height(linkage, theta) must return numbers, got {type(values).__name__}") from None
    require(h.shape == shape, f"height(linkage, theta) must return one height per angle (shape {shape}), got shape {h.shape}")
    require(bool(np.all(np.isfinite(h))), "height(linkage, theta) returned non-finite heights")
    return h


def mechanism_app(linkage: Linkage | None = None, *, height=None) -> LiveApp:
    """Sliders for the crank angle [deg] (redraws while dragging) and the rod length [m].

    Parameters
    ----------
    linkage : Linkage, optional
        L and L1 (default the paper's); the slider sets L2.
    height : callable, optional
        Signature of :meth:`Linkage.height`, ``(linkage, theta) -> plate height above the
        shaft`` (Eq. 1): pass the student's function to see the mechanism and curves it gives.

    Returns
    -------
    LiveApp
    """
    base = Linkage() if linkage is None else linkage
    require(isinstance(base, Linkage), f"linkage must be a Linkage, got {type(base).__name__}")
    controls = {
        "theta_deg": slider(-28.0, -180.0, 180.0, 1.0, "crank θ [deg]", continuous=True, width="360px"),
        "L2": slider(base.L2, 0.10, 0.40, 0.005, "rod L2 [m]", fmt=".3f", width="360px"),
    }
    return LiveApp(lambda theta_deg, L2: _mechanism_state(theta_deg, L2, base, height),
                   MechanismView(new_figure((9, 3.8))), controls, rows=[["theta_deg", "L2"]],
                   failure="Cannot draw", user_code={"height": height})

