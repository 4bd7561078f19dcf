"""``python -m nopath``: the ``nopath`` command."""

import sys

from nopath.cli.main import main

sys.exit(main())
