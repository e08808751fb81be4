"""The ``skboostrange`` command: experiments, detection, training and map labelling.

Each subcommand has ``--help``. Bad input (a missing or damaged file, an unknown
topic, a bad argument) ends with one line naming it on stderr and exit code 2, never
a traceback.
"""

from skboostrange.cli._main import main

__all__ = ["main"]
