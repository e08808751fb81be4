# B.3 of PlaceScanFeatures: mean and standard deviation of the differences of
# consecutive capped ranges, for every cap, in one pass over each scan.

import numpy as np

from libc.math cimport fabs, sqrt


def capped_diff_stats(const double[:, ::1] d, const double[::1] caps):
    """B.3 for a batch: mean and std of ``|min(d_i, c) - min(d_{i+1}, c)|`` per cap.

    Returns shape ``(n, 2 * len(caps))`` laid out ``mean_c0, std_c0, mean_c1, ...``;
    the standard deviation is the population one (two passes, like numpy's).
    """
    cdef Py_ssize_t n = d.shape[0], m = d.shape[1], n_c = caps.shape[0]
    cdef Py_ssize_t s, i, j, k
    cdef double c, a, b, v, mean, ss
    out = np.zeros((n, 2 * n_c), dtype=np.float64)
    cdef double[:, ::1] res = out
    if n == 0 or m == 0:
        return out
    with nogil:
        for s in range(n):
            for k in range(n_c):
                c = caps[k]
                mean = 0.0
                for i in range(m):
                    j = i + 1 if i + 1 < m else 0
                    a = d[s, i] if d[s, i] < c else c
                    b = d[s, j] if d[s, j] < c else c
                    mean += fabs(a - b)
                mean /= m
                ss = 0.0
                for i in range(m):
                    j = i + 1 if i + 1 < m else 0
                    a = d[s, i] if d[s, i] < c else c
                    b = d[s, j] if d[s, j] < c else c
                    v = fabs(a - b) - mean
                    ss += v * v
                res[s, 2 * k] = mean
                res[s, 2 * k + 1] = sqrt(ss / m)
    return out
