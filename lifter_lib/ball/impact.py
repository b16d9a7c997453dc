"""The impact of ball and plate (Section 4, Eqs. 12-13)."""

from __future__ import annotations


def impact(v_plate, v_ball, e, mass_ratio=0.0):
    """The ball's speed just after a hit, V_ba (Eq. 12; Eq. 13 for ``mass_ratio = 0``).

    Eq. 12 divided by the plate's mass M reads
    ``V_ba = ((1 + e) V_Lf + (m/M - e) V_bf) / (1 + m/M)``. Its limit for a plate far heavier
    than the ball (``m/M -> 0``; the paper's "M << m" is a misprint for M >> m) is Eq. 13,
    ``V_ba = (1 + e) V_Lf - e V_bf``. Speeds are upward positive.

    Parameters
    ----------
    v_plate : float or array_like
        The plate's speed just before the hit, V_Lf [m/s].
    v_ball : float or array_like
        The ball's speed just before the hit, V_bf [m/s] (negative: falling).
    e : float or array_like
        Restitution, in [0, 1].
    mass_ratio : float or array_like, optional
        Ball over plate mass, m/M >= 0 (default 0: Eq. 13).

    Returns
    -------
    float or ndarray
        V_ba [m/s].

    Examples
    --------
    A ball falling at 2 m/s onto a plate at rest leaves at e times its speed:

    >>> round(impact(0.0, -2.0, 0.65), 12)
    1.3
    >>> round(impact(0.45, -2.1, 0.65, 0.0027 / 0.3), 4)
    2.07
    """
    return ((1.0 + e) * v_plate + (mass_ratio - e) * v_ball) / (1.0 + mass_ratio)
