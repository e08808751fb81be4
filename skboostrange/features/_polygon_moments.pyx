# Region moments of closed polygons by Green's theorem (set P of PlaceScanFeatures):
# area, perimeter, centroid and the central moments up to order 3, one polygon per row.

import numpy as np

from libc.math cimport fabs, sqrt


def polygon_moment_kernel(const double[:, ::1] x, const double[:, ::1] y):
    """Region moments of closed polygons, one per row (see ``_polygon.polygon_moments``).

    Columns: area (absolute), perimeter, cx, cy, valid (0/1), mu00, mu20, mu02, mu11,
    mu30, mu03, mu21, mu12. The central moments are computed on the vertices moved to
    the centroid and signed for a counter-clockwise polygon; 0 when not valid.
    """
    cdef Py_ssize_t n = x.shape[0], m = x.shape[1], s, i, j
    cdef double cross, signed, perim, sx, sy, cx, cy, sign
    cdef double u, v, un, vn, a, u2, un2, v2, vn2
    cdef double m00, m20, m02, m11, m30, m03, m21, m12
    out = np.zeros((n, 13), dtype=np.float64)
    cdef double[:, ::1] res = out
    if m == 0:
        return out
    with nogil:
        for s in range(n):
            signed = 0.0
            perim = 0.0
            sx = 0.0
            sy = 0.0
            for i in range(m):
                j = i + 1 if i + 1 < m else 0
                cross = x[s, i] * y[s, j] - x[s, j] * y[s, i]
                signed += cross
                sx += (x[s, i] + x[s, j]) * cross
                sy += (y[s, i] + y[s, j]) * cross
                perim += sqrt((x[s, j] - x[s, i]) ** 2 + (y[s, j] - y[s, i]) ** 2)
            signed *= 0.5
            res[s, 0] = fabs(signed)
            res[s, 1] = perim
            if not (fabs(signed) > 1e-12 * perim * perim):
                cx = 0.0
                cy = 0.0
                for i in range(m):
                    cx += x[s, i]
                    cy += y[s, i]
                res[s, 2] = cx / m
                res[s, 3] = cy / m
                continue
            cx = sx / (6.0 * signed)
            cy = sy / (6.0 * signed)
            res[s, 2] = cx
            res[s, 3] = cy
            res[s, 4] = 1.0
            m00 = 0.0
            m20 = 0.0
            m02 = 0.0
            m11 = 0.0
            m30 = 0.0
            m03 = 0.0
            m21 = 0.0
            m12 = 0.0
            for i in range(m):
                j = i + 1 if i + 1 < m else 0
                u = x[s, i] - cx
                v = y[s, i] - cy
                un = x[s, j] - cx
                vn = y[s, j] - cy
                a = u * vn - un * v
                u2 = u * u
                un2 = un * un
                v2 = v * v
                vn2 = vn * vn
                m00 += a
                m20 += (u2 + u * un + un2) * a
                m02 += (v2 + v * vn + vn2) * a
                m11 += (u * vn + 2 * u * v + 2 * un * vn + un * v) * a
                m30 += (u2 * u + u2 * un + u * un2 + un2 * un) * a
                m03 += (v2 * v + v2 * vn + v * vn2 + vn2 * vn) * a
                m21 += (u2 * (3 * v + vn) + 2 * u * un * (v + vn) + un2 * (v + 3 * vn)) * a
                m12 += (v2 * (3 * u + un) + 2 * v * vn * (u + un) + vn2 * (u + 3 * un)) * a
            sign = -1.0 if signed < 0 else 1.0
            res[s, 5] = sign * 0.5 * m00
            res[s, 6] = sign * m20 / 12.0
            res[s, 7] = sign * m02 / 12.0
            res[s, 8] = sign * m11 / 24.0
            res[s, 9] = sign * m30 / 20.0
            res[s, 10] = sign * m03 / 20.0
            res[s, 11] = sign * m21 / 60.0
            res[s, 12] = sign * m12 / 60.0
    return out


cdef extern from "_skb_hypot.h":
    void skb_hypot_n(const double* dx, const double* dy, double* out,
                     Py_ssize_t n) noexcept nogil


def centroid_distances(const double[:, ::1] x, const double[:, ::1] y,
                       const double[::1] cx, const double[::1] cy):
    """``hypot(x - cx[:, None], y - cy[:, None])``: the distance of every end point
    of row ``s`` to the point ``(cx[s], cy[s])``, as ``np.hypot`` gives it on glibc
    (>= 2.35), two points at a time (see ``_skb_hypot.h``)."""
    cdef Py_ssize_t n = x.shape[0], m = x.shape[1], s, i
    if y.shape[0] != n or y.shape[1] != m or cx.shape[0] != n or cy.shape[0] != n:
        raise ValueError("x and y must have the same shape and cx, cy one entry per "
                         "row.")
    out = np.empty((n, m), dtype=np.float64)
    cdef double[:, ::1] res = out
    cdef double[::1] dx = np.empty(max(m, 1)), dy = np.empty(max(m, 1))
    if m == 0:
        return out
    with nogil:
        for s in range(n):
            for i in range(m):
                dx[i] = x[s, i] - cx[s]
                dy[i] = y[s, i] - cy[s]
            skb_hypot_n(&dx[0], &dy[0], &res[s, 0], m)
    return out
