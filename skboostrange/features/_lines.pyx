# Per-scan kernels of PlaceScanFeatures: split-and-merge line extraction (B.7) and the
# pair of smallest local minima of the cyclic range function (B.8, B.9).

import numpy as np

from libc.math cimport atan2, cos, fabs, sin, sqrt
from libc.stdlib cimport free, malloc


cdef double _chord_max(const double* px, const double* py, Py_ssize_t a, Py_ssize_t b,
                       Py_ssize_t* arg) noexcept nogil:
    """Largest distance of points a+1..b-1 to the line through points a and b."""
    cdef double ax = px[a], ay = py[a]
    cdef double ux = px[b] - ax, uy = py[b] - ay
    cdef double norm = sqrt(ux * ux + uy * uy)
    cdef double best = -1.0, dist
    cdef Py_ssize_t k
    arg[0] = -1
    for k in range(a + 1, b):
        if norm > 0:
            dist = fabs(ux * (py[k] - ay) - uy * (px[k] - ax)) / norm
        else:
            dist = sqrt((px[k] - ax) ** 2 + (py[k] - ay) ** 2)
        if dist > best:
            best = dist
            arg[0] = k
    return best


cdef double _tls_max(const double* px, const double* py, Py_ssize_t a,
                     Py_ssize_t b) noexcept nogil:
    """Largest distance of points a..b to their total-least-squares line."""
    cdef Py_ssize_t k, n = b - a + 1
    cdef double mx = 0.0, my = 0.0, sxx = 0.0, syy = 0.0, sxy = 0.0, dx, dy
    cdef double phi, nx, ny, dist, best = 0.0
    for k in range(a, b + 1):
        mx += px[k]
        my += py[k]
    mx /= n
    my /= n
    for k in range(a, b + 1):
        dx = px[k] - mx
        dy = py[k] - my
        sxx += dx * dx
        syy += dy * dy
        sxy += dx * dy
    phi = 0.5 * atan2(2.0 * sxy, sxx - syy)  # direction of the major axis
    nx = -sin(phi)
    ny = cos(phi)
    for k in range(a, b + 1):
        dist = fabs((px[k] - mx) * nx + (py[k] - my) * ny)
        if dist > best:
            best = dist
    return best


cdef Py_ssize_t _scan_lines(const double* d, const double* x, const double* y,
                            Py_ssize_t m, Py_ssize_t min_points, double tol,
                            double* px, double* py, Py_ssize_t* stack,
                            Py_ssize_t* seg, unsigned char* mark) noexcept nogil:
    """Number of beams of one scan on a line of at least ``min_points`` points."""
    cdef Py_ssize_t i, j, start = 0, top, n_seg, a, b, k, count
    cdef double jump, best_jump = -1.0
    # start after the largest range jump so that a wall is not cut at beam 0
    for i in range(m):
        j = i + 1 if i + 1 < m else 0
        jump = fabs(d[i] - d[j])
        if jump > best_jump:
            best_jump = jump
            start = j
    for i in range(m):
        j = start + i
        if j >= m:
            j -= m
        px[i] = x[j]
        py[i] = y[j]
        mark[i] = 0
    # split: iterative end-point fit, segments recorded left to right
    top = 0
    stack[0] = 0
    stack[1] = m - 1
    top = 1
    n_seg = 0
    while top > 0:
        top -= 1
        a = stack[2 * top]
        b = stack[2 * top + 1]
        if b - a >= 2 and _chord_max(px, py, a, b, &k) > tol:
            # right half first so that the left half is processed (recorded) first
            stack[2 * top] = k
            stack[2 * top + 1] = b
            stack[2 * top + 2] = a
            stack[2 * top + 3] = k
            top += 2
        else:
            seg[2 * n_seg] = a
            seg[2 * n_seg + 1] = b
            n_seg += 1
    # merge neighbours whose union still fits one line; mark the long lines
    a = seg[0]
    b = seg[1]
    for i in range(1, n_seg + 1):
        if i < n_seg and _tls_max(px, py, a, seg[2 * i + 1]) <= tol:
            b = seg[2 * i + 1]
            continue
        if b - a + 1 >= min_points:
            for k in range(a, b + 1):
                mark[k] = 1
        if i < n_seg:
            a = seg[2 * i]
            b = seg[2 * i + 1]
    count = 0
    for i in range(m):
        count += mark[i]
    return count


def beams_on_lines(const double[:, ::1] d, const double[:, ::1] x,
                   const double[:, ::1] y, Py_ssize_t min_points, double tol):
    """B.7 for a batch: beams on split-and-merge lines of >= ``min_points`` points."""
    cdef Py_ssize_t n = d.shape[0], m = d.shape[1], s
    out = np.zeros(n, dtype=np.float64)
    cdef double[::1] res = out
    if n == 0 or m < min_points or m < 2:
        return out
    cdef double* px = <double*> malloc(m * sizeof(double))
    cdef double* py = <double*> malloc(m * sizeof(double))
    cdef Py_ssize_t* stack = <Py_ssize_t*> malloc(2 * (m + 2) * sizeof(Py_ssize_t))
    cdef Py_ssize_t* seg = <Py_ssize_t*> malloc(2 * (m + 1) * sizeof(Py_ssize_t))
    cdef unsigned char* mark = <unsigned char*> malloc(m * sizeof(unsigned char))
    if px == NULL or py == NULL or stack == NULL or seg == NULL or mark == NULL:
        free(px); free(py); free(stack); free(seg); free(mark)
        raise MemoryError()
    try:
        with nogil:
            for s in range(n):
                res[s] = _scan_lines(&d[s, 0], &x[s, 0], &y[s, 0], m, min_points, tol,
                                     px, py, stack, seg, mark)
    finally:
        free(px); free(py); free(stack); free(seg); free(mark)
    return out


def minima_pair(const double[:, ::1] d):
    """B.8 and B.9: distance and angle between the beams at the two smallest minima.

    A local minimum is a beam with ``d[i] <= d[i-1]`` and ``d[i] < d[i+1]`` (cyclic).
    The two smallest minima values ``v1 <= v2`` are taken as a multiset; when several
    beams share them, the pair with the smallest angular distance is used, so that the
    result does not depend on where the scan starts. Fewer than two minima give 0, 0.
    """
    cdef Py_ssize_t n = d.shape[0], m = d.shape[1], s, i, j, k, n_min
    cdef Py_ssize_t best_gap, gap
    cdef double v1, v2, prev, nxt, di, dj, theta, inc
    out = np.zeros((n, 2), dtype=np.float64)
    cdef double[:, ::1] res = out
    if n == 0 or m < 3:
        # with one or two beams at most one beam is a strict local minimum
        return out
    inc = 2.0 * 3.141592653589793 / m
    cdef Py_ssize_t* idx = <Py_ssize_t*> malloc(m * sizeof(Py_ssize_t))
    if idx == NULL:
        raise MemoryError()
    try:
        with nogil:
            for s in range(n):
                n_min = 0
                v1 = 0.0
                v2 = 0.0
                for i in range(m):
                    prev = d[s, i - 1] if i > 0 else d[s, m - 1]
                    nxt = d[s, i + 1] if i + 1 < m else d[s, 0]
                    di = d[s, i]
                    if di <= prev and di < nxt:
                        idx[n_min] = i
                        if n_min == 0:
                            v1 = di
                        elif n_min == 1:
                            if di < v1:
                                v2 = v1
                                v1 = di
                            else:
                                v2 = di
                        elif di < v1:
                            v2 = v1
                            v1 = di
                        elif di < v2:
                            v2 = di
                        n_min += 1
                if n_min < 2:
                    continue
                best_gap = m
                for i in range(n_min):
                    di = d[s, idx[i]]
                    if di != v1 and di != v2:
                        continue
                    for j in range(n_min):
                        if j == i:
                            continue
                        dj = d[s, idx[j]]
                        # unordered pair {v1, v2}: one end at v1, the other at v2
                        if not (di == v1 and dj == v2):
                            continue
                        gap = idx[i] - idx[j]
                        if gap < 0:
                            gap = -gap
                        if m - gap < gap:
                            gap = m - gap
                        if gap < best_gap:
                            best_gap = gap
                theta = best_gap * inc
                res[s, 0] = sqrt(fabs(v1 * v1 + v2 * v2 - 2.0 * v1 * v2 * cos(theta)))
                res[s, 1] = theta
    finally:
        free(idx)
    return out


def capped_diff_stats(const double[:, ::1] d, const double[::1] caps):
    """B.3 for a batch: mean and std of ``|min(d_i, c) - min(d_{i+1}, c)|`` per cap.

    Returns shape ``(n, 2 * len(caps))`` laid out ``mean_c0, std_c0, mean_c1, ...``;
    the standard deviation is the population one (two passes, like numpy's).
    """
    cdef Py_ssize_t n = d.shape[0], m = d.shape[1], n_c = caps.shape[0]
    cdef Py_ssize_t s, i, j, k
    cdef double c, a, b, v, mean, ss
    out = np.zeros((n, 2 * n_c), dtype=np.float64)
    cdef double[:, ::1] res = out
    if n == 0 or m == 0:
        return out
    with nogil:
        for s in range(n):
            for k in range(n_c):
                c = caps[k]
                mean = 0.0
                for i in range(m):
                    j = i + 1 if i + 1 < m else 0
                    a = d[s, i] if d[s, i] < c else c
                    b = d[s, j] if d[s, j] < c else c
                    mean += fabs(a - b)
                mean /= m
                ss = 0.0
                for i in range(m):
                    j = i + 1 if i + 1 < m else 0
                    a = d[s, i] if d[s, i] < c else c
                    b = d[s, j] if d[s, j] < c else c
                    v = fabs(a - b) - mean
                    ss += v * v
                res[s, 2 * k] = mean
                res[s, 2 * k + 1] = sqrt(ss / m)
    return out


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
