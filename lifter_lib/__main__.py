"""``python -m lifter_lib``: the course's command line (see :mod:`lifter_lib.cli`)."""

import sys

from .cli import main

sys.exit(main())
