"""``python -m nopath``: the ``nopath`` command."""

import sys

from nopath.cli.main import main

if __name__ == "__main__":  # not when a tool walks the package's modules
    sys.exit(main())
