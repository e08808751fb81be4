"""Region moments of polygons by Green's theorem (batched), and Hu's invariants."""

import numpy as np

__all__ = ["polygon_moments", "polygon_moments_fast", "hu_invariants"]

_KEYS = ("area", "perimeter", "cx", "cy", "valid", "mu00", "mu20", "mu02", "mu11",
         "mu30", "mu03", "mu21", "mu12")


def polygon_moments_fast(x, y):
    """:func:`polygon_moments` computed by a compiled per-polygon loop (same output)."""
    from skboostrange.features._lines import polygon_moment_kernel

    out = polygon_moment_kernel(np.ascontiguousarray(x, dtype=np.float64),
                                np.ascontiguousarray(y, dtype=np.float64))
    mom = {k: out[:, i] for i, k in enumerate(_KEYS)}
    mom["valid"] = mom["valid"] > 0
    return mom


def polygon_moments(x, y):
    """Area, perimeter, centroid and central moments up to order 3 of closed polygons.

    Row ``i`` of ``x`` and ``y`` holds the vertices of polygon ``i`` in order (the last
    vertex joins the first). The moments are those of the enclosed region,
    ``mu_pq = integral (x - cx)^p (y - cy)^q dA``, computed exactly by Green's theorem
    with the vertices moved to the centroid first (for precision). Polygons are
    expected counter-clockwise (a clockwise polygon gets the negated signed moments; its
    area is returned as the absolute value).

    Parameters
    ----------
    x, y : ndarray of shape (n, m)
        Vertex coordinates.

    Returns
    -------
    moments : dict of str -> ndarray of shape (n,)
        ``area`` (absolute), ``perimeter`` (closed), ``cx``, ``cy`` (area centroid; the
        vertex mean for degenerate polygons), ``mu00`` .. ``mu03`` (central moments,
        signs normalised to a counter-clockwise orientation) and ``valid`` (area
        larger than ``1e-12`` times the squared perimeter).
    """
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    xn = np.roll(x, -1, axis=1)
    yn = np.roll(y, -1, axis=1)
    perimeter = np.hypot(xn - x, yn - y).sum(axis=1)
    cross = x * yn - xn * y
    signed = 0.5 * cross.sum(axis=1)
    valid = np.abs(signed) > 1e-12 * perimeter ** 2
    safe = np.where(valid, signed, 1.0)
    cx = np.where(valid, ((x + xn) * cross).sum(axis=1) / (6.0 * safe), x.mean(axis=1))
    cy = np.where(valid, ((y + yn) * cross).sum(axis=1) / (6.0 * safe), y.mean(axis=1))
    # central moments: the same formulas on vertices relative to the centroid
    u = x - cx[:, None]
    v = y - cy[:, None]
    un = np.roll(u, -1, axis=1)
    vn = np.roll(v, -1, axis=1)
    a = u * vn - un * v
    sign = np.where(signed < 0, -1.0, 1.0)
    u2, un2, v2, vn2 = u * u, un * un, v * v, vn * vn
    mom = {
        "mu00": 0.5 * a.sum(axis=1),
        "mu20": ((u2 + u * un + un2) * a).sum(axis=1) / 12.0,
        "mu02": ((v2 + v * vn + vn2) * a).sum(axis=1) / 12.0,
        "mu11": ((u * vn + 2 * u * v + 2 * un * vn + un * v) * a).sum(axis=1) / 24.0,
        "mu30": ((u2 * u + u2 * un + u * un2 + un2 * un) * a).sum(axis=1) / 20.0,
        "mu03": ((v2 * v + v2 * vn + v * vn2 + vn2 * vn) * a).sum(axis=1) / 20.0,
        "mu21": ((u2 * (3 * v + vn) + 2 * u * un * (v + vn) + un2 * (v + 3 * vn)) * a)
        .sum(axis=1) / 60.0,
        "mu12": ((v2 * (3 * u + un) + 2 * v * vn * (u + un) + vn2 * (u + 3 * un)) * a)
        .sum(axis=1) / 60.0,
    }
    for key in mom:
        mom[key] = np.where(valid, mom[key] * sign, 0.0)
    mom.update(area=np.abs(signed), perimeter=perimeter, cx=cx, cy=cy, valid=valid)
    return mom


def hu_invariants(moments):
    """The seven Hu invariants from the central moments of :func:`polygon_moments`.

    Parameters
    ----------
    moments : dict
        Output of :func:`polygon_moments`.

    Returns
    -------
    hu : ndarray of shape (n, 7)
        ``phi_1 .. phi_7`` of the normalised central moments
        ``eta_pq = mu_pq / mu00^(1 + (p + q) / 2)``; 0 for degenerate polygons.
    """
    valid = moments["valid"]
    mu00 = np.where(valid, moments["mu00"], 1.0)

    def eta(key, order):
        return np.where(valid, moments[key] / mu00 ** (1 + order / 2), 0.0)

    n20, n02, n11 = eta("mu20", 2), eta("mu02", 2), eta("mu11", 2)
    n30, n03, n21, n12 = eta("mu30", 3), eta("mu03", 3), eta("mu21", 3), eta("mu12", 3)
    s1, s2 = n30 + n12, n21 + n03
    d1, d2 = n30 - 3 * n12, 3 * n21 - n03
    h1 = n20 + n02
    h2 = (n20 - n02) ** 2 + 4 * n11 ** 2
    h3 = d1 ** 2 + d2 ** 2
    h4 = s1 ** 2 + s2 ** 2
    h5 = d1 * s1 * (s1 ** 2 - 3 * s2 ** 2) + d2 * s2 * (3 * s1 ** 2 - s2 ** 2)
    h6 = (n20 - n02) * (s1 ** 2 - s2 ** 2) + 4 * n11 * s1 * s2
    h7 = d2 * s1 * (s1 ** 2 - 3 * s2 ** 2) - d1 * s2 * (3 * s1 ** 2 - s2 ** 2)
    return np.column_stack([h1, h2, h3, h4, h5, h6, h7])
