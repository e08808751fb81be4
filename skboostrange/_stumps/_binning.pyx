# Binning of the histogram split search: every feature value mapped to the number of
# bin edges below it (at most 255 bins), NaN to bin 255. Features run in OpenMP threads.

from cython.parallel cimport prange
from libc.math cimport isnan
from libc.stdint cimport int32_t, uint8_t

import numpy as np

ctypedef Py_ssize_t intp


def bin_columns(const double[:, ::1] Xt, const double[:, ::1] edges,
                const int32_t[::1] n_edges, int n_threads):
    """Bin every row of Xt (d, n): bin = number of edges < x; NaN goes to bin 255."""
    cdef intp n = Xt.shape[1], d = Xt.shape[0]
    out_arr = np.empty((d, n), dtype=np.uint8)
    cdef uint8_t[:, ::1] out = out_arr
    cdef intp i, j, lo, hi, mid
    cdef double x
    for j in prange(d, nogil=True, num_threads=n_threads, schedule="static"):
        for i in range(n):
            x = Xt[j, i]
            if isnan(x):
                out[j, i] = 255
                continue
            lo = 0
            hi = n_edges[j]
            while lo < hi:
                mid = (lo + hi) // 2
                if edges[j, mid] < x:
                    lo = mid + 1
                else:
                    hi = mid
            out[j, i] = <uint8_t> lo
    return out_arr
