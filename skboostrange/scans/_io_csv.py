"""Scans as CSV text: one row per beam, ``theta,range[,label]``."""

import io
from pathlib import Path

import numpy as np

from skboostrange.scans._scan import LaserScans

__all__ = ["read_scan_csv", "iter_scan_csv", "write_scan_csv"]

_REQUIRED = ("theta", "range")
_OPTIONAL = ("label", "scan", "timestamp")


def _header(first, path):
    cols = [c.strip().lower() for c in first.split(",")]
    unknown = [c for c in cols if c not in _REQUIRED + _OPTIONAL]
    if unknown:
        raise ValueError(
            f"{path}: line 1: unknown column(s) {unknown}; expected theta, range and "
            f"optionally label, scan, timestamp.")
    missing = [c for c in _REQUIRED if c not in cols]
    if missing:
        raise ValueError(f"{path}: line 1: missing column(s) {missing}.")
    if len(set(cols)) != len(cols):
        raise ValueError(f"{path}: line 1: a column appears twice in {cols}.")
    return cols


def iter_scan_csv(path, *, batch_size=1000, range_max=np.inf, range_min=0.0,
                  errors="raise"):
    """Stream scans from a CSV file of beams as LaserScans batches.

    The file has a header naming its columns: ``theta`` (radians) and ``range``
    (metres), and optionally ``label`` (int, per beam), ``scan`` (an integer id; a
    new scan starts where it changes; without it the file is one scan) and
    ``timestamp`` (seconds, constant within a scan). Lines starting with ``#`` are
    comments. Within a scan, ``theta`` must increase (or decrease) in equal steps;
    all scans must share the first scan's angles.

    Parameters
    ----------
    path : str or path-like
        The file.
    batch_size : int, default=1000
        Scans per batch.
    range_max, range_min : float
        Valid range interval (the CSV does not store it).
    errors : {"raise", "skip"}, default="raise"
        A malformed line raises an error naming the file and line, or is skipped and
        counted in ``n_skipped``. A scan whose angles do not fit always raises.

    Yields
    ------
    scans : LaserScans
        With ``beam_labels`` when the file has a ``label`` column.

    See Also
    --------
    read_scan_csv, write_scan_csv
    """
    if errors not in ("raise", "skip"):
        raise ValueError(f"errors must be 'raise' or 'skip'; got {errors!r}.")
    path = Path(path)
    state = {"geom": None, "skipped": 0}
    scans, rows = [], []
    cols = None

    def close_scan(lineno):
        if not rows:
            return
        arr = np.array(rows)
        theta = arr[:, cols.index("theta")]
        n = len(theta)
        inc = (theta[-1] - theta[0]) / (n - 1) if n > 1 else np.nan
        if n > 1 and (inc == 0 or not np.allclose(
                np.diff(theta), inc, rtol=1e-4, atol=1e-6)):
            raise ValueError(
                f"{path}: scan ending at line {lineno}: theta is not evenly spaced.")
        geom = state["geom"]
        if geom is None:
            if n == 1:
                inc = 1.0  # a single beam: the increment is arbitrary
            state["geom"] = geom = (n, theta[0], inc)
        elif n != geom[0] or not np.isclose(theta[0], geom[1], atol=1e-6):
            raise ValueError(
                f"{path}: scan ending at line {lineno}: {n} beams from theta={theta[0]:.6g}"
                f" differ from the first scan ({geom[0]} beams from {geom[1]:.6g}).")
        label = arr[:, cols.index("label")].astype(np.int64) if "label" in cols else None
        ts = arr[0, cols.index("timestamp")] if "timestamp" in cols else np.nan
        scans.append((arr[:, cols.index("range")], label, ts))
        rows.clear()

    def flush():
        n, amin, inc = state["geom"]
        labels = None
        if "label" in cols:
            labels = np.array([s[1] for s in scans])
        batch = LaserScans(np.array([s[0] for s in scans]), angle_min=amin,
                           angle_increment=inc, range_min=range_min, range_max=range_max,
                           timestamps=np.array([s[2] for s in scans]),
                           beam_labels=labels)
        batch.n_skipped = state["skipped"]
        state["skipped"] = 0
        scans.clear()
        return batch

    with open(path, encoding="utf-8") as fh:
        current = None
        lineno = 0
        for lineno, line in enumerate(fh, start=1):
            text = line.strip()
            if not text or text.startswith("#"):
                continue
            if cols is None:
                cols = _header(text, path)
                scan_col = cols.index("scan") if "scan" in cols else None
                continue
            parts = text.split(",")
            try:
                if len(parts) != len(cols):
                    raise ValueError(f"{len(parts)} fields, expected {len(cols)}")
                values = [float(p) for p in parts]
                if "label" in cols and not float(values[cols.index("label")]).is_integer():
                    raise ValueError("label is not an integer")
            except ValueError as exc:
                if errors == "raise":
                    raise ValueError(f"{path}: line {lineno}: {exc}: {text!r}") from exc
                state["skipped"] += 1
                continue
            if scan_col is not None:
                sid = values[scan_col]
                if current is not None and sid != current:
                    close_scan(lineno - 1)
                    if len(scans) == batch_size:
                        yield flush()
                current = sid
            rows.append(values)
        if cols is None:
            raise ValueError(f"{path}: no header line (theta,range[,label]).")
        close_scan(lineno)
        if scans:
            yield flush()
        elif state["geom"] is None:
            raise ValueError(f"{path}: no beam rows.")


def read_scan_csv(path, *, range_max=np.inf, range_min=0.0, errors="raise"):
    """Read a CSV file of beams (``theta,range[,label]``) into one LaserScans.

    Parameters
    ----------
    path : str, path-like or list of them
        The file (see :func:`iter_scan_csv` for the format), or several files (for
        example one file per scan) read in the given order and joined; they must share
        the beam angles.
    range_max, range_min : float
        Valid range interval.
    errors : {"raise", "skip"}, default="raise"
        Handling of malformed lines.

    Returns
    -------
    scans : LaserScans

    Examples
    --------
    >>> import os, tempfile
    >>> from skboostrange.scans import read_scan_csv
    >>> path = os.path.join(tempfile.mkdtemp(), "scan.csv")
    >>> with open(path, "w") as fh:
    ...     _ = fh.write("theta,range,label\\n-0.1,2.0,0\\n0.0,2.1,1\\n0.1,2.2,1\\n")
    >>> scans = read_scan_csv(path, range_max=10.0)
    >>> scans.n_beams, scans.beam_labels.tolist()
    (3, [[0, 1, 1]])
    """
    paths = [path] if isinstance(path, (str, Path)) or not hasattr(path, "__iter__") \
        else list(path)
    if not paths:
        raise ValueError("path is an empty list of files.")
    batches = [b for p in paths for b in iter_scan_csv(
        p, range_max=range_max, range_min=range_min, errors=errors)]
    out = LaserScans.concatenate(batches) if len(batches) > 1 else batches[0]
    out.n_skipped = sum(b.n_skipped for b in batches)
    return out


def write_scan_csv(scans, path):
    """Write scans as CSV (``scan,timestamp,theta,range[,label]``, one row per beam).

    No-returns are written as they are stored (e.g. ``nan``). The file reads back
    with :func:`read_scan_csv`.

    Parameters
    ----------
    scans : LaserScans
        The scans.
    path : str or path-like
        Output file.
    """
    if not isinstance(scans, LaserScans):
        raise TypeError(f"scans must be a LaserScans; got {type(scans).__name__}.")
    S, B = scans.ranges.shape
    cols = [np.repeat(np.arange(S), B), np.repeat(scans.timestamps, B),
            np.tile(scans.angles, S), scans.ranges.ravel()]
    header = "scan,timestamp,theta,range"
    fmt = ["%d", "%.9f", "%.12g", "%.9g"]
    if scans.beam_labels is not None:
        cols.append(scans.beam_labels.ravel())
        header += ",label"
        fmt.append("%d")
    buf = io.StringIO()
    np.savetxt(buf, np.column_stack(cols), fmt=fmt, delimiter=",", header=header,
               comments="")
    Path(path).write_text(buf.getvalue(), encoding="utf-8")
