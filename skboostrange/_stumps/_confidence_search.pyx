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


cdef inline void _scan_exact(intp K, intp j0, const double[:, ::1] xs,
                             const int32_t[:, ::1] order,
                             const uint8_t[:, ::1] boundary, intp nv, const double* pw,
                             bint gentle, double tol, double[::1] loss,
                             double[::1] thr, uint8_t[::1] nan_right,
                             double[:, ::1] sums) noexcept nogil:
    # Features j0 .. j0 + K - 1 (K = 1 or 4, all with nv valid rows) in one pass: K
    # independent chains of running sums hide the latency of the gathers.
    cdef intp m = order.shape[1]
    cdef intp k, p, j
    cdef const int32_t* o[4]
    cdef const uint8_t* bd[4]
    cdef const double* row
    cdef double lp[4]
    cdef double ln[4]
    cdef double vp[4]
    cdef double vn[4]
    cdef double np_[4]
    cdef double nn[4]
    cdef double best[4]
    cdef double prev[4]
    cdef double blp[4]
    cdef double bln[4]
    cdef intp pos[4]
    cdef bint has_nan[4]
    cdef double l
    for k in range(K):
        o[k] = &order[j0 + k, 0]
        bd[k] = &boundary[j0 + k, 0]
        lp[k] = 0.0
        ln[k] = 0.0
    # totals of the valid rows and of all rows, as the prefix sums at nv - 1 and m - 1
    for p in range(nv):
        for k in range(K):
            row = pw + 2 * o[k][p]
            lp[k] = lp[k] + row[0]
            ln[k] = ln[k] + row[1]
    for k in range(K):
        vp[k] = lp[k]
        vn[k] = ln[k]
    for p in range(nv, m):
        for k in range(K):
            row = pw + 2 * o[k][p]
            lp[k] = lp[k] + row[0]
            ln[k] = ln[k] + row[1]
    for k in range(K):
        if nv < m:
            np_[k] = lp[k] - vp[k]
            nn[k] = ln[k] - vn[k]
        else:
            np_[k] = 0.0
            nn[k] = 0.0
        has_nan[k] = np_[k] > 0.0 or nn[k] > 0.0
        lp[k] = 0.0
        ln[k] = 0.0
        best[k] = INFINITY
        prev[k] = INFINITY
        pos[k] = -1
        blp[k] = 0.0
        bln[k] = 0.0
    # every threshold: the first lowest criterion, and the best one before it
    for p in range(nv - 1):
        for k in range(K):
            row = pw + 2 * o[k][p]
            lp[k] = lp[k] + row[0]
            ln[k] = ln[k] + row[1]
        for k in range(K):
            if bd[k][p]:
                l = _loss(lp[k], ln[k], vp[k], vn[k], np_[k], nn[k], has_nan[k], gentle)
                if l < best[k]:
                    prev[k] = best[k]
                    best[k] = l
                    pos[k] = p
                    blp[k] = lp[k]
                    bln[k] = ln[k]
    for k in range(K):
        j = j0 + k
        if pos[k] < 0:
            loss[j] = INFINITY
            thr[j] = NAN
            nan_right[j] = 0
            sums[j, 0] = 0.0
            sums[j, 1] = 0.0
        else:
            if prev[k] <= best[k] + tol:
                # an earlier threshold may be within the tolerance: the lowest wins
                _first_within(o[k], bd[k], pw, pos[k], vp[k], vn[k], np_[k], nn[k],
                              has_nan[k], gentle, best[k] + tol, &pos[k], &blp[k],
                              &bln[k])
            loss[j] = best[k]
            thr[j] = _midpoint(xs[j, pos[k]], xs[j, pos[k] + 1])
            nan_right[j] = (_nan_right(blp[k], bln[k], vp[k], vn[k], np_[k], nn[k],
                                       gentle) if has_nan[k] else 0)
            sums[j, 0] = blp[k]
            sums[j, 1] = bln[k]
        sums[j, 2] = vp[k]
        sums[j, 3] = vn[k]
        sums[j, 4] = np_[k]
        sums[j, 5] = nn[k]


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
            _scan_exact(4, j0, xs, order, boundary, nv, pw, gentle, tol, loss, thr,
                        nan_right, sums)
        else:
            for q in range(4):
                if j0 + q < d:
                    _scan_exact(1, j0 + q, xs, order, boundary, n_valid[j0 + q], pw,
                                gentle, tol, loss, thr, nan_right, sums)


def confidence_hist(const uint8_t[:, ::1] binned, const int32_t[::1] rows, bint all_rows,
                    const double[:, ::1] edges, const uint8_t[:, ::1] nonempty,
                    const int32_t[::1] last_bin, const double[:, ::1] w2, bint gentle,
                    double tol, int n_threads, double[::1] loss, double[::1] thr,
                    uint8_t[::1] nan_right, double[:, ::1] sums):
    """confidence_exact over the bins: thresholds are bin edges, bin 255 holds NaN.

    The per-bin class weights are summed in row order (as ``np.bincount`` does), the
    positions are the nonempty bins below the feature's last one.
    """
    cdef intp d = binned.shape[0], n = binned.shape[1], n_act = rows.shape[0]
    cdef intp j, q, b, last, pos, nrow
    cdef int32_t i
    cdef const uint8_t* col
    cdef const double* pw = &w2[0, 0]
    cdef double* H
    cdef double* buf
    cdef double lp, ln, vp, vn, np_, nn, best, bound, l
    cdef bint has_nan
    nrow = n if all_rows else n_act
    with nogil, parallel(num_threads=n_threads):
        H = <double*> malloc((512 + 256) * sizeof(double))
        buf = H + 512
        for j in prange(d, schedule="dynamic"):
            col = &binned[j, 0]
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
            sums[j, 2] = vp
            sums[j, 3] = vn
            sums[j, 4] = np_
            sums[j, 5] = nn
            if pos < 0:
                loss[j] = INFINITY
                thr[j] = NAN
                nan_right[j] = 0
                sums[j, 0] = 0.0
                sums[j, 1] = 0.0
            else:
                lp = 0.0
                ln = 0.0
                for b in range(pos + 1):
                    lp = lp + H[2 * b]
                    ln = ln + H[2 * b + 1]
                loss[j] = best
                thr[j] = edges[j, pos]
                nan_right[j] = _nan_right(lp, ln, vp, vn, np_, nn, gentle) if has_nan else 0
                sums[j, 0] = lp
                sums[j, 1] = ln
        free(H)
