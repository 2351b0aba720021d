"""``python -m terrain_planner``: see :mod:`terrain_planner.cli`."""

import sys

from .cli import main

sys.exit(main())
