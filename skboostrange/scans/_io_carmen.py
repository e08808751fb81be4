"""Read laser messages from CARMEN log files (plain or gzip)."""

from __future__ import annotations

import gzip
import math
import numbers
import zlib
from collections import Counter
from os import PathLike
from pathlib import Path
from typing import Literal

import numpy as np

from skboostrange.scans._io_common import (
    Report,
    check_batch_size,
    check_errors,
    check_max_scans,
    collect,
)
from skboostrange.scans._scan import LaserScans, span_problem

__all__ = ["iter_carmen_log", "read_carmen_log"]

_OLD = ("FLASER", "RLASER")
_NEW = ("ROBOTLASER1", "ROBOTLASER2", "RAWLASER1", "RAWLASER2", "RAWLASER3", "RAWLASER4")
# what a damaged gzip stream raises while it is read (BadGzipFile is an OSError)
_DAMAGE = (EOFError, OSError, zlib.error)


def _open_text(path):
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"log {str(path)!r} does not exist.")
    with open(path, "rb") as fh:
        magic = fh.read(2)
    if magic == b"\x1f\x8b":
        return gzip.open(path, "rt", encoding="utf-8", errors="replace")
    return open(path, "rt", encoding="utf-8", errors="replace")


def _lines(path, damage):
    """(line number, text) of every line; damage of a gzip stream ends the iteration
    and is stored in ``damage`` (a one-item list) with the last good line number."""
    lineno = 0
    with _open_text(path) as fh:
        try:
            for lineno, line in enumerate(fh, start=1):
                yield lineno, line
        except _DAMAGE as exc:
            damage.append((lineno, exc))


def _floats(tok, what):
    try:
        if "_" in "".join(tok):  # Python's digit separators are no log numbers
            raise ValueError
        return np.array(tok, dtype=np.float64)
    except (ValueError, OverflowError, TypeError):
        raise ValueError(f"{what} are not all numbers") from None


def _count(tok, i):
    try:
        n = int(tok[i])
    except (ValueError, IndexError):
        raise ValueError("no reading count") from None
    if n < 1:
        raise ValueError(f"number of readings {n} < 1")
    return n


def _finite(values, what):
    if not np.all(np.isfinite(values)):
        raise ValueError(f"non-finite {what} {values.tolist()}")
    return values


def _old_geometry(n, fov):
    # 180-degree field of view centred on the heading (CARMEN's FLASER convention);
    # a single reading points along the heading (its increment is arbitrary: fov)
    span = np.pi if fov is None else fov
    if n == 1:
        return (1, 0.0, span, None)
    inc = span / (n - 1) if n % 2 == 1 else span / n
    return (n, -0.5 * span, inc, None)


def _parse_old(tok, fov):
    """FLASER/RLASER n r_1..r_n x y theta odom_x odom_y odom_theta [ts [host [logger_ts]]]."""
    n = _count(tok, 1)
    if len(tok) < 2 + n + 6:
        raise ValueError(
            f"{len(tok)} fields: expected {n} readings and 6 pose values after the count")
    rest = tok[2 + n + 6:]
    # tail: nothing, "timestamp" (old) or "ipc_timestamp hostname logger_timestamp"
    if len(rest) not in (0, 1, 3):
        raise ValueError(
            f"{len(rest)} fields after the pose, expected 0, 1 or 3 (does the reading "
            f"count {n} match the line?)")
    ranges = _floats(tok[2:2 + n], "the readings")
    pose = _finite(_floats(tok[2 + n:2 + n + 6], f"the 6 pose values after {n} readings"),
                   "pose")[:3]
    stamps = _floats(rest[0::2], "the timestamps") if rest else np.array([np.nan])
    return ranges, pose, float(stamps[0]), _old_geometry(n, fov)


def _parse_new(tok):
    """ROBOTLASER1 / RAWLASERx: type start fov res max_range accuracy remission n r..."""
    if len(tok) < 9:
        raise ValueError(f"{len(tok)} fields: too few for the header of the message")
    start, span, res, max_range = _floats(tok[2:6], "angles and maximum range")
    n = _count(tok, 8)
    if len(tok) < 9 + n + 1:
        raise ValueError(f"{len(tok)} fields: too few for {n} readings")
    ranges = _floats(tok[9:9 + n], "the readings")
    try:
        n_rem = int(tok[9 + n])
    except ValueError:
        raise ValueError("no remission count") from None
    if n_rem < 0:
        raise ValueError(f"number of remission values {n_rem} < 0")
    rest = tok[10 + n + n_rem:]
    pose = np.full(3, np.nan)
    # tails: ROBOTLASER laser pose, robot pose, tv rv 3 distances, ts [host logger_ts];
    # RAWLASER ts [host logger_ts]
    robot = tok[0].startswith("ROBOTLASER")
    expected = (12, 14) if robot else (1, 3)
    if len(tok) < 10 + n + n_rem or len(rest) not in expected:
        raise ValueError(
            f"{len(rest)} fields after the remission values, expected {expected[0]} or "
            f"{expected[1]} (do the reading and remission counts match the line?)")
    if robot:
        pose = _finite(_floats(rest[3:6], "the robot pose"), "pose")
        ts = float(_floats(rest[11:12], "the timestamp")[0])
    else:
        ts = float(_floats(rest[0:1], "the timestamp")[0])
    _finite(np.array([start, span, res]), "start angle, field of view or resolution")
    if res <= 0 and n > 1:
        res = span / (n - 1)
    if n == 1 and res == 0:
        res = span if span != 0 else 1.0  # one beam: the increment is arbitrary
    if res == 0:
        raise ValueError("angular resolution 0 and field of view 0")
    if (problem := span_problem(n, res)) is not None:
        raise ValueError(problem)
    return ranges, pose, ts, (n, float(start), float(res), float(max_range))


def _parse(head, tok, fov):
    return _parse_old(tok, fov) if head in _OLD else _parse_new(tok)


def _head(line):
    return line[:12].split(" ", 1)[0].strip()


def _same_geometry(g, ref):
    return g[0] == ref[0] and math.isclose(g[1], ref[1], rel_tol=1e-9, abs_tol=1e-12) \
        and math.isclose(g[2], ref[2], rel_tol=1e-9, abs_tol=1e-15)


def _survey(path, message, fov):
    """First pass: the message kind and its most common beam geometry.

    Lines are tallied by their reading count (FLASER/RLASER, when the field count fits
    it) or by count, start angle and resolution (the newer messages); ties go to the
    geometry seen first. The geometry is taken from the first line of the most common
    key that parses in full. Returns (kind, geometry or None).
    """
    kind = message
    tally, first = Counter(), {}
    for lineno, line in _lines(path, []):
        head = _head(line)
        if head not in _OLD and head not in _NEW:
            continue
        if kind is None:
            kind = head
        if head != kind:
            continue
        tok = line.split()
        try:
            if head in _OLD:  # the count and the field count must agree
                n = int(tok[1])
                key = n if n >= 1 and len(tok) - 8 - n in (0, 1, 3) else None
            else:
                key = (tok[8], tok[2], tok[4])
        except (ValueError, IndexError):
            continue
        if key is None:
            continue
        tally[key] += 1
        first.setdefault(key, (lineno, line))
    # the geometry of the most common kind of line that parses in full
    for key, _ in tally.most_common():
        _, line = first[key]
        try:
            return kind, _parse(kind, line.split(), fov)[3]
        except (ValueError, IndexError):
            continue
    return kind, None


def _check_options(message, range_max, fov, errors):
    """Check the options that iter_carmen_log and read_carmen_log share."""
    check_errors(errors)
    if message is not None and message not in _OLD + _NEW:
        raise ValueError(
            f"message must be one of {', '.join(_OLD + _NEW)} or None; got {message!r}.")
    if range_max is not None and (isinstance(range_max, bool) or not isinstance(
            range_max, numbers.Real) or not range_max > 0):
        raise ValueError(f"range_max must be None or a positive number; got {range_max!r}.")
    if fov is not None and (isinstance(fov, bool) or not isinstance(fov, numbers.Real)
                            or not 0 < fov <= 2 * np.pi):
        raise ValueError(f"fov must be None or in (0, 2 pi] radians; got {fov!r}.")


def _carmen_batches(path, message, batch_size, range_max, fov, errors):
    """Yield LaserScans batches; return a Report of what was skipped or lost."""
    report = Report(path, "line(s)")
    kind, geom = _survey(path, message, fov)
    rows, poses, stamps = [], [], []

    def flush():
        nonlocal rows, poses, stamps
        n, amin, inc, rmax = geom
        if range_max is not None:
            rmax = range_max
        elif rmax is None or not np.isfinite(rmax) or rmax <= 0:
            rmax = 81.0
        batch = LaserScans(np.array(rows).reshape(len(rows), n), angle_min=amin,
                           angle_increment=inc, range_min=0.0, range_max=float(rmax),
                           timestamps=np.array(stamps), poses=np.array(poses).reshape(-1, 3),
                           frame_id=kind, sequence=np.zeros(len(rows), dtype=np.int64))
        batch.n_skipped = report.pop_batch_skipped()
        rows, poses, stamps = [], [], []
        return batch

    damage = []
    for lineno, line in _lines(path, damage):
        head = _head(line)
        if head != kind:
            continue
        try:
            ranges, pose, ts, g = _parse(head, line.split(), fov)
            if geom is None:  # pragma: no cover - the survey found no good line
                raise ValueError("no line of this kind parses")
            if not _same_geometry(g, geom):
                raise ValueError(
                    f"{g[0]} readings from {g[1]:.6g} rad step {g[2]:.6g} differ from the "
                    f"log's beam geometry ({geom[0]}, {geom[1]:.6g}, {geom[2]:.6g}: the "
                    f"most common one among its {kind} lines)")
        except (ValueError, IndexError) as exc:
            report.skip(errors, f"{path}: line {lineno}: malformed {head} message: {exc}",
                        exc)
            continue
        rows.append(ranges)
        poses.append(pose)
        stamps.append(ts)
        if len(rows) == batch_size:
            yield flush()
    if damage:
        lineno, exc = damage[0]
        where = f"after line {lineno} ({type(exc).__name__}: {exc})"
        if errors == "raise":
            raise ValueError(f"{path}: the compressed log is cut or damaged {where}") \
                from exc
        report.damage = where
    if rows:
        yield flush()
    return report


def iter_carmen_log(path, message=None, *, batch_size=1000, range_max=None, fov=None,
                    errors="raise"):
    """Stream the laser scans of a CARMEN log as LaserScans batches.

    Reads FLASER/RLASER (old front/rear laser format, with or without the
    ``hostname logger_timestamp`` tail of newer logs), ROBOTLASER1/2 and RAWLASER1-4
    lines; gzip-compressed logs are detected from their first bytes. Other messages
    (ODOM, PARAM, NEFF, comments) are passed over.

    The beam geometry of the log (number of readings, start angle, increment) is the
    most common one among the lines of the chosen message kind, found in a first pass
    over the file; a line with another geometry is malformed. A line is also
    malformed when its field count does not fit its own reading count, when a value
    is not a number or when its pose is not finite.

    Parameters
    ----------
    path : str or path-like
        The log file (``.log`` or ``.log.gz``).
    message : str, default=None
        The laser message to read (e.g. "FLASER", "RLASER", "ROBOTLASER1",
        "RAWLASER2"); None takes the first laser message kind in the file. Lines of
        other laser kinds are passed over (a log often holds several sensors).
    batch_size : int, default=1000
        Scans per batch.
    range_max : float, default=None
        Largest valid range. None: the message's own maximum range for ROBOTLASER /
        RAWLASER, and 81.0 m for FLASER/RLASER (the old format stores none; SICK
        scanners report no-returns as about 81.9 m, which this rule turns into
        no-returns).
    fov : float, default=None
        Field of view in radians for FLASER/RLASER (default pi, CARMEN's
        convention: beams from -fov/2, increment fov/n for an even number n of
        readings and fov/(n - 1) for an odd one; a line of one reading is one beam
        along the heading, with the arbitrary increment fov).
    errors : {"raise", "skip"}, default="raise"
        "raise": a malformed laser line, or a compressed log that is cut or damaged,
        raises a ValueError naming the file and the line. "skip": malformed lines are
        left out and counted in each batch's ``n_skipped``; a cut or damaged
        compressed log ends the stream after the last line that could be read (every
        scan before the damage is yielded); at the end one ``UserWarning`` names the
        file, the number of skipped lines and the damage.

    Yields
    ------
    scans : LaserScans
        With ``poses`` (the corrected robot pose x, y, theta of each scan; finite,
        NaN for RAWLASER, which carries none), ``timestamps`` (the ipc timestamp) and
        ``n_skipped`` (the lines skipped since the previous batch).

    See Also
    --------
    read_carmen_log : Read everything into one batch.
    """
    _check_options(message, range_max, fov, errors)
    batch_size = check_batch_size(batch_size)
    report = yield from _carmen_batches(path, message, batch_size, range_max, fov, errors)
    report.warn()


def read_carmen_log(path: str | PathLike[str], message: str | None = None, *,
                    max_scans: int | None = None, range_max: float | None = None,
                    fov: float | None = None,
                    errors: Literal["raise", "skip"] = "raise") -> LaserScans:
    """Read the laser scans of a CARMEN log into one LaserScans.

    Parameters
    ----------
    path : str or path-like
        The log file (``.log`` or ``.log.gz``).
    message : str, default=None
        The laser message kind (see :func:`iter_carmen_log`).
    max_scans : int, default=None
        Stop after this many scans (None: all of them; 0 gives an empty batch with the
        log's geometry).
    range_max, fov : float, default=None
        See :func:`iter_carmen_log`.
    errors : {"raise", "skip"}, default="raise"
        "raise": a malformed laser line or a cut or damaged compressed log raises a
        ValueError naming the file and the line. "skip": returns every well-formed
        scan up to the damage; ``n_skipped`` counts the malformed lines left out,
        ``truncated`` tells whether damage ended the read, and a ``UserWarning``
        names the file and both. A log without a single readable scan raises.

    Returns
    -------
    scans : LaserScans
        With ``n_skipped`` (number of skipped lines) and ``truncated`` (bool).

    Examples
    --------
    >>> import gzip, os, tempfile
    >>> from skboostrange.scans import read_carmen_log
    >>> path = os.path.join(tempfile.mkdtemp(), "tiny.log.gz")
    >>> with gzip.open(path, "wt") as fh:
    ...     _ = fh.write("FLASER 4 1.0 1.5 2.0 81.9 0 0 0 0 0 0 12.5 host 12.5\\n")
    >>> scans = read_carmen_log(path)
    >>> scans.n_scans, scans.n_beams, int(scans.valid_mask().sum())
    (1, 4, 3)
    """
    _check_options(message, range_max, fov, errors)
    max_scans = check_max_scans(max_scans)
    size = 1000 if max_scans is None else max(1, min(1000, max_scans))
    return collect(_carmen_batches(path, message, size, range_max, fov, errors),
                   max_scans, path, "no readable laser message found")
