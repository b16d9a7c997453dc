"""pytest plugin loaded by ``pyproject.toml`` (``-p lifter_lib.testing``).

It runs before any notebook kernel starts, so the kernels nbval launches inherit:

* ``MPLBACKEND=Agg`` -- no window ever opens, in CI or on a laptop;
* ``LIFTER_UNDER_TEST=1`` -- notebooks read it through :func:`lifter_lib.course.under_test`
  and shorten their longest batches (and say so in the text).
"""

import os

os.environ["MPLBACKEND"] = "Agg"
os.environ["LIFTER_UNDER_TEST"] = "1"
