# Prediction with a list of fitted stumps: summed leaf values per row and the side
# of every row at every stump. Rows are independent and run in OpenMP threads.

from cython.parallel cimport prange
from libc.stdint cimport uint8_t

import numpy as np

ctypedef Py_ssize_t intp


cdef inline bint _goes_right(double x, double t, uint8_t nan_r) noexcept nogil:
    # without a branch on the value: a row's side is as good as random
    return (x > t) | ((x != x) & (nan_r != 0))


cdef inline void _add_leaf_values(const double[:, :] X, intp i, const intp[::1] features,
                                  const double[::1] thresholds,
                                  const uint8_t[::1] nan_right,
                                  const double[:, :, ::1] values,
                                  double* out) noexcept nogil:
    """Add the leaf value of row ``i`` at every stump (``values[t, side]``, K values)
    to ``out``."""
    cdef intp t, k, f, K = values.shape[2]
    cdef const double* val
    for t in range(features.shape[0]):
        f = features[t]
        val = &values[t, f >= 0 and _goes_right(X[i, f], thresholds[t], nan_right[t]), 0]
        for k in range(K):
            out[k] += val[k]


cdef inline void _leaf_sums_4(const double[:, :] X, intp i, const intp[::1] features,
                              const double[::1] thresholds, const uint8_t[::1] nan_right,
                              const double[:, :, ::1] values,
                              double[:, ::1] out) noexcept nogil:
    """One score per row (K = 1): the sums of rows ``i .. i + 3`` into ``out[i:i + 4, 0]``.

    Each row's sum is built as in ``_add_leaf_values``, from 0 and in stump order (so
    the result is the same to the bit); the four sums are independent, so the adds
    of one row do not wait for those of the previous one.
    """
    cdef intp t, f
    cdef double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0, th
    cdef uint8_t nr
    for t in range(features.shape[0]):
        f = features[t]
        if f < 0:  # a constant stump: its left value for every row
            s0 += values[t, 0, 0]
            s1 += values[t, 0, 0]
            s2 += values[t, 0, 0]
            s3 += values[t, 0, 0]
            continue
        th = thresholds[t]
        nr = nan_right[t]
        s0 += values[t, _goes_right(X[i, f], th, nr), 0]
        s1 += values[t, _goes_right(X[i + 1, f], th, nr), 0]
        s2 += values[t, _goes_right(X[i + 2, f], th, nr), 0]
        s3 += values[t, _goes_right(X[i + 3, f], th, nr), 0]
    out[i, 0] = s0
    out[i + 1, 0] = s1
    out[i + 2, 0] = s2
    out[i + 3, 0] = s3


def stumps_decision(const double[:, :] X, const intp[::1] features,
                    const double[::1] thresholds, const uint8_t[::1] nan_right,
                    const double[:, :, ::1] values, int n_threads=1):
    """Sum of the stumps' leaf values for every row: (n, K). ``values`` is the
    (T, 2, K) table of both leaves of every stump (``_search.leaf_table``)."""
    cdef intp n = X.shape[0], K = values.shape[2]
    if values.shape[0] != features.shape[0] or values.shape[1] != 2:
        raise ValueError("values must have shape (n_stumps, 2, K).")
    out_arr = np.zeros((n, K), dtype=np.float64)
    cdef double[:, ::1] out = out_arr
    cdef intp i, b, n4 = n // 4
    if K == 1:
        # binary models: blocks of four rows, the rest one row at a time
        if n_threads <= 1 or n < 256:
            with nogil:
                for b in range(n4):
                    _leaf_sums_4(X, 4 * b, features, thresholds, nan_right, values, out)
        else:
            for b in prange(n4, nogil=True, num_threads=n_threads, schedule="static"):
                _leaf_sums_4(X, 4 * b, features, thresholds, nan_right, values, out)
        with nogil:
            for i in range(4 * n4, n):
                _add_leaf_values(X, i, features, thresholds, nan_right, values, &out[i, 0])
    elif n_threads <= 1 or n < 256:
        with nogil:
            for i in range(n):
                _add_leaf_values(X, i, features, thresholds, nan_right, values, &out[i, 0])
    else:
        for i in prange(n, nogil=True, num_threads=n_threads, schedule="static"):
            _add_leaf_values(X, i, features, thresholds, nan_right, values, &out[i, 0])
    return out_arr


def stumps_sides(const double[:, :] X, const intp[::1] features,
                 const double[::1] thresholds, const uint8_t[::1] nan_right,
                 int n_threads=1):
    """(n, T) uint8: 1 where the row goes right at stump t (constant stumps: 0)."""
    cdef intp n = X.shape[0], T = features.shape[0]
    out_arr = np.zeros((n, T), dtype=np.uint8)
    cdef uint8_t[:, ::1] out = out_arr
    cdef intp i, t, f
    for i in prange(n, nogil=True, num_threads=n_threads if n >= 256 else 1,
                    schedule="static"):
        for t in range(T):
            f = features[t]
            if f >= 0 and _goes_right(X[i, f], thresholds[t], nan_right[t]):
                out[i, t] = 1
    return out_arr
