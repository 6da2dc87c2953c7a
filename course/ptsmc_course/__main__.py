"""``python -m ptsmc_course``: the course's commands (:mod:`ptsmc_course.cli`)."""

import sys

from ptsmc_course.cli import main

sys.exit(main())
