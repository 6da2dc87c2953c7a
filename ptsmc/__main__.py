"""``python -m ptsmc``: the command line (:mod:`ptsmc.cli.main`)."""

import sys

from ptsmc.cli.main import main

sys.exit(main())
