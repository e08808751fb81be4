# Presorted layout of the exact split search: per feature, the row indices in
# increasing order of the feature value, the sorted values and the boundaries between
# distinct values; filtering it to the rows of a child node; the side of every row at
# a chosen split. Features are independent and run in OpenMP threads.

from cython.parallel cimport prange
from libc.stdint cimport int8_t, int32_t, uint8_t

ctypedef Py_ssize_t intp


def finish_presort(const double[:, ::1] Xt, const intp[:, ::1] o,
                   const int32_t[::1] rows, bint remap, int n_threads,
                   double[:, ::1] xs, int32_t[:, ::1] order, uint8_t[:, ::1] boundary):
    """From ``o = argsort(Xt, axis=1)``: sorted values, row indices and boundaries.

    ``order[j, p] = rows[o[j, p]]`` when ``remap`` (Xt holds only the weighted rows),
    else ``o[j, p]``; ``boundary[j, p]`` is 1 where sorted values p and p + 1 differ.
    """
    cdef intp d = Xt.shape[0], n = Xt.shape[1]
    cdef intp j, p, i
    for j in prange(d, nogil=True, num_threads=n_threads, schedule="static"):
        for p in range(n):
            i = o[j, p]
            xs[j, p] = Xt[j, i]
            order[j, p] = rows[i] if remap else <int32_t> i
        for p in range(n - 1):
            boundary[j, p] = xs[j, p] != xs[j, p + 1]
        if n > 0:
            boundary[j, n - 1] = 0


def interleave_presort(const int32_t[:, ::1] order, const uint8_t[:, ::1] boundary,
                       const int32_t[:, ::1] group_features, int n_threads,
                       int32_t[:, :, ::1] order4, int8_t[:, :, ::1] bd4):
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
                order4[g, p, q] = order[j, p]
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
