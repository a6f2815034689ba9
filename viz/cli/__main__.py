"""``python -m viz.cli``: the ``whirl`` command line."""

import sys

from viz.cli import main

sys.exit(main())
