"""Region moments of polygons by Green's theorem (batched), and Hu's invariants."""

import numpy as np

from skboostrange.features._polygon_moments import polygon_moment_kernel

__all__ = ["polygon_moments", "hu_invariants"]

_KEYS = ("area", "perimeter", "cx", "cy", "valid", "mu00", "mu20", "mu02", "mu11",
         "mu30", "mu03", "mu21", "mu12")


def polygon_moments(x, y):
    """Area, perimeter, centroid and central moments up to order 3 of closed polygons.

    Row ``i`` of ``x`` and ``y`` holds the vertices of polygon ``i`` in order (the last
    vertex joins the first). The moments are those of the enclosed region,
    ``mu_pq = integral (x - cx)^p (y - cy)^q dA``, computed exactly by Green's theorem
    with the vertices moved to the centroid first (for precision), in one compiled
    pass per polygon. Polygons are expected counter-clockwise (a clockwise polygon
    gets the negated signed moments; its area is returned as the absolute value).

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
    out = polygon_moment_kernel(np.ascontiguousarray(x, dtype=np.float64),
                                np.ascontiguousarray(y, dtype=np.float64))
    mom = {k: out[:, i] for i, k in enumerate(_KEYS)}
    mom["valid"] = mom["valid"] > 0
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
