"""Geometric fits batched over groups of 2D points (reference for the segment kernels).

Every function takes the points of many groups in one flat ``(n_points, 2)`` array
and ``offsets`` of shape ``(n_groups + 1,)`` (group ``i`` is
``points[offsets[i]:offsets[i + 1]]``, no group empty) and returns one value per
group, computed with segment reductions (``np.add.reduceat``) over the whole batch.
"""

import numpy as np

__all__ = [
    "group_sum",
    "group_mean",
    "group_median",
    "fit_line_tls",
    "fit_circle_kasa",
    "polyline_steps",
    "turning_geometry",
]


def _starts(offsets):
    return np.asarray(offsets[:-1], dtype=np.intp)


def group_sum(values, offsets):
    """Sum of ``values`` (n_points, ...) per group."""
    if len(offsets) <= 1:
        return np.zeros((0,) + np.shape(values)[1:])
    return np.add.reduceat(values, _starts(offsets), axis=0)


def group_mean(values, offsets):
    """Mean of ``values`` (n_points, ...) per group."""
    n = np.diff(offsets).astype(np.float64)
    out = group_sum(values, offsets)
    return out / n.reshape((-1,) + (1,) * (out.ndim - 1))


def group_median(values, offsets):
    """Median of the 1-D ``values`` per group (one sort of the whole batch)."""
    values = np.asarray(values, dtype=np.float64)
    counts = np.diff(offsets)
    if len(counts) == 0:
        return np.zeros(0)
    gid = np.repeat(np.arange(len(counts), dtype=np.float64), counts)
    lo = values.min()
    span = values.max() - lo + 1.0
    # groups stay in their own key interval, so one argsort sorts within every group
    order = np.argsort(gid * span + (values - lo))
    sv = values[order]
    start = np.asarray(offsets[:-1])
    upper = sv[start + counts // 2]
    lower = sv[start + (counts - 1) // 2]
    return 0.5 * (upper + lower)


def fit_line_tls(points, offsets):
    """Total-least-squares line of every group.

    Returns
    -------
    centroid : ndarray of shape (n_groups, 2)
    normal : ndarray of shape (n_groups, 2)
        Unit normal of the line (the direction of least scatter).
    residual : ndarray of shape (n_groups,)
        Sum of squared orthogonal distances to the line (the smaller eigenvalue of
        the scatter matrix); 0 for one or two points.
    """
    centroid = group_mean(points, offsets)
    n = np.diff(offsets)
    d = points - np.repeat(centroid, n, axis=0)
    sxx = group_sum(d[:, 0] * d[:, 0], offsets)
    syy = group_sum(d[:, 1] * d[:, 1], offsets)
    sxy = group_sum(d[:, 0] * d[:, 1], offsets)
    half = 0.5 * (sxx - syy)
    root = np.hypot(half, sxy)
    residual = np.maximum(0.5 * (sxx + syy) - root, 0.0)
    # principal direction angle; the normal is perpendicular to it
    phi = 0.5 * np.arctan2(2.0 * sxy, sxx - syy)
    normal = np.column_stack([-np.sin(phi), np.cos(phi)])
    return centroid, normal, residual


def fit_circle_kasa(points, offsets, *, max_radius=100.0, rcond=1e-10):
    """Algebraic (Kasa) circle fit of every group, with a finite cap on the radius.

    Solves ``[-2x, -2y, 1] [xc, yc, k]^T = -(x^2 + y^2)`` by least squares (in
    centred coordinates, which gives the same circle), ``r = sqrt(xc^2 + yc^2 - k)``.
    When the points are (near) collinear or coincide, or the fitted radius exceeds
    ``max_radius``, the circle is replaced by the circle of radius ``max_radius`` whose
    centre lies on the fitted direction (or else the line's normal, on the side away
    from the origin) at ``max_radius`` from the centroid.

    Returns
    -------
    center : ndarray of shape (n_groups, 2)
    radius : ndarray of shape (n_groups,)
    residual : ndarray of shape (n_groups,)
        ``sum_j (radius - ||x_j - center||)^2``.
    """
    n = np.diff(offsets)
    centroid = group_mean(points, offsets)
    d = points - np.repeat(centroid, n, axis=0)
    u, v = d[:, 0], d[:, 1]
    w = u * u + v * v
    suu = group_sum(u * u, offsets)
    svv = group_sum(v * v, offsets)
    suv = group_sum(u * v, offsets)
    suw = group_sum(u * w, offsets)
    svw = group_sum(v * w, offsets)
    det = suu * svv - suv * suv
    scale = (suu + svv) ** 2
    ok = det > rcond * scale
    safe = np.where(ok, det, 1.0)
    uc = np.where(ok, 0.5 * (svv * suw - suv * svw) / safe, 0.0)
    vc = np.where(ok, 0.5 * (suu * svw - suv * suw) / safe, 0.0)
    radius = np.sqrt(uc * uc + vc * vc + group_sum(w, offsets) / n)
    ok &= np.isfinite(radius) & (radius <= max_radius)
    # capped circle: centre at max_radius from the centroid along the fitted offset,
    # or along the line normal pointing away from the sensor when there is none
    off_norm = np.hypot(uc, vc)
    _, normal, _ = fit_line_tls(points, offsets)
    away = np.sign(np.sum(normal * centroid, axis=1))
    away[away == 0] = 1.0
    normal = normal * away[:, None]
    use_fit = off_norm > 0
    direction = np.where(use_fit[:, None],
                         np.column_stack([uc, vc]) / np.where(use_fit, off_norm, 1.0)[:, None],
                         normal)
    # when the fitted centre sits at the centroid (e.g. coincident points) the normal is used
    center_rel = np.where(ok[:, None], np.column_stack([uc, vc]), direction * max_radius)
    radius = np.where(ok, radius, max_radius)
    dist = np.hypot(u - np.repeat(center_rel[:, 0], n), v - np.repeat(center_rel[:, 1], n))
    residual = group_sum((np.repeat(radius, n) - dist) ** 2, offsets)
    return centroid + center_rel, radius, residual


def polyline_steps(points, offsets):
    """Distances between consecutive points of every group.

    Returns
    -------
    steps : ndarray of shape (n_points - n_groups,)
        ``||x_j - x_{j-1}||`` for j > 1 of every group, groups concatenated.
    step_offsets : ndarray of shape (n_groups + 1,)
        Boundaries into ``steps`` (groups of one point have no step).
    """
    diff = np.diff(points, axis=0)
    inner = np.ones(len(diff), dtype=bool)
    inner[np.asarray(offsets[1:-1]) - 1] = False  # pairs that cross a group boundary
    steps = np.hypot(diff[inner, 0], diff[inner, 1])
    n = np.diff(offsets)
    step_offsets = np.concatenate([[0], np.cumsum(n - 1)])
    return steps, step_offsets


def turning_geometry(points, offsets):
    """Menger curvature and signed turning angle at every interior point.

    Returns
    -------
    curvature : ndarray of shape (n_points - 2 n_groups,)
        ``4 A / (|ab| |bc| |ca|)`` for each triple ``(a, b, c)`` of consecutive
        points (0 where two of them coincide).
    turn : ndarray of shape (n_points - 2 n_groups,)
        Angle from ``b - a`` to ``c - b``, counter-clockwise positive, in (-pi, pi]
        (0 where a step has zero length).
    triple_offsets : ndarray of shape (n_groups + 1,)
        Boundaries into both arrays (groups of fewer than 3 points have none).
    """
    n = np.diff(offsets)
    n_tri = np.maximum(n - 2, 0)
    tri_offsets = np.concatenate([[0], np.cumsum(n_tri)])
    total = int(tri_offsets[-1])
    if total == 0:
        return np.zeros(0), np.zeros(0), tri_offsets
    # index of the middle point of each triple
    base = np.repeat(np.asarray(offsets[:-1]) + 1 - tri_offsets[:-1], n_tri)
    mid = base + np.arange(total)
    a, bp, c = points[mid - 1], points[mid], points[mid + 1]
    d1 = bp - a
    d2 = c - bp
    cross = d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]
    dot = d1[:, 0] * d2[:, 0] + d1[:, 1] * d2[:, 1]
    l1 = np.hypot(d1[:, 0], d1[:, 1])
    l2 = np.hypot(d2[:, 0], d2[:, 1])
    l3 = np.hypot(c[:, 0] - a[:, 0], c[:, 1] - a[:, 1])
    denom = l1 * l2 * l3
    # 4 A = 2 |cross|
    curvature = np.where(denom > 0, 2.0 * np.abs(cross) / np.where(denom > 0, denom, 1.0),
                         0.0)
    turn = np.where((l1 > 0) & (l2 > 0), np.arctan2(cross, dot), 0.0)
    turn = np.where(turn == -np.pi, np.pi, turn)
    return curvature, turn, tri_offsets
