"""Run the people detector node: ``python -m skboostrange.ros [--ros-args ...]``."""

import sys

from skboostrange.ros._node import main

if __name__ == "__main__":
    sys.exit(main())
