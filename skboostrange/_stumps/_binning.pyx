# Binning of the histogram split search: every feature value mapped to the number of
# bin edges below it (at most 255 bins), NaN to bin 255. Features run in OpenMP threads.

from cython.parallel cimport prange
from libc.math cimport fabs, isfinite, isnan
from libc.stdint cimport int32_t, uint8_t

import numpy as np

ctypedef Py_ssize_t intp


cdef inline uint8_t _bin(const double* e, double x) noexcept nogil:
    # The number of edges below x in e[0 .. 254], ascending and padded with +inf (a
    # feature has at most 254 edges, so e[254] is +inf): eight halving steps with no
    # branch, since whether a value lies above an edge is a coin toss for the branch
    # predictor and a mispredicted binary search costs several times this one. NaN
    # (every comparison false) is set to 255 by the caller.
    cdef intp pos = 0
    pos += 128 * (e[127] < x)
    pos += 64 * (e[pos + 63] < x)
    pos += 32 * (e[pos + 31] < x)
    pos += 16 * (e[pos + 15] < x)
    pos += 8 * (e[pos + 7] < x)
    pos += 4 * (e[pos + 3] < x)
    pos += 2 * (e[pos + 1] < x)
    pos += e[pos] < x
    return <uint8_t> pos


def _codes_for(edges, n_edges, intp d, intp n):
    # the edges _bin reads (255 columns, at most 254 edges a feature) and the output
    if edges.shape[1] != 255:
        raise ValueError(f"edges must have 255 columns; got {edges.shape[1]}.")
    if d and np.max(n_edges) > 254:
        raise ValueError("a feature has more than 254 bin edges.")
    return np.empty((d, n), dtype=np.uint8)


def bin_columns(const double[:, ::1] Xt, const double[:, ::1] edges,
                const int32_t[::1] n_edges, int n_threads):
    """Bin every row of Xt (d, n): bin = number of edges < x; NaN goes to bin 255.

    ``edges`` has 255 columns: row j holds feature j's ``n_edges[j] <= 254`` edges in
    ascending order, then +inf.
    """
    cdef intp n = Xt.shape[1], d = Xt.shape[0]
    out_arr = _codes_for(edges, n_edges, d, n)
    cdef uint8_t[:, ::1] out = out_arr
    cdef intp i, j
    cdef double x
    cdef const double* e
    for j in prange(d, nogil=True, num_threads=n_threads, schedule="static"):
        e = &edges[j, 0]
        for i in range(n):
            x = Xt[j, i]
            if isnan(x):
                out[j, i] = 255
            else:
                out[j, i] = _bin(e, x)
    return out_arr


cdef enum:
    # features binned together in one pass over the rows of a row-major X
    ROW_BLOCK = 16


def bin_rows(const double[:, ::1] X, const double[:, ::1] edges,
             const int32_t[::1] n_edges, int n_threads):
    """:func:`bin_columns` of ``X.T`` from a row-major X (n, d), without transposing it:
    each thread bins a block of 16 features, reading the rows' 16 values side by side.
    """
    cdef intp n = X.shape[0], d = X.shape[1], nb = (d + ROW_BLOCK - 1) // ROW_BLOCK
    out_arr = _codes_for(edges, n_edges, d, n)
    cdef uint8_t[:, ::1] out = out_arr
    cdef intp i, j, jb, j0, j1
    cdef double x
    for jb in prange(nb, nogil=True, num_threads=n_threads, schedule="static"):
        j0 = jb * ROW_BLOCK
        j1 = min(j0 + ROW_BLOCK, d)
        for i in range(n):
            for j in range(j0, j1):
                x = X[i, j]
                if isnan(x):
                    out[j, i] = 255
                else:
                    out[j, i] = _bin(&edges[j, 0], x)
    return out_arr


def heavier_binned(const uint8_t[::1] codes, intp b, const double[::1] mass,
                   const int32_t[::1] rows, bint all_rows):
    """Whether the rows of bin ``> b`` carry more ``mass`` than those of bin ``<= b``.

    NaN (bin 255) counts on neither side; only ``rows`` count unless ``all_rows``.
    One pass over the binned column, where masking copies of it cost five.
    """
    cdef intp n = codes.shape[0] if all_rows else rows.shape[0], q, i
    cdef double above = 0.0, below = 0.0
    cdef uint8_t c
    with nogil:
        for q in range(n):
            i = q if all_rows else rows[q]
            c = codes[i]
            if c == 255:
                continue
            if c > b:
                above += mass[i]
            else:
                below += mass[i]
    return above > below


cdef inline bint _same_ratio(double b, double a, double s, double rtol) noexcept nogil:
    # b == s * a within rtol of the factor: b / a within rtol * |s| of s (a != 0)
    cdef double r
    if a == 0.0:
        return b == 0.0
    r = b / a
    return fabs(r - s) <= rtol * fabs(s)


cdef intp _count_same(const double* prev, const double* v, intp stride, intp n_act,
                      const int32_t* rows, bint all_rows, double s, double rtol,
                      intp* relevant) noexcept nogil:
    # the rows where either is nonzero (into relevant) and, of those, the ones with
    # v == s prev within rtol of s
    cdef intp q, i, count = 0
    relevant[0] = 0
    for q in range(n_act):
        i = (q if all_rows else rows[q]) * stride
        if prev[i] != 0.0 or v[i] != 0.0:
            relevant[0] += 1
            count += _same_ratio(v[i], prev[i], s, rtol)
    return count


cdef bint _common_factor(const double* prev, const double* v, intp stride, intp n_act,
                         const int32_t* rows, bint all_rows, double rtol,
                         double min_share, double* factor) noexcept nogil:
    # The factor s with v[i] == s prev[i] on the most of the rows where either is
    # nonzero (element i at [i * stride]), among two candidates: the ratio of the first
    # such row and, when that covers fewer than half of them, the ratio of the first
    # row without it (a boosting round has two groups of rows). False when the better
    # one covers fewer than min_share of those rows.
    cdef intp q, i, count, best_count = -1, relevant, attempt
    cdef double s = 1.0, best = 1.0, a, b
    cdef bint found
    for attempt in range(2):
        found = False
        for q in range(n_act):
            i = (q if all_rows else rows[q]) * stride
            a = prev[i]
            b = v[i]
            if a != 0.0 and (attempt == 0 or not _same_ratio(b, a, s, rtol)):
                s = b / a
                found = True
                break
        if not found:
            if attempt == 1:
                break  # the rows off the first factor are all 0 in prev
            # every weighted row is 0 in prev: a common factor only if v is 0 there too
            for q in range(n_act):
                i = (q if all_rows else rows[q]) * stride
                if v[i] != 0.0:
                    return False
            factor[0] = 1.0
            return True
        if not isfinite(s):
            break
        count = _count_same(prev, v, stride, n_act, rows, all_rows, s, rtol, &relevant)
        if count > best_count:
            best, best_count = s, count
        if 2 * count >= relevant:
            break
    if best_count < 0 or best_count < min_share * relevant:
        return False
    factor[0] = best
    return True


def scaled_rows(const double[:, ::1] prev, const double[:, ::1] v, const int32_t[::1] rows,
                bint all_rows, double rtol, double min_share):
    """How far each column of ``v`` (n, K) is one factor times that of ``prev``.

    Per column, the factor is the ratio ``v / prev`` that most of the rows where either
    is nonzero share, of two candidates: that of the first weighted row where ``prev``
    is nonzero and, if fewer than half share it, that of the first row that does not.
    Returns ``None`` when in some column the factor covers fewer than ``min_share`` of
    those rows, else ``(factors, changed, delta)``: the weighted rows where some
    column of ``v`` is not its factor times ``prev`` (within ``rtol`` of the factor),
    and ``v - factors * prev`` there.
    """
    cdef intp n_act = v.shape[0] if all_rows else rows.shape[0], K = v.shape[1]
    cdef intp q, i, k, n_ch = 0
    cdef bint ok = True, same
    factors_arr = np.ones(K)
    cdef double[::1] factors = factors_arr
    if prev.shape[0] != v.shape[0] or prev.shape[1] != K:
        raise ValueError("scaled_rows: prev and v differ in shape.")
    if n_act == 0:
        return None
    changed_arr = np.empty(n_act, dtype=np.int32)
    delta_arr = np.empty((n_act, K))
    cdef int32_t[::1] changed = changed_arr
    cdef double[:, ::1] delta = delta_arr
    with nogil:
        for k in range(K):
            if not _common_factor(&prev[0, k], &v[0, k], K, n_act, &rows[0] if not all_rows
                                  else NULL, all_rows, rtol, min_share, &factors[k]):
                ok = False
                break
        if ok:
            for q in range(n_act):
                i = q if all_rows else rows[q]
                same = True
                for k in range(K):
                    same = same and _same_ratio(v[i, k], prev[i, k], factors[k], rtol)
                if not same:
                    changed[n_ch] = <int32_t> i
                    for k in range(K):
                        delta[n_ch, k] = v[i, k] - factors[k] * prev[i, k]
                    n_ch += 1
    if not ok:
        return None
    return factors_arr, changed_arr[:n_ch].copy(), delta_arr[:n_ch].copy()
