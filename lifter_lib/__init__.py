"""lifter_lib: the library behind the *lifter* course.

The course rebuilds "A receding horizon control for lifting ping-pong ball" (IFAC 2005).
One module per idea of the paper; each module's docstring names the sections and
equations it implements. Lower layers (kinematics, motor) never import higher ones
(controllers, simulator), and nothing below ``plots`` and ``widgets`` knows about plotting.
"""

from .errors import LifterError
from .kinematics import Linkage

__all__ = ["LifterError", "Linkage"]
__version__ = "0.1.0"
