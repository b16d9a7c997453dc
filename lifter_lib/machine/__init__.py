"""The machine (Sections 2.1 and 3): the slider-crank of Eq. 1 and the DC motor of Eqs. 2 and 9."""

from .linkage import Linkage, plate_motion
from .motor import Motor

__all__ = ["Linkage", "Motor", "plate_motion"]
