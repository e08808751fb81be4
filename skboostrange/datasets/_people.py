"""People in 2D range data: a scan simulator and the leg_tracker bags loader."""

import numbers
from pathlib import Path

import numpy as np
from sklearn.utils import Bunch, check_random_state

from skboostrange.datasets._base import get_data_home
from skboostrange.scans._scan import LaserScans

__all__ = ["make_people_scans", "load_leg_tracker", "LEG_TRACKER_BAGS"]

#: Bag file -> (laser topics, annotated?) of the leg_tracker recordings.
LEG_TRACKER_BAGS = {
    "positive_1": ("positive_1_extracted.bag", ("/training_scan",), True),
    "positive_2": ("positive_2_extracted.bag", ("/training_scan",), True),
    "positive_3": ("positive_3_extracted.bag", ("/training_scan",), True),
    "positive_4": ("positive_4_extracted.bag", ("/training_scan",), True),
    "positive_6": ("positive_6_extracted.bag", ("/training_scan",), True),
    "positive_7": ("positive_7_extracted.bag", ("/training_scan",), True),
    "negative_2": ("negative_2.bag", ("/left_scan", "/right_scan", "/rear_scan"), False),
}


def _ray_segments(origin, dirs, seg_a, seg_b):
    """Distance along unit rays ``dirs`` (B, 2) from ``origin`` to segments a->b (K, 2)."""
    if len(seg_a) == 0:
        return np.full(len(dirs), np.inf)
    e = seg_b - seg_a                              # (K, 2)
    w = seg_a - origin                             # (K, 2)
    dx, dy = dirs[:, 0:1], dirs[:, 1:2]            # (B, 1)
    den = dx * e[None, :, 1] - dy * e[None, :, 0]  # cross(d, e)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (w[None, :, 0] * e[None, :, 1] - w[None, :, 1] * e[None, :, 0]) / den
        u = (w[None, :, 0] * dy - w[None, :, 1] * dx) / den
    hit = (np.abs(den) > 1e-12) & (t > 1e-9) & (u >= 0) & (u <= 1)
    return np.where(hit, t, np.inf).min(axis=1)


def _ray_circles(origin, dirs, centers, radii):
    """Distance along rays to circles; ``centers`` (..., C, 2) broadcast against (B,)."""
    w = centers - origin                                       # (..., C, 2)
    proj = dirs[:, 0, None] * w[..., None, :, 0] + dirs[:, 1, None] * w[..., None, :, 1]
    perp2 = (w[..., None, :, 0] ** 2 + w[..., None, :, 1] ** 2) - proj ** 2
    disc = radii[..., None, :] ** 2 - perp2
    with np.errstate(invalid="ignore"):
        t = proj - np.sqrt(disc)
    return np.where((disc >= 0) & (t > 1e-9), t, np.inf)       # (..., B, C)


def _room(rng, clutter):
    """Walls and clutter of one rectangular room; returns segments, circles, sensor pose."""
    w, h = rng.uniform(4.0, 10.0), rng.uniform(3.0, 7.0)
    corners = np.array([[0, 0], [w, 0], [w, h], [0, h]], dtype=float)
    a = [corners[i] for i in range(4)]
    b = [corners[(i + 1) % 4] for i in range(4)]
    circles, radii = [], []
    sensor = np.array([rng.uniform(0.5, 1.5), rng.uniform(0.3 * h, 0.7 * h)])
    heading = rng.uniform(-0.4, 0.4)
    for _ in range(clutter):
        kind = rng.choice(["box", "chair", "bin", "pole"], p=[0.35, 0.3, 0.2, 0.15])
        # furniture stands along the walls (within 1 m), people walk in between
        side = rng.randint(3)
        if side == 0:
            c = np.array([rng.uniform(2.0, w - 0.3), rng.uniform(0.3, 1.0)])
        elif side == 1:
            c = np.array([rng.uniform(2.0, w - 0.3), rng.uniform(h - 1.0, h - 0.3)])
        else:
            c = np.array([rng.uniform(w - 1.0, w - 0.3), rng.uniform(0.3, h - 0.3)])
        if kind == "box":
            sx, sy = rng.uniform(0.3, 1.2), rng.uniform(0.3, 0.8)
            ang = rng.uniform(0, np.pi)
            rot = np.array([[np.cos(ang), -np.sin(ang)], [np.sin(ang), np.cos(ang)]])
            box = (np.array([[-sx, -sy], [sx, -sy], [sx, sy], [-sx, sy]]) / 2) @ rot.T + c
            a += [box[i] for i in range(4)]
            b += [box[(i + 1) % 4] for i in range(4)]
        elif kind == "chair":  # four thin legs 0.4 m apart: a classic confuser
            for dx, dy in ((0, 0), (0.4, 0), (0, 0.4), (0.4, 0.4)):
                circles.append(c + [dx, dy])
                radii.append(rng.uniform(0.012, 0.03))
        elif kind == "bin":
            circles.append(c)
            radii.append(rng.uniform(0.1, 0.25))
        else:
            circles.append(c)
            radii.append(rng.uniform(0.03, 0.08))
    return (np.array(a), np.array(b), np.array(circles).reshape(-1, 2),
            np.array(radii), (w, h), sensor, heading)


def make_people_scans(n_scans=200, n_beams=768, *, fov=1.5 * np.pi, n_sequences=4,
                      max_people=3, clutter=6, range_max=11.0, noise=0.01, dropout=0.02,
                      scan_period=0.1, leg_radius=(0.045, 0.07), random_state=None):
    """Simulate laser scans of people walking in cluttered rooms, with leg labels.

    Each sequence is one rectangular room (4-10 m by 3-7 m) with a static sensor near
    one end and random clutter along the other walls: boxes, chairs (four thin legs,
    a classic false positive), bins and poles. Up to ``max_people`` people walk
    (0.3-1.4 m/s, bouncing off the walls) or stand; a person is two legs, circles of radius ``leg_radius`` 0.2 m apart,
    swinging along the walking direction. Ranges are ray-cast exactly and then get
    Gaussian noise; beams without a return within ``range_max`` and random dropouts
    are ``inf``.

    Parameters
    ----------
    n_scans : int, default=200
        Total number of scans (split evenly over the sequences).
    n_beams : int, default=768
        Beams per scan.
    fov : float, default=1.5 * pi
        Field of view in radians (the default and 768 beams match a Hokuyo UTM-30LX
        as in the leg_tracker recordings).
    n_sequences : int, default=4
        Number of rooms (``sequence`` ids 0..n_sequences - 1).
    max_people : int, default=3
        Largest number of people per room (each room draws 1..max_people).
    clutter : int, default=6
        Clutter objects per room.
    range_max : float, default=11.0
        Sensor range.
    noise : float, default=0.01
        Standard deviation of the range noise in metres.
    dropout : float, default=0.02
        Probability that a beam is a no-return.
    scan_period : float, default=0.1
        Time between scans in seconds.
    leg_radius : (float, float), default=(0.045, 0.07)
        Range of the leg radii.
    random_state : int, RandomState instance or None, default=None
        Seed.

    Returns
    -------
    scans : LaserScans
        With ``sequence`` (room id), ``timestamps``, ``beam_labels`` (1 where a beam
        hits a leg) and ``annotations`` (per scan, the centroid of the visible points
        of every leg hit by at least 3 beams, as in the leg_tracker annotations).

    See Also
    --------
    load_leg_tracker : The real recordings.
    run_people_experiment : Uses this simulator when the real data is absent.

    Examples
    --------
    >>> from skboostrange.datasets import make_people_scans
    >>> scans = make_people_scans(n_scans=10, n_beams=360, random_state=0)
    >>> scans.ranges.shape, scans.beam_labels.shape
    ((10, 360), (10, 360))
    """
    for name, value, low in (("n_scans", n_scans, 1), ("n_beams", n_beams, 1),
                             ("n_sequences", n_sequences, 1), ("max_people", max_people, 0),
                             ("clutter", clutter, 0)):
        if not isinstance(value, numbers.Integral) or value < low:
            raise ValueError(f"{name} must be an int >= {low}; got {value!r}.")
    if not 0 < fov <= 2 * np.pi:
        raise ValueError(f"fov must be in (0, 2 pi]; got {fov!r}.")
    if n_sequences > n_scans:
        raise ValueError(f"n_sequences={n_sequences} exceeds n_scans={n_scans}.")
    rng = check_random_state(random_state)
    inc = fov / n_beams
    angle_min = -fov / 2
    rel = angle_min + inc * np.arange(n_beams)
    sizes = np.full(n_sequences, n_scans // n_sequences)
    sizes[: n_scans % n_sequences] += 1

    all_r, all_lab, ann_pts, ann_cnt, seq, stamps = [], [], [], [], [], []
    t0 = 0.0
    for q, S in enumerate(sizes):
        a, b, circ, crad, (w, h), sensor, heading = _room(rng, clutter)
        dirs = np.column_stack([np.cos(rel + heading), np.sin(rel + heading)])
        static = _ray_segments(sensor, dirs, a, b)
        if len(circ):
            static = np.minimum(static, _ray_circles(sensor, dirs, circ, crad).min(axis=1))
        P = rng.randint(1 if max_people else 0, max_people + 1)
        t = np.arange(S) * scan_period
        legs_c = np.zeros((S, 2 * P, 2))
        legs_r = np.repeat(rng.uniform(*leg_radius, size=P), 2)
        for p in range(P):
            pos = np.array([rng.uniform(1.5, w - 0.5), rng.uniform(0.5, h - 0.5)])
            speed = 0.0 if rng.rand() < 0.25 else rng.uniform(0.3, 1.4)
            ang = rng.uniform(-np.pi, np.pi)
            vel = speed * np.array([np.cos(ang), np.sin(ang)])
            # straight walk with reflections at the room walls (triangle wave)
            lo, hi = np.array([0.6, 0.4]), np.array([w - 0.4, h - 0.4])
            span = hi - lo
            raw = (np.clip(pos, lo, hi) - lo)[None, :] + t[:, None] * vel[None, :]
            m = np.mod(raw, 2 * span)
            body = lo + np.where(m > span, 2 * span - m, m)
            step_dir = np.gradient(body, axis=0) if S > 1 else np.zeros_like(body)
            norm = np.linalg.norm(step_dir, axis=1, keepdims=True)
            fwd = np.where(norm > 1e-9, step_dir / np.maximum(norm, 1e-12),
                           [np.cos(ang), np.sin(ang)])
            side = np.column_stack([-fwd[:, 1], fwd[:, 0]])
            phase = 2 * np.pi * 0.9 * t * (speed > 0) + rng.uniform(0, 2 * np.pi)
            swing = (0.15 * min(speed, 1.0) * np.sin(phase))[:, None]
            legs_c[:, 2 * p] = body + 0.1 * side + swing * fwd
            legs_c[:, 2 * p + 1] = body - 0.1 * side - swing * fwd
        r = np.broadcast_to(static, (S, n_beams)).copy()
        lab = np.zeros((S, n_beams), dtype=np.int64)
        if P:
            tl = _ray_circles(sensor, dirs, legs_c, legs_r)         # (S, B, 2P)
            nearest = tl.argmin(axis=2)
            tleg = np.take_along_axis(tl, nearest[..., None], axis=2)[..., 0]
            on_leg = tleg < r
            r = np.where(on_leg, tleg, r)
            lab[on_leg] = 1
            which = np.where(on_leg, nearest, -1)
        r = r + noise * rng.randn(S, n_beams)
        r[(r > range_max) | (rng.rand(S, n_beams) < dropout)] = np.inf
        if P:
            # annotation: centroid of each leg's visible points (>= 3 beams)
            hit = np.isfinite(r) & (which >= 0)
            sidx, bidx = np.nonzero(hit)
            key = sidx * (2 * P) + which[sidx, bidx]
            xs = r[sidx, bidx] * np.cos(rel[bidx])
            ys = r[sidx, bidx] * np.sin(rel[bidx])
            cnt = np.bincount(key, minlength=S * 2 * P)
            sx = np.bincount(key, xs, minlength=S * 2 * P)
            sy = np.bincount(key, ys, minlength=S * 2 * P)
            good = cnt >= 3
            cx = np.where(good, sx / np.maximum(cnt, 1), np.nan).reshape(S, 2 * P)
            cy = np.where(good, sy / np.maximum(cnt, 1), np.nan).reshape(S, 2 * P)
            ok = good.reshape(S, 2 * P)
            ann_pts.append(np.column_stack([cx[ok], cy[ok]]))
            ann_cnt.append(ok.sum(axis=1))
            lab[~np.isfinite(r)] = 0
        else:
            ann_cnt.append(np.zeros(S, dtype=np.int64))
        all_r.append(r)
        all_lab.append(lab)
        seq.append(np.full(S, q))
        stamps.append(t0 + t)
        t0 += S * scan_period + 10.0
    counts = np.concatenate(ann_cnt)
    pts = np.concatenate(ann_pts) if ann_pts else np.empty((0, 2))
    return LaserScans(np.concatenate(all_r), angle_min=angle_min, angle_increment=inc,
                      range_min=0.0, range_max=range_max,
                      timestamps=np.concatenate(stamps), frame_id="laser",
                      sequence=np.concatenate(seq),
                      annotations=(pts, np.concatenate([[0], np.cumsum(counts)])),
                      beam_labels=np.concatenate(all_lab))


def load_leg_tracker(data_home=None, *, bags=None, max_scans=None, errors="raise"):
    """Load the leg_tracker bags: laser scans with leg annotations.

    The recordings of the open-source ``leg_tracker`` ROS package (A. Leigh, BSD-3;
    Leigh et al., "Person tracking and following with 2D laser scanners", ICRA 2015):
    six ``positive_*_extracted.bag`` files whose ``/leg_cluster_positions`` PoseArray
    holds the centroid of every leg cluster of each ``/training_scan`` scan (only
    segments near these positions are reliable labels), and ``negative_2.bag`` with
    three lasers in empty rooms (every segment a negative). Needs the ``rosbags``
    package.

    Parameters
    ----------
    data_home : str or path-like, default=None
        The recorded-data folder (see :func:`get_data_home`); the bags are read from
        ``people/leg_tracker`` below it.
    bags : list of str, default=None
        Subset of ``LEG_TRACKER_BAGS`` keys (e.g. ``["positive_1", "negative_2"]``).
    max_scans : int, default=None
        Read at most this many scans per topic (for quick runs).
    errors : {"raise", "skip"}, default="raise"
        Handling of unreadable messages.

    Returns
    -------
    data : Bunch
        ``scans`` (list of LaserScans, one per bag topic), ``names`` (``"bag"`` or
        ``"bag:topic"``), ``bag`` (bag key per entry), ``positive`` (bool per entry:
        annotated bag), ``path`` (folder read).

    Examples
    --------
    >>> from skboostrange.datasets import load_leg_tracker
    >>> data = load_leg_tracker(bags=["positive_2"], max_scans=5)  # doctest: +SKIP
    """
    home = get_data_home(data_home, required=True)
    folder = Path(home) / "people" / "leg_tracker"
    if not folder.is_dir():
        raise FileNotFoundError(f"no people/leg_tracker folder under {str(home)!r}.")
    keys = list(LEG_TRACKER_BAGS) if bags is None else list(bags)
    unknown = [k for k in keys if k not in LEG_TRACKER_BAGS]
    if unknown:
        raise ValueError(
            f"bags contains unknown names {unknown}; known: {list(LEG_TRACKER_BAGS)}.")
    from skboostrange.scans._io_rosbag import read_rosbag

    out = Bunch(scans=[], names=[], bag=[], positive=[], path=folder)
    for key in keys:
        fname, topics, annotated = LEG_TRACKER_BAGS[key]
        for topic in topics:
            scans = read_rosbag(folder / fname, topic,
                                annotation_topic="auto" if annotated else None,
                                max_scans=max_scans, errors=errors)
            out.scans.append(scans)
            out.names.append(key if len(topics) == 1 else f"{key}:{topic}")
            out.bag.append(key)
            out.positive.append(annotated)
    out.positive = np.array(out.positive)
    return out
