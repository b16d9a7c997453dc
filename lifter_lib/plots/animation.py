"""An animation of a simulated run: the crank, the rod, the plate and the ball (Sections 2.1 and 5)."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.animation import FuncAnimation
from matplotlib.patches import Circle

from ..errors import LifterError, require_positive
from . import _layout

BALL_RADIUS = 0.020  #: the ping-pong ball (40 mm) [m]


def lifting_animation(result, t_from: float, t_to: float, *, fps: float = 12.0, dpi: float = 50.0,
                      title: str = "") -> str:
    """The machine lifting the ball from ``t_from`` to ``t_to``, at true scale, in real time (Sections 2.1, 5):
    a looping HTML animation with its frames embedded, for ``IPython.display.HTML``.

    Parameters
    ----------
    result : lifter_lib.sim.simulator.SimResult
    t_from, t_to : float
        The window [s], inside the run (a LifterError otherwise).
    fps : float, optional
        Frames per second of simulated time.
    dpi : float, optional
        Resolution of the frames, 10 to 300 (the output grows with its square).
    title : str, optional
        Title above the time.

    Returns
    -------
    str
        The HTML (at most 2 MB: a LifterError asks for fewer frames or a lower dpi otherwise).
    """
    _check_window(result, t_from, t_to, fps)
    if not 10 <= require_positive("dpi", dpi) <= 300:
        raise LifterError(f"dpi must be in [10, 300], got {dpi:g}")
    lk, s = result.setup.linkage, result.setup
    frames = np.arange(t_from, t_to, 1.0 / fps)
    theta = np.interp(frames, result.t, result.crank_angle)
    ball = result.ball_at(frames)  # bottom of the ball, above the plate's lowest point
    hr = [s.hr_at(t) for t in frames] if s.controller == "controller1" else None
    fig, ax = plt.subplots(figsize=(2.8, 5.2), dpi=dpi)
    _layout(fig, left=0.04, right=0.96, bottom=0.02, top=0.9)
    top = lk.y_min + max(float(np.max(ball)) + 2.5 * BALL_RADIUS, max(hr or [0.0]) + 0.03, 0.25)
    ax.set(xlim=(-0.05, lk.L + 0.06), ylim=(-0.04, top), aspect="equal", xticks=[], yticks=[])
    _static_scene(ax, lk)
    crank, = ax.plot([], [], "-o", color="C0", lw=3, ms=3)
    rod, = ax.plot([], [], "-o", color="C2", lw=2, ms=3)
    plate, = ax.plot([], [], color="C3", lw=4)
    target, = ax.plot([], [], "k--", lw=0.8)
    ball_patch = ax.add_patch(Circle((lk.L, 0.0), BALL_RADIUS, color="C1"))
    label = ax.set_title("", fontsize=9)

    def draw(i):
        (ox, oy), (px, py), (qx, qy) = lk.joints(theta[i])
        crank.set_data([ox, px], [oy, py])
        rod.set_data([px, qx], [py, qy])
        plate.set_data([lk.L - 0.03, lk.L + 0.03], [qy, qy])
        ball_patch.center = (lk.L, lk.y_min + ball[i] + BALL_RADIUS)
        if hr is not None:
            target.set_data([lk.L - 0.05, lk.L + 0.05], [lk.y_min + hr[i]] * 2)
        text = f"t = {frames[i]:.2f} s" + (f", Hr = {hr[i]:g} m (dashed)" if hr is not None else "")
        label.set_text(f"{title}\n{text}" if title else text)
        return crank, rod, plate, target, ball_patch, label

    anim = FuncAnimation(fig, draw, frames=len(frames), interval=1000.0 / fps, blit=False)
    plt.close(fig)  # so that a notebook does not also show the figure as a still picture
    html = anim.to_jshtml(default_mode="loop")
    if len(html) >= 2_000_000:
        raise LifterError(f"the animation's HTML is {len(html) / 1e6:.2f} MB; use fewer frames or a lower dpi")
    return html


def _static_scene(ax, lk) -> None:
    """What does not move: a scale bar (cheaper frames than tick labels), the crank's circle, the guide, the shaft."""
    ax.plot([-0.04, -0.04], [0.05, 0.15], color="0.3", lw=1.5)
    ax.text(-0.035, 0.1, "10 cm", rotation=90, va="center", fontsize=8)
    circle = np.linspace(0, 2 * np.pi, 60)
    ax.plot(lk.L1 * np.cos(circle), lk.L1 * np.sin(circle), ":", color="0.6", lw=0.8)
    ax.plot([lk.L, lk.L], [lk.y_min - 0.02, lk.y_max], color="0.5", lw=5, alpha=0.3)
    ax.plot(0, 0, "ks", ms=5)


def _check_window(result, t_from, t_to, fps):
    """The window of :func:`lifting_animation`: inside the run, at most 2000 frames."""
    t_end = float(result.t[-1]) if len(result.t) else 0.0
    if not 0.0 <= t_from < t_to <= t_end:
        raise LifterError(f"the window [{t_from:g}, {t_to:g}] s must lie inside the run [0, {t_end:g}] s")
    if not 0 < (t_to - t_from) * fps <= 2000:
        raise LifterError(f"the window gives {(t_to - t_from) * fps:.0f} frames at fps = {fps:g}; "
                          "it must give 1 to 2000: shorten it or lower fps")
