# B.8 and B.9 of PlaceScanFeatures: the pair of smallest local minima of the cyclic
# range function of each scan.

import numpy as np

from libc.math cimport cos, fabs, sqrt
from libc.stdlib cimport free, malloc


def minima_pair(const double[:, ::1] d):
    """B.8 and B.9: distance and angle between the beams at the two smallest minima.

    A local minimum is a beam with ``d[i] <= d[i-1]`` and ``d[i] < d[i+1]`` (cyclic).
    The two smallest minima values ``v1 <= v2`` are taken as a multiset; when several
    beams share them, the pair with the smallest angular distance is used, so that the
    result does not depend on where the scan starts. Fewer than two minima give 0, 0.
    """
    cdef Py_ssize_t n = d.shape[0], m = d.shape[1], s, i, j, k, n_min
    cdef Py_ssize_t best_gap, gap
    cdef double v1, v2, prev, nxt, di, dj, theta, inc
    out = np.zeros((n, 2), dtype=np.float64)
    cdef double[:, ::1] res = out
    if n == 0 or m < 3:
        # with one or two beams at most one beam is a strict local minimum
        return out
    inc = 2.0 * 3.141592653589793 / m
    cdef Py_ssize_t* idx = <Py_ssize_t*> malloc(m * sizeof(Py_ssize_t))
    if idx == NULL:
        raise MemoryError()
    try:
        with nogil:
            for s in range(n):
                n_min = 0
                v1 = 0.0
                v2 = 0.0
                for i in range(m):
                    prev = d[s, i - 1] if i > 0 else d[s, m - 1]
                    nxt = d[s, i + 1] if i + 1 < m else d[s, 0]
                    di = d[s, i]
                    if di <= prev and di < nxt:
                        idx[n_min] = i
                        if n_min == 0:
                            v1 = di
                        elif n_min == 1:
                            if di < v1:
                                v2 = v1
                                v1 = di
                            else:
                                v2 = di
                        elif di < v1:
                            v2 = v1
                            v1 = di
                        elif di < v2:
                            v2 = di
                        n_min += 1
                if n_min < 2:
                    continue
                best_gap = m
                for i in range(n_min):
                    di = d[s, idx[i]]
                    if di != v1 and di != v2:
                        continue
                    for j in range(n_min):
                        if j == i:
                            continue
                        dj = d[s, idx[j]]
                        # unordered pair {v1, v2}: one end at v1, the other at v2
                        if not (di == v1 and dj == v2):
                            continue
                        gap = idx[i] - idx[j]
                        if gap < 0:
                            gap = -gap
                        if m - gap < gap:
                            gap = m - gap
                        if gap < best_gap:
                            best_gap = gap
                theta = best_gap * inc
                res[s, 0] = sqrt(fabs(v1 * v1 + v2 * v2 - 2.0 * v1 * v2 * cos(theta)))
                res[s, 1] = theta
    finally:
        free(idx)
    return out
