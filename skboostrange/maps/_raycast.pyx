# Ray casting on an occupancy grid (Amanatides & Woo grid traversal), OpenMP over poses.

import numpy as np

from skboostrange._validation import check_finite

from cpython.exc cimport PyErr_CheckSignals
from cython.parallel cimport prange
from libc.math cimport cos, sin, floor, INFINITY

# Cell visits per block of poses cast without the GIL; Python signal handlers (Ctrl-C)
# run between blocks, so a block takes milliseconds even on a large grid.
cdef double _BLOCK_VISITS = 4.0e6


cdef inline bint _slab(double g, double d, double size, double* t_in,
                       double* t_out) noexcept nogil:
    """The ray parameters ``t_in <= t_out`` between which ``g + t * d`` lies in
    ``[0, size)``, on one axis; False when it never does (``d == 0`` outside)."""
    if d > 0:
        t_in[0] = -g / d
        t_out[0] = (size - g) / d
    elif d < 0:
        t_in[0] = (size - g) / d
        t_out[0] = -g / d
    elif 0.0 <= g < size:
        t_in[0] = -INFINITY
        t_out[0] = INFINITY
    else:
        return False
    return True


cdef inline void _axis_steps(double g, Py_ssize_t i, double d, Py_ssize_t* step,
                             double* t_delta, double* t_next) noexcept nogil:
    """Grid traversal along one axis from position ``g`` in cell ``i``, direction
    ``d``: the cell step, the ray length per cell and to the next cell boundary."""
    if d > 0:
        step[0] = 1
        t_delta[0] = 1.0 / d
        t_next[0] = (i + 1 - g) * t_delta[0]
    elif d < 0:
        step[0] = -1
        t_delta[0] = -1.0 / d
        t_next[0] = (g - i) * t_delta[0]
    else:
        step[0] = 0
        t_delta[0] = INFINITY
        t_next[0] = INFINITY


cdef inline double _cast_one(const unsigned char[:, ::1] blocked, Py_ssize_t height,
                             Py_ssize_t width, double gx, double gy, double angle,
                             double max_t) noexcept nogil:
    """Distance in cells from (gx, gy) along ``angle`` to the first blocked cell.

    Positions outside the grid march (in closed form) to the point where the ray
    enters it, the outside counting as free; a ray that never enters, or enters
    beyond ``max_t``, reads ``max_t``. The traversal visits at most
    ``width + height + 1`` cells, whatever the inputs.
    """
    return _cast_dir(blocked, height, width, gx, gy, cos(angle), sin(angle), max_t)


cdef inline double _cast_dir(const unsigned char[:, ::1] blocked, Py_ssize_t height,
                             Py_ssize_t width, double gx, double gy, double dx,
                             double dy, double max_t) noexcept nogil:
    # _cast_one along the direction (dx, dy) = (cos, sin) of the ray's angle
    cdef double w = <double> width
    cdef double h = <double> height
    cdef double t0 = 0.0, tx0, tx1, ty0, ty1, t1, ex, ey
    cdef Py_ssize_t ix, iy, step_x, step_y, n_steps
    cdef Py_ssize_t max_steps = width + height + 2
    cdef double t_max_x, t_max_y, t_delta_x, t_delta_y, t
    if 0.0 <= gx < w and 0.0 <= gy < h:
        ix = <Py_ssize_t> floor(gx)
        iy = <Py_ssize_t> floor(gy)
    else:
        # entry into the grid [0, w) x [0, h) by the slab method
        if not (_slab(gx, dx, w, &tx0, &tx1) and _slab(gy, dy, h, &ty0, &ty1)):
            return max_t
        t0 = tx0 if tx0 > ty0 else ty0
        t1 = tx1 if tx1 < ty1 else ty1
        if not (t0 < t1) or t1 <= 0.0:
            return max_t  # the ray misses the grid or points away from it
        if t0 < 0.0:
            t0 = 0.0
        if t0 >= max_t:
            return max_t
        ex = gx + t0 * dx
        ey = gy + t0 * dy
        # the entry point lies on the grid's boundary up to rounding: clamp its cell
        ix = 0 if ex < 0.0 else (width - 1 if ex >= w else <Py_ssize_t> floor(ex))
        iy = 0 if ey < 0.0 else (height - 1 if ey >= h else <Py_ssize_t> floor(ey))
    if blocked[iy, ix]:
        return t0
    _axis_steps(gx, ix, dx, &step_x, &t_delta_x, &t_max_x)
    _axis_steps(gy, iy, dy, &step_y, &t_delta_y, &t_max_y)
    # every step crosses one cell boundary: a ray crosses at most width + height of
    # them before it leaves the grid, so the bound only guards against rounding.
    # Which boundary comes next alternates irregularly along a slanted ray, so a
    # step is taken without a branch on it: both axes are updated by a selected
    # increment, the axis not crossed by an exact 0 (the same sums as branching).
    cdef const unsigned char* cells = &blocked[0, 0]
    cdef bint bx
    for n_steps in range(max_steps):
        bx = t_max_x < t_max_y
        t = t_max_x if bx else t_max_y
        ix = ix + (step_x if bx else 0)
        iy = iy + (0 if bx else step_y)
        t_max_x = t_max_x + (t_delta_x if bx else 0.0)
        t_max_y = t_max_y + (0.0 if bx else t_delta_y)
        if not (t <= max_t):
            return max_t
        if <size_t> ix >= <size_t> width or <size_t> iy >= <size_t> height:
            return max_t
        if cells[iy * width + ix]:
            return t if t > t0 else t0
    return max_t


cdef void _cast_block(const unsigned char[:, ::1] blocked, const double[::1] gx,
                      const double[::1] gy, const double[::1] theta,
                      const double[::1] angles, double max_t, double scale,
                      Py_ssize_t start, Py_ssize_t stop, int n_threads,
                      const double[:, ::1] dirs, double[:, ::1] res) noexcept nogil:
    cdef Py_ssize_t height = blocked.shape[0]
    cdef Py_ssize_t width = blocked.shape[1]
    cdef Py_ssize_t m = angles.shape[0]
    cdef Py_ssize_t i, k
    if dirs.shape[0] == m:
        # every pose of the block has the same heading: the directions of its beams
        # were computed once (with the same cos and sin of the same angles)
        if n_threads > 0:
            for i in prange(start, stop, schedule="dynamic", chunksize=1,
                            num_threads=n_threads):
                for k in range(m):
                    res[i, k] = scale * _cast_dir(blocked, height, width, gx[i], gy[i],
                                                  dirs[k, 0], dirs[k, 1], max_t)
        else:
            for i in prange(start, stop, schedule="dynamic", chunksize=1):
                for k in range(m):
                    res[i, k] = scale * _cast_dir(blocked, height, width, gx[i], gy[i],
                                                  dirs[k, 0], dirs[k, 1], max_t)
        return
    if n_threads > 0:
        for i in prange(start, stop, schedule="dynamic", chunksize=1,
                        num_threads=n_threads):
            for k in range(m):
                res[i, k] = scale * _cast_one(blocked, height, width, gx[i], gy[i],
                                              theta[i] + angles[k], max_t)
    else:
        for i in prange(start, stop, schedule="dynamic", chunksize=1):
            for k in range(m):
                res[i, k] = scale * _cast_one(blocked, height, width, gx[i], gy[i],
                                              theta[i] + angles[k], max_t)


def _check_poses(gx, gy, theta):
    check_finite(lambda count, i: (
        f"poses must be finite; {count} pose(s) are not, the first is pose {i}: grid "
        f"position ({float(gx[i])!r}, {float(gy[i])!r}) (the pose minus the map origin, "
        f"over the resolution), heading {float(theta[i])!r}."), gx, gy, theta)


def _check_angles(angles):
    check_finite(lambda count, k: (
        f"angles must be finite; {count} beam angle(s) are not, the first is beam {k}: "
        f"{float(angles[k])!r} (check angle_min)."), angles)


def cast_rays(blocked, gx, gy, theta, angles, max_t, scale, int n_threads=0):
    """Ranges of ``len(angles)`` rays from each grid position ``(gx, gy)``.

    ``blocked[iy, ix]`` is non-zero for cells that stop a ray; row ``iy`` grows with
    the world ``y``. Positions are in cell units (a cell spans ``[ix, ix + 1)``), the
    ray of pose ``i`` and beam ``k`` points at ``theta[i] + angles[k]``. Ranges are the
    distance to the boundary of the first blocked cell, capped at ``max_t`` (also for
    rays that leave the grid), multiplied by ``scale``.

    A position outside the grid is cast as well: the ray travels through the outside
    (which counts as free) to the point where it enters the grid and goes on from
    there, so a wall in front of a sensor standing outside the map is seen; a ray that
    misses the grid reads ``max_t``. A position inside a blocked cell reads 0.

    Every ray visits at most ``width + height + 1`` cells. The poses are cast in
    blocks without the GIL, and Python's signal handlers run between blocks, so a
    long cast stops on Ctrl-C (``KeyboardInterrupt``).

    Raises
    ------
    ValueError
        When a pose (``gx``, ``gy``, ``theta``), a beam angle, ``max_t`` or ``scale``
        is not finite (``max_t`` and ``scale`` must also be positive), when the
        arrays' lengths differ, or when ``blocked`` is not 2-D.
    """
    blocked = np.ascontiguousarray(blocked, dtype=np.uint8)
    if blocked.ndim != 2:
        raise ValueError(f"blocked must be a 2-D grid, got shape {blocked.shape}.")
    gx = np.ascontiguousarray(gx, dtype=np.float64).reshape(-1)
    gy = np.ascontiguousarray(gy, dtype=np.float64).reshape(-1)
    theta = np.ascontiguousarray(theta, dtype=np.float64).reshape(-1)
    angles = np.ascontiguousarray(angles, dtype=np.float64).reshape(-1)
    cdef Py_ssize_t n = gx.shape[0]
    cdef Py_ssize_t m = angles.shape[0]
    if gy.shape[0] != n or theta.shape[0] != n:
        raise ValueError(
            "poses: gx, gy and theta must have the same length, got "
            f"{gx.shape[0]}, {gy.shape[0]} and {theta.shape[0]}."
        )
    try:
        max_t = float(max_t)
        scale = float(scale)
    except (TypeError, ValueError, OverflowError):
        raise ValueError(
            f"max_range (max_t={max_t!r}) and resolution (scale={scale!r}) must be "
            "numbers."
        ) from None
    if not (np.isfinite(scale) and scale > 0):
        raise ValueError(f"resolution (scale) must be finite and positive, got {scale!r}.")
    if not (np.isfinite(max_t) and max_t > 0):
        raise ValueError(
            "max_range must be finite and positive; in cells (max_range / resolution) "
            f"it is {max_t!r}."
        )
    _check_poses(gx, gy, theta)
    _check_angles(angles)
    with np.errstate(over="ignore"):
        overflow = n and m and not np.isfinite(np.abs(theta).max() + np.abs(angles).max())
    if overflow:
        raise ValueError(
            "poses: heading + beam angle overflows; give headings and angle_min in "
            f"radians of moderate size (largest |theta| {float(np.abs(theta).max())!r})."
        )
    out = np.empty((n, m), dtype=np.float64)
    if n == 0 or m == 0:
        return out
    cdef double[:, ::1] res = out
    cdef const unsigned char[:, ::1] grid = blocked
    cdef const double[::1] cgx = gx, cgy = gy, cth = theta, cang = angles
    # cells visited per pose at most: bounded by the grid and by the ray's length
    cdef double per_ray = min(<double> (blocked.shape[0] + blocked.shape[1] + 2),
                              2.0 * max_t + 4.0)
    # (at least 16 poses a block, one pose a thread at a time: with many beams a block
    # of the visit budget held only four poses, handed to one thread in one piece)
    cdef Py_ssize_t block = max(16, <Py_ssize_t> (_BLOCK_VISITS / (per_ray * m)))
    cdef Py_ssize_t start = 0, stop
    cdef double c_max_t = max_t, c_scale = scale
    cdef Py_ssize_t k
    # one heading for every pose (a map labelled cell by cell): the beams' directions
    # once, instead of a cosine and a sine per ray
    dirs_arr = np.empty((m if np.all(theta == theta[0]) else 0, 2))
    cdef double[:, ::1] dirs = dirs_arr
    for k in range(dirs.shape[0]):
        dirs[k, 0] = cos(cth[0] + cang[k])
        dirs[k, 1] = sin(cth[0] + cang[k])
    while start < n:
        stop = min(n, start + block)
        with nogil:
            _cast_block(grid, cgx, cgy, cth, cang, c_max_t, c_scale, start, stop,
                        n_threads, dirs, res)
        PyErr_CheckSignals()
        start = stop
    return out
