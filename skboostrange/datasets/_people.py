"""People in 2D range data: a scan simulator and the leg_tracker bags loader."""

import numbers
from pathlib import Path

import numpy as np
from sklearn.utils import Bunch, check_random_state

from skboostrange.datasets._base import get_data_home
from skboostrange.scans._scan import LaserScans

__all__ = ["make_people_scans", "load_leg_tracker", "LEG_TRACKER_BAGS", "PEOPLE_SENSORS"]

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


def _make_people_scans_plain(n_scans, n_beams, fov, n_sequences, max_people, clutter,
                             range_max, noise, dropout, scan_period, leg_radius,
                             random_state):
    """The original simulator (static sensor, fixed sensor model); see make_people_scans."""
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


# the sensor models, one row a sensor: geometry, then nuisance
_GEOMETRY_KEYS = ("fov", "n_beams", "range_max", "scan_period")
_NUISANCE_KEYS = ("noise", "noise_rel", "mixed_pixels", "edge_dropout", "dropout",
                  "far_dropout", "leg_radius")
_SENSOR_KEYS = _GEOMETRY_KEYS + _NUISANCE_KEYS
_GEOMETRY = {
    "leg_tracker":    (270.0, 768, 11.0, 0.133),
    "hokuyo_utm30":   (270.0, 1080, 30.0, 0.025),
    "hokuyo_urg04":   (240.0, 682, 5.6, 0.1),
    "hokuyo_86deg":   (86.1, 245, 20.0, 0.025),
    "sick_270_05deg": (270.0, 541, 20.0, 0.02),
    "sick_180_1deg":  (180.0, 181, 30.0, 0.0133),
    "lidar360_05deg": (360.0, 720, 12.0, 0.1),
    "lidar360_1deg":  (360.0, 360, 8.0, 0.2),
}
_NUISANCE = {
    "leg_tracker":    (0.01, 0.0, 0.3, 0.2, 0.02, 0.1, (0.045, 0.07)),
    "hokuyo_utm30":   (0.01, 0.001, 0.4, 0.3, 0.02, 0.2, (0.045, 0.075)),
    "hokuyo_urg04":   (0.015, 0.01, 0.4, 0.3, 0.05, 0.3, (0.04, 0.065)),
    "hokuyo_86deg":   (0.012, 0.002, 0.4, 0.3, 0.03, 0.3, (0.05, 0.085)),
    "sick_270_05deg": (0.012, 0.0, 0.2, 0.1, 0.01, 0.1, (0.05, 0.09)),
    "sick_180_1deg":  (0.015, 0.0, 0.2, 0.1, 0.01, 0.1, (0.05, 0.09)),
    "lidar360_05deg": (0.02, 0.005, 0.3, 0.4, 0.15, 0.5, (0.04, 0.09)),
    "lidar360_1deg":  (0.02, 0.01, 0.3, 0.4, 0.1, 0.5, (0.04, 0.09)),
}
#: Sensor models of :func:`make_people_scans` (``sensor=NAME``). Geometry: field of
#: view in degrees, beams, ``range_max`` (m), scan period (s); nuisance: range noise
#: ``noise`` + ``noise_rel`` * range (m), probability of a mixed pixel / a dropped
#: return at an object's edge, random and far-range missing returns, and the mounting
#: height as the range of leg cross-section radii (m) it sees.
PEOPLE_SENSORS = {name: dict(zip(_SENSOR_KEYS, _GEOMETRY[name] + _NUISANCE[name]))
                  for name in _GEOMETRY}


def _random_geometry(rng):
    """A sensor geometry drawn over the ranges of 2D lidars in use."""
    fov = float(rng.choice([rng.uniform(86.0, 360.0), 180.0, 240.0, 270.0, 360.0]))
    res = rng.uniform(0.25, 1.0)
    n_beams = max(int(round(fov / res)), 16)
    return dict(fov=fov, n_beams=n_beams, range_max=float(rng.uniform(5.6, 30.0)),
                scan_period=float(rng.uniform(0.0125, 0.2)))


def _draw_nuisance(rng, base, randomize):
    """Per-sequence sensor nuisance, mounting, clothing and robot motion."""
    p = dict(base)
    if randomize:
        p["noise"] = base["noise"] * rng.uniform(0.3, 2.5)
        p["noise_rel"] = rng.uniform(0.0, 0.01)
        p["mixed_pixels"] = rng.uniform(0.0, 0.5)
        p["edge_dropout"] = rng.uniform(0.0, 0.4)
        p["dropout"] = rng.uniform(0.0, 0.25)
        p["far_dropout"] = rng.uniform(0.0, 0.7)
        lo = rng.uniform(0.04, 0.075)           # ankle to knee height
        p["leg_radius"] = (lo, min(lo + rng.uniform(0.005, 0.02), 0.09))
        p["trousers"] = rng.uniform(0.0, 0.025)  # loose trousers widen the section
        p["skirt"] = rng.uniform(0.0, 0.15)
        p["bag"] = rng.uniform(0.0, 0.2)
        p["dark"] = rng.uniform(0.0, 0.4)
        p["robot_speed"] = 0.0 if rng.rand() < 0.4 else rng.uniform(0.1, 1.2)
        p["standing"] = rng.uniform(0.0, 0.6)
    else:
        p.update(trousers=0.0, skirt=0.05, bag=0.1, dark=0.1, robot_speed=0.0,
                 standing=0.25)
    return p


def _scene(rng, n_clutter, corridor):
    """Walls with doors and corners, and clutter; returns primitives and the free box."""
    if corridor:
        w, h = rng.uniform(10.0, 25.0), rng.uniform(1.8, 3.2)
    else:
        w, h = rng.uniform(4.0, 14.0), rng.uniform(3.0, 10.0)
    segs = []

    def wall(p, q, doors):
        p, q = np.asarray(p, float), np.asarray(q, float)
        length = np.linalg.norm(q - p)
        u = (q - p) / length
        out = np.array([-u[1], u[0]])
        cuts = []
        for _ in range(doors):
            width = rng.uniform(0.8, 1.2)
            if length > width + 1.0:
                s0 = rng.uniform(0.3, length - width - 0.3)
                cuts.append((s0, s0 + width))
        cuts.sort()
        s = 0.0
        for a0, a1 in cuts:
            if a0 > s:
                segs.append((p + s * u, p + a0 * u))
                # the room behind the door, its door posts and far wall
                depth = rng.uniform(0.8, 4.0)
                segs.append((p + a0 * u, p + a0 * u - 0.1 * out))
                segs.append((p + a1 * u, p + a1 * u - 0.1 * out))
                segs.append((p + (a0 - 0.5) * u - depth * out,
                             p + (a1 + 0.5) * u - depth * out))
                s = a1
        if s < length:
            segs.append((p + s * u, q))

    c = [(0, 0), (w, 0), (w, h), (0, h)]
    for i in range(4):
        wall(c[i], c[(i + 1) % 4], rng.binomial(2, 0.35))
    if not corridor and rng.rand() < 0.5:  # an inner corner (a partition wall)
        x0 = rng.uniform(0.4 * w, 0.8 * w)
        y1 = rng.uniform(0.3 * h, 0.6 * h)
        segs.append((np.array([x0, h]), np.array([x0, h - y1])))
        segs.append((np.array([x0, h - y1]), np.array([w, h - y1])))
    circles, radii = [], []
    kinds = ["box", "chair", "table", "bin", "pole", "plant", "column"]
    for _ in range(n_clutter):
        kind = rng.choice(kinds, p=[0.3, 0.12, 0.08, 0.15, 0.08, 0.12, 0.15])
        cc = np.array([rng.uniform(0.4, w - 0.4), rng.uniform(0.3, h - 0.3)])
        if rng.rand() < 0.7:  # most furniture stands within 1.2 m of a wall
            k = rng.randint(4)
            cc[k % 2] = (rng.uniform(0.3, 1.2) if k < 2 else
                         (w, h)[k % 2] - rng.uniform(0.3, 1.2))
        if kind == "box":
            sx, sy = rng.uniform(0.2, 1.2), rng.uniform(0.2, 0.8)
            ang = rng.uniform(0, np.pi)
            rot = np.array([[np.cos(ang), -np.sin(ang)], [np.sin(ang), np.cos(ang)]])
            box = (np.array([[-sx, -sy], [sx, -sy], [sx, sy], [-sx, sy]]) / 2) @ rot.T + cc
            segs += [(box[i], box[(i + 1) % 4]) for i in range(4)]
        elif kind in ("chair", "table"):
            side = rng.uniform(0.35, 0.5) if kind == "chair" else rng.uniform(0.6, 1.4)
            r0 = rng.uniform(0.01, 0.025) if kind == "chair" else rng.uniform(0.015, 0.045)
            ang = rng.uniform(0, np.pi)
            rot = np.array([[np.cos(ang), -np.sin(ang)], [np.sin(ang), np.cos(ang)]])
            for d in ((0, 0), (1, 0), (0, 1), (1, 1)):
                circles.append(cc + rot @ (side * np.array(d, float)))
                radii.append(r0)
        elif kind == "bin":
            circles.append(cc)
            radii.append(rng.uniform(0.1, 0.25))
        elif kind == "pole":
            circles.append(cc)
            radii.append(rng.uniform(0.02, 0.1))
        elif kind == "column":
            circles.append(cc)
            radii.append(rng.uniform(0.12, 0.4))
        else:  # a plant: a pot, or a few stems
            if rng.rand() < 0.5:
                circles.append(cc)
                radii.append(rng.uniform(0.1, 0.2))
            else:
                k = rng.randint(3, 9)
                circles += list(cc + rng.uniform(-0.2, 0.2, size=(k, 2)))
                radii += list(rng.uniform(0.005, 0.025, size=k))
    a = np.array([s[0] for s in segs], float)
    b = np.array([s[1] for s in segs], float)
    return a, b, np.array(circles, float).reshape(-1, 2), np.array(radii, float), (w, h)


def _triangle(lo, hi, start, vel, t):
    """Straight motion reflected at the box [lo, hi] (a triangle wave)."""
    span = np.maximum(hi - lo, 1e-6)
    raw = (np.clip(start, lo, hi) - lo)[None, :] + t[:, None] * vel[None, :]
    m = np.mod(raw, 2 * span)
    return lo + np.where(m > span, 2 * span - m, m)


def _cast(origins, dirs, a, b, centers, radii):
    """Range and primitive index of the nearest hit; ``centers`` (C, K, 2) per scan."""
    C, B = dirs.shape[:2]
    ts = []
    if len(a):
        e = b - a
        w = a[None, :, :] - origins[:, None, :]                       # (C, K, 2)
        dx, dy = dirs[..., 0:1], dirs[..., 1:2]                         # (C, B, 1)
        den = dx * e[None, None, :, 1] - dy * e[None, None, :, 0]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (w[:, None, :, 0] * e[None, None, :, 1]
                 - w[:, None, :, 1] * e[None, None, :, 0]) / den
            u = (w[:, None, :, 0] * dy - w[:, None, :, 1] * dx) / den
        ok = (np.abs(den) > 1e-12) & (t > 1e-9) & (u >= 0) & (u <= 1)
        ts.append(np.where(ok, t, np.inf))
    if centers.shape[1]:
        w = centers - origins[:, None, :]                              # (C, K, 2)
        proj = np.einsum("cbd,ckd->cbk", dirs, w)
        perp2 = (w ** 2).sum(-1)[:, None, :] - proj ** 2
        disc = radii[:, None, :] ** 2 - perp2
        with np.errstate(invalid="ignore"):
            t = proj - np.sqrt(disc)
        ts.append(np.where((disc >= 0) & (t > 1e-9), t, np.inf))
    if not ts:
        return np.full((C, B), np.inf), np.full((C, B), -1)
    t = np.concatenate(ts, axis=2)
    idx = t.argmin(axis=2)
    r = np.take_along_axis(t, idx[..., None], axis=2)[..., 0]
    return r, np.where(np.isfinite(r), idx, -1)


def _simulate_sequence(rng, p, S, rel, max_people, n_clutter):
    """Ranges, beam labels and leg ids of one sequence (one scene, one sensor model)."""
    B = len(rel)
    a, b, circ, crad, (w, h) = _scene(rng, n_clutter, corridor=rng.rand() < 0.2)
    t = np.arange(S) * p["scan_period"]
    # the robot: still, or driving through the free space with a slow yaw wobble
    start = np.array([rng.uniform(0.5, 1.5), rng.uniform(0.3 * h, 0.7 * h)])
    if p["robot_speed"] > 0:
        ang = rng.uniform(-0.5, 0.5)
        vel = p["robot_speed"] * np.array([np.cos(ang), np.sin(ang)])
        origin = _triangle(np.array([0.4, 0.4]), np.array([w - 0.4, h - 0.4]), start,
                           vel, t)
        heading = (np.arctan2(vel[1], vel[0]) + 0.2 * np.sin(2 * np.pi * t / 7.0)
                   + rng.uniform(-0.3, 0.3))
    else:
        origin = np.broadcast_to(start, (S, 2)).copy()
        heading = np.full(S, rng.uniform(-np.pi, np.pi) if p["fov"] >= 359 else
                          rng.uniform(-0.4, 0.4))
    # people: two legs (or one skirt section) each, maybe a carried bag
    P = rng.randint(1 if max_people else 0, max_people + 1)
    dyn_c, dyn_r, dyn_lab, dyn_leg = [], [], [], []
    leg_id = 0
    for _ in range(P):
        pos = np.array([rng.uniform(1.0, w - 0.4), rng.uniform(0.4, h - 0.4)])
        speed = 0.0 if rng.rand() < p["standing"] else rng.uniform(0.3, 1.6)
        ang = rng.uniform(-np.pi, np.pi)
        vel = speed * np.array([np.cos(ang), np.sin(ang)])
        body = _triangle(np.array([0.4, 0.3]), np.array([w - 0.3, h - 0.3]), pos, vel, t)
        step = np.gradient(body, axis=0) if S > 1 else np.zeros_like(body)
        norm = np.linalg.norm(step, axis=1, keepdims=True)
        face = rng.uniform(-np.pi, np.pi)
        fwd = np.where(norm > 1e-9, step / np.maximum(norm, 1e-12),
                       [np.cos(face), np.sin(face)])
        side = np.column_stack([-fwd[:, 1], fwd[:, 0]])
        if rng.rand() < p["skirt"]:
            dyn_c.append(body)
            dyn_r.append(np.full(S, rng.uniform(0.15, 0.3)))
            dyn_lab.append(1)
            dyn_leg.append(leg_id)
            leg_id += 1
            half = 0.25
        else:
            rad = rng.uniform(*p["leg_radius"]) + rng.uniform(0, p["trousers"])
            rad = min(rad, 0.09)
            half = rng.uniform(0.06, 0.14)   # half the stance width: legs may merge
            phase = 2 * np.pi * rng.uniform(0.7, 1.1) * t + rng.uniform(0, 2 * np.pi)
            swing = (rng.uniform(0.1, 0.2) * min(speed, 1.2) * np.sin(phase))[:, None]
            for sgn in (1, -1):
                dyn_c.append(body + sgn * half * side + sgn * swing * fwd)
                dyn_r.append(np.full(S, rad * rng.uniform(0.9, 1.1)))
                dyn_lab.append(1)
                dyn_leg.append(leg_id)
                leg_id += 1
        if rng.rand() < p["bag"]:  # a carried bag beside the legs, not a person
            gap = half + rng.uniform(0.15, 0.3)
            dyn_c.append(body + gap * side * rng.choice([-1, 1]))
            dyn_r.append(np.full(S, rng.uniform(0.06, 0.15)))
            dyn_lab.append(0)
            dyn_leg.append(-1)
    n_seg, n_circ = len(a), len(circ)
    K = n_seg + n_circ + len(dyn_c)
    label = np.zeros(K, dtype=np.int64)
    legs = np.full(K, -1)
    if dyn_c:
        label[n_seg + n_circ:] = dyn_lab
        legs[n_seg + n_circ:] = dyn_leg
    dark = rng.rand(K) < p["dark"]
    centers = np.concatenate([np.broadcast_to(circ, (S, n_circ, 2))]
                             + [c[:, None, :] for c in dyn_c], axis=1)
    radii = np.concatenate([np.broadcast_to(crad, (S, n_circ))]
                           + [r[:, None] for r in dyn_r], axis=1)
    R = np.empty((S, B))
    hit = np.empty((S, B), dtype=np.int64)
    chunk = max(1, 200000 // max(B * K, 1))
    for s0 in range(0, S, chunk):
        sl = slice(s0, min(S, s0 + chunk))
        ang = heading[sl, None] + rel[None, :]
        dirs = np.stack([np.cos(ang), np.sin(ang)], axis=-1)
        R[sl], hit[sl] = _cast(origin[sl], dirs, a, b, centers[sl], radii[sl])
    lab = np.where(hit >= 0, label[np.maximum(hit, 0)], 0)
    leg = np.where(hit >= 0, legs[np.maximum(hit, 0)], -1)
    # mixed pixels and dropped returns at depth edges (the near side's edge beam)
    fin = np.isfinite(R)
    Rf = np.where(fin, R, 1e3)
    d = Rf[:, 1:] - Rf[:, :-1]
    edge = np.abs(d) > 0.1
    near_is_right = d > 0            # beam i nearer than beam i+1
    si, bi = np.nonzero(edge)
    nb = np.where(near_is_right[si, bi], bi, bi + 1)
    fb = np.where(near_is_right[si, bi], bi + 1, bi)
    u = rng.rand(len(si))
    mixed = (u < p["mixed_pixels"]) & fin[si, fb]
    drop = (~mixed) & (u < p["mixed_pixels"] + p["edge_dropout"])
    rn, rf = R[si, nb], R[si, fb]
    R[si[mixed], nb[mixed]] = rn[mixed] + rng.rand(mixed.sum()) * (rf - rn)[mixed]
    lab[si[mixed], nb[mixed]] = 0
    leg[si[mixed], nb[mixed]] = -1
    R[si[drop], nb[drop]] = np.inf
    # range noise, then missing returns: random, far, and dark surfaces
    R = R + (p["noise"] + p["noise_rel"] * np.where(np.isfinite(R), R, 0)) * rng.randn(S, B)
    rm = p["range_max"]
    frac = np.where(np.isfinite(R), np.clip(R / rm, 0, 1), 1.0)
    miss = rng.rand(S, B) < p["dropout"] + p["far_dropout"] * frac ** 2
    on_dark = (hit >= 0) & dark[np.maximum(hit, 0)]
    miss |= on_dark & (rng.rand(S, B) < 0.3 + 0.7 * (frac > rng.uniform(0.1, 0.5)))
    R[miss | (R > rm) | (R <= 0)] = np.inf
    valid = np.isfinite(R)
    lab[~valid] = 0
    leg[~valid] = -1
    return R, lab, leg, P


def make_people_scans(n_scans=200, n_beams=None, *, fov=None, n_sequences=4,
                      max_people=3, clutter=6, range_max=None, noise=None, dropout=None,
                      scan_period=None, leg_radius=None, sensor=None, randomize=False,
                      return_info=False, random_state=None):
    """Simulate laser scans of people walking in cluttered rooms, with leg labels.

    Without ``sensor`` and ``randomize`` (the defaults) this is the original simple
    simulator: each sequence is one rectangular room (4-10 m by 3-7 m) with a static
    sensor near one end and random clutter along the other walls (boxes, chairs with
    four thin legs, bins and poles); up to ``max_people`` people walk (0.3-1.4 m/s,
    bouncing off the walls) or stand, each two legs (circles of radius ``leg_radius``
    0.2 m apart) swinging along the walking direction; ranges are ray-cast exactly
    and get Gaussian noise; beams without a return within ``range_max`` and random
    dropouts are ``inf``. The defaults are a 768-beam, 270-degree, 11 m sensor.

    With ``sensor`` (a name of ``PEOPLE_SENSORS`` or ``"random"``) or
    ``randomize=True`` the richer simulator is used, meant for training detectors that
    must work on other lidars:

    - *sensor model*: field of view, beams, ``range_max`` and scan period from the
      preset (``"random"`` draws them once per call: 86-360 degrees, 0.25-1 degree
      beams, 5.6-30 m, 12.5-200 ms); range noise ``noise + noise_rel * range``;
      at every depth edge the nearer object's edge beam becomes, with the model's
      probabilities, a *mixed pixel* (a range between the two surfaces, as Hokuyo and
      SICK scanners give) or a no-return; random, far-range (quadratic in
      ``range / range_max``) and dark-surface missing returns.
    - *mounting height and clothing*: leg cross-sections 4-9 cm in radius (ankle to
      knee), loose trousers, skirts (one 15-30 cm section for a person), stance
      widths that merge two legs into one segment, carried bags (negatives).
    - *scenes*: rooms (4-14 m by 3-10 m) or corridors with doors (and the room behind),
      inner corners, boxes, chairs and tables (thin legs), bins, poles, columns, potted
      plants and thin stems (most within 1.2 m of a wall, some anywhere); several
      people walking (0.3-1.6 m/s) or standing, occluding each other and the
      background; the robot still or driving (0.1-1.2 m/s) through the room.

    ``randomize=True`` draws every nuisance (noise, mixed pixels, dropouts, dark
    surfaces, leg radii, clothing, bags, robot motion, the share of people standing)
    per sequence over wide ranges; with ``randomize=False`` and a ``sensor`` they keep
    the preset's nominal values (scenes and people are random in both cases). The beam
    geometry is one per call, since one ``LaserScans`` holds one geometry: to cover
    several sensors, call once per preset (or with ``sensor="random"``).

    Parameters
    ----------
    n_scans : int, default=200
        Total number of scans (split evenly over the sequences).
    n_beams : int, default=None
        Beams per scan; None: the sensor's (768 without a sensor).
    fov : float, default=None
        Field of view in radians; None: the sensor's (1.5 pi without a sensor, which
        with 768 beams matches the leg_tracker recordings).
    n_sequences : int, default=4
        Number of scenes (``sequence`` ids 0..n_sequences - 1).
    max_people : int, default=3
        Largest number of people per scene (each draws 1..max_people).
    clutter : int, default=6
        Clutter objects per scene (the rich simulator draws ``clutter // 2`` to
        ``clutter`` of them when ``randomize``).
    range_max : float, default=None
        Sensor range; None: the sensor's (11 m without a sensor).
    noise : float, default=None
        Standard deviation of the range noise in metres; None: the sensor's (0.01).
    dropout : float, default=None
        Probability that a beam is a no-return; None: the sensor's (0.02).
    scan_period : float, default=None
        Time between scans in seconds; None: the sensor's (0.1 s without a sensor).
    leg_radius : (float, float), default=None
        Range of the leg radii; None: the sensor's ((0.045, 0.07) without a sensor).
    sensor : str, default=None
        A sensor model: a key of ``PEOPLE_SENSORS`` or ``"random"``.
    randomize : bool, default=False
        Draw the sensor nuisances, mounting height, clothing and robot motion per
        sequence (see above).
    return_info : bool, default=False
        Also return a DataFrame with one row per sequence: the sensor name and every
        parameter drawn for it.
    random_state : int, RandomState instance or None, default=None
        Seed.

    Returns
    -------
    scans : LaserScans
        With ``sequence`` (scene id), ``timestamps``, ``beam_labels`` (1 where a beam
        hits a leg or a skirt), ``annotations`` (per scan, the centroid of the visible
        points of every leg hit by at least 3 beams, as in the leg_tracker
        annotations) and ``frame_id`` the sensor's name (``"laser"`` for the plain
        simulator).
    info : DataFrame
        Only with ``return_info=True``: index ``sequence``.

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
    >>> scans = make_people_scans(n_scans=6, n_sequences=2, sensor="lidar360_05deg",
    ...                           randomize=True, random_state=0)
    >>> scans.n_beams, scans.frame_id, scans.is_full_circle
    (720, 'lidar360_05deg', True)
    """
    plain = dict(n_beams=768, fov=1.5 * np.pi, range_max=11.0, noise=0.01, dropout=0.02,
                 scan_period=0.1, leg_radius=(0.045, 0.07))
    given = dict(n_beams=n_beams, fov=fov, range_max=range_max, noise=noise,
                 dropout=dropout, scan_period=scan_period, leg_radius=leg_radius)
    if sensor is None and not randomize:
        args = {k: (plain[k] if v is None else v) for k, v in given.items()}
        scans = _make_people_scans_plain(n_scans, args["n_beams"], args["fov"],
                                         n_sequences, max_people, clutter,
                                         args["range_max"], args["noise"],
                                         args["dropout"], args["scan_period"],
                                         args["leg_radius"], random_state)
        if return_info:
            import pandas as pd
            info = pd.DataFrame({"sensor": "plain", **{k: [v] * n_sequences for k, v in
                                                       args.items()}},
                                index=pd.Index(range(n_sequences), name="sequence"))
            return scans, info
        return scans
    for name, value, low in (("n_scans", n_scans, 1), ("n_sequences", n_sequences, 1),
                             ("max_people", max_people, 0), ("clutter", clutter, 0)):
        if not isinstance(value, numbers.Integral) or value < low:
            raise ValueError(f"{name} must be an int >= {low}; got {value!r}.")
    if n_sequences > n_scans:
        raise ValueError(f"n_sequences={n_sequences} exceeds n_scans={n_scans}.")
    rng = check_random_state(random_state)
    if sensor is None:
        name = "default"
        base = dict(PEOPLE_SENSORS["leg_tracker"])
        base.update(fov=270.0, scan_period=0.1)
    elif sensor == "random":
        name = "random"
        base = dict(PEOPLE_SENSORS["leg_tracker"])
        base.update(_random_geometry(rng))
    elif isinstance(sensor, str) and sensor in PEOPLE_SENSORS:
        name = sensor
        base = dict(PEOPLE_SENSORS[sensor])
    else:
        raise ValueError(f"sensor must be None, 'random' or one of {list(PEOPLE_SENSORS)};"
                         f" got {sensor!r}.")
    base["fov"] = np.radians(base["fov"])
    for k, v in given.items():
        if v is not None:
            base[k] = v
    if not isinstance(base["n_beams"], numbers.Integral) or base["n_beams"] < 1:
        raise ValueError(f"n_beams must be an int >= 1; got {base['n_beams']!r}.")
    if not 0 < base["fov"] <= 2 * np.pi:
        raise ValueError(f"fov must be in (0, 2 pi]; got {base['fov']!r}.")
    if not base["range_max"] > 0:
        raise ValueError(f"range_max must be positive; got {base['range_max']!r}.")
    lo, hi = base["leg_radius"]
    if not 0 < lo <= hi:
        raise ValueError(f"leg_radius must be (low, high) with 0 < low <= high; got "
                         f"{base['leg_radius']!r}.")
    B = int(base["n_beams"])
    inc = base["fov"] / B
    angle_min = -base["fov"] / 2
    rel = angle_min + inc * np.arange(B)
    sizes = np.full(n_sequences, n_scans // n_sequences)
    sizes[: n_scans % n_sequences] += 1
    fixed = {k for k, v in given.items() if v is not None}
    out_r, out_lab, ann_pts, ann_cnt, seq, stamps, rows = [], [], [], [], [], [], []
    t0 = 0.0
    for q, S in enumerate(sizes):
        p = _draw_nuisance(rng, base, randomize)
        for k in fixed:  # what the caller set stays set
            p[k] = base[k]
        p["fov"] = np.degrees(base["fov"])
        k_clutter = rng.randint(clutter // 2, clutter + 1) if randomize else clutter
        R, lab, leg, P = _simulate_sequence(rng, p, S, rel, max_people, k_clutter)
        # annotation: centroid of each leg's visible points (>= 3 beams)
        sidx, bidx = np.nonzero(leg >= 0)
        L = max(int(leg.max()) + 1, 1)
        key = sidx * L + leg[sidx, bidx]
        xs = R[sidx, bidx] * np.cos(rel[bidx])
        ys = R[sidx, bidx] * np.sin(rel[bidx])
        cnt = np.bincount(key, minlength=S * L).reshape(S, L)
        sx = np.bincount(key, xs, minlength=S * L).reshape(S, L)
        sy = np.bincount(key, ys, minlength=S * L).reshape(S, L)
        ok = cnt >= 3
        ann_pts.append(np.column_stack([sx[ok] / cnt[ok], sy[ok] / cnt[ok]]))
        ann_cnt.append(ok.sum(axis=1))
        out_r.append(R)
        out_lab.append(lab)
        seq.append(np.full(S, q))
        stamps.append(t0 + np.arange(S) * p["scan_period"])
        t0 += S * p["scan_period"] + 10.0
        rows.append({"sensor": name, **{k: p[k] for k in _SENSOR_KEYS}, "n_people": P,
                     **{k: p[k] for k in ("trousers", "skirt", "bag", "dark",
                                          "robot_speed", "standing")},
                     "clutter": k_clutter})
    counts = np.concatenate(ann_cnt)
    scans = LaserScans(np.concatenate(out_r), angle_min=angle_min, angle_increment=inc,
                       range_min=0.0, range_max=float(base["range_max"]),
                       timestamps=np.concatenate(stamps), frame_id=name,
                       sequence=np.concatenate(seq),
                       annotations=(np.concatenate(ann_pts),
                                    np.concatenate([[0], np.cumsum(counts)])),
                       beam_labels=np.concatenate(out_lab))
    if return_info:
        import pandas as pd
        return scans, pd.DataFrame(rows, index=pd.Index(range(n_sequences),
                                                        name="sequence"))
    return scans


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
