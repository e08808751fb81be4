"""Read sensor_msgs/LaserScan topics (and PoseArray annotations) from ROS1/ROS2 bags."""

from __future__ import annotations

import contextlib
import math
from collections import Counter
from os import PathLike
from pathlib import Path
from typing import Literal

import numpy as np

from skboostrange._optional import import_optional
from skboostrange.scans._io_common import (
    Report,
    check_batch_size,
    check_errors,
    check_max_scans,
    collect,
)
from skboostrange.scans._io_rosbag_recover import ROS1_MAGIC, bag_file_kind
from skboostrange.scans._io_rosbag_recover import recover as recover_bag
from skboostrange.scans._scan import LaserScans, span_problem

__all__ = ["iter_rosbag", "read_rosbag", "rosbag_topics"]

_SCAN = "sensor_msgs/msg/LaserScan"
_fast_decode = True  # decode LaserScan bytes with numpy; the tests compare with rosbags
_POSES = "geometry_msgs/msg/PoseArray"


def _any_reader():
    highlevel = import_optional("rosbags.highlevel", extra="ros",
                                purpose="Reading ROS bags")
    return highlevel.AnyReader


def _cause(exc):
    return f"{type(exc).__name__}: {exc}"


@contextlib.contextmanager
def _opened(path, errors="raise", recover=False):
    reader = _open(path, errors, recover)
    try:
        yield reader
    finally:
        try:
            reader.close()
        except Exception:  # pragma: no cover - closing a damaged bag
            pass


def _open(path, errors="raise", recover=False):
    """An open reader: rosbags' AnyReader, or (errors="skip") the recovery reader when
    rosbags cannot open a damaged bag (``recover=True``: the recovery reader at once).
    Any failure is a ValueError naming the file."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"bag {str(path)!r} does not exist.")
    AnyReader = _any_reader()
    first = "the bag's index could not be read"
    if not recover:
        try:
            reader = AnyReader([path])
            reader.open()
            reader.damage = None
            return reader
        except Exception as exc:  # rosbags raises its own errors, or worse, on damage
            # a file is recovered only as a ROS 1 bag (a ROS 2 database from its
            # folder): for any other file the hint below would send the user round
            kind = bag_file_kind(path) if path.is_file() else "folder"
            if kind is None and path.stat().st_size == 0:
                raise ValueError(f"{path}: the file is empty, not a ROS bag.") from exc
            if kind is None:
                raise ValueError(
                    f"{path}: not a ROS bag ({_cause(exc)}): a ROS 1 bag file starts "
                    f"with {ROS1_MAGIC.decode().strip()!r} and this one does not; a "
                    f"ROS 2 bag is a folder.") from exc
            if kind == "sqlite":
                raise ValueError(
                    f"{path}: a ROS 2 database that cannot be read ({_cause(exc)}); "
                    f"a cut or damaged one is recovered from its bag folder "
                    f"{str(path.parent)!r} with errors='skip' (--errors skip on the "
                    f"command line).") from exc
            if kind == "mcap":
                raise ValueError(f"{path}: an MCAP file that cannot be read "
                                 f"({_cause(exc)}); a damaged MCAP file is not "
                                 f"recovered.") from exc
            if errors == "raise":
                raise ValueError(
                    f"{path}: not a readable ROS bag ({_cause(exc)}); errors='skip' "
                    f"(--errors skip on the command line) reads what a cut or "
                    f"damaged bag holds before the damage.") from exc
            first = _cause(exc)
    try:
        return recover_bag(path)
    except Exception as exc:
        raise ValueError(
            f"{path}: not a readable ROS bag ({first}); nothing could be "
            f"recovered from it ({_cause(exc)}).") from exc


def rosbag_topics(path):
    """Topics of a bag with their message type and count.

    Parameters
    ----------
    path : str or path-like
        A ROS1 ``.bag`` file or a ROS2 bag folder.

    Returns
    -------
    topics : dict
        ``{topic: (msgtype, msgcount)}`` (counts from the bag's index).

    Raises
    ------
    ValueError
        When the bag cannot be opened (cut, damaged, not a bag); the message names
        the file and rosbags' error.
    """
    with _opened(path) as reader:
        out = {}
        for c in reader.connections:
            t, n = out.get(c.topic, (c.msgtype, 0))
            out[c.topic] = (t, n + c.msgcount)
        return out


def _pick(reader, path, topic, msgtype, what):
    conns = [c for c in reader.connections if c.msgtype == msgtype]
    if topic is None:
        topics = sorted({c.topic for c in conns})
        if len(topics) != 1:
            raise ValueError(
                f"{path}: {len(topics)} {msgtype} topics ({', '.join(topics) or 'none'}); "
                f"choose one with {what}= (on the command line "
                f"--{what.replace('_', '-')}).")
        topic = topics[0]
    sel = [c for c in reader.connections if c.topic == topic]
    if not sel:
        raise ValueError(
            f"{path}: no topic {topic!r}; topics: "
            f"{', '.join(sorted({c.topic for c in reader.connections}))}.")
    if any(c.msgtype != msgtype for c in sel):
        raise ValueError(f"{path}: topic {topic!r} is {sel[0].msgtype}, not {msgtype}.")
    return topic, sel


_F32 = np.dtype("<f4")


def _decode_scan_ros1(raw):
    """Decode a ROS1 sensor_msgs/LaserScan from its bytes (little endian)."""
    buf = memoryview(raw)
    sec, nsec, flen = np.frombuffer(buf, "<u4", 3, 4)
    o = 16 + int(flen)
    frame = bytes(buf[16:o]).decode("utf-8", "replace")
    f = np.frombuffer(buf, _F32, 7, o)
    n = int(np.frombuffer(buf, "<u4", 1, o + 28)[0])
    ranges = np.frombuffer(buf, _F32, n, o + 32).astype(np.float64)
    intensities = _intensities(buf, o + 32 + 4 * n, exact=True)
    return f, ranges, frame, sec + 1e-9 * nsec, intensities


def _intensities(buf, o, exact):
    """The intensities array, which must end the message (CDR may pad to 4 bytes)."""
    m = int(np.frombuffer(buf, "<u4", 1, o)[0])
    extra = len(buf) - (o + 4 + 4 * m)
    if extra < 0 or (extra != 0 if exact else extra > 3):
        raise ValueError("LaserScan byte length does not match its arrays")
    return np.frombuffer(buf, _F32, m, o + 4).astype(np.float64)


def _decode_scan_cdr(raw):
    """Decode a ROS2 (CDR) sensor_msgs/LaserScan from its bytes."""
    buf = memoryview(raw)
    if buf[1] != 1:
        raise ValueError("big-endian CDR")
    sec = int(np.frombuffer(buf, "<i4", 1, 4)[0])
    nsec, flen = np.frombuffer(buf, "<u4", 2, 8)
    o = 16 + int(flen)                       # offsets below are from the payload start (4)
    frame = bytes(buf[16:o]).rstrip(b"\0").decode("utf-8", "replace")
    o = 4 + ((o - 4 + 3) // 4) * 4
    f = np.frombuffer(buf, _F32, 7, o)
    n = int(np.frombuffer(buf, "<u4", 1, o + 28)[0])
    ranges = np.frombuffer(buf, _F32, n, o + 32).astype(np.float64)
    intensities = _intensities(buf, o + 32 + 4 * n, exact=False)
    return f, ranges, frame, sec + 1e-9 * nsec, intensities


def _decode_scan(reader, raw, msgtype, bag_ns, fast):
    """(n, angle_min, increment, range_min, range_max, frame, ranges, stamp,
    intensities)."""
    if fast:
        try:
            f, ranges, frame, stamp, intensities = (_decode_scan_cdr if reader.is2
                                                    else _decode_scan_ros1)(raw)
            return (len(ranges), float(f[0]), float(f[2]), float(f[5]), float(f[6]),
                    frame, ranges, stamp if stamp > 0 else bag_ns * 1e-9, intensities)
        except (ValueError, IndexError, TypeError):
            pass  # anything unusual goes through the full deserializer
    msg = reader.deserialize(raw, msgtype)
    return (len(msg.ranges), float(msg.angle_min), float(msg.angle_increment),
            float(msg.range_min), float(msg.range_max), msg.header.frame_id,
            np.asarray(msg.ranges, dtype=np.float64), _stamp(msg, bag_ns),
            np.asarray(msg.intensities, dtype=np.float64))


def _stamp(msg, bag_ns):
    st = msg.header.stamp
    t = st.sec + 1e-9 * st.nanosec
    return t if t > 0 else bag_ns * 1e-9


def _messages(reader, conns, path, topic, errors, report, last=True):
    """(index, conn, bag time, raw) of the topic's messages; damage ends the stream
    ("skip", recorded in ``report``) or raises a ValueError naming the file."""
    i = -1
    it = reader.messages(connections=conns)
    while True:
        try:
            c, ts, raw = next(it)
        except StopIteration:
            break
        except Exception as exc:  # rosbags' own errors, struct, lz4, sqlite ...
            where = f"after {topic} message {i}" if i >= 0 else f"before any {topic} message"
            if errors == "raise":
                raise ValueError(f"{path}: the bag is damaged {where} ({_cause(exc)}).") \
                    from exc
            report.damage = f"{where} ({_cause(exc)})"
            if not getattr(reader, "recovered", False):
                report.lost = sum(c.msgcount for c in conns) - (i + 1)
            return
        i += 1
        yield i, c, ts, raw
    damage = getattr(reader, "damage", None)
    if last and damage is not None and report.damage is None:
        report.damage = damage  # where the recovery reader met the damage


def _read_annotations(reader, path, conns, errors):
    times, poses = [], []
    report = Report(path, "message(s)")
    topic = conns[0].topic
    for i, c, ts, raw in _messages(reader, conns, path, topic, errors, report,
                                   last=False):
        try:
            msg = reader.deserialize(raw, c.msgtype)
            pts = np.array([[p.position.x, p.position.y] for p in msg.poses],
                           dtype=np.float64).reshape(-1, 2)
        except Exception as exc:
            report.skip(errors, f"{path}: {c.topic} message {i} could not be read: {exc}",
                        exc)
            continue
        times.append(ts)
        poses.append(pts)
    return np.array(times, dtype=np.int64), poses, report


def _check_geometry(g):
    """Why a scan's geometry (n, angle_min, increment, range_min, range_max) is unusable."""
    n, amin, inc, rmin, rmax = g[:5]
    if n < 1:
        return "0 beams"
    if not math.isfinite(inc) or inc == 0:
        return f"angle_increment {inc!r} (must be finite and non-zero)"
    if not math.isfinite(amin):
        return f"angle_min {amin!r} (must be finite)"
    if math.isnan(rmin) or math.isnan(rmax) or not rmax > rmin:
        return f"range_min {rmin!r} and range_max {rmax!r} (need range_max > range_min)"
    return span_problem(n, inc)


_SURVEY = 50  # the topic's beam geometry: the most common among its first messages


def _rosbag_batches(path, topic, annotation_topic, batch_size, errors, recover=False):
    report = Report(path, "message(s)")
    yielded = False
    with _opened(path, errors, recover) as reader:
        recovered = getattr(reader, "recovered", False)
        topic, conns = _pick(reader, path, topic, _SCAN, "topic")
        report.subject = topic
        ann = None
        if annotation_topic is not None:
            has_pose = any(c.msgtype == _POSES for c in reader.connections)
            if annotation_topic != "auto" or has_pose:
                try:
                    _, aconns = _pick(reader, path,
                                      None if annotation_topic == "auto" else annotation_topic,
                                      _POSES, "annotation_topic")
                except ValueError:
                    if annotation_topic != "auto":
                        raise
                    aconns = None
                if aconns is not None:
                    ann = _read_annotations(reader, path, aconns, errors)
                    report.n_skipped += ann[2].n_skipped
                    if ann[2].damage is not None:
                        report.damage = f"in {aconns[0].topic}: {ann[2].damage}"
        n_scan_msgs = sum(c.msgcount for c in conns)
        by_order = ann is not None and len(ann[1]) == n_scan_msgs \
            and ann[2].damage is None

        geom = None
        rows, stamps, bag_times, inten = [], [], [], []

        def flush():
            nonlocal rows, stamps, bag_times, inten
            ranges = np.array(rows, dtype=np.float64).reshape(len(rows), geom[0])
            intensities = None
            if any(v is not None for v in inten):
                intensities = np.full(ranges.shape, np.nan)
                for k, v in enumerate(inten):
                    if v is not None:
                        intensities[k] = v
            annotations = None
            if ann is not None:
                annotations = [_match(ann, k, bt, by_order, period)
                               for k, bt in bag_times]
            batch = LaserScans(ranges, angle_min=geom[1], angle_increment=geom[2],
                               range_min=geom[3], range_max=geom[4],
                               timestamps=np.array(stamps), frame_id=geom[5],
                               sequence=np.zeros(len(rows), dtype=np.int64),
                               annotations=annotations, intensities=intensities)
            batch.n_skipped = report.pop_batch_skipped()
            rows, stamps, bag_times, inten = [], [], [], []
            return batch

        period = None
        if ann is not None and not by_order and len(ann[0]) > 1:
            period = float(np.median(np.diff(ann[0])))

        def decoded():
            for i, c, ts, raw in _messages(reader, conns, path, topic, errors, report):
                try:
                    d = _decode_scan(reader, raw, c.msgtype, ts, _fast_decode)
                    why = _check_geometry(d[:5])
                    if why is not None:
                        raise ValueError(f"unusable beam geometry: {why}")
                except Exception as exc:
                    yield i, ts, None, exc
                    continue
                yield i, ts, d, None

        stream = decoded()
        head = []
        for item in stream:
            head.append(item)
            if len(head) == _SURVEY:
                break
        tally = Counter((d[0], d[1], d[2]) for _, _, d, _ in head if d is not None)
        if tally:
            key = tally.most_common(1)[0][0]
            geom = next(d[:3] + (d[3], d[4], d[5]) for _, _, d, _ in head
                        if d is not None and (d[0], d[1], d[2]) == key)

        def all_items():
            yield from head
            yield from stream

        for i, ts, d, exc in all_items():
            if exc is None:
                n, amin, inc, rmin, rmax, frame, row, stamp, intensity = d
                g = (n, amin, inc)
                if g != geom[:3] and (
                        g[0] != geom[0] or not math.isclose(g[1], geom[1], abs_tol=1e-8)
                        or not math.isclose(g[2], geom[2], rel_tol=1e-6)):
                    exc = ValueError(
                        f"beam geometry ({g[0]} beams, angle_min {g[1]:.6g}, increment "
                        f"{g[2]:.6g}) differs from the topic's ({geom[0]}, "
                        f"{geom[1]:.6g}, {geom[2]:.6g}: the most common among its first "
                        f"{_SURVEY} messages)")
            if exc is not None:
                report.skip(errors, f"{path}: {topic} message {i} could not be read: {exc}",
                            exc)
                continue
            rows.append(row)
            # an empty or mis-sized intensities array: the scan has none (NaN)
            inten.append(intensity if len(intensity) == n else None)
            stamps.append(stamp)
            bag_times.append((i, ts))
            if len(rows) == batch_size:
                yielded = True
                yield flush()
        if rows:
            yielded = True
            yield flush()
    if errors == "skip" and not yielded and report.damage is not None and not recovered:
        # the index read failed before the first scan: read the records in file order
        try:
            return (yield from _rosbag_batches(path, topic, annotation_topic, batch_size,
                                               errors, recover=True))
        except ValueError:
            pass
    return report


def iter_rosbag(path, topic=None, *, annotation_topic="auto", batch_size=1000,
                errors="raise"):
    """Stream the LaserScan messages of one topic of a bag as LaserScans batches.

    Works for ROS1 bags and ROS2 bags (sqlite3 or mcap) through the optional
    ``rosbags`` package, without a ROS installation. Only ``batch_size`` scans are in
    memory at a time.

    The topic's beam geometry (beam count, angle_min, angle_increment) is the most
    common one among its first 50 messages; a message with another one, with 0
    beams, a zero or non-finite increment or beams that cover more than a full turn,
    or range limits that are NaN or not ordered is malformed.

    Parameters
    ----------
    path : str or path-like
        A ROS1 ``.bag`` file or a ROS2 bag folder.
    topic : str, default=None
        The sensor_msgs/LaserScan topic; None takes the only one (an error if there
        are several).
    annotation_topic : str, "auto" or None, default="auto"
        A geometry_msgs/PoseArray topic of positions (x, y of every pose, in the
        laser frame) attached to the scans as ``annotations``. "auto" uses the only
        PoseArray topic when there is exactly one, None reads none. Annotation
        message ``i`` goes with scan ``i`` when both topics have the same number of
        messages; otherwise every scan takes the annotation message nearest in bag
        time if it is within half the median scan period (else no positions).
    batch_size : int, default=1000
        Scans per yielded batch.
    errors : {"raise", "skip"}, default="raise"
        "raise": a bag that cannot be opened, a damaged chunk or page, or a
        malformed message raises a ValueError naming the file (and the topic and
        message number). "skip": malformed messages are left out and counted in
        each batch's ``n_skipped``; damage ends the stream after the last message
        read before it; a bag that rosbags cannot open at all (a cut ROS1 bag has
        lost its index, a cut sqlite3 file its last pages) is read record by record
        up to the damage, in file order. At the end one ``UserWarning`` names the
        file, the number of skipped messages, the damage and, when the bag's index
        tells, how many messages of the topic were lost.

    Yields
    ------
    scans : LaserScans
        Consecutive batches (one ``sequence`` id per bag topic: 0). ``intensities``
        holds the messages' intensities where they are non-empty and have one value
        per beam (NaN for the other scans of the batch), None when no scan of the
        batch has them.

    See Also
    --------
    read_rosbag : Read everything into one batch.
    """
    check_errors(errors)
    batch_size = check_batch_size(batch_size)
    report = yield from _rosbag_batches(path, topic, annotation_topic, batch_size, errors)
    report.warn()


def _match(ann, k, bag_time, by_order, period):
    times, poses = ann[0], ann[1]
    if by_order:
        return poses[k]
    if len(times) == 0:
        return np.empty((0, 2))
    j = int(np.clip(np.searchsorted(times, bag_time), 1, len(times) - 1)) \
        if len(times) > 1 else 0
    if len(times) > 1 and abs(times[j - 1] - bag_time) < abs(times[j] - bag_time):
        j -= 1
    limit = 0.5 * period if period else np.inf
    return poses[j] if abs(times[j] - bag_time) <= limit else np.empty((0, 2))


def read_rosbag(path: str | PathLike[str], topic: str | None = None, *,
                annotation_topic: str | None = "auto", max_scans: int | None = None,
                errors: Literal["raise", "skip"] = "raise") -> LaserScans:
    """Read the LaserScan messages of one topic of a bag into one LaserScans.

    Parameters
    ----------
    path : str or path-like
        A ROS1 ``.bag`` file or a ROS2 bag folder.
    topic : str, default=None
        The sensor_msgs/LaserScan topic (None: the only one).
    annotation_topic : str, "auto" or None, default="auto"
        PoseArray positions to attach (see :func:`iter_rosbag`).
    max_scans : int, default=None
        Stop after this many scans (None: all; 0 gives an empty batch with the
        topic's geometry).
    errors : {"raise", "skip"}, default="raise"
        "raise": an unreadable bag or message raises a ValueError naming the file.
        "skip": returns every well-formed scan readable before the damage (see
        :func:`iter_rosbag`); ``n_skipped`` counts the malformed messages left out,
        ``truncated`` tells whether damage ended the read, and a ``UserWarning``
        names the file, the counts and the damage. A bag without a single readable
        scan raises.

    Returns
    -------
    scans : LaserScans
        With ``n_skipped`` (number of skipped messages) and ``truncated`` (bool);
        ``intensities`` as :func:`iter_rosbag` fills them.

    See Also
    --------
    iter_rosbag : The streaming reader.
    """
    check_errors(errors)
    max_scans = check_max_scans(max_scans)
    size = 1000 if max_scans is None else max(1, min(1000, max_scans))
    return collect(_rosbag_batches(path, topic, annotation_topic, size, errors),
                   max_scans, path, "no readable LaserScan message on the topic")
