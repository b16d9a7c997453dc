"""Fig. 8 of the paper drawn with matplotlib: the lifting control system, and Controller 1 inside
(the feedforward, Eqs. 13, 19, 15, and the two PI loops, Eqs. 16-21).
"""

from __future__ import annotations

from matplotlib.patches import Circle, FancyBboxPatch

_BOX = {"boxstyle": "round,pad=0.02,rounding_size=0.8", "linewidth": 1.2}


def _axes(ax) -> None:
    ax.set_axis_off()
    ax.set_aspect("equal")


def _box(ax, x, y, w, h, text, color="#e8f0fb", fontsize=9):
    """A block centred at (x, y); returns its edges (left, right, bottom, top)."""
    ax.add_patch(FancyBboxPatch((x - w / 2, y - h / 2), w, h, facecolor=color, edgecolor="0.25", **_BOX))
    ax.text(x, y, text, ha="center", va="center", fontsize=fontsize)
    return x - w / 2, x + w / 2, y - h / 2, y + h / 2


def _sum(ax, x, y, r=1.3, signs=""):
    """A summing junction at (x, y), with its signs written next to it."""
    ax.add_patch(Circle((x, y), r, facecolor="white", edgecolor="0.25", linewidth=1.2))
    ax.text(x, y, "Σ", ha="center", va="center", fontsize=8)
    if signs:
        ax.text(x - r, y + r, signs, fontsize=8, ha="right", va="bottom")


def _arrow(ax, points, label="", where=0.5, offset=(0.0, 0.9), fontsize=9, ha="center", seg=0):
    """A polyline with an arrow head at its end; ``label`` near the fraction ``where`` of segment ``seg``."""
    xs, ys = zip(*points, strict=True)
    ax.plot(xs[:-1], ys[:-1], color="0.2", lw=1.1)
    ax.annotate("", xy=points[-1], xytext=points[-2], arrowprops={"arrowstyle": "-|>", "color": "0.2", "lw": 1.1})
    if label:
        (x0, y0), (x1, y1) = points[seg], points[seg + 1]
        ax.text(x0 + where * (x1 - x0) + offset[0], y0 + where * (y1 - y0) + offset[1], label, ha=ha,
                va="bottom", fontsize=fontsize)


def fig8(axes=None):
    """The paper's Fig. 8 with its symbols: the control system for lifting the ball (top) and, below,
    inside Controller 1: the feedforward (Eqs. 13, 19, 15) plus the PI loops (Eqs. 16-18) of Eqs. 20-21.

    Parameters
    ----------
    axes : pair of matplotlib.axes.Axes, optional
        Where to draw the two diagrams (default: a new figure).

    Returns
    -------
    matplotlib.figure.Figure
    """
    if axes is None:
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(2, 1, figsize=(11, 9.8))
        fig.subplots_adjust(left=0.01, right=0.99, top=0.96, bottom=0.01, hspace=0.08)
    _loop(axes[0])
    _controller1(axes[1])
    return axes[0].figure


def _loop(ax):
    """The upper diagram of Fig. 8: the whole loop."""
    _axes(ax)
    c1 = _box(ax, 14, 22, 16, 9, "Controller 1\nEqs. 10-21\n(e, $K_p, K_i, K_{py}, K_{iy}$)", "#fde9d9")
    inv = _box(ax, 40, 22, 13, 9, "Eq. 1 inverted\n$\\theta(Y_{ref})$, $dy/d\\theta$")
    c2 = _box(ax, 64, 22, 14, 9, "Controller 2\nRH control\nEqs. 6-8, $N$, $dh$", "#fde9d9")
    mot = _box(ax, 86, 22, 12, 9, "motor (Eq. 9)\n$a\\,/\\,(s(s+\\alpha))$")
    crank = _box(ax, 86, 6, 12, 7, "slider-crank\nEq. 1: $y(\\theta_1)$")
    ball = _box(ax, 60, 6, 16, 7, "plate hits ball\nEqs. 11-13, real $e$", "#e6f4e6")
    _arrow(ax, [(-2, 22), (c1[0], 22)], "$H_r$", offset=(0, 0.8))
    _arrow(ax, [(c1[1], 22), (inv[0], 22)], "$T_{ref}(k+1)$\n$Y_{ref}(k+1)$\n$V_{ref}(k+1)$", offset=(0, 0.8),
           fontsize=8)
    _arrow(ax, [(inv[1], 22), (c2[0], 22)], "$M_{ref}(k+1)$\n$V_{mref}(k+1)$\nat $T_{ref}$", offset=(0, 0.8),
           fontsize=8)
    _arrow(ax, [(c2[1], 22), (mot[0], 22)], "$u$ [V]", offset=(0, 0.8))
    _arrow(ax, [(mot[1] - 6, mot[2]), (86, crank[3])], "$\\theta_1$", offset=(1.6, -0.5))
    _arrow(ax, [(crank[0], 6), (ball[1], 6)], "plate $y$", offset=(0, 0.6))
    _arrow(ax, [(mot[0] + 2, mot[3]), (mot[0] + 2, 31), (c2[0] + 3, 31), (c2[0] + 3, c2[3])],
           "encoder: $\\theta_1$, $\\dot\\theta_1$", where=0.5, offset=(0, 0.3), fontsize=8, seg=1)
    _arrow(ax, [(ball[0], 7.5), (17, 7.5), (17, c1[2])], "microphone: hit time, $T(k)$", where=0.45,
           offset=(0, 0.4), fontsize=8)
    _arrow(ax, [(ball[0], 4.5), (10, 4.5), (10, c1[2])], "potentiometer: $Y_p(k)$, $V_{Lf}(k)$", where=0.42,
           offset=(0, -2.2), fontsize=8)
    ax.set_xlim(-3, 93)
    ax.set_ylim(-1, 34)
    ax.set_title("Fig. 8: the control system for lifting a ball (one update of Controller 1 per hit k)", fontsize=10)


def _controller1(ax):
    """The lower diagram of Fig. 8: Controller 1 inside."""
    _axes(ax)
    mem = _box(ax, 36, 47, 44, 5.5, "memory $z^{-1}$ (the state): $t(k-1)$, $Y_p(k-1)$, $\\sum e_T$, $\\sum e_y$",
               "#eeeeee", fontsize=8)
    est = _box(ax, 10, 36, 16, 7, "$V_{bf}(k)$ from $T(k)$,\n$Y_p(k-1)$, $Y_p(k)$")
    imp = _box(ax, 33, 36, 15, 7, "Eq. 13, nominal $e$:\n$V_{ba}(k)$")
    t_ref = _box(ax, 55, 36, 15, 7, "Eq. 19: $T_{ref}(k+1)$\n(down to $Y_{pref}$)")
    ff = _box(ax, 55, 24, 17, 7, "Eqs. 14-15: feed-\nforward, $V_{bf}(k+1)$")
    tdes = _box(ax, 10, 13, 14, 6, "Eq. 16: $T_{des}(H_r)$")
    pi_t = _box(ax, 44, 13, 18, 6.5, "PI, Eq. 17:\n$K_p e_T + K_i\\sum_{j\\leq k} e_T(j)$", "#fde9d9")
    pi_y = _box(ax, 44, 2, 18, 6.5, "PI, Eq. 18:\n$K_{py} e_y + K_{iy}\\sum_{j\\leq k} e_y(j)$", "#fde9d9")
    _sum(ax, 27, 13, signs="+ −")
    _sum(ax, 27, 2, signs="+ −")
    _sum(ax, 72, 24, signs="+ +")
    _sum(ax, 72, 2, signs="+ +")
    _arrow(ax, [(mem[0], 47), (est[0] + 3, 47), (est[0] + 3, est[3])])
    _arrow(ax, [(mem[1], 47), (66, 47), (66, 18.5), (49, 18.5), (49, pi_t[3])], "sums", where=0.5,
           offset=(1.8, 0), fontsize=7, seg=1)
    _arrow(ax, [(est[1], 36), (imp[0], 36)], "$V_{bf}(k)$", offset=(0, 0.7), fontsize=8)
    _arrow(ax, [(-4, 29.5), (imp[0] + 4, 29.5), (imp[0] + 4, imp[2])], "$V_{Lf}(k)$", where=0.3, offset=(0, 0.3),
           fontsize=8)
    _arrow(ax, [(imp[1], 36), (t_ref[0], 36)], "$V_{ba}(k)$", offset=(0, 0.7), fontsize=8)
    _arrow(ax, [(55, t_ref[2]), (55, ff[3])])
    _arrow(ax, [(ff[1], 24), (70.7, 24)])
    _arrow(ax, [(73.3, 24), (92, 24)], "$V_{ref}(k+1)$ (Eq. 20)", offset=(0, 0.6), fontsize=8)
    _arrow(ax, [(t_ref[1], 36), (92, 36)], "$T_{ref}(k+1)$", where=0.75, offset=(0, 0.5), fontsize=8)
    _arrow(ax, [(-4, 24), (ff[0], 24)], "$H_r$", where=0.2, offset=(0, 0.5), fontsize=8)
    _arrow(ax, [(tdes[1], 13), (25.7, 13)])
    _arrow(ax, [(-4, 8.5), (27, 8.5), (27, 11.7)], "$T(k)$ (microphone)", where=0.3, offset=(0, 0.3), fontsize=8)
    _arrow(ax, [(28.3, 13), (pi_t[0], 13)], "$e_T(k)$", offset=(0, 0.4), fontsize=8)
    _arrow(ax, [(pi_t[1], 13), (72, 13), (72, 22.7)])
    _arrow(ax, [(-4, 2), (25.7, 2)], "$Y_{pref}$ (Eq. 10)", where=0.3, offset=(0, 0.3), fontsize=8)
    _arrow(ax, [(-4, -3), (27, -3), (27, 0.7)], "$Y_p(k)$ (potentiometer)", where=0.3, offset=(0, 0.3), fontsize=8)
    _arrow(ax, [(28.3, 2), (pi_y[0], 2)], "$e_y(k)$", offset=(0, 0.4), fontsize=8)
    _arrow(ax, [(pi_y[1], 2), (70.7, 2)])
    _arrow(ax, [(72, -4), (72, 0.7)], "$Y_{pref}$", where=0.0, offset=(2.2, 0.0), fontsize=8)
    _arrow(ax, [(73.3, 2), (92, 2)], "$Y_{ref}(k+1)$ (Eq. 21)", offset=(0, 0.5), fontsize=8)
    ax.set_xlim(-5, 95)
    ax.set_ylim(-6, 51)
    ax.set_title("Inside Controller 1 at hit k: feedforward (top) plus the time and height PI loops", fontsize=10)

