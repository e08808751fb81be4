"""Read laser messages from CARMEN log files (plain or gzip)."""

import gzip
from pathlib import Path

import numpy as np

from skboostrange.scans._scan import LaserScans

__all__ = ["iter_carmen_log", "read_carmen_log"]

_OLD = ("FLASER", "RLASER")
_NEW = ("ROBOTLASER1", "ROBOTLASER2", "RAWLASER1", "RAWLASER2", "RAWLASER3", "RAWLASER4")


def _open_text(path):
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"log {str(path)!r} does not exist.")
    with open(path, "rb") as fh:
        magic = fh.read(2)
    if magic == b"\x1f\x8b":
        return gzip.open(path, "rt", encoding="utf-8", errors="replace")
    return open(path, "rt", encoding="utf-8", errors="replace")


def _parse_old(tok, fov):
    """FLASER/RLASER n r_1..r_n x y theta odom_x odom_y odom_theta [ts [host [logger_ts]]]."""
    n = int(tok[1])
    if n < 1:
        raise ValueError(f"number of readings {n} < 1")
    if len(tok) < 2 + n + 6:
        raise ValueError(
            f"{len(tok)} fields: expected {n} readings and 6 pose values after the count")
    ranges = np.array(tok[2:2 + n], dtype=np.float64)
    pose = np.array(tok[2 + n:2 + n + 3], dtype=np.float64)
    rest = tok[2 + n + 6:]
    # tail: nothing, "timestamp" (old) or "ipc_timestamp hostname logger_timestamp"
    if len(rest) not in (0, 1, 3):
        raise ValueError(
            f"{len(rest)} fields after the pose, expected 0, 1 or 3 (does the reading "
            f"count {n} match the line?)")
    ts = float(rest[0]) if rest else np.nan
    if len(rest) == 3:
        float(rest[2])
    # 180-degree field of view centred on the heading (CARMEN's FLASER convention)
    span = np.pi if fov is None else fov
    inc = span / (n - 1) if n % 2 == 1 else span / n
    return ranges, pose, ts, (n, -0.5 * span, inc, None)


def _parse_new(tok):
    """ROBOTLASER1 / RAWLASERx: type start fov res max_range accuracy remission n r..."""
    start, fov, res, max_range = (float(v) for v in tok[2:6])
    n = int(tok[8])
    if n < 1:
        raise ValueError(f"number of readings {n} < 1")
    if len(tok) < 9 + n + 1:
        raise ValueError(f"{len(tok)} fields: too few for {n} readings")
    ranges = np.array(tok[9:9 + n], dtype=np.float64)
    n_rem = int(tok[9 + n])
    rest = tok[10 + n + n_rem:]
    pose = np.full(3, np.nan)
    # tails: ROBOTLASER laser pose, robot pose, tv rv 3 distances, ts [host logger_ts];
    # RAWLASER ts [host logger_ts]
    expected = (12, 14) if tok[0].startswith("ROBOTLASER") else (1, 3)
    if len(rest) not in expected:
        raise ValueError(
            f"{len(rest)} fields after the remission values, expected {expected[0]} or "
            f"{expected[1]} (do the reading and remission counts match the line?)")
    if tok[0].startswith("ROBOTLASER"):
        pose = np.array(rest[3:6], dtype=np.float64)  # robot pose
        ts = float(rest[11])
    else:
        ts = float(rest[0])
    if res <= 0 and n > 1:
        res = fov / (n - 1)
    return ranges, pose, ts, (n, start, res, max_range)


def iter_carmen_log(path, message=None, *, batch_size=1000, range_max=None, fov=None,
                    errors="raise"):
    """Stream the laser scans of a CARMEN log as LaserScans batches.

    Reads FLASER/RLASER (old front/rear laser format, with or without the
    ``hostname logger_timestamp`` tail of newer logs), ROBOTLASER1/2 and RAWLASER1-4
    lines; gzip-compressed logs are detected from their first bytes. Other messages
    (ODOM, PARAM, NEFF, comments) are passed over.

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
        readings and fov/(n - 1) for an odd one).
    errors : {"raise", "skip"}, default="raise"
        A malformed laser line raises an error naming the file and line number, or is
        skipped and counted in the batch's ``n_skipped``.

    Yields
    ------
    scans : LaserScans
        With ``poses`` (the corrected robot pose x, y, theta of each scan) and
        ``timestamps`` (the ipc timestamp).

    See Also
    --------
    read_carmen_log : Read everything into one batch.
    """
    if errors not in ("raise", "skip"):
        raise ValueError(f"errors must be 'raise' or 'skip'; got {errors!r}.")
    if not isinstance(batch_size, int) or batch_size < 1:
        raise ValueError(f"batch_size must be a positive int; got {batch_size!r}.")
    if message is not None and message not in _OLD + _NEW:
        raise ValueError(
            f"message must be one of {', '.join(_OLD + _NEW)} or None; got {message!r}.")
    rows, poses, stamps, skipped = [], [], [], 0
    geom = None
    kind = message

    def flush():
        nonlocal rows, poses, stamps, skipped
        n, amin, inc, rmax = geom
        if range_max is not None:
            rmax = range_max
        elif rmax is None or not np.isfinite(rmax) or rmax <= 0:
            rmax = 81.0
        batch = LaserScans(np.array(rows), angle_min=amin, angle_increment=inc,
                           range_min=0.0, range_max=float(rmax),
                           timestamps=np.array(stamps), poses=np.array(poses),
                           frame_id=kind, sequence=np.zeros(len(rows), dtype=np.int64))
        batch.n_skipped = skipped
        rows, poses, stamps, skipped = [], [], [], 0
        return batch

    with _open_text(path) as fh:
        for lineno, line in enumerate(fh, start=1):
            head = line[:12].split(" ", 1)[0].strip()
            if head not in _OLD and head not in _NEW:
                continue
            if kind is None:
                kind = head
            if head != kind:
                continue
            tok = line.split()
            try:
                if head in _OLD:
                    ranges, pose, ts, g = _parse_old(tok, fov)
                else:
                    ranges, pose, ts, g = _parse_new(tok)
                if geom is None:
                    geom = g
                elif g[0] != geom[0] or not np.isclose(g[1], geom[1]) \
                        or not np.isclose(g[2], geom[2]):
                    raise ValueError(
                        f"{g[0]} readings from {g[1]:.6g} rad step {g[2]:.6g} differ from "
                        f"the first {kind} line ({geom[0]}, {geom[1]:.6g}, {geom[2]:.6g})")
            except (ValueError, IndexError) as exc:
                if errors == "raise":
                    raise ValueError(
                        f"{path}: line {lineno}: malformed {head} message: {exc}") from exc
                skipped += 1
                continue
            rows.append(ranges)
            poses.append(pose)
            stamps.append(ts)
            if len(rows) == batch_size:
                yield flush()
    if rows:
        yield flush()
    elif geom is None and kind is not None and skipped:
        raise ValueError(f"{path}: every {kind} line was malformed ({skipped} skipped).")


def read_carmen_log(path, message=None, *, max_scans=None, range_max=None, fov=None,
                    errors="raise"):
    """Read the laser scans of a CARMEN log into one LaserScans.

    Parameters
    ----------
    path : str or path-like
        The log file (``.log`` or ``.log.gz``).
    message : str, default=None
        The laser message kind (see :func:`iter_carmen_log`).
    max_scans : int, default=None
        Stop after this many scans.
    range_max, fov, errors
        See :func:`iter_carmen_log`.

    Returns
    -------
    scans : LaserScans
        With ``n_skipped`` (number of skipped lines).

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
    batches, total, skipped = [], 0, 0
    size = 1000 if max_scans is None else max(1, min(1000, int(max_scans)))
    for batch in iter_carmen_log(path, message, batch_size=size, range_max=range_max,
                                 fov=fov, errors=errors):
        skipped += batch.n_skipped
        if max_scans is not None and total + batch.n_scans > max_scans:
            batch = batch[: max_scans - total]
        batches.append(batch)
        total += batch.n_scans
        if max_scans is not None and total >= max_scans:
            break
    if not batches:
        raise ValueError(f"{path}: no laser message found.")
    out = LaserScans.concatenate(batches) if len(batches) > 1 else batches[0]
    out.n_skipped = skipped
    return out
