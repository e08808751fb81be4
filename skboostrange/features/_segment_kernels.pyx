# cython: language_level=3
"""The 14 segment features of SegmentFeatures: one pass per segment over its points.

The tests compare it with a whole-batch numpy implementation (tests/reference), which
runs at about 2,000 768-beam scans per second against the 10,000 this kernel is for.

The context features need, per segment, its centroid, its reach (largest distance of
a point to the centroid), width and two jumps: the *geometry*, an (n_segments, 6)
array with the columns below. ``segment_features_kernel`` fills it on the way (it has
all of it at hand) when given one, and ``segment_geometry_kernel`` computes it alone,
with the same expressions, so both give the same values to the bit.
"""

import numpy as np

cimport numpy as cnp
from libc.math cimport atan2, fabs, isfinite, sqrt, sin, cos, M_PI, INFINITY
from libc.stdlib cimport malloc, free

cdef extern from "_skb_hypot.h":
    # hypot as glibc (>= 2.35) computes it, inlined, and two at a time (see the header)
    double skb_hypot(double x, double y) noexcept nogil
    void skb_hypot_n(const double* dx, const double* dy, double* out,
                     Py_ssize_t n) noexcept nogil


def _hypot(x, y):
    """The kernels' hypot of two equal-length float64 arrays, one value at a time
    (``skb_hypot``) and two at a time (``skb_hypot_n``), for the tests."""
    cdef const double[::1] xv = np.ascontiguousarray(x, dtype=np.float64)
    cdef const double[::1] yv = np.ascontiguousarray(y, dtype=np.float64)
    cdef Py_ssize_t k, n = xv.shape[0]
    if yv.shape[0] != n:
        raise ValueError("x and y must have the same length.")
    one = np.empty(n)
    many = np.empty(n)
    cdef double[::1] ov = one, mv = many
    for k in range(n):
        ov[k] = skb_hypot(xv[k], yv[k])
    if n:
        skb_hypot_n(&xv[0], &yv[0], &mv[0], n)
    return one, many

cnp.import_array()

# columns of the geometry array
cdef enum:
    G_CX = 0
    G_CY = 1
    G_REACH = 2
    G_WIDTH = 3
    G_JUMP_PREV = 4
    G_JUMP_NEXT = 5
GEOMETRY_COLUMNS = ("centroid_x", "centroid_y", "reach", "width", "jump_prev",
                    "jump_next")


cdef inline double _norm(double x, double y) noexcept nogil:
    # hypot, not sqrt(x * x + y * y): the squares underflow to 0 for steps below
    # 1e-154 (a degenerate triangle, curvature 0) and overflow above 1e154
    return skb_hypot(x, y)


cdef inline void _centroid(const double[:, ::1] pts, Py_ssize_t s, Py_ssize_t e,
                           double* mx, double* my) noexcept nogil:
    """Mean of points ``s:e`` (the same sums, in the same order, for the feature and
    the geometry kernels, so both give the context features the same centroids)."""
    cdef Py_ssize_t j
    cdef double sx = 0.0, sy = 0.0
    for j in range(s, e):
        sx += pts[j, 0]
        sy += pts[j, 1]
    mx[0] = sx / (e - s)
    my[0] = sy / (e - s)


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


def _check_shape(name, array, Py_ssize_t rows, Py_ssize_t cols):
    """The kernels write without bounds checks: a wrong output shape must not reach
    them."""
    if array.shape[0] != rows or array.shape[1] != cols:
        raise ValueError(f"{name} must have shape ({rows}, {cols}); got "
                         f"({array.shape[0]}, {array.shape[1]}).")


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
                            double[:, :] out, double[:, ::1] geometry=None):
    """Fill ``out`` (n_segments, 14; it may be columns of a wider array) with the
    features in SEGMENT_FEATURE_NAMES order, and ``geometry`` (n_segments, 6) when
    given."""
    cdef Py_ssize_t m = offsets.shape[0] - 1
    cdef Py_ssize_t i, j, s, e, n, k, q, maxn = 1
    cdef double mx, my, u, v, w, sxx, syy, sxy, suw, svw, sw, det, scale, uc, vc, rad
    cdef double w_max
    cdef bint with_geometry = geometry is not None
    cdef double half, root, phi, nx, ny, offn, cx, cy, d, acc, acc2, step, mean_step
    cdef double ax, ay, bx, by, l1, l2, l3, cr, dotp, t, curv, turn, cnt, spd
    cdef bint ok
    cdef double* buf
    cdef double* stp
    cdef double* hx
    cdef double* hy
    cdef double* hd
    cdef double* l3s
    _check_shape("out", out, m, 14)
    if with_geometry:
        _check_shape("geometry", geometry, m, 6)
    for i in range(m):
        if offsets[i + 1] - offsets[i] > maxn:
            maxn = offsets[i + 1] - offsets[i]
    # buf: scratch for the medians; stp: the n - 1 step lengths of the segment, each
    # computed once (hypot is the costliest call here) and read by the boundary,
    # regularity and curvature features, which all use the same steps; l3s: the
    # n - 2 distances between a point's two neighbours. Every loop that needs one
    # hypot per point first writes the differences to hx, hy and has skb_hypot_n
    # compute them into hd (or stp, l3s) two at a time, then sums in point order.
    buf = <double*>malloc(6 * maxn * sizeof(double))
    if buf == NULL:
        raise MemoryError()
    stp = buf + maxn
    l3s = buf + 2 * maxn
    hx = buf + 3 * maxn
    hy = buf + 4 * maxn
    hd = buf + 5 * maxn
    try:
        with nogil:
            for i in range(m):
                s = offsets[i]
                e = offsets[i + 1]
                n = e - s
                out[i, 0] = n
                _centroid(pts, s, e, &mx, &my)
                sxx = 0.0
                syy = 0.0
                sxy = 0.0
                suw = 0.0
                svw = 0.0
                sw = 0.0
                w_max = 0.0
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
                    if w > w_max:
                        w_max = w
                # 2 std, 7 linearity
                out[i, 1] = sqrt(sw / (n - 1 if n > 1 else 1))
                half = 0.5 * (sxx - syy)
                root = skb_hypot(half, sxy)
                t = 0.5 * (sxx + syy) - root
                out[i, 6] = t if t > 0 else 0.0
                # 3 mad_from_median (per-axis median)
                for j in range(n):
                    buf[j] = pts[s + j, 0]
                cx = _median(buf, n)
                for j in range(n):
                    buf[j] = pts[s + j, 1]
                cy = _median(buf, n)
                for j in range(n):
                    hx[j] = pts[s + j, 0] - cx
                    hy[j] = pts[s + j, 1] - cy
                skb_hypot_n(hx, hy, hd, n)
                acc = 0.0
                for j in range(n):
                    acc += hd[j]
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
                    offn = skb_hypot(uc, vc)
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
                for j in range(n):
                    hx[j] = pts[s + j, 0] - mx - uc
                    hy[j] = pts[s + j, 1] - my - vc
                skb_hypot_n(hx, hy, hd, n)
                acc = 0.0
                for j in range(n):
                    d = rad - hd[j]
                    acc += d * d
                out[i, 7] = acc
                out[i, 8] = rad
                # 10 boundary length; 12 mean curvature, 13 mean angular difference in
                # the same walk: stp[k] = |x_{k+1} - x_k| (local k), each computed once
                # and read again for the interior point before it and by 11;
                # l3s[k] = |x_{k+2} - x_k|
                for j in range(n - 1):
                    hx[j] = pts[s + j + 1, 0] - pts[s + j, 0]
                    hy[j] = pts[s + j + 1, 1] - pts[s + j, 1]
                skb_hypot_n(hx, hy, stp, n - 1)
                for j in range(n - 2):
                    hx[j] = pts[s + j + 2, 0] - pts[s + j, 0]
                    hy[j] = pts[s + j + 2, 1] - pts[s + j, 1]
                if n > 2:
                    skb_hypot_n(hx, hy, l3s, n - 2)
                acc = 0.0
                curv = 0.0
                turn = 0.0
                for j in range(s + 1, e):
                    step = stp[j - s - 1]
                    acc += step
                    if j == s + 1:
                        continue
                    # the interior point q = j - 1, between steps l1 (into q), l2 (out)
                    q = j - 1
                    ax = pts[q, 0] - pts[q - 1, 0]
                    ay = pts[q, 1] - pts[q - 1, 1]
                    bx = pts[j, 0] - pts[q, 0]
                    by = pts[j, 1] - pts[q, 1]
                    cr = ax * by - ay * bx
                    dotp = ax * bx + ay * by
                    l1 = stp[q - s - 1]  # = _norm(ax, ay)
                    l2 = step            # = _norm(bx, by)
                    l3 = l3s[q - s - 1]  # = _norm(x_j - x_{q-1})
                    if l1 * l2 * l3 > 0:
                        curv += 2.0 * fabs(cr) / (l1 * l2 * l3)
                    if l1 > 0 and l2 > 0:
                        t = atan2(cr, dotp)
                        if t == -M_PI:
                            t = M_PI
                        turn += t
                out[i, 9] = acc
                # 11 regularity
                acc2 = 0.0
                if n > 1:
                    mean_step = acc / (n - 1)
                    for k in range(n - 1):
                        acc2 += (stp[k] - mean_step) * (stp[k] - mean_step)
                out[i, 10] = sqrt(acc2 / (n - 2 if n > 2 else 1))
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
                if with_geometry:  # as segment_geometry_kernel computes it
                    geometry[i, G_CX] = mx
                    geometry[i, G_CY] = my
                    geometry[i, G_REACH] = sqrt(w_max)
                    geometry[i, G_WIDTH] = out[i, 5]
                    geometry[i, G_JUMP_PREV] = out[i, 3]
                    geometry[i, G_JUMP_NEXT] = out[i, 4]
    finally:
        free(buf)


def segment_geometry_kernel(const double[:, ::1] pts, const double[::1] ranges,
                            const long long[::1] offsets, const double[::1] prev_range,
                            const double[::1] next_range, double[:, ::1] geometry):
    """Fill ``geometry`` (n_segments, 6) as ``segment_features_kernel`` does, alone."""
    cdef Py_ssize_t m = offsets.shape[0] - 1
    cdef Py_ssize_t i, j, s, e
    cdef double mx, my, u, v, w, w_max
    _check_shape("geometry", geometry, m, 6)
    with nogil:
        for i in range(m):
            s = offsets[i]
            e = offsets[i + 1]
            _centroid(pts, s, e, &mx, &my)
            w_max = 0.0
            for j in range(s, e):
                u = pts[j, 0] - mx
                v = pts[j, 1] - my
                w = u * u + v * v
                if w > w_max:
                    w_max = w
            geometry[i, G_CX] = mx
            geometry[i, G_CY] = my
            geometry[i, G_REACH] = sqrt(w_max)
            geometry[i, G_WIDTH] = _norm(pts[e - 1, 0] - pts[s, 0], pts[e - 1, 1] - pts[s, 1])
            geometry[i, G_JUMP_PREV] = ranges[s] - prev_range[i]
            geometry[i, G_JUMP_NEXT] = ranges[e - 1] - next_range[i]


cdef inline void _beam_neighbours(const cnp.int64_t* order, Py_ssize_t first,
                                  Py_ssize_t stop, Py_ssize_t a, bint ring,
                                  Py_ssize_t* prv, Py_ssize_t* nxt) noexcept nogil:
    # The segments before and after position ``a`` of a scan's beam order
    # ``order[first:stop]``, -1 for none; on a full circle (``ring``) the first and
    # the last are adjacent.
    prv[0] = -1
    nxt[0] = -1
    if a > first:
        prv[0] = order[a - 1]
    elif ring:
        prv[0] = order[stop - 1]
    if a + 1 < stop:
        nxt[0] = order[a + 1]
    elif ring:
        nxt[0] = order[first]


def segment_context_kernel(const double[:, ::1] points, const cnp.int64_t[::1] offsets,
                           const double[:, ::1] geometry,
                           const cnp.int64_t[::1] order, const cnp.int64_t[::1] starts,
                           const unsigned char[::1] wrap,
                           double leg_width, double near,
                           double pair_radius, double legs_radius, double front_jump,
                           double line_tol, double line_reach, double cap_distance,
                           double cap_offset, double[:, :] out):
    """The context features of SegmentFeatures(context=True), one scan at a time.

    ``geometry`` is the (n_segments, 6) array of ``segment_geometry_kernel`` (or the
    by-product of ``segment_features_kernel``). ``order[starts[g]:starts[g + 1]]``
    are the segments of scan ``g`` in beam order; ``wrap[g]`` is 1 when that scan
    covers the full circle, so that its first and last segment neighbour each other.
    Per segment, ``geom`` holds:
    centroid x, y, width, chord direction x, y, first point x, y, last point x, y,
    smaller jump (clipped). Columns of ``out`` (it may be columns of a wider array):
    pair_distance, pair_width_ratio, n_near, line_support, neighbour_line_offset,
    pair_jump, n_legs_near. Distances are compared squared; a segment none of whose
    points can lie within ``hypot(line_reach, line_tol)`` of the centroid (known from
    its reach, its largest point distance to its own centroid) is not scanned point
    by point.
    """
    cdef Py_ssize_t n = offsets.shape[0] - 1
    cdef Py_ssize_t g, a, b, i, j, k, p, partner, prv, nxt
    _check_shape("geometry", geometry, n, 6)
    _check_shape("out", out, n, 7)
    if wrap.shape[0] != starts.shape[0] - 1:
        raise ValueError(f"wrap must have {starts.shape[0] - 1} entries (one per scan); "
                         f"got {wrap.shape[0]}.")
    cdef double d, d2, best2, cx, cy, ux, uy, vx, vy, wi, wj, ex, ey, L, sc, so, cnt_line
    cdef double n_near, n_legs
    cdef double near2 = near * near, pair2 = pair_radius * pair_radius
    cdef double legs2 = legs_radius * legs_radius
    cdef double reach_r = sqrt(line_reach * line_reach + line_tol * line_tol)
    cdef double* rad = <double*> malloc(max(n, 1) * sizeof(double))
    cdef double[:, ::1] geom = np.empty((n, 10))
    # the leg-like segments of the scan at hand, in beam order
    cdef Py_ssize_t[::1] legs = np.empty(max(n, 1), dtype=np.intp)
    cdef Py_ssize_t n_leglike
    cdef double jp, jn
    cdef bint ring
    if rad == NULL:
        raise MemoryError()
    try:
        with nogil:
            for i in range(n):
                geom[i, 0] = geometry[i, G_CX]
                geom[i, 1] = geometry[i, G_CY]
                p = offsets[i + 1] - 1
                geom[i, 5] = points[offsets[i], 0]
                geom[i, 6] = points[offsets[i], 1]
                geom[i, 7] = points[p, 0]
                geom[i, 8] = points[p, 1]
                ex = geom[i, 7] - geom[i, 5]
                ey = geom[i, 8] - geom[i, 6]
                L = geometry[i, G_WIDTH]  # hypot(ex, ey)
                geom[i, 2] = L
                if L < 1e-12:
                    L = 1e-12
                geom[i, 3] = ex / L
                geom[i, 4] = ey / L
                jp = geometry[i, G_JUMP_PREV]
                jn = geometry[i, G_JUMP_NEXT]
                d = jp if jp < jn else jn
                if d != d:  # NaN neighbour range
                    d = cap_offset
                geom[i, 9] = d if d < cap_offset else cap_offset
                if geom[i, 9] < -cap_offset:
                    geom[i, 9] = -cap_offset
                rad[i] = geometry[i, G_REACH]
            for g in range(starts.shape[0] - 1):
                # on a full circle the scan's first and last segment are neighbours,
                # so no segment is an end
                ring = wrap[g] and starts[g + 1] - starts[g] > 1
                # partners and n_legs_near look at the leg-like segments only: a list
                # of them spares the loop over all segments a branch on the width
                n_leglike = 0
                for b in range(starts[g], starts[g + 1]):
                    if geom[order[b], 2] < leg_width:
                        legs[n_leglike] = b
                        n_leglike += 1
                for a in range(starts[g], starts[g + 1]):
                    i = order[a]
                    cx = geom[i, 0]
                    cy = geom[i, 1]
                    wi = geom[i, 2]
                    ux = geom[i, 3]
                    uy = geom[i, 4]
                    best2 = INFINITY
                    partner = -1
                    n_near = 0.0
                    n_legs = 0.0
                    cnt_line = 0.0
                    for b in range(starts[g], starts[g + 1]):
                        if b == a:
                            continue
                        j = order[b]
                        vx = geom[j, 0] - cx
                        vy = geom[j, 1] - cy
                        d2 = vx * vx + vy * vy
                        if d2 < near2:
                            n_near += 1.0
                        if d2 < pair2 and sqrt(d2) - rad[j] < reach_r:
                            for p in range(offsets[j], offsets[j + 1]):
                                vx = points[p, 0] - cx
                                vy = points[p, 1] - cy
                                if (fabs(vx * uy - vy * ux) < line_tol
                                        and fabs(vx * ux + vy * uy) < line_reach):
                                    cnt_line += 1.0
                    for k in range(n_leglike):  # in beam order: the first nearest wins
                        b = legs[k]
                        if b == a:
                            continue
                        j = order[b]
                        vx = geom[j, 0] - cx
                        vy = geom[j, 1] - cy
                        d2 = vx * vx + vy * vy
                        if d2 < best2:
                            best2 = d2
                            partner = j
                        if d2 < legs2 and geom[j, 9] < front_jump:
                            n_legs += 1.0
                    if partner >= 0:
                        d = skb_hypot(geom[partner, 0] - cx, geom[partner, 1] - cy)
                        out[i, 0] = d if d < cap_distance else cap_distance
                        wj = geom[partner, 2]
                        if wj < wi:
                            out[i, 1] = wj / (wi if wi > 1e-12 else 1e-12)
                        else:
                            out[i, 1] = wi / (wj if wj > 1e-12 else 1e-12)
                        out[i, 5] = geom[partner, 9]
                    else:
                        out[i, 0] = cap_distance
                        out[i, 1] = 0.0
                        out[i, 5] = cap_offset
                    out[i, 2] = n_near
                    out[i, 3] = cnt_line
                    out[i, 6] = n_legs
                    # line through the previous segment's last and the next one's first
                    # point
                    _beam_neighbours(&order[0], starts[g], starts[g + 1], a, ring, &prv,
                                     &nxt)
                    if prv >= 0 and nxt >= 0:
                        ex = geom[nxt, 5] - geom[prv, 7]
                        ey = geom[nxt, 6] - geom[prv, 8]
                        L = skb_hypot(ex, ey)
                        if L < 1e-12:
                            L = 1e-12
                        sc = (ex * (cy - geom[prv, 8]) - ey * (cx - geom[prv, 7])) / L
                        so = (ex * (-geom[prv, 8]) - ey * (-geom[prv, 7])) / L
                        if so > 0:
                            d = sc
                        elif so < 0:
                            d = -sc
                        else:
                            d = fabs(sc)
                        if d > cap_offset:
                            d = cap_offset
                        elif d < -cap_offset:
                            d = -cap_offset
                        out[i, 4] = d
                    else:
                        out[i, 4] = cap_offset
    finally:
        free(rad)


def score_context_kernel(const double[::1] cx, const double[::1] cy,
                         const cnp.int64_t[::1] order, const cnp.int64_t[::1] starts,
                         const unsigned char[::1] wrap, const double[::1] score,
                         double radius, double no_neighbour, double[:, :] out):
    """The score context of AutoContextClassifier, one scan at a time.

    ``order[starts[g]:starts[g + 1]]`` are the segments of scan ``g`` in beam order
    and ``wrap[g]`` is 1 when the scan covers the full circle (as for
    ``segment_context_kernel``). Columns of ``out``: the largest ``score`` of another
    segment of the scan whose centroid lies within ``radius`` of the segment's (0
    without one), then the larger and the smaller score of the two segments adjacent
    in beam order (``no_neighbour`` for a missing one, at the ends of a partial scan).
    A scan's segments are compared pairwise: a scan holds tens of segments, and the
    pairs cost less than building a search tree per call.
    """
    cdef Py_ssize_t n = cx.shape[0]
    cdef Py_ssize_t g, a, b, i, j, prv, nxt
    cdef double r2 = radius * radius, best, dx, dy, sp, sn
    cdef bint ring
    if cy.shape[0] != n or score.shape[0] != n or order.shape[0] != n:
        raise ValueError(f"cx, cy, score and order must have one entry per segment "
                         f"({n}); got {cy.shape[0]}, {score.shape[0]} and "
                         f"{order.shape[0]}.")
    _check_shape("out", out, n, 3)
    if starts.shape[0] < 1 or starts[0] != 0 or starts[starts.shape[0] - 1] != n:
        raise ValueError(f"starts must run from 0 to {n}.")
    if wrap.shape[0] != starts.shape[0] - 1:
        raise ValueError(f"wrap must have {starts.shape[0] - 1} entries (one per scan); "
                         f"got {wrap.shape[0]}.")
    with nogil:
        for g in range(starts.shape[0] - 1):
            ring = wrap[g] and starts[g + 1] - starts[g] > 1
            for a in range(starts[g], starts[g + 1]):
                i = order[a]
                best = 0.0
                for b in range(starts[g], starts[g + 1]):
                    j = order[b]
                    if j == i:
                        continue
                    dx = cx[j] - cx[i]
                    dy = cy[j] - cy[i]
                    if dx * dx + dy * dy <= r2 and score[j] > best:
                        best = score[j]
                out[i, 0] = best
                _beam_neighbours(&order[0], starts[g], starts[g + 1], a, ring, &prv, &nxt)
                sp = score[prv] if prv >= 0 else no_neighbour
                sn = score[nxt] if nxt >= 0 else no_neighbour
                out[i, 1] = sp if sp > sn else sn
                out[i, 2] = sn if sp > sn else sp


def temporal_score_kernel(const double[::1] cx, const double[::1] cy,
                          const cnp.int64_t[::1] order, const cnp.int64_t[::1] starts,
                          const cnp.int64_t[::1] earlier, const double[::1] score,
                          double radius, double no_scan, double[::1] out):
    """One column of the temporal score context of AutoContextClassifier.

    ``order[starts[g]:starts[g + 1]]`` are the segments of scan ``g`` (as for
    ``score_context_kernel``) and ``earlier[g]`` is the scan (an index into
    ``starts``) whose scores the segments of scan ``g`` look back to, or -1. Each
    segment of scan ``g`` gets the largest ``score`` of a segment of scan
    ``earlier[g]`` whose centroid lies within ``radius`` of its own (0 without one),
    or ``no_scan`` when ``earlier[g]`` is -1. Pairwise, as in the score context: a
    scan holds tens of segments.
    """
    cdef Py_ssize_t n = cx.shape[0]
    cdef Py_ssize_t n_scans = starts.shape[0] - 1
    cdef Py_ssize_t g, e, a, b, i, j
    cdef double r2 = radius * radius, best, dx, dy
    if cy.shape[0] != n or score.shape[0] != n or order.shape[0] != n or out.shape[0] != n:
        raise ValueError(f"cx, cy, score, order and out must have one entry per segment "
                         f"({n}); got {cy.shape[0]}, {score.shape[0]}, {order.shape[0]} "
                         f"and {out.shape[0]}.")
    if n_scans < 0 or starts[0] != 0 or starts[n_scans] != n:
        raise ValueError(f"starts must run from 0 to {n}.")
    if earlier.shape[0] != n_scans:
        raise ValueError(f"earlier must have {n_scans} entries (one per scan); got "
                         f"{earlier.shape[0]}.")
    for g in range(n_scans):
        if not -1 <= earlier[g] < n_scans:
            raise ValueError(f"earlier[{g}] = {earlier[g]} is not a scan index or -1.")
    with nogil:
        for g in range(n_scans):
            e = earlier[g]
            for a in range(starts[g], starts[g + 1]):
                i = order[a]
                if e < 0:
                    out[i] = no_scan
                    continue
                best = 0.0
                for b in range(starts[e], starts[e + 1]):
                    j = order[b]
                    dx = cx[j] - cx[i]
                    dy = cy[j] - cy[i]
                    if dx * dx + dy * dy <= r2 and score[j] > best:
                        best = score[j]
                out[i] = best
