# B.3 and B.6 of PlaceScanFeatures: statistics of the differences of consecutive
# (capped) ranges, one pass over each scan per statistic.

import numpy as np

from libc.math cimport fabs, sqrt
from libc.stdlib cimport free, malloc


def capped_diff_stats(const double[:, ::1] d, const double[::1] caps):
    """B.3 for a batch: mean and std of ``|min(d_i, c) - min(d_{i+1}, c)|`` per cap.

    Returns shape ``(n, 2 * len(caps))`` laid out ``mean_c0, std_c0, mean_c1, ...``;
    the standard deviation is the population one (two passes, like numpy's).

    Every cap has its own running sum, added beam after beam as a loop per cap would,
    so the sums are the same; the caps are updated together in the inner loop, which
    makes the sums independent chains of additions instead of one long chain (a loop
    per cap waits on each addition's latency, about four times slower).
    """
    cdef Py_ssize_t n = d.shape[0], m = d.shape[1], n_c = caps.shape[0]
    cdef Py_ssize_t s, i, j, k
    cdef double a, b, ca, cb, v
    out = np.zeros((n, 2 * n_c), dtype=np.float64)
    cdef double[:, ::1] res = out
    if n == 0 or m == 0 or n_c == 0:
        return out
    cdef double* acc = <double*> malloc(2 * n_c * sizeof(double))
    if acc == NULL:
        raise MemoryError()
    cdef double* mean = acc + n_c
    try:
        with nogil:
            for s in range(n):
                for k in range(n_c):
                    acc[k] = 0.0
                for i in range(m):
                    j = i + 1 if i + 1 < m else 0
                    a = d[s, i]
                    b = d[s, j]
                    for k in range(n_c):
                        ca = a if a < caps[k] else caps[k]
                        cb = b if b < caps[k] else caps[k]
                        acc[k] += fabs(ca - cb)
                for k in range(n_c):
                    mean[k] = acc[k] / m
                    acc[k] = 0.0
                for i in range(m):
                    j = i + 1 if i + 1 < m else 0
                    a = d[s, i]
                    b = d[s, j]
                    for k in range(n_c):
                        ca = a if a < caps[k] else caps[k]
                        cb = b if b < caps[k] else caps[k]
                        v = fabs(ca - cb) - mean[k]
                        acc[k] += v * v
                for k in range(n_c):
                    res[s, 2 * k] = mean[k]
                    res[s, 2 * k + 1] = sqrt(acc[k] / m)
    finally:
        free(acc)
    return out


def gap_counts(const double[:, ::1] diff, const double[::1] thresholds):
    """B.6 for a batch: the number of differences ``diff[s, i] > t`` per threshold.

    ``thresholds`` must be sorted ascending. Each difference is placed by a binary
    search among the thresholds (the count of thresholds strictly below it, as
    ``np.searchsorted(..., side="left")``), and the counts above each threshold are the
    suffix sums of that histogram: O(m log T) per scan instead of O(m T). A NaN
    difference counts above every threshold, as searchsorted places NaN last (the
    features never give one: the ranges are made finite first).
    Returns shape ``(n, len(thresholds))``, float64.
    """
    cdef Py_ssize_t n = diff.shape[0], m = diff.shape[1], n_t = thresholds.shape[0]
    cdef Py_ssize_t s, i, k, lo, hi, mid
    cdef double v
    cdef long total
    out = np.zeros((n, n_t), dtype=np.float64)
    cdef double[:, ::1] res = out
    if n == 0 or n_t == 0:
        return out
    cdef long* hist = <long*> malloc((n_t + 1) * sizeof(long))
    if hist == NULL:
        raise MemoryError()
    try:
        with nogil:
            for s in range(n):
                for k in range(n_t + 1):
                    hist[k] = 0
                for i in range(m):
                    v = diff[s, i]
                    # lo = number of thresholds < v
                    lo = 0
                    hi = n_t
                    if v != v:
                        lo = n_t
                    while lo < hi:
                        mid = (lo + hi) >> 1
                        if thresholds[mid] < v:
                            lo = mid + 1
                        else:
                            hi = mid
                    hist[lo] += 1
                # diff > thresholds[k]  <=>  more than k thresholds lie below it
                total = 0
                for k in range(n_t - 1, -1, -1):
                    total += hist[k + 1]
                    res[s, k] = total
    finally:
        free(hist)
    return out
