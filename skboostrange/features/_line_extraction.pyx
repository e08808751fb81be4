# B.7 of PlaceScanFeatures: split-and-merge line extraction over the beam end points of
# each scan, and the number of beams that lie on a line of at least min_points points.
#
# The result depends only on the cyclic sequence of ranges, not on which beam comes
# first: the walk starts at a canonical beam (after the largest range jump, ties broken
# by the lexicographically smallest rotation of the ranges) and the end points are
# computed in the frame of that beam, so that a cyclic shift of the beams gives the
# same floating-point operations and therefore exactly the same count.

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


cdef inline int _key_cmp(const double* d, const unsigned char* cand, Py_ssize_t a,
                         Py_ssize_t b) noexcept nogil:
    """Order of the keys (not a candidate, range) of beams a and b: -1, 0 or 1."""
    if cand[a] != cand[b]:
        return -1 if cand[a] > cand[b] else 1
    if d[a] < d[b]:
        return -1
    if d[a] > d[b]:
        return 1
    return 0


cdef Py_ssize_t _canonical_start(const double* d, Py_ssize_t m,
                                 unsigned char* cand) noexcept nogil:
    """The beam after the largest range jump; ties: the smallest rotation of the ranges.

    The start of the lexicographically smallest rotation of the keys (candidate first,
    then range) is found in O(m) by the two-pointer minimal-rotation algorithm; it is a
    candidate, and the same beam for every cyclic shift of ``d``.
    """
    cdef Py_ssize_t i, j, k, a, b, nxt, n_cand = 0, first = 0
    cdef double jump, best_jump = -1.0
    cdef int c
    for i in range(m):
        nxt = i + 1 if i + 1 < m else 0
        jump = fabs(d[i] - d[nxt])
        if jump > best_jump:
            best_jump = jump
    for i in range(m):
        # candidate: beam i follows the largest jump (from beam i - 1)
        j = i - 1 if i > 0 else m - 1
        cand[i] = fabs(d[j] - d[i]) == best_jump
        if cand[i]:
            if n_cand == 0:
                first = i
            n_cand += 1
    if n_cand == 1:  # the usual case with noisy ranges
        return first
    i = 0
    j = 1
    k = 0
    while i < m and j < m and k < m:
        a = i + k
        b = j + k
        c = _key_cmp(d, cand, a - m if a >= m else a, b - m if b >= m else b)
        if c == 0:
            k += 1
            continue
        if c > 0:
            i = i + k + 1
        else:
            j = j + k + 1
        if i == j:
            j += 1
        k = 0
    return i if i < j else j


cdef Py_ssize_t _scan_lines(const double* d, const double* cosr, const double* sinr,
                            Py_ssize_t m, Py_ssize_t min_points, double tol,
                            double* px, double* py, Py_ssize_t* stack,
                            Py_ssize_t* seg, unsigned char* mark) noexcept nogil:
    """Number of beams of one scan on a line of at least ``min_points`` points.

    ``cosr[i], sinr[i]``: direction of the beam ``i`` increments after the start.
    """
    cdef Py_ssize_t i, j, start, top, n_seg, a, b, k, count
    # start after the largest range jump so that a wall is not cut at the start
    start = _canonical_start(d, m, mark)
    for i in range(m):
        j = start + i
        if j >= m:
            j -= m
        px[i] = d[j] * cosr[i]
        py[i] = d[j] * sinr[i]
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


def beams_on_lines(const double[:, ::1] d, double angle_increment, Py_ssize_t min_points,
                   double tol):
    """B.7 for a batch: beams on split-and-merge lines of >= ``min_points`` points.

    ``d[s, i]`` is the range of beam ``i`` of scan ``s``; the beams are
    ``angle_increment`` apart and the scan is cyclic (beam m - 1 neighbours beam 0).
    """
    cdef Py_ssize_t n = d.shape[0], m = d.shape[1], s, i
    out = np.zeros(n, dtype=np.float64)
    cdef double[::1] res = out
    if n == 0 or m < min_points or m < 2:
        return out
    rel = angle_increment * np.arange(m, dtype=np.float64)
    cdef double[::1] cosr = np.cos(rel)
    cdef double[::1] sinr = np.sin(rel)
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
                res[s] = _scan_lines(&d[s, 0], &cosr[0], &sinr[0], m, min_points, tol,
                                     px, py, stack, seg, mark)
    finally:
        free(px); free(py); free(stack); free(seg); free(mark)
    return out
