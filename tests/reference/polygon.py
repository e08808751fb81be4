"""Region moments of polygons by Green's theorem in whole-batch numpy operations.

Reference for the compiled kernel behind ``skboostrange.features._polygon.polygon_moments``
(same output).
"""

import numpy as np


def polygon_moments_numpy(x, y):
    """Area, perimeter, centroid and central moments up to order 3 of closed polygons.

    The inputs and outputs of ``skboostrange.features._polygon.polygon_moments`` (see
    its docstring), computed on whole arrays instead of one polygon at a time.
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
