"""``python -m skboostrange.cli``: the same as the ``skboostrange`` command."""

import sys

from skboostrange.cli._main import main

if __name__ == "__main__":
    sys.exit(main())
