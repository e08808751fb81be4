# Split search of the stump engine: the best threshold of every feature.
#
# Exact mode scans rows presorted once per fit (see _presort.pyx); histogram mode scans
# per-bin sums of the binned columns (see _binning.pyx). Both come in a halfline form
# (the heaviest region {x > thr} or {x <= thr} for one or more weight columns) and a
# SAMME form (the two-leaf stump that classifies the most weight correctly, each leaf
# predicting its heaviest class). Every search is one pass of running sums per feature.
# Features are independent, so the outer loop runs in OpenMP threads; each feature is
# handled by one thread from start to end, which makes the result independent of the
# number of threads.

from cython.parallel cimport parallel, prange
from libc.math cimport INFINITY, NAN
from libc.stdint cimport int32_t, uint8_t
from libc.stdlib cimport free, malloc

ctypedef Py_ssize_t intp


cdef inline double _midpoint(double a, double b) noexcept nogil:
    # A threshold strictly between a < b such that a <= thr < b holds in floating point.
    cdef double m = a + (b - a) * 0.5
    if m >= b:
        m = a
    return m


cdef struct _Best1:
    double gain
    intp pos
    uint8_t right


cdef inline _Best1 _no_best() noexcept nogil:
    cdef _Best1 b
    b.gain = -INFINITY
    b.pos = -1
    b.right = 0
    return b


cdef inline void _update(_Best1* b, double l, double tt, double tol, intp p) noexcept nogil:
    cdef double r = tt - l
    if r > b.gain + tol:
        b.gain = r
        b.pos = p
        b.right = 1
    if l > b.gain + tol:
        b.gain = l
        b.pos = p
        b.right = 0


cdef inline double _nan_mass(const int32_t* o, intp nv, intp n_act,
                             const double* v) noexcept nogil:
    cdef double nm = 0.0
    cdef intp p
    for p in range(nv, n_act):
        nm = nm + v[o[p]]
    return nm


def halfline_gains_1(const int32_t[:, ::1] order, const uint8_t[:, ::1] boundary,
                     const int32_t[::1] n_valid, const double[::1] v, double total,
                     int n_threads, double[::1] gain_right, double[::1] gain_left,
                     double[::1] nan_mass):
    """The best summed weight of {x > thr} and of {x <= thr} per feature, no positions.

    Without positions the inner loop is a running sum with a running min and max (the
    best right region is ``total - min``, the best left one ``max``), which the
    compiler keeps in registers without branches on the bests; ``locate_1`` finds the
    threshold afterwards, for the features that need one. -inf where a feature has no
    threshold. Four features with equal valid counts are scanned together.
    """
    cdef intp d = order.shape[0], n_act = order.shape[1]
    cdef intp n_groups = (d + 3) // 4
    cdef intp g, j, j0, p, nv, q
    cdef double l0, l1, l2, l3, mn0, mn1, mn2, mn3, mx0, mx1, mx2, mx3
    cdef double nm0, nm1, nm2, nm3
    cdef const int32_t* o0
    cdef const int32_t* o1
    cdef const int32_t* o2
    cdef const int32_t* o3
    cdef const uint8_t* d0
    cdef const uint8_t* d1
    cdef const uint8_t* d2
    cdef const uint8_t* d3
    cdef const double* pv = &v[0]
    for g in prange(n_groups, nogil=True, num_threads=n_threads, schedule="dynamic"):
        j0 = 4 * g
        if (j0 + 3 < d and n_valid[j0] == n_valid[j0 + 1] and
                n_valid[j0] == n_valid[j0 + 2] and n_valid[j0] == n_valid[j0 + 3]):
            nv = n_valid[j0]
            o0 = &order[j0, 0]
            o1 = &order[j0 + 1, 0]
            o2 = &order[j0 + 2, 0]
            o3 = &order[j0 + 3, 0]
            d0 = &boundary[j0, 0]
            d1 = &boundary[j0 + 1, 0]
            d2 = &boundary[j0 + 2, 0]
            d3 = &boundary[j0 + 3, 0]
            l0 = 0.0
            l1 = 0.0
            l2 = 0.0
            l3 = 0.0
            mn0 = INFINITY
            mn1 = INFINITY
            mn2 = INFINITY
            mn3 = INFINITY
            mx0 = -INFINITY
            mx1 = -INFINITY
            mx2 = -INFINITY
            mx3 = -INFINITY
            for p in range(nv - 1):
                l0 = l0 + pv[o0[p]]
                l1 = l1 + pv[o1[p]]
                l2 = l2 + pv[o2[p]]
                l3 = l3 + pv[o3[p]]
                if d0[p]:
                    mn0 = l0 if l0 < mn0 else mn0
                    mx0 = l0 if l0 > mx0 else mx0
                if d1[p]:
                    mn1 = l1 if l1 < mn1 else mn1
                    mx1 = l1 if l1 > mx1 else mx1
                if d2[p]:
                    mn2 = l2 if l2 < mn2 else mn2
                    mx2 = l2 if l2 > mx2 else mx2
                if d3[p]:
                    mn3 = l3 if l3 < mn3 else mn3
                    mx3 = l3 if l3 > mx3 else mx3
            nm0 = _nan_mass(o0, nv, n_act, pv)
            nm1 = _nan_mass(o1, nv, n_act, pv)
            nm2 = _nan_mass(o2, nv, n_act, pv)
            nm3 = _nan_mass(o3, nv, n_act, pv)
            _gains_out(j0, nm0, mn0, mx0, total, gain_right, gain_left, nan_mass)
            _gains_out(j0 + 1, nm1, mn1, mx1, total, gain_right, gain_left, nan_mass)
            _gains_out(j0 + 2, nm2, mn2, mx2, total, gain_right, gain_left, nan_mass)
            _gains_out(j0 + 3, nm3, mn3, mx3, total, gain_right, gain_left, nan_mass)
        else:
            for q in range(4):
                j = j0 + q
                if j >= d:
                    break
                nv = n_valid[j]
                o0 = &order[j, 0]
                d0 = &boundary[j, 0]
                l0 = 0.0
                mn0 = INFINITY
                mx0 = -INFINITY
                for p in range(nv - 1):
                    l0 = l0 + pv[o0[p]]
                    if d0[p]:
                        mn0 = l0 if l0 < mn0 else mn0
                        mx0 = l0 if l0 > mx0 else mx0
                nm0 = _nan_mass(o0, nv, n_act, pv)
                _gains_out(j, nm0, mn0, mx0, total, gain_right, gain_left, nan_mass)


cdef inline void _gains_4_one(const int32_t* o, const uint8_t* bd, intp nv, intp n_act,
                              const double* pv, double* lo, double* hi,
                              double* nm) noexcept nogil:
    # one feature, four weight columns: lowest / highest partial sum at a threshold and
    # the NaN rows' summed weight per column
    cdef intp p
    cdef double l0 = 0.0, l1 = 0.0, l2 = 0.0, l3 = 0.0
    cdef double a0 = INFINITY, a1 = INFINITY, a2 = INFINITY, a3 = INFINITY
    cdef double b0 = -INFINITY, b1 = -INFINITY, b2 = -INFINITY, b3 = -INFINITY
    cdef const double* row
    for p in range(nv - 1):
        row = pv + 4 * o[p]
        l0 = l0 + row[0]
        l1 = l1 + row[1]
        l2 = l2 + row[2]
        l3 = l3 + row[3]
        if bd[p]:
            a0 = l0 if l0 < a0 else a0
            a1 = l1 if l1 < a1 else a1
            a2 = l2 if l2 < a2 else a2
            a3 = l3 if l3 < a3 else a3
            b0 = l0 if l0 > b0 else b0
            b1 = l1 if l1 > b1 else b1
            b2 = l2 if l2 > b2 else b2
            b3 = l3 if l3 > b3 else b3
    lo[0] = a0
    lo[1] = a1
    lo[2] = a2
    lo[3] = a3
    hi[0] = b0
    hi[1] = b1
    hi[2] = b2
    hi[3] = b3
    _nan_mass_4(o, nv, n_act, pv, nm)


cdef inline void _nan_mass_4(const int32_t* o, intp nv, intp n_act, const double* pv,
                             double* nm) noexcept nogil:
    cdef intp p
    cdef double l0 = 0.0, l1 = 0.0, l2 = 0.0, l3 = 0.0
    cdef const double* row
    for p in range(nv, n_act):
        row = pv + 4 * o[p]
        l0 = l0 + row[0]
        l1 = l1 + row[1]
        l2 = l2 + row[2]
        l3 = l3 + row[3]
    nm[0] = l0
    nm[1] = l1
    nm[2] = l2
    nm[3] = l3


cdef inline void _gains_4_two(const int32_t* o, const uint8_t* bd, const int32_t* u,
                              const uint8_t* be, intp nv, intp n_act, const double* pv,
                              double* lo, double* hi, double* nm) noexcept nogil:
    # two features with the same valid count (rows of lo / hi / nm 4 apart), four
    # columns each: eight independent running sums in flight. Each feature's sums,
    # minima and maxima are formed in the same order as by _gains_4_one, so the results
    # are the same bit for bit
    cdef intp p
    cdef double l0 = 0.0, l1 = 0.0, l2 = 0.0, l3 = 0.0
    cdef double m0 = 0.0, m1 = 0.0, m2 = 0.0, m3 = 0.0
    cdef double a0 = INFINITY, a1 = INFINITY, a2 = INFINITY, a3 = INFINITY
    cdef double b0 = -INFINITY, b1 = -INFINITY, b2 = -INFINITY, b3 = -INFINITY
    cdef double c0 = INFINITY, c1 = INFINITY, c2 = INFINITY, c3 = INFINITY
    cdef double e0 = -INFINITY, e1 = -INFINITY, e2 = -INFINITY, e3 = -INFINITY
    cdef const double* row
    cdef const double* rw
    for p in range(nv - 1):
        row = pv + 4 * o[p]
        rw = pv + 4 * u[p]
        l0 = l0 + row[0]
        l1 = l1 + row[1]
        l2 = l2 + row[2]
        l3 = l3 + row[3]
        m0 = m0 + rw[0]
        m1 = m1 + rw[1]
        m2 = m2 + rw[2]
        m3 = m3 + rw[3]
        if bd[p]:
            a0 = l0 if l0 < a0 else a0
            a1 = l1 if l1 < a1 else a1
            a2 = l2 if l2 < a2 else a2
            a3 = l3 if l3 < a3 else a3
            b0 = l0 if l0 > b0 else b0
            b1 = l1 if l1 > b1 else b1
            b2 = l2 if l2 > b2 else b2
            b3 = l3 if l3 > b3 else b3
        if be[p]:
            c0 = m0 if m0 < c0 else c0
            c1 = m1 if m1 < c1 else c1
            c2 = m2 if m2 < c2 else c2
            c3 = m3 if m3 < c3 else c3
            e0 = m0 if m0 > e0 else e0
            e1 = m1 if m1 > e1 else e1
            e2 = m2 if m2 > e2 else e2
            e3 = m3 if m3 > e3 else e3
    lo[0] = a0
    lo[1] = a1
    lo[2] = a2
    lo[3] = a3
    hi[0] = b0
    hi[1] = b1
    hi[2] = b2
    hi[3] = b3
    lo[4] = c0
    lo[5] = c1
    lo[6] = c2
    lo[7] = c3
    hi[4] = e0
    hi[5] = e1
    hi[6] = e2
    hi[7] = e3
    _nan_mass_4(o, nv, n_act, pv, nm)
    _nan_mass_4(u, nv, n_act, pv, nm + 4)


def halfline_gains_4(const int32_t[:, ::1] order, const uint8_t[:, ::1] boundary,
                     const int32_t[::1] n_valid, const double[:, ::1] v4, int n_threads,
                     double[:, ::1] low, double[:, ::1] high, double[:, ::1] nan_mass):
    """halfline_gains_1 for four weight columns at once (``v4`` of shape (n, 4)).

    The four weights of a row share a cache line and their running sums are
    independent, so one pass costs far less than four; two features with the same
    valid count are scanned together (eight running sums in flight, as
    halfline_gains_1 keeps four), each with the arithmetic of a feature scanned alone.
    Per feature and column: the lowest and highest partial sum at a threshold (+inf /
    -inf without threshold) and the NaN rows' summed weight.
    """
    cdef intp d = order.shape[0], n_act = order.shape[1]
    cdef intp n_pairs = (d + 1) // 2
    cdef intp g, j, j0
    cdef const double* pv = &v4[0, 0]
    for g in prange(n_pairs, nogil=True, num_threads=n_threads, schedule="dynamic"):
        j0 = 2 * g
        if j0 + 1 < d and n_valid[j0] == n_valid[j0 + 1]:
            _gains_4_two(&order[j0, 0], &boundary[j0, 0], &order[j0 + 1, 0],
                         &boundary[j0 + 1, 0], n_valid[j0], n_act, pv,
                         &low[j0, 0], &high[j0, 0], &nan_mass[j0, 0])
        else:
            for j in range(j0, min(j0 + 2, d)):
                _gains_4_one(&order[j, 0], &boundary[j, 0], n_valid[j], n_act, pv,
                             &low[j, 0], &high[j, 0], &nan_mass[j, 0])


cdef inline void _gains_out(intp j, double nm, double mn, double mx, double total,
                            double[::1] gain_right, double[::1] gain_left,
                            double[::1] nan_mass) noexcept nogil:
    nan_mass[j] = nm
    if mx == -INFINITY:  # no boundary: no threshold
        gain_right[j] = -INFINITY
        gain_left[j] = -INFINITY
    else:
        gain_right[j] = total - nm - mn
        gain_left[j] = mx


def locate_1(const double[:, ::1] xs, const int32_t[:, ::1] order,
             const uint8_t[:, ::1] boundary, const int32_t[::1] n_valid,
             const double[::1] v, double total, double tol, intp j):
    """The threshold of feature j's best region by the engine's tie rule: scanning the
    thresholds upwards, a region replaces the best so far only when it beats it by
    more than ``tol``, and {x > thr} is tried before {x <= thr} (so the lowest
    threshold wins ties, right before left).

    Returns (gain without the NaN mass, threshold, right); gain -inf when none.
    """
    cdef intp nv = n_valid[j], n_act = xs.shape[1]
    cdef const int32_t* o = &order[j, 0]
    cdef const double* pv = &v[0]
    cdef _Best1 b = _no_best()
    cdef double l = 0.0, tt
    cdef intp p
    with nogil:
        tt = total - _nan_mass(o, nv, n_act, pv)
        for p in range(nv - 1):
            l = l + pv[o[p]]
            if boundary[j, p]:
                _update(&b, l, tt, tol, p)
    if b.pos < 0:
        return -INFINITY, NAN, False
    return b.gain, _midpoint(xs[j, b.pos], xs[j, b.pos + 1]), bool(b.right)


def halfline_hist_1(const uint8_t[:, ::1] binned, const int32_t[::1] rows, bint all_rows,
                    const double[:, ::1] edges, const uint8_t[:, ::1] nonempty,
                    const int32_t[::1] last_bin, const double[::1] v, double tol,
                    int n_threads, double[::1] gain, double[::1] thr, uint8_t[::1] right,
                    double[::1] nan_mass):
    """halfline_hist for a single weight column.

    Two interleaved histograms (even and odd rows) halve the stalls of consecutive rows
    falling into the same bin.
    """
    cdef intp d = binned.shape[0], n = binned.shape[1], n_act = rows.shape[0]
    cdef intp j, q, b, last
    cdef const uint8_t* col
    cdef double* H
    cdef double l, tt
    cdef _Best1 bst
    with nogil, parallel(num_threads=n_threads):
        H = <double*> malloc(512 * sizeof(double))
        for j in prange(d, schedule="dynamic"):
            col = &binned[j, 0]
            for q in range(512):
                H[q] = 0.0
            if all_rows:
                for q in range(0, n - 1, 2):
                    H[col[q]] += v[q]
                    H[256 + col[q + 1]] += v[q + 1]
                if n % 2:
                    H[col[n - 1]] += v[n - 1]
            else:
                for q in range(n_act):
                    H[col[rows[q]]] += v[rows[q]]
            for b in range(256):
                H[b] += H[256 + b]
            last = last_bin[j]
            tt = 0.0
            for b in range(last + 1):
                tt = tt + H[b]
            bst = _no_best()
            l = 0.0
            for b in range(last):
                l = l + H[b]
                if nonempty[j, b]:
                    _update(&bst, l, tt, tol, b)
            nan_mass[j] = H[255]
            if bst.pos < 0:
                gain[j] = -INFINITY
                thr[j] = NAN
                right[j] = 0
            else:
                gain[j] = bst.gain + (H[255] if H[255] > 0 else 0.0)
                thr[j] = edges[j, bst.pos]
                right[j] = bst.right
        free(H)


def halfline_hist(const uint8_t[:, ::1] binned, const int32_t[::1] rows,
                  const double[:, ::1] edges, const uint8_t[:, ::1] nonempty,
                  const int32_t[::1] last_bin, const double[:, ::1] v,
                  const double[::1] tol, int n_threads,
                  double[:, ::1] gain, double[:, ::1] thr, uint8_t[:, ::1] right,
                  double[:, ::1] nan_mass):
    """Histogram version of halfline_exact: thresholds are bin edges; bin 255 is NaN."""
    cdef intp d = binned.shape[0], n_act = rows.shape[0], K = v.shape[1]
    cdef intp j, q, b, k, pos, last
    cdef int32_t i
    cdef double l, r, tk
    cdef double* H
    cdef double* L
    cdef double* T
    cdef double* best
    cdef intp* bpos
    cdef uint8_t* bright
    with nogil, parallel(num_threads=n_threads):
        H = <double*> malloc((256 + 3) * K * sizeof(double))
        L = H + 256 * K
        T = L + K
        best = L + 2 * K
        bpos = <intp*> malloc(K * sizeof(intp))
        bright = <uint8_t*> malloc(K * sizeof(uint8_t))
        for j in prange(d, schedule="dynamic"):
            for q in range(256 * K):
                H[q] = 0.0
            for q in range(n_act):
                i = rows[q]
                b = binned[j, i]
                for k in range(K):
                    H[b * K + k] += v[i, k]
            last = last_bin[j]
            for k in range(K):
                L[k] = 0.0
                tk = 0.0
                for b in range(last + 1):
                    tk = tk + H[b * K + k]
                T[k] = tk
                best[k] = -INFINITY
                bpos[k] = -1
                bright[k] = 0
            for b in range(last):
                for k in range(K):
                    L[k] += H[b * K + k]
                if nonempty[j, b]:
                    for k in range(K):
                        l = L[k]
                        r = T[k] - l
                        if r > best[k] + tol[k]:
                            best[k] = r
                            bpos[k] = b
                            bright[k] = 1
                        if l > best[k] + tol[k]:
                            best[k] = l
                            bpos[k] = b
                            bright[k] = 0
            for k in range(K):
                nan_mass[j, k] = H[255 * K + k]
                pos = bpos[k]
                if pos < 0:
                    gain[j, k] = -INFINITY
                    thr[j, k] = NAN
                    right[j, k] = 0
                else:
                    gain[j, k] = best[k] + (H[255 * K + k] if H[255 * K + k] > 0 else 0.0)
                    thr[j, k] = edges[j, pos]
                    right[j, k] = bright[k]
        free(H)
        free(bpos)
        free(bright)


cdef inline void _samme_candidate(intp K, double* L, double* T, double* N,
                                  double* g_nan_left, double* g_nan_right) noexcept nogil:
    # Correctly classified weight of the best two-leaf stump at this threshold, with the
    # NaN rows sent left or right; each leaf predicts its heaviest class.
    cdef intp k
    cdef double l, r, ml = -INFINITY, mr = -INFINITY, mln = -INFINITY, mrn = -INFINITY
    for k in range(K):
        l = L[k]
        r = T[k] - l
        if l > ml:
            ml = l
        if r > mr:
            mr = r
        if l + N[k] > mln:
            mln = l + N[k]
        if r + N[k] > mrn:
            mrn = r + N[k]
    g_nan_left[0] = mln + mr
    g_nan_right[0] = ml + mrn


def samme_exact(const double[:, ::1] xs, const int32_t[:, ::1] order,
                const int32_t[::1] n_valid, const double[:, ::1] v,
                const double[::1] total, double tol, int n_threads,
                double[::1] gain, double[::1] thr, uint8_t[::1] nan_right):
    """Best two-leaf stump per feature for class weights v (n, K) >= 0."""
    cdef intp d = xs.shape[0], n_act = xs.shape[1], K = v.shape[1]
    cdef intp j, p, k, nv, pos
    cdef int32_t i
    cdef double g0, g1, best
    cdef uint8_t bnan
    cdef double* L
    cdef double* T
    cdef double* N
    with nogil, parallel(num_threads=n_threads):
        L = <double*> malloc(3 * K * sizeof(double))
        T = L + K
        N = L + 2 * K
        for j in prange(d, schedule="dynamic"):
            nv = n_valid[j]
            for k in range(K):
                L[k] = 0.0
                N[k] = 0.0
            for p in range(nv, n_act):
                i = order[j, p]
                for k in range(K):
                    N[k] += v[i, k]
            for k in range(K):
                T[k] = total[k] - N[k]
            best = -INFINITY
            pos = -1
            bnan = 0
            for p in range(nv - 1):
                i = order[j, p]
                for k in range(K):
                    L[k] += v[i, k]
                if xs[j, p] != xs[j, p + 1]:
                    _samme_candidate(K, L, T, N, &g0, &g1)
                    if g0 > best + tol:
                        best = g0
                        pos = p
                        bnan = 0
                    if g1 > best + tol:
                        best = g1
                        pos = p
                        bnan = 1
            if pos < 0:
                gain[j] = -INFINITY
                thr[j] = NAN
                nan_right[j] = 0
            else:
                gain[j] = best
                thr[j] = _midpoint(xs[j, pos], xs[j, pos + 1])
                nan_right[j] = bnan
        free(L)


def samme_hist(const uint8_t[:, ::1] binned, const int32_t[::1] rows,
               const double[:, ::1] edges, const uint8_t[:, ::1] nonempty,
               const int32_t[::1] last_bin, const double[:, ::1] v,
               double tol, int n_threads,
               double[::1] gain, double[::1] thr, uint8_t[::1] nan_right):
    """Histogram version of samme_exact."""
    cdef intp d = binned.shape[0], n_act = rows.shape[0], K = v.shape[1]
    cdef intp j, q, b, k, pos, last
    cdef int32_t i
    cdef double g0, g1, best, tk
    cdef uint8_t bnan
    cdef double* H
    cdef double* L
    cdef double* T
    cdef double* N
    with nogil, parallel(num_threads=n_threads):
        H = <double*> malloc((256 + 3) * K * sizeof(double))
        L = H + 256 * K
        T = L + K
        N = L + 2 * K
        for j in prange(d, schedule="dynamic"):
            for q in range(256 * K):
                H[q] = 0.0
            for q in range(n_act):
                i = rows[q]
                b = binned[j, i]
                for k in range(K):
                    H[b * K + k] += v[i, k]
            last = last_bin[j]
            for k in range(K):
                L[k] = 0.0
                N[k] = H[255 * K + k]
                tk = 0.0
                for b in range(last + 1):
                    tk = tk + H[b * K + k]
                T[k] = tk
            best = -INFINITY
            pos = -1
            bnan = 0
            for b in range(last):
                for k in range(K):
                    L[k] += H[b * K + k]
                if nonempty[j, b]:
                    _samme_candidate(K, L, T, N, &g0, &g1)
                    if g0 > best + tol:
                        best = g0
                        pos = b
                        bnan = 0
                    if g1 > best + tol:
                        best = g1
                        pos = b
                        bnan = 1
            if pos < 0:
                gain[j] = -INFINITY
                thr[j] = NAN
                nan_right[j] = 0
            else:
                gain[j] = best
                thr[j] = edges[j, pos]
                nan_right[j] = bnan
        free(H)
