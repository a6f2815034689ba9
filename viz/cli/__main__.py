"""``python -m viz.cli``: the ``whirl`` command line."""

import sys

from viz.cli import main

if __name__ == "__main__":  # worker processes (spawned) import this module again without running the command
    sys.exit(main())
