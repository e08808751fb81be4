# Ray casting on an occupancy grid (Amanatides & Woo grid traversal), OpenMP over poses.

import numpy as np

from cython.parallel cimport prange
from libc.math cimport cos, sin, floor, fabs, INFINITY


cdef inline double _cast_one(const unsigned char[:, ::1] blocked, Py_ssize_t height,
                             Py_ssize_t width, double gx, double gy, double angle,
                             double max_t) noexcept nogil:
    """Distance in cells from (gx, gy) along ``angle`` to the first blocked cell."""
    cdef double dx = cos(angle)
    cdef double dy = sin(angle)
    cdef Py_ssize_t ix = <Py_ssize_t> floor(gx)
    cdef Py_ssize_t iy = <Py_ssize_t> floor(gy)
    cdef Py_ssize_t step_x, step_y
    cdef double t_max_x, t_max_y, t_delta_x, t_delta_y, t
    if ix < 0 or iy < 0 or ix >= width or iy >= height:
        return max_t
    if blocked[iy, ix]:
        return 0.0
    if dx > 0:
        step_x = 1
        t_delta_x = 1.0 / dx
        t_max_x = (ix + 1 - gx) * t_delta_x
    elif dx < 0:
        step_x = -1
        t_delta_x = -1.0 / dx
        t_max_x = (gx - ix) * t_delta_x
    else:
        step_x = 0
        t_delta_x = INFINITY
        t_max_x = INFINITY
    if dy > 0:
        step_y = 1
        t_delta_y = 1.0 / dy
        t_max_y = (iy + 1 - gy) * t_delta_y
    elif dy < 0:
        step_y = -1
        t_delta_y = -1.0 / dy
        t_max_y = (gy - iy) * t_delta_y
    else:
        step_y = 0
        t_delta_y = INFINITY
        t_max_y = INFINITY
    while True:
        if t_max_x < t_max_y:
            t = t_max_x
            ix = ix + step_x
            t_max_x = t_max_x + t_delta_x
        else:
            t = t_max_y
            iy = iy + step_y
            t_max_y = t_max_y + t_delta_y
        if t > max_t:
            return max_t
        if ix < 0 or iy < 0 or ix >= width or iy >= height:
            return max_t
        if blocked[iy, ix]:
            return t


def cast_rays(const unsigned char[:, ::1] blocked, const double[::1] gx,
              const double[::1] gy, const double[::1] theta, const double[::1] angles,
              double max_t, double scale, int n_threads=0):
    """Ranges of ``len(angles)`` rays from each grid position ``(gx, gy)``.

    ``blocked[iy, ix]`` is non-zero for cells that stop a ray; row ``iy`` grows with
    the world ``y``. Positions are in cell units (a cell spans ``[ix, ix + 1)``), the
    ray of pose ``i`` and beam ``k`` points at ``theta[i] + angles[k]``. Ranges are the
    distance to the boundary of the first blocked cell, capped at ``max_t`` (also for
    rays that leave the grid), multiplied by ``scale``.
    """
    cdef Py_ssize_t n = gx.shape[0]
    cdef Py_ssize_t m = angles.shape[0]
    cdef Py_ssize_t height = blocked.shape[0]
    cdef Py_ssize_t width = blocked.shape[1]
    if gy.shape[0] != n or theta.shape[0] != n:
        raise ValueError("gx, gy and theta must have the same length.")
    out = np.empty((n, m), dtype=np.float64)
    cdef double[:, ::1] res = out
    cdef Py_ssize_t i, k
    if n == 0 or m == 0:
        return out
    if n_threads > 0:
        for i in prange(n, nogil=True, schedule="dynamic", chunksize=16,
                        num_threads=n_threads):
            for k in range(m):
                res[i, k] = scale * _cast_one(blocked, height, width, gx[i], gy[i],
                                              theta[i] + angles[k], max_t)
    else:
        for i in prange(n, nogil=True, schedule="dynamic", chunksize=16):
            for k in range(m):
                res[i, k] = scale * _cast_one(blocked, height, width, gx[i], gy[i],
                                              theta[i] + angles[k], max_t)
    return out
