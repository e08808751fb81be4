# Presorted layout of the exact split search: per feature, the row indices in
# increasing order of the feature value, the sorted values and the boundaries between
# distinct values; filtering it to the rows of a child node; the side of every row at
# a chosen split. Features are independent and run in OpenMP threads.

from cython.parallel cimport prange
from libc.math cimport INFINITY, NAN, ceil, floor, isnan
from libc.stdint cimport int8_t, int32_t, uint8_t, uint16_t, uint64_t
from libc.stdlib cimport free, malloc
from libc.string cimport memcpy, memset

ctypedef Py_ssize_t intp


ctypedef fused order4_t:
    int32_t
    uint16_t


def interleave_presort(const int32_t[:, ::1] order, const uint8_t[:, ::1] boundary,
                       const int32_t[:, ::1] group_features, int n_threads,
                       order4_t[:, :, ::1] order4, int8_t[:, :, ::1] bd4):
    """The presorted order of groups of four features side by side, for AVX2 passes.

    ``order4[g, p, q] = order[group_features[g, q], p]`` and ``bd4[g, p, q]`` is -1
    where that feature's ``boundary`` is set, else 0.
    """
    cdef intp n_groups = group_features.shape[0], n = order.shape[1]
    cdef intp g, p, q, j
    for g in prange(n_groups, nogil=True, num_threads=n_threads, schedule="static"):
        for q in range(4):
            j = group_features[g, q]
            for p in range(n):
                order4[g, p, q] = <order4_t> order[j, p]
                bd4[g, p, q] = -1 if boundary[j, p] else 0


def filter_presort(const double[:, ::1] xs, const int32_t[:, ::1] order,
                   const int32_t[::1] new_index, int n_threads,
                   double[:, ::1] out_xs, int32_t[:, ::1] out_order,
                   uint8_t[:, ::1] out_boundary):
    """Keep the entries whose row has ``new_index[row] >= 0``, renumbered, in order."""
    cdef intp d = xs.shape[0], n = xs.shape[1], m = out_xs.shape[1]
    cdef intp j, p, q
    cdef int32_t r
    for j in prange(d, nogil=True, num_threads=n_threads, schedule="static"):
        q = 0
        for p in range(n):
            r = new_index[order[j, p]]
            if r >= 0:
                out_xs[j, q] = xs[j, p]
                out_order[j, q] = r
                q = q + 1
        for p in range(m - 1):
            out_boundary[j, p] = out_xs[j, p] != out_xs[j, p + 1]
        if m > 0:
            out_boundary[j, m - 1] = 0


def presorted_sides(const double[:, ::1] xs, const int32_t[:, ::1] order,
                    const int32_t[::1] n_valid, intp feature, double threshold,
                    uint8_t nan_right, uint8_t[::1] out):
    """out[row] = 1 where the row goes right at (feature, threshold); rows not in the
    presorted order (no weight) are left untouched."""
    cdef intp nv = n_valid[feature], n = xs.shape[1], p
    with nogil:
        for p in range(nv):
            out[order[feature, p]] = xs[feature, p] > threshold
        for p in range(nv, n):
            out[order[feature, p]] = nan_right


# -- radix sort -------------------------------------------------------------------------
# numpy's sort and argsort of a float64 row of 20,000 values take about 45 and 55 ns a
# value on the machines this engine is tuned on, which made sorting the features half
# of a whole 100-round fit. An LSD radix sort on the order-preserving integer image of
# each double (11-bit digits, six passes, one counting pass for all of them, a pass
# skipped where every value shares its digit) sorts a row in 10-15 ns a value. NaN maps
# to the largest key, so it sorts last as in numpy; -0.0 sorts before 0.0, which is
# irrelevant here (only the sorted values and the boundaries between distinct values
# are used, and -0.0 == 0.0).

cdef enum:
    _RADIX_BITS = 11
    _RADIX_SIZE = 2048
    _RADIX_PASSES = 6


cdef inline uint64_t _key_of(double x) noexcept nogil:
    cdef uint64_t u
    if isnan(x):
        return 0xFFFFFFFFFFFFFFFFULL
    memcpy(&u, &x, 8)
    if u >> 63:
        return ~u
    return u | 0x8000000000000000ULL


cdef inline double _double_of(uint64_t k) noexcept nogil:
    cdef uint64_t u
    cdef double x
    if k == 0xFFFFFFFFFFFFFFFFULL:
        return NAN
    if k >> 63:
        u = k & 0x7FFFFFFFFFFFFFFFULL
    else:
        u = ~k
    memcpy(&x, &u, 8)
    return x


cdef int _radix_sort(uint64_t* key, int32_t* idx, intp n, uint64_t* key2, int32_t* idx2,
                     intp* counts, bint with_index) noexcept nogil:
    """Sort ``key[:n]`` (and ``idx`` along with it when ``with_index``); the result is
    in ``key``/``idx`` when 0 is returned, in ``key2``/``idx2`` when 1."""
    cdef intp i, p, b, acc, c
    cdef int shift, src = 0
    cdef uint64_t k
    cdef uint64_t* ka
    cdef uint64_t* kb
    cdef int32_t* ia
    cdef int32_t* ib
    cdef intp* cnt
    memset(counts, 0, _RADIX_PASSES * _RADIX_SIZE * sizeof(intp))
    for i in range(n):
        k = key[i]
        for p in range(_RADIX_PASSES):
            counts[p * _RADIX_SIZE + <intp> ((k >> (p * _RADIX_BITS)) & (_RADIX_SIZE - 1))] += 1
    for p in range(_RADIX_PASSES):
        shift = p * _RADIX_BITS
        cnt = counts + p * _RADIX_SIZE
        if n == 0 or cnt[<intp> ((key[0] >> shift) & (_RADIX_SIZE - 1))] == n:
            continue  # every key has the same digit here
        acc = 0
        for b in range(_RADIX_SIZE):
            c = cnt[b]
            cnt[b] = acc
            acc = acc + c
        if src == 0:
            ka, kb, ia, ib = key, key2, idx, idx2
        else:
            ka, kb, ia, ib = key2, key, idx2, idx
        if with_index:
            for i in range(n):
                k = ka[i]
                b = cnt[<intp> ((k >> shift) & (_RADIX_SIZE - 1))]
                cnt[<intp> ((k >> shift) & (_RADIX_SIZE - 1))] = b + 1
                kb[b] = k
                ib[b] = ia[i]
        else:
            for i in range(n):
                k = ka[i]
                b = cnt[<intp> ((k >> shift) & (_RADIX_SIZE - 1))]
                cnt[<intp> ((k >> shift) & (_RADIX_SIZE - 1))] = b + 1
                kb[b] = k
        src = 1 - src
    return src


cdef struct _Radix:
    # the buffers of radix sorts of rows of n values: keys and row numbers, twice
    intp n
    uint64_t* key
    int32_t* idx
    intp* counts


cdef int _radix_open(_Radix* r, intp n) noexcept nogil:
    r.n = n
    r.key = <uint64_t*> malloc(2 * (n + 1) * sizeof(uint64_t))
    r.idx = <int32_t*> malloc(2 * (n + 1) * sizeof(int32_t))
    r.counts = <intp*> malloc(_RADIX_PASSES * _RADIX_SIZE * sizeof(intp))
    if r.key == NULL or r.idx == NULL or r.counts == NULL:
        _radix_close(r)
        return -1
    return 0


cdef void _radix_close(_Radix* r) noexcept nogil:
    free(r.key)
    free(r.idx)
    free(r.counts)
    r.key, r.idx, r.counts = NULL, NULL, NULL


cdef void _argsort_row(_Radix* r, const double* x, uint64_t** keys,
                       int32_t** order) noexcept nogil:
    # a stable argsort of x[:n], NaN last: the sorted keys and the positions in x
    cdef intp i, n = r.n
    for i in range(n):
        r.key[i] = _key_of(x[i])
        r.idx[i] = <int32_t> i
    if _radix_sort(r.key, r.idx, n, r.key + n, r.idx + n, r.counts, True):
        keys[0], order[0] = r.key + n, r.idx + n
    else:
        keys[0], order[0] = r.key, r.idx


cdef int _open_or_raise(_Radix* r, intp n) except -1 nogil:
    if _radix_open(r, n) < 0:
        with gil:
            raise MemoryError()
    return 0


def sort_rows(double[:, ::1] X):
    """Sort every row of ``X`` in place, NaN last (as ``X.sort(axis=1)``)."""
    cdef intp m = X.shape[0], n = X.shape[1], j, i
    cdef _Radix r
    cdef uint64_t* res
    if n == 0 or m == 0:
        return
    with nogil:
        _open_or_raise(&r, n)
        for j in range(m):
            for i in range(n):
                r.key[i] = _key_of(X[j, i])
            res = (r.key + n if _radix_sort(r.key, NULL, n, r.key + n, NULL, r.counts,
                                            False) else r.key)
            for i in range(n):
                X[j, i] = _double_of(res[i])
        _radix_close(&r)


def presort_rows(const double[:, ::1] Xt, const int32_t[::1] rows, bint remap,
                 double[:, ::1] xs, int32_t[:, ::1] order, uint8_t[:, ::1] boundary):
    """Per row of ``Xt``, one after another (no threads: the callers run blocks of rows
    in threads): the sorted values ``xs``, the row indices in that order (``rows[i]``
    for column ``i`` when ``remap``, else ``i``) and ``boundary``, 1 where sorted
    values p and p + 1 differ. Values that tie keep the order of their columns."""
    cdef intp m = Xt.shape[0], n = Xt.shape[1], j, i, p
    cdef _Radix r
    cdef uint64_t* rk
    cdef int32_t* ri
    if n == 0 or m == 0:
        return
    with nogil:
        _open_or_raise(&r, n)
        for j in range(m):
            _argsort_row(&r, &Xt[j, 0], &rk, &ri)
            for p in range(n):
                i = ri[p]
                xs[j, p] = Xt[j, i]
                order[j, p] = rows[i] if remap else <int32_t> i
            for p in range(n - 1):
                boundary[j, p] = xs[j, p] != xs[j, p + 1]
            boundary[j, n - 1] = 0
        _radix_close(&r)


def bin_sorted_rows(const double[:, ::1] Xt, intp max_bins, double[:, ::1] edges,
                    int32_t[::1] n_edges, uint8_t[:, ::1] codes):
    """Bin edges and bin codes of every row of ``Xt`` (m, n) from one radix argsort.

    Row j gets the edges of ``_search._bin_edges`` (its docstring has the rule; the
    same doubles, from the same arithmetic) in ``edges[j, :n_edges[j]]``, +inf after
    them, and ``codes[j, i]``, the number of edges below ``Xt[j, i]`` (255 for NaN),
    as ``_binning.bin_columns`` gives them. Walking the sorted values against the
    edges gives every code in one step, where a binary search per value is a chain
    of eight dependent loads. Rows are done one after another (no threads: the
    callers run blocks of rows in threads).
    """
    cdef intp m = Xt.shape[0], n = Xt.shape[1], j, i, p, k, nv, n_dist, ne, e_ptr
    cdef intp lo, hi
    cdef double a, b, mid, e, step, pos, top
    cdef _Radix r
    cdef uint64_t* rk
    cdef int32_t* ri
    cdef double* xs
    cdef double ev[256]
    if max_bins < 2 or max_bins > 255:
        raise ValueError(f"max_bins must be in [2, 255]; got {max_bins}.")
    if edges.shape[0] != m or edges.shape[1] != 255 or codes.shape[0] != m \
            or codes.shape[1] != n or n_edges.shape[0] != m:
        raise ValueError("bin_sorted_rows: output shapes do not match Xt.")
    if m == 0:
        return
    with nogil:
        _open_or_raise(&r, n)
        xs = <double*> malloc((n + 1) * sizeof(double))
        if xs == NULL:
            _radix_close(&r)
            with gil:
                raise MemoryError()
        step = 1.0 / <double> max_bins  # numpy's linspace(0, 1, max_bins + 1) steps
        for j in range(m):
            _argsort_row(&r, &Xt[j, 0], &rk, &ri)
            nv = 0
            for p in range(n):
                xs[p] = Xt[j, ri[p]]
                if rk[p] != 0xFFFFFFFFFFFFFFFFULL:
                    nv = p + 1
            # the edges
            ne = 0
            if nv > 0:
                n_dist = 1
                for p in range(1, nv):
                    if xs[p] != xs[p - 1]:
                        n_dist += 1
                if n_dist <= max_bins:
                    # midpoints between consecutive distinct values
                    a = xs[0]
                    for p in range(1, nv):
                        b = xs[p]
                        if b != a:
                            mid = a + (b - a) * 0.5
                            ev[ne] = a if mid >= b else mid
                            ne += 1
                            a = b
                else:
                    # the max_bins - 1 inner quantiles (method "midpoint"), without
                    # repeats, below the largest value
                    top = xs[nv - 1]
                    for k in range(1, max_bins):
                        pos = (<double> k * step) * <double> (nv - 1)
                        lo = <intp> floor(pos)
                        hi = <intp> ceil(pos)
                        e = xs[lo] + (xs[hi] - xs[lo]) * 0.5
                        if e < top and (ne == 0 or e != ev[ne - 1]):
                            ev[ne] = e
                            ne += 1
            n_edges[j] = <int32_t> ne
            for k in range(255):
                edges[j, k] = ev[k] if k < ne else INFINITY
            # the codes: the number of edges below each sorted value
            e_ptr = 0
            for p in range(nv):
                while e_ptr < ne and ev[e_ptr] < xs[p]:
                    e_ptr += 1
                codes[j, ri[p]] = <uint8_t> e_ptr
            for p in range(nv, n):
                codes[j, ri[p]] = 255
        free(xs)
        _radix_close(&r)
