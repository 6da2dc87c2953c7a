import sys

from ptsmc.cli.main import main

sys.exit(main())
