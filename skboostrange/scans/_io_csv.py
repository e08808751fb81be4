"""Scans as CSV text: one row per beam, ``theta,range[,label]``."""

from __future__ import annotations

import csv
import io
import json
import numbers
import warnings
from collections.abc import Sequence
from os import PathLike
from pathlib import Path
from typing import Literal

import numpy as np
import pandas as pd

from skboostrange.scans._io_common import (
    Report,
    check_batch_size,
    check_errors,
    check_max_scans,
    collect,
)
from skboostrange.scans._scan import LaserScans, span_problem

__all__ = ["read_scan_csv", "iter_scan_csv", "write_scan_csv"]

_REQUIRED = ("theta", "range")
_OPTIONAL = ("label", "scan", "timestamp", "intensity")
_META = "# skboostrange-scans "  # the writer's comment line: the exact beam geometry
_NAN = ["nan", "NaN", "NAN", "-nan", "-NaN", "-NAN", "+nan", "+NaN", "+NAN"]
_CHUNK = 1 << 18   # rows parsed at a time
_PD3 = int(pd.__version__.split(".")[0]) >= 3


class _BadRows(Exception):
    """Rows that the fast parse could not convert: parse again, carefully."""


def _open(path, errors):
    return open(path, encoding="utf-8-sig", errors="strict" if errors == "raise"
                else "replace", newline=None)


def _not_text(path, exc):
    data = Path(path).read_bytes()
    start = getattr(exc, "start", 0)
    line = data.count(b"\n", 0, start) + 1 if start < len(data) else "?"
    return ValueError(f"{path}: line {line}: not UTF-8 text ({exc.reason}); is it a CSV "
                      f"file?")


def _preamble(path, errors):
    """(columns, geometry metadata or None, physical lines before the first data row)."""
    meta = None
    try:
        with _open(path, errors) as fh:
            for lineno, line in enumerate(fh, start=1):
                text = line.strip()
                if not text:
                    continue
                if text.startswith("#"):
                    if line.startswith(_META):
                        meta = _metadata(path, lineno, line[len(_META):], errors)
                    continue
                return _header(text, path, lineno), meta, lineno
    except UnicodeDecodeError as exc:
        raise _not_text(path, exc) from None
    raise ValueError(f"{path}: no header line (theta,range[,label]).")


def _metadata(path, lineno, text, errors):
    try:
        meta = json.loads(text)
        geom = {k: float(meta[k]) for k in ("angle_min", "angle_increment")}
        if not all(np.isfinite(v) for v in geom.values()) or geom["angle_increment"] == 0:
            raise ValueError("non-finite angle or zero increment")
        for k in ("range_min", "range_max"):
            if k in meta:
                geom[k] = float(meta[k])
        geom["frame_id"] = str(meta.get("frame_id", ""))
        return geom
    except (ValueError, TypeError, KeyError, AttributeError) as exc:
        if errors == "raise":
            raise ValueError(f"{path}: line {lineno}: unreadable scan geometry comment "
                             f"({exc}).") from None
        return None


def _header(text, path, lineno):
    cols = [c.strip().lower() for c in text.split(",")]
    unknown = [c for c in cols if c not in _REQUIRED + _OPTIONAL]
    if unknown:
        raise ValueError(
            f"{path}: line {lineno}: unknown column(s) {unknown}; expected theta, range "
            f"and optionally label, scan, timestamp, intensity.")
    missing = [c for c in _REQUIRED if c not in cols]
    if missing:
        raise ValueError(f"{path}: line {lineno}: missing column(s) {missing}.")
    if len(set(cols)) != len(cols):
        raise ValueError(f"{path}: line {lineno}: a column appears twice in {cols}.")
    return cols


def _data_lines(path, skip):
    """Physical line numbers and texts of the data rows (only to word an error)."""
    with open(path, encoding="utf-8-sig", errors="replace") as fh:
        return [(k, line.rstrip("\n")) for k, line in enumerate(fh, start=1)
                if k > skip and line.strip() and not line.strip().startswith("#")]


def _chunks(path, cols, skip, errors, careful, bad_lines):
    """DataFrames of ``_CHUNK`` rows.

    A row with too many fields is a parser error ("raise"; in the careful "skip" parse
    it is counted in ``bad_lines`` and dropped); an absent field reads as "" and fails
    its conversion, so a row with too few fields is malformed too.
    """
    kw = dict(header=None, names=cols, skiprows=skip, comment="#", index_col=False,
              skip_blank_lines=True, quoting=csv.QUOTE_NONE, chunksize=_CHUNK,
              encoding="utf-8", keep_default_na=False,
              encoding_errors="strict" if errors == "raise" else "replace")
    if careful:
        kw.update(dtype=object, na_values={})
        if errors == "skip":
            kw.update(engine="python", on_bad_lines=lambda fields: bad_lines.append(1))
    else:
        floats = [c for c in cols if c != "label"]
        kw.update(dtype={c: (np.int64 if c == "label" else np.float64) for c in cols},
                  na_values={c: _NAN for c in floats}, engine="c")
        if not _PD3:  # pandas 3 parses floats exactly by default
            kw.update(float_precision="round_trip")
    with warnings.catch_warnings():
        # a first row with more fields than names would otherwise be cut silently,
        # and a label like 1e30 cast to int64 with only a RuntimeWarning
        warnings.simplefilter("error", pd.errors.ParserWarning)
        warnings.simplefilter("error", RuntimeWarning)
        yield from pd.read_csv(path, **kw)


def _number(v):
    """float(v), without Python's digit separators ("1_0" is not a CSV number)."""
    if "_" in v:
        raise ValueError(v)
    return float(v)


def _to_float(values):
    """Float64 of an object column; NaN and a False flag where a value is no number."""
    out = np.full(len(values), np.nan)
    ok = np.zeros(len(values), bool)
    for i, v in enumerate(values):
        try:
            out[i] = _number(v)
            ok[i] = True
        except (ValueError, TypeError):
            pass
    return out, ok


_I64 = 2.0 ** 63


def _to_label(values):
    """Int64 labels; a False flag for anything that is not an integer in int64's range."""
    out = np.zeros(len(values), np.int64)
    ok = np.zeros(len(values), bool)
    for i, v in enumerate(values):
        if not isinstance(v, str) or "_" in v:
            continue
        try:
            k = int(v)
        except (ValueError, TypeError, OverflowError):
            try:
                f = float(v)
            except (ValueError, TypeError):
                continue
            if not (np.isfinite(f) and f.is_integer() and -_I64 <= f < _I64):
                continue
            k = int(f)
        if -2 ** 63 <= k < 2 ** 63:
            out[i], ok[i] = k, True
    return out, ok


def _convert(df, cols):
    """Column arrays, a problem code per row (0: good) and the problems' wording."""
    n = len(df)
    code = np.zeros(n, np.int16)
    reasons = [None]

    def flag(mask, text):
        mask = mask & (code == 0)
        if mask.any():
            reasons.append(text)
            code[mask] = len(reasons) - 1

    out = {}
    for c in cols:
        v = df[c].to_numpy()
        if v.dtype != object:
            out[c] = v
            continue
        out[c], ok = _to_label(v) if c == "label" else _to_float(v)
        if not ok.all():
            flag(~ok & (v == ""), f"field {c!r} is empty or missing")
            flag(~ok, "label {} is not an integer in int64's range" if c == "label"
                 else f"{c} {{}} is not a number")
    flag(~np.isfinite(out["theta"]), "theta {} is not finite")
    if "scan" in out:
        flag(~np.isfinite(out["scan"]), "scan id {} is not finite")
    return out, code, reasons


def _geometry_check(theta, ref, where, path):
    """Whether theta fits the reference angles; raises when it does not."""
    n = len(theta)
    scale = float(np.max(np.abs(theta)))
    if ref is None:
        if n == 1:
            return
        inc = (theta[-1] - theta[0]) / (n - 1)
        if not np.isfinite(inc) or inc == 0:
            raise ValueError(f"{path}: {where}: theta does not change along the scan.")
        tol = 1e-4 * abs(inc) + min(1e-6, 1e-2 * abs(inc)) + 4 * np.spacing(scale)
        if np.max(np.abs(np.diff(theta) - inc)) > tol:
            raise ValueError(f"{path}: {where}: theta is not evenly spaced.")
        return
    amin, inc, n_ref = ref
    if n != n_ref:
        raise ValueError(
            f"{path}: {where}: {n} beams from theta={theta[0]:.6g} differ from the first "
            f"scan ({n_ref} beams from {amin:.6g}).")
    expected = amin + np.arange(n) * inc
    tol = 1e-4 * abs(inc) + min(1e-6, 1e-2 * abs(inc)) + 4 * np.spacing(
        max(scale, float(np.max(np.abs(expected)))))
    if np.max(np.abs(theta - expected)) > tol:
        raise ValueError(
            f"{path}: {where}: theta from {theta[0]:.6g} step "
            f"{(theta[-1] - theta[0]) / max(n - 1, 1):.6g} differs from the first scan's "
            f"beams ({n_ref} from {amin:.6g} step {inc:.6g}).")


def _csv_batches(path, batch_size, range_max, range_min, errors):
    """Yield LaserScans batches of one file; return a Report."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"CSV file {str(path)!r} does not exist.")
    report = Report(path, "row(s)")
    cols, meta, skip = _preamble(path, errors)
    if meta is not None:
        range_min = meta.get("range_min", 0.0) if range_min is None else range_min
        range_max = meta.get("range_max", np.inf) if range_max is None else range_max
    range_min = 0.0 if range_min is None else range_min
    range_max = np.inf if range_max is None else range_max
    if not range_max > range_min:
        raise ValueError(f"{path}: range_max={range_max!r} must be larger than "
                         f"range_min={range_min!r}.")
    frame = "" if meta is None else meta["frame_id"]
    state = {"ref": None, "scans": [], "n_scans": 0}

    def add_scan(rows):
        theta = rows["theta"]
        where = f"scan {state['n_scans']}" + (
            f" (scan id {rows['scan'][0]:.17g})" if "scan" in rows else "")
        if state["ref"] is None:
            if meta is not None:
                ref = (meta["angle_min"], meta["angle_increment"], len(theta))
            elif len(theta) == 1:
                ref = (float(theta[0]), 1.0, 1)  # one beam: the increment is arbitrary
            else:
                _geometry_check(theta, None, where, path)
                ref = (float(theta[0]), float((theta[-1] - theta[0]) / (len(theta) - 1)),
                       len(theta))
            if (problem := span_problem(ref[2], ref[1])) is not None:
                raise ValueError(f"{path}: {where}: {problem}.")
            state["ref"] = ref
        _geometry_check(theta, state["ref"], where, path)
        label = rows["label"] if "label" in rows else None
        ts = rows["timestamp"][0] if "timestamp" in rows else np.nan
        state["scans"].append((rows["range"], label, ts, rows.get("intensity")))
        state["n_scans"] += 1

    def flush():
        amin, inc, n = state["ref"]
        scans = state["scans"]
        labels = None if "label" not in cols else np.array([s[1] for s in scans])
        inten = None if "intensity" not in cols else np.array([s[3] for s in scans])
        batch = LaserScans(np.array([s[0] for s in scans]).reshape(len(scans), n),
                           angle_min=amin, angle_increment=inc, range_min=range_min,
                           range_max=range_max, timestamps=np.array([s[2] for s in scans]),
                           beam_labels=labels, frame_id=frame, intensities=inten)
        batch.n_skipped = report.pop_batch_skipped()
        state["scans"] = []
        return batch

    pending = []  # column dicts of the scan that may continue in the next chunk
    done_rows = 0  # rows of the chunks already used (a careful re-read skips them)
    bad_lines = []
    lines = None

    def rows_of(arrays, sel):
        return {c: a[sel] for c, a in arrays.items()}

    def use(arrays):
        """Split a chunk's good rows into scans; keep the last one pending."""
        nonlocal pending
        if pending:
            arrays = {c: np.concatenate([p[c] for p in pending] + [arrays[c]])
                      for c in arrays}
            pending = []
        if not len(arrays["theta"]):
            return
        if "scan" not in arrays:
            pending = [arrays]
            return
        sid = arrays["scan"]
        starts = np.concatenate([[0], np.flatnonzero(sid[1:] != sid[:-1]) + 1])
        for a, b in zip(starts[:-1], starts[1:]):
            add_scan(rows_of(arrays, slice(a, b)))
        pending = [rows_of(arrays, slice(starts[-1], None))]

    def chunks(careful):
        try:
            for df in _chunks(path, cols, skip, errors, careful, bad_lines):
                yield df
        except UnicodeDecodeError as exc:
            raise _not_text(path, exc) from None
        except (pd.errors.ParserError, pd.errors.ParserWarning, RuntimeWarning,
                csv.Error, pd.errors.EmptyDataError, OverflowError) as exc:
            if careful or not isinstance(exc, (pd.errors.ParserError, RuntimeWarning,
                                               pd.errors.ParserWarning)):
                raise ValueError(f"{path}: {str(exc).strip()}") from None
            raise _BadRows() from None
        except ValueError as exc:  # a field the fast parse could not convert
            if careful:
                raise ValueError(f"{path}: {exc}") from None
            raise _BadRows() from None

    def process(careful):
        nonlocal done_rows, lines
        seen = 0
        for df in chunks(careful):
            start, seen = seen, seen + len(df)
            if seen <= done_rows:
                continue
            if start < done_rows:
                df = df.iloc[done_rows - start:]
                start = done_rows
            arrays, code, reasons = _convert(df, cols)
            bad = np.flatnonzero(code)
            if len(bad):
                if errors == "raise":
                    if careful or lines is None:
                        lines = _data_lines(path, skip)
                    k = start + int(bad[0])
                    ln, text = lines[k] if k < len(lines) else ("?", "")
                    why = reasons[code[bad[0]]]
                    col = next((c for c in cols if why.startswith(c)), "theta")
                    why = why.format(df[col].iloc[int(bad[0])])
                    raise ValueError(f"{path}: line {ln}: {why}: {text!r}")
                arrays = rows_of(arrays, code == 0)
                report.count_skipped(len(bad))
            if bad_lines:
                report.count_skipped(len(bad_lines))
                bad_lines.clear()
            use(arrays)
            done_rows = seen
            while len(state["scans"]) >= batch_size:
                extra = state["scans"][batch_size:]
                state["scans"] = state["scans"][:batch_size]
                yield flush()
                state["scans"] = extra

    try:
        yield from process(careful=False)
    except _BadRows:
        yield from process(careful=True)
    if pending:
        use({c: np.empty(0, np.int64 if c == "label" else np.float64) for c in cols})
        arrays = {c: np.concatenate([p[c] for p in pending]) for c in cols}
        pending = []
        add_scan(arrays)
    if state["scans"]:
        yield flush()
    elif state["n_scans"] == 0:
        raise ValueError(f"{path}: no beam rows" + (
            f" ({report.n_skipped} malformed row(s) skipped)." if report.n_skipped
            else "."))
    return report


def _check_ranges(range_max, range_min):
    for name, v in (("range_max", range_max), ("range_min", range_min)):
        if v is not None and (isinstance(v, bool) or not isinstance(v, numbers.Real)
                              or np.isnan(v)):
            raise ValueError(f"{name} must be None or a real number; got {v!r}.")


def iter_scan_csv(path, *, batch_size=1000, range_max=None, range_min=None,
                  errors="raise"):
    """Stream scans from a CSV file of beams as LaserScans batches.

    The file has a header naming its columns: ``theta`` (radians) and ``range``
    (metres), and optionally ``label`` (int, per beam), ``scan`` (an id; a new scan
    starts where it changes; without it the file is one scan) and ``timestamp``
    (seconds, constant within a scan: the first row's value is taken) and
    ``intensity`` (float, per beam; ``nan`` where unknown). ``#`` starts
    a comment; blank lines are passed over. Within a scan, ``theta`` must increase
    (or decrease) in equal steps; all scans must share the first scan's angles. A
    comment line ``# skboostrange-scans {...}`` (JSON, written by
    :func:`write_scan_csv`) records the exact ``angle_min``, ``angle_increment``,
    ``range_min``, ``range_max`` and ``frame_id``; when present, the scans take that
    geometry (theta must fit it) and those range limits.

    The file is parsed by :func:`pandas.read_csv`, 262,144 rows at a time.

    Parameters
    ----------
    path : str or path-like
        The file.
    batch_size : int, default=1000
        Scans per batch.
    range_max, range_min : float, default=None
        Valid range interval. None: the values recorded in the file's geometry
        comment, else ``inf`` and ``0.0``.
    errors : {"raise", "skip"}, default="raise"
        "raise": a malformed row (a field that is not a number, a field too many or
        too few, a non-finite theta or scan id, a label that is not an integer within
        int64) raises a ValueError naming the file, the line and the problem. "skip":
        malformed rows are left out and counted in each batch's ``n_skipped``, and one
        ``UserWarning`` at the end names the file and the count. In both modes, a
        file that is not UTF-8 text, has no valid header, or holds a scan whose
        angles do not fit (uneven steps, another beam count or other angles than
        the first scan) raises a ValueError naming the file.

    Yields
    ------
    scans : LaserScans
        With ``beam_labels`` when the file has a ``label`` column and
        ``intensities`` when it has an ``intensity`` column.

    See Also
    --------
    read_scan_csv, write_scan_csv
    """
    check_errors(errors)
    batch_size = check_batch_size(batch_size)
    _check_ranges(range_max, range_min)
    report = yield from _csv_batches(path, batch_size, range_max, range_min, errors)
    report.warn()


def read_scan_csv(path: str | PathLike[str] | Sequence[str | PathLike[str]], *,
                  range_max: float | None = None, range_min: float | None = None,
                  max_scans: int | None = None,
                  errors: Literal["raise", "skip"] = "raise") -> LaserScans:
    """Read a CSV file of beams (``theta,range[,label]``) into one LaserScans.

    Parameters
    ----------
    path : str, path-like or list of them
        The file (see :func:`iter_scan_csv` for the format), or several files (for
        example one file per scan) read in the given order and joined; they must share
        the beam angles.
    range_max, range_min : float, default=None
        Valid range interval (None: the file's recorded values, else ``inf`` and 0).
    max_scans : int, default=None
        Stop after this many scans (None: all).
    errors : {"raise", "skip"}, default="raise"
        "raise": a malformed row raises a ValueError naming the file and line.
        "skip": malformed rows are left out; ``n_skipped`` counts them and a
        ``UserWarning`` names each file that had some (see :func:`iter_scan_csv`).

    Returns
    -------
    scans : LaserScans
        With ``n_skipped`` (malformed rows left out) and ``truncated`` (always False:
        a CSV file has no damage that ends a read early; a damaged row is malformed).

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
    check_errors(errors)
    max_scans = check_max_scans(max_scans)
    _check_ranges(range_max, range_min)
    paths = [path] if isinstance(path, (str, Path)) or not hasattr(path, "__iter__") \
        else list(path)
    if not paths:
        raise ValueError("path is an empty list of files.")
    parts, total = [], 0
    for p in paths:
        left = None if max_scans is None else max_scans - total
        size = 1000 if left is None else max(1, min(1000, left))
        part = collect(_csv_batches(p, size, range_max, range_min, errors), left, p,
                       "no beam rows")
        parts.append(part)
        total += part.n_scans
        if max_scans is not None and total >= max_scans:
            break
    try:
        out = LaserScans.concatenate(parts) if len(parts) > 1 else parts[0]
    except ValueError as exc:
        raise ValueError(f"{', '.join(str(p) for p in paths)}: the files do not share "
                         f"one beam geometry: {exc}") from None
    out.n_skipped = sum(p.n_skipped for p in parts)
    out.truncated = False
    return out


def write_scan_csv(scans: LaserScans, path: str | PathLike[str]) -> None:
    """Write scans as CSV (``scan,timestamp,theta,range[,label][,intensity]``, one row
    per beam; ``label`` when the scans have beam labels, ``intensity`` when they have
    intensities). Per-scan data (``poses``, ``sequence``, ``labels``,
    ``annotations``) has no column: a ``UserWarning`` names what is left out.

    Floats are written with 17 significant digits and labels as integers, so that
    :func:`read_scan_csv` gives the same ranges, timestamps, labels and intensities
    back, bit for
    bit (no-returns as they are stored, e.g. ``nan``, ``inf``). A first comment line
    records the exact beam geometry, range limits and frame id (JSON), which the
    reader uses.

    Parameters
    ----------
    scans : LaserScans
        The scans.
    path : str or path-like
        Output file.

    Examples
    --------
    >>> import os, tempfile
    >>> import numpy as np
    >>> from skboostrange.scans import LaserScans, read_scan_csv, write_scan_csv
    >>> scans = LaserScans(np.array([[1.0, np.nan, 0.1 + 0.2]]), angle_min=-1e-9,
    ...                    angle_increment=1e-9, range_max=5.0)
    >>> path = os.path.join(tempfile.mkdtemp(), "scans.csv")
    >>> write_scan_csv(scans, path)
    >>> back = read_scan_csv(path)
    >>> np.array_equal(back.ranges, scans.ranges, equal_nan=True)
    True
    >>> back.angle_increment == scans.angle_increment, back.range_max
    (True, 5.0)
    """
    if not isinstance(scans, LaserScans):
        raise TypeError(f"scans must be a LaserScans; got {type(scans).__name__}.")
    # the format has one row per beam: what the scans carry per scan is not written,
    # and a reader of the file would not know it was there
    # (one sequence reads back as one sequence; no annotated point is nothing lost)
    dropped = [name for name, lost in (
        ("poses", scans.poses is not None),
        ("sequence", scans.sequence is not None and len(np.unique(scans.sequence)) > 1),
        ("labels", scans.labels is not None),
        ("annotations", scans._ann_points is not None and len(scans._ann_points) > 0))
        if lost]
    if dropped:
        warnings.warn(f"write_scan_csv: {path}: the scans' {', '.join(dropped)} are not "
                      f"written (the CSV holds per-beam columns only: scan, timestamp, "
                      f"theta, range, label, intensity).", UserWarning, stacklevel=2)
    S, B = scans.ranges.shape
    meta = dict(angle_min=scans.angle_min, angle_increment=scans.angle_increment,
                range_min=scans.range_min, range_max=scans.range_max,
                frame_id=scans.frame_id)
    fcols = [np.repeat(scans.timestamps, B), np.tile(scans.angles, S),
             scans.ranges.ravel()]
    header = "scan,timestamp,theta,range"
    has_inten = scans.intensities is not None
    buf = io.StringIO()
    buf.write(_META + json.dumps(meta) + "\n" + header
              + (",label" if scans.beam_labels is not None else "")
              + (",intensity" if has_inten else "") + "\n")
    if S * B:
        # %.17g: every float64 reads back bit for bit; labels stay int64 (no float cast)
        fmt = ("%d,%.17g,%.17g,%.17g" + (",%d" if scans.beam_labels is not None else "")
               + (",%.17g" if has_inten else ""))
        cols = [np.repeat(np.arange(S), B).tolist()] + [c.tolist() for c in fcols]
        if scans.beam_labels is not None:
            cols.append(scans.beam_labels.ravel().tolist())
        if has_inten:
            cols.append(scans.intensities.ravel().tolist())
        buf.write("\n".join(map(fmt.__mod__, zip(*cols))) + "\n")
    Path(path).write_text(buf.getvalue(), encoding="utf-8")
