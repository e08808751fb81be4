# Prediction with a list of fitted stumps: summed leaf values per row and the side
# of every row at every stump. Rows are independent and run in OpenMP threads.

from cython.parallel cimport prange
from libc.math cimport isnan
from libc.stdint cimport uint8_t

import numpy as np

ctypedef Py_ssize_t intp


cdef inline bint _goes_right(double x, double t, uint8_t nan_r) noexcept nogil:
    if isnan(x):
        return nan_r != 0
    return x > t


cdef inline void _add_leaf_values(const double[:, :] X, intp i, const intp[::1] features,
                                  const double[::1] thresholds,
                                  const uint8_t[::1] nan_right,
                                  const double[:, ::1] left_values,
                                  const double[:, ::1] right_values,
                                  double* out_row) noexcept nogil:
    """Add the leaf value of row ``i`` at every stump to ``out_row`` (K values)."""
    cdef intp t, k, f, K = left_values.shape[1]
    cdef const double* val
    for t in range(features.shape[0]):
        f = features[t]
        if f >= 0 and _goes_right(X[i, f], thresholds[t], nan_right[t]):
            val = &right_values[t, 0]
        else:
            val = &left_values[t, 0]
        for k in range(K):
            out_row[k] += val[k]


def stumps_decision(const double[:, :] X, const intp[::1] features,
                    const double[::1] thresholds, const uint8_t[::1] nan_right,
                    const double[:, ::1] left_values, const double[:, ::1] right_values,
                    int n_threads=1):
    """Sum of the stumps' leaf values for every row: (n, K)."""
    cdef intp n = X.shape[0], T = features.shape[0], K = left_values.shape[1]
    out_arr = np.zeros((n, K), dtype=np.float64)
    cdef double[:, ::1] out = out_arr
    cdef intp i
    if n_threads <= 1 or n < 256:
        with nogil:
            for i in range(n):
                _add_leaf_values(X, i, features, thresholds, nan_right, left_values,
                                 right_values, &out[i, 0])
    else:
        for i in prange(n, nogil=True, num_threads=n_threads, schedule="static"):
            _add_leaf_values(X, i, features, thresholds, nan_right, left_values,
                             right_values, &out[i, 0])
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
