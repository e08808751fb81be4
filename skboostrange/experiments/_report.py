"""The report of an experiment and the progress messages the experiments log."""

import logging
import sys
import time
from dataclasses import dataclass, field

import pandas as pd

__all__ = ["ExperimentReport"]

#: The experiments' logger; ``python -m skboostrange.experiments`` sends it to stderr.
logger = logging.getLogger("skboostrange.experiments")


@dataclass
class ExperimentReport:
    """Results of one experiment: a title and an ordered list of sections.

    Each section is a ``(heading, content)`` pair where ``content`` is a string or a
    :class:`pandas.DataFrame`. ``results`` holds the raw numbers (for tests and
    notebooks); ``str(report)`` and :meth:`to_markdown` give the printed form.

    Parameters
    ----------
    title : str
        The experiment's name.
    sections : list of (str, str or DataFrame)
        The printed parts, in order.
    results : dict
        Raw values (scores, confusion matrices, fitted models) keyed by name.

    Examples
    --------
    >>> import pandas as pd
    >>> from skboostrange.experiments import ExperimentReport
    >>> report = ExperimentReport("Demo").add(
    ...     "Scores", pd.DataFrame({"model": ["a", "b"], "accuracy": [0.91234, 1.0]}))
    >>> print(report.to_markdown())
    # Demo
    <BLANKLINE>
    ## Scores
    <BLANKLINE>
    | model   | accuracy   |
    |:--------|:-----------|
    | a       | 0.9123     |
    | b       | 1          |
    <BLANKLINE>
    """

    title: str
    sections: list = field(default_factory=list)
    results: dict = field(default_factory=dict)

    def add(self, heading, content):
        """Append a section and return ``self``."""
        self.sections.append((heading, content))
        return self

    def to_markdown(self):
        """Return the report as Markdown text.

        Tables are written by :meth:`pandas.DataFrame.to_markdown` (GitHub pipe
        tables); a named or non-default index becomes the first column, floats are
        printed with 4 significant digits (no decimals from 10,000 on).
        """
        parts = [f"# {self.title}", ""]
        for heading, content in self.sections:
            parts += [f"## {heading}", ""]
            if isinstance(content, pd.DataFrame):
                parts.append(_frame_to_markdown(content))
            else:
                parts.append(str(content))
            parts.append("")
        return "\n".join(parts)

    def __str__(self):
        return self.to_markdown()


def _frame_to_markdown(frame):
    if frame.index.name or not isinstance(frame.index, pd.RangeIndex):
        frame = frame.reset_index()
    cells = frame.map(_fmt)
    cells.columns = [str(c) for c in frame.columns]
    # every cell already formatted: tabulate must not re-parse numbers
    return cells.to_markdown(index=False, disable_numparse=True, stralign="left")


def _fmt(value):
    if isinstance(value, float):
        return f"{value:.4g}" if abs(value) < 1e4 else f"{value:.0f}"
    return str(value)


def progress_logger(name, verbose, to=None):
    """Return ``log(message)``, which reports the progress of the job ``name``.

    Messages go to the logger ``to`` (default: the ``skboostrange.experiments``
    logger), prefixed with the name and the seconds since this call, at level INFO
    when ``verbose > 0`` and DEBUG otherwise. When logging is not configured (no
    handler on the logger or its parents), INFO messages are written to stderr, as
    logging's last-resort handler does for warnings, so that ``verbose=1`` shows
    progress in a plain session.
    """
    level = logging.INFO if verbose and verbose > 0 else logging.DEBUG
    target = logger if to is None else to
    start = time.perf_counter()

    def log(message):
        text = f"[{name} {time.perf_counter() - start:6.1f}s] {message}"
        if level == logging.INFO and not target.hasHandlers():
            print(text, file=sys.stderr, flush=True)
        else:
            target.log(level, "%s", text)

    return log
