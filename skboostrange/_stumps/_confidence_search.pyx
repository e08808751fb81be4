# Confidence-rated split search of the stump engine (Real and Gentle AdaBoost).
#
# A confidence-rated stump is scored by a sum over its two sides of a function of the
# side's class weights (W+, W-): ``2 sqrt(W+ W-)`` (Real AdaBoost's normaliser Z) or
# ``4 W+ W- / (W+ + W-)`` (Gentle AdaBoost's weighted squared error). Per feature, one
# pass of running sums of (W+, W-) along the presorted order (exact mode) or over the
# bins (histogram mode) scores every threshold in registers; NaN rows go to the side
# that gives the lower criterion.
#
# The criterion of a position is computed with the same floating-point operations, in
# the same order, as the vectorised numpy formulation (prefix sums by sequential
# addition, ``max(W+ W-, 0)``, ``max(W+ + W-, tiny)``), so the results are
# bit-for-bit those of that formulation. Each feature is handled by one thread from
# start to end, which makes the result independent of the number of threads.

from cython.parallel cimport parallel, prange
from libc.math cimport INFINITY, NAN, sqrt
from libc.stdint cimport int32_t, uint8_t
from libc.stdlib cimport free, malloc

ctypedef Py_ssize_t intp

#: The smallest normal double: the floor of a side's total weight in the Gentle
#: criterion (an empty side scores 0 / tiny = 0).
cdef double TINY = 2.2250738585072014e-308


cdef inline double _midpoint(double a, double b) noexcept nogil:
    # A threshold strictly between a < b such that a <= thr < b holds in floating point.
    cdef double m = a + (b - a) * 0.5
    if m >= b:
        m = a
    return m


cdef inline double _side(double a, double b, bint gentle) noexcept nogil:
    # One side's share of the criterion from its class weights (a, b) = (W+, W-).
    # Prefix sums may round a zero weight to about -1e-17: the product is clipped to 0.
    cdef double x = a * b
    cdef double t
    if not x > 0.0:
        x = 0.0
    if gentle:
        t = a + b
        if not t > TINY:
            t = TINY
        return (x * 4.0) / t
    return sqrt(x) * 2.0


cdef inline double _loss(double lp, double ln, double vp, double vn, double np_,
                         double nn, bint has_nan, bint gentle) noexcept nogil:
    # The criterion with left sums (lp, ln), valid totals (vp, vn) and NaN totals
    # (np_, nn); with NaN weight, the better of NaN left and NaN right.
    cdef double rp = vp - lp, rn = vn - ln
    cdef double a, b
    if not has_nan:
        return _side(lp, ln, gentle) + _side(rp, rn, gentle)
    a = _side(lp + np_, ln + nn, gentle) + _side(rp, rn, gentle)
    b = _side(lp, ln, gentle) + _side(rp + np_, rn + nn, gentle)
    return b if b < a else a


cdef inline bint _below(double a, double b, double c, double d, double cut,
                        bint gentle) noexcept nogil:
    # A division- and root-free test, conservative: False only when the criterion of
    # sides (a, b) | (c, d) is certainly above ``cut``, which is the best criterion so
    # far plus the tolerance, inflated by a relative margin far above the rounding
    # errors of the test and of the criterion.
    # Real: sqrt(P) + sqrt(Q) < cut  <=>  4 P Q < (cut^2 - P - Q)^2 and cut^2 > P + Q,
    #       with P = 4 max(a b, 0) and Q = 4 max(c d, 0);
    # Gentle: P / S + Q / T < cut  <=>  P T + Q S < cut S T (S, T > 0), with the
    #       floored side totals S and T (tested only where S T cannot underflow).
    cdef double x = a * b, y = c * d, s, t, r
    if not x > 0.0:
        x = 0.0
    if not y > 0.0:
        y = 0.0
    x = x * 4.0
    y = y * 4.0
    if gentle:
        s = a + b
        t = c + d
        if not (s > 1e-150 and t > 1e-150):
            return True
        return x * t + y * s < cut * s * t
    r = cut * cut - x - y
    return r > 0.0 and 4.0 * x * y < r * r


cdef inline bint _may_beat(double lp, double ln, double vp, double vn, double np_,
                           double nn, bint has_nan, bint gentle,
                           double cut) noexcept nogil:
    # _below for the split (with NaN left or right when the NaN rows weigh something)
    cdef double rp = vp - lp, rn = vn - ln
    if not has_nan:
        return _below(lp, ln, rp, rn, cut, gentle)
    return (_below(lp + np_, ln + nn, rp, rn, cut, gentle)
            or _below(lp, ln, rp + np_, rn + nn, cut, gentle))


#: Relative margin of the pruning bound (the rounding errors are below 1e-15).
cdef double MARGIN = 1e-9


cdef inline uint8_t _nan_right(double lp, double ln, double vp, double vn, double np_,
                               double nn, bint gentle) noexcept nogil:
    # Does NaN right give the strictly lower criterion (left on a tie)?
    cdef double rp = vp - lp, rn = vn - ln
    cdef double a = _side(lp + np_, ln + nn, gentle) + _side(rp, rn, gentle)
    cdef double b = _side(lp, ln, gentle) + _side(rp + np_, rn + nn, gentle)
    return b < a


cdef inline void _first_within(const int32_t* o, const uint8_t* bd, const double* pw,
                               intp stop, double vp, double vn, double np_, double nn,
                               bint has_nan, bint gentle, double bound, intp* pos,
                               double* blp, double* bln) noexcept nogil:
    # The lowest position below ``stop`` whose criterion is <= bound (leaves pos, blp,
    # bln unchanged when there is none): the tie rule, rescanned only when a position
    # before the best one may lie within the tolerance of the best.
    cdef double lp = 0.0, ln = 0.0
    cdef const double* row
    cdef intp p
    for p in range(stop):
        row = pw + 2 * o[p]
        lp = lp + row[0]
        ln = ln + row[1]
        if bd[p] and _loss(lp, ln, vp, vn, np_, nn, has_nan, gentle) <= bound:
            pos[0] = p
            blp[0] = lp
            bln[0] = ln
            return


cdef struct _Feature:
    # The running state of one feature's scan.
    const int32_t* o       # presorted rows
    const uint8_t* bd      # boundaries between distinct values
    double lp, ln          # running sums (W+, W-)
    double vp, vn          # totals of the valid rows
    double np_, nn         # totals of the NaN rows
    double best, prev      # lowest criterion so far, and the one before it
    double cut             # the pruning bound: (best + tol) (1 + MARGIN)
    double blp, bln        # running sums at the best position
    intp pos               # the best position, -1 for none
    bint has_nan


cdef inline void _start(_Feature* f, const int32_t* o, const uint8_t* bd) noexcept nogil:
    f.o = o
    f.bd = bd
    f.lp = 0.0
    f.ln = 0.0


cdef inline void _add(_Feature* f, intp p, const double* pw) noexcept nogil:
    cdef const double* row = pw + 2 * f.o[p]
    f.lp = f.lp + row[0]
    f.ln = f.ln + row[1]


cdef inline void _set_valid(_Feature* f) noexcept nogil:
    f.vp = f.lp
    f.vn = f.ln


cdef inline void _set_totals(_Feature* f, bint any_nan) noexcept nogil:
    # NaN totals as (all rows) - (valid rows), as the prefix sums give them
    if any_nan:
        f.np_ = f.lp - f.vp
        f.nn = f.ln - f.vn
    else:
        f.np_ = 0.0
        f.nn = 0.0
    f.has_nan = f.np_ > 0.0 or f.nn > 0.0
    f.lp = 0.0
    f.ln = 0.0
    f.best = INFINITY
    f.prev = INFINITY
    f.cut = INFINITY
    f.pos = -1
    f.blp = 0.0
    f.bln = 0.0


cdef inline void _consider(_Feature* f, intp p, bint gentle, double tol) noexcept nogil:
    # Score position p (after _add): the criterion is computed only where a cheap bound
    # does not rule out that it is within the tolerance of the best so far. The
    # positions left out can be neither the best nor tied with it, so the result is
    # that of scoring all of them.
    cdef double l
    if f.bd[p] and _may_beat(f.lp, f.ln, f.vp, f.vn, f.np_, f.nn, f.has_nan, gentle,
                             f.cut):
        l = _loss(f.lp, f.ln, f.vp, f.vn, f.np_, f.nn, f.has_nan, gentle)
        if l < f.best:
            f.prev = f.best
            f.best = l
            f.pos = p
            f.blp = f.lp
            f.bln = f.ln
            f.cut = (l + tol) * (1.0 + MARGIN)


cdef inline void _store(intp j, double best, double threshold, uint8_t nan_r, double lp,
                        double ln, double vp, double vn, double np_, double nn,
                        double[::1] loss, double[::1] thr, uint8_t[::1] nan_right,
                        double[:, ::1] sums) noexcept nogil:
    """Feature ``j``'s result: its loss, threshold and NaN side, and the class weights
    left of the threshold, of the valid values and of the NaNs (no stump: INFINITY,
    NaN, 0 and no weight on the left)."""
    loss[j] = best
    thr[j] = threshold
    nan_right[j] = nan_r
    sums[j, 0] = lp
    sums[j, 1] = ln
    sums[j, 2] = vp
    sums[j, 3] = vn
    sums[j, 4] = np_
    sums[j, 5] = nn


cdef inline void _finish(_Feature* f, intp j, const double[:, ::1] xs, const double* pw,
                         bint gentle, double tol, double[::1] loss, double[::1] thr,
                         uint8_t[::1] nan_right, double[:, ::1] sums) noexcept nogil:
    if f.pos < 0:
        _store(j, INFINITY, NAN, 0, 0.0, 0.0, f.vp, f.vn, f.np_, f.nn, loss, thr,
               nan_right, sums)
        return
    if f.prev <= f.best + tol:
        # an earlier threshold may be within the tolerance: the lowest wins
        _first_within(f.o, f.bd, pw, f.pos, f.vp, f.vn, f.np_, f.nn, f.has_nan,
                      gentle, f.best + tol, &f.pos, &f.blp, &f.bln)
    _store(j, f.best, _midpoint(xs[j, f.pos], xs[j, f.pos + 1]),
           _nan_right(f.blp, f.bln, f.vp, f.vn, f.np_, f.nn, gentle) if f.has_nan else 0,
           f.blp, f.bln, f.vp, f.vn, f.np_, f.nn, loss, thr, nan_right, sums)


cdef void _scan_one(intp j, const double[:, ::1] xs, const int32_t[:, ::1] order,
                    const uint8_t[:, ::1] boundary, intp nv, const double* pw,
                    bint gentle, double tol, double[::1] loss, double[::1] thr,
                    uint8_t[::1] nan_right, double[:, ::1] sums) noexcept nogil:
    cdef intp m = order.shape[1], p
    cdef _Feature f
    _start(&f, &order[j, 0], &boundary[j, 0])
    for p in range(nv):
        _add(&f, p, pw)
    _set_valid(&f)
    for p in range(nv, m):
        _add(&f, p, pw)
    _set_totals(&f, nv < m)
    for p in range(nv - 1):
        _add(&f, p, pw)
        _consider(&f, p, gentle, tol)
    _finish(&f, j, xs, pw, gentle, tol, loss, thr, nan_right, sums)


cdef void _scan_four(intp j, const double[:, ::1] xs, const int32_t[:, ::1] order,
                     const uint8_t[:, ::1] boundary, intp nv, const double* pw,
                     bint gentle, double tol, double[::1] loss, double[::1] thr,
                     uint8_t[::1] nan_right, double[:, ::1] sums) noexcept nogil:
    # _scan_one for features j .. j + 3, all with nv valid rows, in one pass: four
    # independent chains of running sums hide the latency of the gathers.
    cdef intp m = order.shape[1], p
    cdef _Feature f0, f1, f2, f3
    _start(&f0, &order[j, 0], &boundary[j, 0])
    _start(&f1, &order[j + 1, 0], &boundary[j + 1, 0])
    _start(&f2, &order[j + 2, 0], &boundary[j + 2, 0])
    _start(&f3, &order[j + 3, 0], &boundary[j + 3, 0])
    for p in range(nv):
        _add(&f0, p, pw)
        _add(&f1, p, pw)
        _add(&f2, p, pw)
        _add(&f3, p, pw)
    _set_valid(&f0)
    _set_valid(&f1)
    _set_valid(&f2)
    _set_valid(&f3)
    for p in range(nv, m):
        _add(&f0, p, pw)
        _add(&f1, p, pw)
        _add(&f2, p, pw)
        _add(&f3, p, pw)
    _set_totals(&f0, nv < m)
    _set_totals(&f1, nv < m)
    _set_totals(&f2, nv < m)
    _set_totals(&f3, nv < m)
    for p in range(nv - 1):
        _add(&f0, p, pw)
        _add(&f1, p, pw)
        _add(&f2, p, pw)
        _add(&f3, p, pw)
        _consider(&f0, p, gentle, tol)
        _consider(&f1, p, gentle, tol)
        _consider(&f2, p, gentle, tol)
        _consider(&f3, p, gentle, tol)
    _finish(&f0, j, xs, pw, gentle, tol, loss, thr, nan_right, sums)
    _finish(&f1, j + 1, xs, pw, gentle, tol, loss, thr, nan_right, sums)
    _finish(&f2, j + 2, xs, pw, gentle, tol, loss, thr, nan_right, sums)
    _finish(&f3, j + 3, xs, pw, gentle, tol, loss, thr, nan_right, sums)


def confidence_exact(const double[:, ::1] xs, const int32_t[:, ::1] order,
                     const uint8_t[:, ::1] boundary, const int32_t[::1] n_valid,
                     const double[:, ::1] w2, bint gentle, double tol, int n_threads,
                     double[::1] loss, double[::1] thr, uint8_t[::1] nan_right,
                     double[:, ::1] sums):
    """The best confidence-rated split of every feature over the presorted rows.

    ``w2[i] = (W+, W-)`` of row i (one of the two is 0). Per feature: the lowest
    criterion over the thresholds (``loss``, +inf without threshold), the lowest
    threshold whose criterion is within ``tol`` of it (``thr``), whether NaN goes right
    there (``nan_right``, strictly lower criterion; 0 when the NaN rows weigh nothing)
    and ``sums[j] = (left W+, left W-, valid W+, valid W-, NaN W+, NaN W-)`` at it.
    Four features with equal valid counts are scanned together.
    """
    cdef intp d = order.shape[0]
    cdef intp n_groups = (d + 3) // 4
    cdef intp g, j0, q, nv
    cdef const double* pw = &w2[0, 0]
    for g in prange(n_groups, nogil=True, num_threads=n_threads, schedule="dynamic"):
        j0 = 4 * g
        nv = n_valid[j0]
        if (j0 + 3 < d and nv == n_valid[j0 + 1] and nv == n_valid[j0 + 2]
                and nv == n_valid[j0 + 3]):
            _scan_four(j0, xs, order, boundary, nv, pw, gentle, tol, loss, thr,
                       nan_right, sums)
        else:
            for q in range(4):
                if j0 + q < d:
                    _scan_one(j0 + q, xs, order, boundary, n_valid[j0 + q], pw,
                              gentle, tol, loss, thr, nan_right, sums)


def confidence_hist(const uint8_t[:, ::1] binned, const int32_t[::1] rows, bint all_rows,
                    const double[:, ::1] edges, const uint8_t[:, ::1] nonempty,
                    const int32_t[::1] last_bin, const double[:, ::1] w2, bint gentle,
                    double tol, int n_threads, double[::1] loss, double[::1] thr,
                    uint8_t[::1] nan_right, double[:, ::1] sums, double[:, ::1] hist,
                    bint rebuild, double scale_pos, double scale_neg,
                    const int32_t[::1] changed, const double[:, ::1] delta):
    """confidence_exact over the bins: thresholds are bin edges, bin 255 holds NaN.

    ``hist[j]`` keeps feature j's per-bin class weights (``hist[j, 2 b]`` W+ and
    ``hist[j, 2 b + 1]`` W- of bin b) between queries. ``rebuild``: they are summed
    afresh over the rows in row order (as ``np.bincount`` does). Otherwise they are
    those of an earlier query whose weights times ``scale_pos`` and ``scale_neg`` are
    this one's except on the rows ``changed``, where ``delta`` (one column per class)
    is added. The positions are the nonempty bins below the feature's last one.
    """
    cdef intp d = binned.shape[0], n = binned.shape[1], n_act = rows.shape[0]
    cdef intp j, q, b, last, pos, nrow, n_ch = changed.shape[0]
    cdef int32_t i
    cdef const uint8_t* col
    cdef const double* pw = &w2[0, 0]
    cdef double* H
    cdef double* buf
    cdef double lp, ln, vp, vn, np_, nn, best, bound, l
    cdef bint has_nan
    nrow = n if all_rows else n_act
    with nogil, parallel(num_threads=n_threads):
        buf = <double*> malloc(256 * sizeof(double))
        for j in prange(d, schedule="dynamic"):
            col = &binned[j, 0]
            H = &hist[j, 0]
            if rebuild:
                for q in range(512):
                    H[q] = 0.0
                if all_rows:
                    for q in range(n):
                        b = 2 * col[q]
                        H[b] += pw[2 * q]
                        H[b + 1] += pw[2 * q + 1]
                else:
                    for q in range(n_act):
                        i = rows[q]
                        b = 2 * col[i]
                        H[b] += pw[2 * i]
                        H[b + 1] += pw[2 * i + 1]
            else:
                for q in range(256):
                    H[2 * q] = H[2 * q] * scale_pos
                    H[2 * q + 1] = H[2 * q + 1] * scale_neg
                for q in range(n_ch):
                    b = 2 * col[changed[q]]
                    H[b] += delta[q, 0]
                    H[b + 1] += delta[q, 1]
            # H[2 b] holds W+ and H[2 b + 1] W- of bin b
            vp = 0.0
            vn = 0.0
            for b in range(255):
                vp = vp + H[2 * b]
                vn = vn + H[2 * b + 1]
            np_ = H[510]
            nn = H[511]
            has_nan = np_ > 0.0 or nn > 0.0
            last = last_bin[j]
            lp = 0.0
            ln = 0.0
            best = INFINITY
            for b in range(last):
                lp = lp + H[2 * b]
                ln = ln + H[2 * b + 1]
                l = INFINITY
                if nonempty[j, b]:
                    l = _loss(lp, ln, vp, vn, np_, nn, has_nan, gentle)
                    if l < best:
                        best = l
                buf[b] = l
            pos = -1
            if best < INFINITY:
                bound = best + tol
                for b in range(last):
                    if buf[b] <= bound:
                        pos = b
                        break
            if pos < 0:
                _store(j, INFINITY, NAN, 0, 0.0, 0.0, vp, vn, np_, nn, loss, thr,
                       nan_right, sums)
            else:
                lp = 0.0
                ln = 0.0
                for b in range(pos + 1):
                    lp = lp + H[2 * b]
                    ln = ln + H[2 * b + 1]
                _store(j, best, edges[j, pos],
                       _nan_right(lp, ln, vp, vn, np_, nn, gentle) if has_nan else 0,
                       lp, ln, vp, vn, np_, nn, loss, thr, nan_right, sums)
        free(buf)
