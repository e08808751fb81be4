# cython: language_level=3
"""The 14 segment features of SegmentFeatures: one pass per segment over its points.

The tests compare it with a whole-batch numpy implementation (tests/reference), which
runs at about 2,000 768-beam scans per second against the 10,000 this kernel is for.
"""

import numpy as np

cimport numpy as cnp
from libc.math cimport atan2, fabs, hypot, isfinite, sqrt, sin, cos, M_PI
from libc.stdlib cimport malloc, free

cnp.import_array()


cdef inline double _norm(double x, double y) noexcept nogil:
    # hypot, not sqrt(x * x + y * y): the squares underflow to 0 for steps below
    # 1e-154 (a degenerate triangle, curvature 0) and overflow above 1e154
    return hypot(x, y)


cdef double _select(double* a, Py_ssize_t n, Py_ssize_t k) noexcept nogil:
    """k-th smallest of a[0..n) (quickselect; reorders a so a[:k] <= a[k])."""
    cdef Py_ssize_t lo = 0, hi = n - 1, i, j
    cdef double pivot, tmp
    while hi > lo:
        pivot = a[(lo + hi) // 2]
        i = lo
        j = hi
        while i <= j:
            while a[i] < pivot:
                i += 1
            while a[j] > pivot:
                j -= 1
            if i <= j:
                tmp = a[i]
                a[i] = a[j]
                a[j] = tmp
                i += 1
                j -= 1
        if k <= j:
            hi = j
        elif k >= i:
            lo = i
        else:
            break
    return a[k]


cdef double _median(double* buf, Py_ssize_t n) noexcept nogil:
    cdef Py_ssize_t k = n // 2, j
    cdef double upper = _select(buf, n, k), lower
    if n % 2 == 1:
        return upper
    lower = buf[0]
    for j in range(1, k):
        if buf[j] > lower:
            lower = buf[j]
    return 0.5 * (upper + lower)


def segment_features_kernel(const double[:, ::1] pts, const double[::1] ranges,
                            const double[::1] prev_scan, const long long[::1] offsets,
                            const double[::1] prev_range, const double[::1] next_range,
                            const double[::1] dt, double max_radius, double rcond,
                            double[:, ::1] out):
    """Fill ``out`` (n_segments, 14) with the features in SEGMENT_FEATURE_NAMES order."""
    cdef Py_ssize_t m = offsets.shape[0] - 1
    cdef Py_ssize_t i, j, s, e, n, k, maxn = 1
    cdef double mx, my, u, v, w, sxx, syy, sxy, suw, svw, sw, det, scale, uc, vc, rad
    cdef double half, root, phi, nx, ny, offn, cx, cy, d, acc, acc2, step, mean_step
    cdef double ax, ay, bx, by, l1, l2, l3, cr, dotp, t, curv, turn, cnt, spd
    cdef bint ok
    cdef double* buf
    for i in range(m):
        if offsets[i + 1] - offsets[i] > maxn:
            maxn = offsets[i + 1] - offsets[i]
    buf = <double*>malloc(maxn * sizeof(double))
    if buf == NULL:
        raise MemoryError()
    try:
        with nogil:
            for i in range(m):
                s = offsets[i]
                e = offsets[i + 1]
                n = e - s
                out[i, 0] = n
                mx = 0.0
                my = 0.0
                for j in range(s, e):
                    mx += pts[j, 0]
                    my += pts[j, 1]
                mx /= n
                my /= n
                sxx = 0.0
                syy = 0.0
                sxy = 0.0
                suw = 0.0
                svw = 0.0
                sw = 0.0
                for j in range(s, e):
                    u = pts[j, 0] - mx
                    v = pts[j, 1] - my
                    w = u * u + v * v
                    sxx += u * u
                    syy += v * v
                    sxy += u * v
                    suw += u * w
                    svw += v * w
                    sw += w
                # 2 std, 7 linearity
                out[i, 1] = sqrt(sw / (n - 1 if n > 1 else 1))
                half = 0.5 * (sxx - syy)
                root = hypot(half, sxy)
                t = 0.5 * (sxx + syy) - root
                out[i, 6] = t if t > 0 else 0.0
                # 3 mad_from_median (per-axis median)
                for j in range(n):
                    buf[j] = pts[s + j, 0]
                cx = _median(buf, n)
                for j in range(n):
                    buf[j] = pts[s + j, 1]
                cy = _median(buf, n)
                acc = 0.0
                for j in range(s, e):
                    acc += _norm(pts[j, 0] - cx, pts[j, 1] - cy)
                out[i, 2] = acc / n
                # 4, 5 jumps; 6 width
                out[i, 3] = ranges[s] - prev_range[i]
                out[i, 4] = ranges[e - 1] - next_range[i]
                out[i, 5] = _norm(pts[e - 1, 0] - pts[s, 0], pts[e - 1, 1] - pts[s, 1])
                # 8 circularity, 9 radius: Kasa fit in centred coordinates, capped
                det = sxx * syy - sxy * sxy
                scale = (sxx + syy) * (sxx + syy)
                ok = det > rcond * scale
                uc = 0.0
                vc = 0.0
                if ok:
                    uc = 0.5 * (syy * suw - sxy * svw) / det
                    vc = 0.5 * (sxx * svw - sxy * suw) / det
                rad = sqrt(uc * uc + vc * vc + sw / n)
                ok = ok and isfinite(rad) and rad <= max_radius
                if not ok:
                    offn = hypot(uc, vc)
                    if offn > 0:
                        nx = uc / offn
                        ny = vc / offn
                    else:
                        phi = 0.5 * atan2(2.0 * sxy, sxx - syy)
                        nx = -sin(phi)
                        ny = cos(phi)
                        if nx * mx + ny * my < 0:
                            nx = -nx
                            ny = -ny
                    uc = nx * max_radius
                    vc = ny * max_radius
                    rad = max_radius
                acc = 0.0
                for j in range(s, e):
                    d = rad - _norm(pts[j, 0] - mx - uc, pts[j, 1] - my - vc)
                    acc += d * d
                out[i, 7] = acc
                out[i, 8] = rad
                # 10 boundary length, 11 regularity
                acc = 0.0
                for j in range(s + 1, e):
                    acc += _norm(pts[j, 0] - pts[j - 1, 0], pts[j, 1] - pts[j - 1, 1])
                out[i, 9] = acc
                acc2 = 0.0
                if n > 1:
                    mean_step = acc / (n - 1)
                    for j in range(s + 1, e):
                        step = _norm(pts[j, 0] - pts[j - 1, 0], pts[j, 1] - pts[j - 1, 1])
                        acc2 += (step - mean_step) * (step - mean_step)
                out[i, 10] = sqrt(acc2 / (n - 2 if n > 2 else 1))
                # 12 mean curvature, 13 mean angular difference
                curv = 0.0
                turn = 0.0
                for j in range(s + 1, e - 1):
                    ax = pts[j, 0] - pts[j - 1, 0]
                    ay = pts[j, 1] - pts[j - 1, 1]
                    bx = pts[j + 1, 0] - pts[j, 0]
                    by = pts[j + 1, 1] - pts[j, 1]
                    cr = ax * by - ay * bx
                    dotp = ax * bx + ay * by
                    l1 = _norm(ax, ay)
                    l2 = _norm(bx, by)
                    l3 = _norm(pts[j + 1, 0] - pts[j - 1, 0], pts[j + 1, 1] - pts[j - 1, 1])
                    if l1 * l2 * l3 > 0:
                        curv += 2.0 * fabs(cr) / (l1 * l2 * l3)
                    if l1 > 0 and l2 > 0:
                        t = atan2(cr, dotp)
                        if t == -M_PI:
                            t = M_PI
                        turn += t
                if n > 2:
                    out[i, 11] = curv / (n - 2)
                    out[i, 12] = -turn / (n - 2)
                else:
                    out[i, 11] = 0.0
                    out[i, 12] = 0.0
                # 14 mean speed
                spd = 0.0
                cnt = 0.0
                if isfinite(dt[i]) and dt[i] > 0:
                    for j in range(s, e):
                        if isfinite(prev_scan[j]):
                            spd += ranges[j] - prev_scan[j]
                            cnt += 1.0
                out[i, 13] = spd / cnt / dt[i] if cnt > 0 else 0.0
    finally:
        free(buf)
