"""Exercise checks of Chapter 1 (Section 2.1, Eq. 1): the lifting machine."""

from __future__ import annotations

import math

import numpy as np

from ...errors import require_positive
from ...machine.linkage import Linkage, plate_height, plate_motion
from . import _student
from ._base import CheckResult, exercise, number, verdict

# Linkages the chapter never uses (L, L1, L2) [m]; each closes (L2 > L + L1) and has a stroke.
_UNSEEN_LINKAGES = ((0.08, 0.02, 0.15), (0.12, 0.03, 0.26), (0.05, 0.012, 0.09), (0.03, 0.025, 0.2))
# Crank angles [rad] the chapter never uses, over several revolutions and both signs.
_UNSEEN_THETAS = np.random.default_rng(20050701).uniform(-2 * np.pi, 4 * np.pi, 41)


# ----- the slips a student is likely to make in Eq. 1, as functions of (theta, L, L1, L2) -----------------
_SLIPS = (
    (lambda th, L, L1, L2: L1 * np.sin(th) + L2 * np.sin(np.arccos(L / L2 + (L1 / L2) * np.cos(th))),
     "the sign under the arccos: loop closure gives alpha - beta cos(theta), not alpha + beta cos(theta)"),
    (lambda th, L, L1, L2: plate_height(np.radians(th), L, L1, L2),
     "degrees and radians mixed: theta already is in radians, so do not convert it (np.sin takes radians)"),
    (lambda th, L, L1, L2: L1 * np.sin(th) - L2 * np.sin(np.arccos(L / L2 - (L1 / L2) * np.cos(th))),
     "the wrong branch: that is the lower root (P below the crank pin); Eq. 1 adds L2 sin(arccos(...))"),
    (lambda th, L, L1, L2: L1 * np.sin(th) + L2 * np.sin(np.arccos(np.clip(L1 / L2 - (L / L2) * np.cos(th), -1, 1))),
     "alpha and beta swapped: alpha = L/L2 stands alone, beta = L1/L2 multiplies cos(theta)"),
    (lambda th, L, L1, L2: plate_height(th, L, L1, L2) - Linkage(L=L, L1=L1, L2=L2).y_min,
     "that is the displacement from the lowest point; Eq. 1 is the height above the motor shaft"),
    (lambda th, L, L1, L2: L1 * np.cos(th) + L2 * np.sin(np.arccos(L / L2 - (L1 / L2) * np.sin(th))),
     "cos and sin swapped: the crank pin is at (L1 cos(theta), L1 sin(theta)), so Eq. 1 starts "
     "with L1 sin(theta) and has beta cos(theta) under the arccos"),
    (lambda th, L, L1, L2: L1 * np.sin(th) + L2 * np.cos(np.arccos(L / L2 - (L1 / L2) * np.cos(th))),
     "cos where Eq. 1 has sin: the rod's vertical part is L2 sin(arccos(alpha - beta cos(theta)))"),
)


def _cases():
    """One float angle on each unseen linkage, then the whole array of angles on each."""
    names = ("theta", "L", "L1", "L2")
    singles = [dict(zip(names, (float(th), *dims), strict=True))
               for th, dims in zip((0.7, 2.3, -1.9, 4.4), _UNSEEN_LINKAGES, strict=True)]
    return singles + [dict(zip(names, (_UNSEEN_THETAS, *dims), strict=True)) for dims in _UNSEEN_LINKAGES]


@exercise("1.1", "plate_height", slips=_SLIPS)
def ex1_plate_height(fn) -> CheckResult:
    """Exercise 1.1: the student's Eq. 1, ``fn(theta, L, L1, L2)`` -> height of P above the shaft [m]."""
    with np.errstate(all="ignore"):
        failure = _student.first_failure(fn, _cases(), plate_height, name="plate_height", rel=0.0, abs_=1e-12,
                                         slips=_SLIPS, what="the height [m]")
    if failure and "theta = [" in failure and ("raised" in failure or "shape" in failure):
        failure += " Use numpy (np.sin, np.arccos) so that theta may be an array of angles."
    return verdict(failure, f"Eq. 1 matches on {len(_UNSEEN_LINKAGES)} other linkages and {_UNSEEN_THETAS.size} "
                   "other angles, floats and arrays (to 1e-12 m).")


@exercise("1.2", "my_stroke")
def ex1_stroke(answer_m, L=0.1, L1=0.025, L2=0.2) -> CheckResult:
    """Exercise 1.2: the stroke of the linkage ``(L, L1, L2)`` from its folded/stretched positions."""
    k = Linkage(L, L1, L2)
    y_max, expected = k.y_max, k.stroke
    return number("my_stroke", answer_m, expected, rel=1e-6, what="the stroke [m]",
                  hint="At the extremes crank and rod lie on one line: |OP| = L2 ± L1, and P is at x = L.",
                  slips=[(y_max, "that is the highest point's height y_max; the stroke is y_max - y_min"),
                         (2 * k.L1, "that is the crank's diameter 2 L1; the rod's tilt adds to the "
                                    "travel: use |OP| = L2 ± L1 with P at x = L (Pythagoras)"),
                         (1e3 * expected, "the stroke in mm; the check wants metres")])


@exercise("1.3", "my_span")
def ex1_rise_angle_deg(answer_deg) -> CheckResult:
    """Exercise 1.3: the crank angle swept while the plate rises, in degrees."""
    span = math.degrees(Linkage().rising_span)
    return number("my_span", answer_deg, span, rel=1e-4, what="the rising span [deg]",
                  hint="Subtract the crank angle of the lowest point from that of the highest (both from atan2).",
                  slips=[(360 - span, "that is the span of the fall; the plate rises from the lowest "
                                      "point's angle up to the highest point's"),
                         (math.radians(span), "the span in radians; the check wants degrees"),
                         (span - 180, "half a turn is missing: at the lowest point the crank points away "
                                      "from P, atan2(y_min, L) - 180°")])


@exercise("1.4", "my_long_stroke")
def ex1_longer_rod_stroke(L2, answer_m) -> CheckResult:
    """Exercise 1.4: the stroke for another rod length L2 (the linkage must still close)."""
    k = Linkage(L2=L2)
    return number("my_long_stroke", answer_m, k.stroke, rel=1e-6, what=f"the stroke for L2 = {L2} m",
                  hint="Use Linkage(L2=...) or the folded/stretched positions again.",
                  slips=[(Linkage().stroke, "that is the stroke of the paper's rod, L2 = 0.2 m"),
                         (2 * k.L1, "that is the limit 2 L1 of a very long rod, not this rod's stroke")])


@exercise("1.5", "a_mid")
def ex1_accel_at_middle(omega, answer_m_s2) -> CheckResult:
    """Exercise 1.5: the plate's acceleration [m/s^2] at the middle of the stroke on the rising
    branch, with the crank at a constant ``omega`` [rad/s] (Eq. 1 differentiated twice)."""
    omega = require_positive("omega", omega)
    k = Linkage()
    th = k.theta_from_displacement(k.stroke / 2)
    expected = plate_motion(th, omega, 0.0, *k.dims)[2]
    return number("a_mid", answer_m_s2, expected, rel=1e-4,
                  what=f"the plate's acceleration at {omega:g} rad/s [m/s^2]",
                  hint="At constant crank speed the acceleration is y''(theta) omega^2 (no omega_dot term); "
                       "take theta on the rising branch (k.theta_from_displacement).",
                  slips=[(-expected, "the size is right but the sign is not: is the plate still speeding up there?"),
                         (expected / omega, "y''(theta) omega, where the acceleration needs omega squared")])
