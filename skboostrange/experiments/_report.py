"""A small container for the printed results of an experiment."""

from dataclasses import dataclass, field

import pandas as pd

__all__ = ["ExperimentReport"]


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
    """

    title: str
    sections: list = field(default_factory=list)
    results: dict = field(default_factory=dict)

    def add(self, heading, content):
        """Append a section and return ``self``."""
        self.sections.append((heading, content))
        return self

    def to_markdown(self):
        """Return the report as Markdown text."""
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
    frame = frame.reset_index() if frame.index.name or not isinstance(
        frame.index, pd.RangeIndex
    ) else frame
    cols = [str(c) for c in frame.columns]
    rows = [[_fmt(v) for v in row] for row in frame.itertuples(index=False)]
    widths = [max(len(c), *(len(r[i]) for r in rows)) if rows else len(c)
              for i, c in enumerate(cols)]
    line = lambda cells: "| " + " | ".join(c.ljust(w) for c, w in zip(cells, widths)) + " |"
    out = [line(cols), "|" + "|".join("-" * (w + 2) for w in widths) + "|"]
    out += [line(r) for r in rows]
    return "\n".join(out)


def _fmt(value):
    if isinstance(value, float):
        return f"{value:.4g}" if abs(value) < 1e4 else f"{value:.0f}"
    return str(value)
