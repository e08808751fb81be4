"""What the benchmark scripts share: best-of-R timing, Markdown tables, the people scans.

The scripts run as ``python benchmarks/bench_NAME.py``, which puts this folder on
``sys.path``: they ``import _bench``.
"""

import time

import numpy as np
import pandas as pd


def best(fn, repeat=1):
    """(Best wall seconds of ``repeat`` runs of ``fn()``, the result of the last run).

    The best run is the one the rest of the machine disturbed least.
    """
    seconds, out = np.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        seconds = min(seconds, time.perf_counter() - t0)
    return seconds, out


def _number_like(cell):
    text = str(cell).replace(",", "").rstrip("x%")
    if not text:
        return True
    try:
        float(text)
    except ValueError:
        return False
    return True


def markdown(rows, columns):
    """``rows`` (a sequence of cells each) under ``columns``, as a Markdown table.

    Cells print as given (format numbers before); columns of numbers (``1,234``,
    ``0.25``, ``1.5x``, blanks) are right-aligned, the others left-aligned.
    """
    frame = pd.DataFrame([list(r) for r in rows], columns=list(columns))
    align = ["right" if len(frame) and frame[c].map(_number_like).all() else "left"
             for c in frame.columns]
    return frame.to_markdown(index=False, disable_numparse=True, colalign=align)


def people_scans(home):
    """All recorded leg_tracker scans (768 beams) when ``home`` holds them, else 2,500
    simulated 768-beam scans; and a description of the source."""
    from skboostrange.datasets import load_leg_tracker, make_people_scans
    from skboostrange.scans import LaserScans

    if home is not None and (home / "people" / "leg_tracker").is_dir():
        scans = LaserScans.concatenate(load_leg_tracker(home).scans, new_sequences=True)
        return scans, f"leg_tracker bags ({scans.n_beams} beams, 270 deg)"
    scans = make_people_scans(n_scans=2500, n_beams=768, random_state=0)
    return scans, "simulated (make_people_scans, 768 beams)"
