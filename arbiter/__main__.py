"""``python -m arbiter``: the same command line as the ``arbiter`` script."""

import sys

from arbiter.cli import main

sys.exit(main())
