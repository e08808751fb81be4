"""Read sensor_msgs/LaserScan topics (and PoseArray annotations) from ROS1/ROS2 bags."""

import math
from pathlib import Path

import numpy as np

from skboostrange.scans._scan import LaserScans

__all__ = ["iter_rosbag", "read_rosbag", "rosbag_topics"]

_SCAN = "sensor_msgs/msg/LaserScan"
_fast_decode = True  # decode LaserScan bytes with numpy; the tests compare with rosbags
_POSES = "geometry_msgs/msg/PoseArray"


def _any_reader():
    try:
        from rosbags.highlevel import AnyReader
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError(
            "Reading ROS bags needs the optional package 'rosbags': install it with "
            "`pip install skboostrange[ros]` (or `pip install rosbags`)."
        ) from exc
    return AnyReader


def _open(path):
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"bag {str(path)!r} does not exist.")
    return _any_reader()([path])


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
    """
    with _open(path) as reader:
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
                f"choose one with {what}=.")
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
    _check_tail(buf, o + 32 + 4 * n, exact=True)
    return f, ranges, frame, sec + 1e-9 * nsec


def _check_tail(buf, o, exact):
    """The intensities array must end the message (CDR may pad to 4 bytes)."""
    m = int(np.frombuffer(buf, "<u4", 1, o)[0])
    extra = len(buf) - (o + 4 + 4 * m)
    if extra < 0 or (extra != 0 if exact else extra > 3):
        raise ValueError("LaserScan byte length does not match its arrays")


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
    _check_tail(buf, o + 32 + 4 * n, exact=False)
    return f, ranges, frame, sec + 1e-9 * nsec


def _decode_scan(reader, raw, msgtype, bag_ns, fast):
    """(n, angle_min, increment, range_min, range_max, frame, ranges, stamp)."""
    if fast:
        try:
            f, ranges, frame, stamp = (_decode_scan_cdr if reader.is2
                                       else _decode_scan_ros1)(raw)
            return (len(ranges), float(f[0]), float(f[2]), float(f[5]), float(f[6]),
                    frame, ranges, stamp if stamp > 0 else bag_ns * 1e-9)
        except (ValueError, IndexError, TypeError):
            pass  # anything unusual goes through the full deserializer
    msg = reader.deserialize(raw, msgtype)
    return (len(msg.ranges), float(msg.angle_min), float(msg.angle_increment),
            float(msg.range_min), float(msg.range_max), msg.header.frame_id,
            np.asarray(msg.ranges, dtype=np.float64), _stamp(msg, bag_ns))


def _stamp(msg, bag_ns):
    st = msg.header.stamp
    t = st.sec + 1e-9 * st.nanosec
    return t if t > 0 else bag_ns * 1e-9


def _read_annotations(reader, path, conns, errors):
    times, poses, skipped = [], [], 0
    for i, (c, ts, raw) in enumerate(reader.messages(connections=conns)):
        try:
            msg = reader.deserialize(raw, c.msgtype)
            pts = np.array([[p.position.x, p.position.y] for p in msg.poses],
                           dtype=np.float64).reshape(-1, 2)
        except Exception as exc:
            if errors == "raise":
                raise ValueError(
                    f"{path}: {c.topic} message {i} could not be read: {exc}") from exc
            skipped += 1
            continue
        times.append(ts)
        poses.append(pts)
    return np.array(times, dtype=np.int64), poses, skipped


def iter_rosbag(path, topic=None, *, annotation_topic="auto", batch_size=1000,
                errors="raise"):
    """Stream the LaserScan messages of one topic of a bag as LaserScans batches.

    Works for ROS1 bags and ROS2 bags (sqlite3 or mcap) through the optional
    ``rosbags`` package, without a ROS installation. Only ``batch_size`` scans are in
    memory at a time.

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
        What to do with a message that cannot be decoded or does not match the
        topic's beam geometry: raise an error naming the file, topic and message
        number, or skip it (the batch's ``n_skipped`` attribute counts them).

    Yields
    ------
    scans : LaserScans
        Consecutive batches (one ``sequence`` id per bag topic: 0).

    See Also
    --------
    read_rosbag : Read everything into one batch.
    """
    if errors not in ("raise", "skip"):
        raise ValueError(f"errors must be 'raise' or 'skip'; got {errors!r}.")
    if not isinstance(batch_size, int) or batch_size < 1:
        raise ValueError(f"batch_size must be a positive int; got {batch_size!r}.")
    with _open(path) as reader:
        topic, conns = _pick(reader, path, topic, _SCAN, "topic")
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
        n_scan_msgs = sum(c.msgcount for c in conns)
        by_order = ann is not None and len(ann[1]) == n_scan_msgs

        geom = None
        rows, stamps, bag_times, skipped = [], [], [], 0
        if ann is not None:
            skipped += ann[2]

        def flush():
            nonlocal rows, stamps, bag_times, skipped
            ranges = np.array(rows, dtype=np.float64).reshape(len(rows), geom[0])
            annotations = None
            if ann is not None:
                annotations = [_match(ann, k, bt, by_order, period)
                               for k, bt in bag_times]
            batch = LaserScans(ranges, angle_min=geom[1], angle_increment=geom[2],
                               range_min=geom[3], range_max=geom[4],
                               timestamps=np.array(stamps), frame_id=geom[5],
                               sequence=np.zeros(len(rows), dtype=np.int64),
                               annotations=annotations)
            batch.n_skipped = skipped
            rows, stamps, bag_times, skipped = [], [], [], 0
            return batch

        period = None
        if ann is not None and not by_order and len(ann[0]) > 1:
            period = float(np.median(np.diff(ann[0])))
        for i, (c, ts, raw) in enumerate(reader.messages(connections=conns)):
            try:
                n, amin, inc, rmin, rmax, frame, row, stamp = _decode_scan(
                    reader, raw, c.msgtype, ts, _fast_decode)
                g = (n, amin, inc, rmin, rmax, frame)
                if geom is None:
                    geom = g
                elif g[:3] != geom[:3] and (
                        g[0] != geom[0] or not math.isclose(g[1], geom[1], abs_tol=1e-8)
                        or not math.isclose(g[2], geom[2], rel_tol=1e-6)):
                    raise ValueError(
                        f"beam geometry ({g[0]} beams, angle_min {g[1]:.6g}, increment "
                        f"{g[2]:.6g}) differs from the topic's first scan ({geom[0]}, "
                        f"{geom[1]:.6g}, {geom[2]:.6g})")
            except Exception as exc:
                if errors == "raise":
                    raise ValueError(
                        f"{path}: {topic} message {i} could not be read: {exc}") from exc
                skipped += 1
                continue
            rows.append(row)
            stamps.append(stamp)
            bag_times.append((i, ts))
            if len(rows) == batch_size:
                yield flush()
        if rows:
            yield flush()


def _match(ann, k, bag_time, by_order, period):
    times, poses, _ = ann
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


def read_rosbag(path, topic=None, *, annotation_topic="auto", max_scans=None,
                errors="raise"):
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
        Stop after this many scans.
    errors : {"raise", "skip"}, default="raise"
        Handling of unreadable messages (see :func:`iter_rosbag`).

    Returns
    -------
    scans : LaserScans
        With ``n_skipped`` (number of skipped messages).

    See Also
    --------
    iter_rosbag : The streaming reader.
    """
    batches, total = [], 0
    skipped = 0
    size = 1000 if max_scans is None else max(1, min(1000, int(max_scans)))
    for batch in iter_rosbag(path, topic, annotation_topic=annotation_topic,
                             batch_size=size, errors=errors):
        skipped += batch.n_skipped
        if max_scans is not None and total + batch.n_scans > max_scans:
            batch = batch[: max_scans - total]
        batches.append(batch)
        total += batch.n_scans
        if max_scans is not None and total >= max_scans:
            break
    if not batches:
        raise ValueError(f"{path}: no readable LaserScan message on the topic.")
    out = LaserScans.concatenate(batches) if len(batches) > 1 else batches[0]
    out.n_skipped = skipped
    return out
