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


def scaled_rows(const double[::1] prev, const double[::1] v, const int32_t[::1] rows,
                bint all_rows, double rtol, double min_share):
    """How far ``v`` is one factor times ``prev`` on the weighted rows.

    The factor is the ratio ``v / prev`` of the first weighted row, or, if fewer than
    ``min_share`` of the rows share that one, of the first row that does not. Returns
    ``None`` when neither factor covers ``min_share`` of the rows, else ``(factor,
    changed, delta)``: the rows where ``v`` is not the factor times ``prev`` (within
    ``rtol`` of the factor) and ``v - factor * prev`` there.
    """
    cdef intp n_act = v.shape[0] if all_rows else rows.shape[0]
    cdef intp q, i, count, n_ch, attempt
    cdef double s = 0.0, a, b
    cdef bint found
    if n_act == 0:
        return None
    for attempt in range(2):
        found = False
        with nogil:
            for q in range(n_act):
                i = q if all_rows else rows[q]
                a = prev[i]
                b = v[i]
                if a != 0.0 and (attempt == 0 or not _same_ratio(b, a, s, rtol)):
                    s = b / a
                    found = True
                    break
        if not found or not isfinite(s):
            return None
        count = 0
        with nogil:
            for q in range(n_act):
                i = q if all_rows else rows[q]
                count += _same_ratio(v[i], prev[i], s, rtol)
        if count >= min_share * n_act:
            break
    else:
        return None
    n_ch = n_act - count
    changed_arr = np.empty(n_ch, dtype=np.int32)
    delta_arr = np.empty(n_ch)
    cdef int32_t[::1] changed = changed_arr
    cdef double[::1] delta = delta_arr
    with nogil:
        n_ch = 0
        for q in range(n_act):
            i = q if all_rows else rows[q]
            if not _same_ratio(v[i], prev[i], s, rtol):
                changed[n_ch] = <int32_t> i
                delta[n_ch] = v[i] - s * prev[i]
                n_ch += 1
    return s, changed_arr, delta_arr
