# Ray casting on an occupancy grid (Amanatides & Woo grid traversal), OpenMP over poses.

import numpy as np

from skboostrange._validation import check_finite

from cpython.exc cimport PyErr_CheckSignals
from cython.parallel cimport prange
from libc.math cimport cos, sin, floor, INFINITY
from libc.stdint cimport int64_t
from libc.stdlib cimport free, malloc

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


# A grid traversal is a chain of dependent steps (compare, select, add: about six
# cycles each), so one ray at a time leaves the core mostly waiting; where the
# processor has AVX2, four rays of a pose are in flight at once (_cast_pose_avx2),
# 1.8x faster. Each ray still takes exactly the steps and additions it would take
# alone, so the ranges are the same to the bit. The grid is read with a border of
# cells marked _OUTSIDE, so a step needs no bounds check: a ray that leaves the grid
# reads the border (max_t).
DEF _OUTSIDE = 2


cdef struct _Ray:
    double t_max_x      # ray length to the next vertical / horizontal cell boundary
    double t_max_y
    double t_delta_x    # ray length per cell, along x / y
    double t_delta_y
    double t0           # where the ray entered the grid (0 inside)
    double result       # the range in cells, once the ray has ended
    Py_ssize_t cell     # index of the current cell in the bordered grid
    Py_ssize_t step_x   # index step to the next cell along x / y (0 when parallel)
    Py_ssize_t step_y
    Py_ssize_t beam


cdef inline bint _ray_start(const unsigned char* cells, Py_ssize_t height,
                            Py_ssize_t width, double gx, double gy, double dx,
                            double dy, double max_t, _Ray* ray) noexcept nogil:
    """Start the ray from (gx, gy) along (dx, dy) = (cos, sin) of its angle, in cells;
    False (and ``ray.result`` set) when it ends before its first step.

    ``cells`` is the bordered grid, rows of ``width + 2``. Positions outside the grid
    march (in closed form) to the point where the ray enters it, the outside counting
    as free; a ray that never enters, or enters beyond ``max_t``, reads ``max_t``.
    """
    cdef double w = <double> width
    cdef double h = <double> height
    cdef double t0 = 0.0, tx0, tx1, ty0, ty1, t1, ex, ey
    cdef Py_ssize_t ix, iy
    if 0.0 <= gx < w and 0.0 <= gy < h:
        ix = <Py_ssize_t> floor(gx)
        iy = <Py_ssize_t> floor(gy)
    else:
        # entry into the grid [0, w) x [0, h) by the slab method
        if not (_slab(gx, dx, w, &tx0, &tx1) and _slab(gy, dy, h, &ty0, &ty1)):
            ray.result = max_t
            return False
        t0 = tx0 if tx0 > ty0 else ty0
        t1 = tx1 if tx1 < ty1 else ty1
        if not (t0 < t1) or t1 <= 0.0:
            ray.result = max_t  # the ray misses the grid or points away from it
            return False
        if t0 < 0.0:
            t0 = 0.0
        if t0 >= max_t:
            ray.result = max_t
            return False
        ex = gx + t0 * dx
        ey = gy + t0 * dy
        # the entry point lies on the grid's boundary up to rounding: clamp its cell
        ix = 0 if ex < 0.0 else (width - 1 if ex >= w else <Py_ssize_t> floor(ex))
        iy = 0 if ey < 0.0 else (height - 1 if ey >= h else <Py_ssize_t> floor(ey))
    ray.cell = (iy + 1) * (width + 2) + ix + 1
    if cells[ray.cell]:
        ray.result = t0
        return False
    _axis_steps(gx, ix, dx, &ray.step_x, &ray.t_delta_x, &ray.t_max_x)
    _axis_steps(gy, iy, dy, &ray.step_y, &ray.t_delta_y, &ray.t_max_y)
    ray.step_y *= width + 2
    ray.t0 = t0
    return True


cdef inline double _range_at(double t, unsigned char c, double t0,
                             double max_t) noexcept nogil:
    """The range of a ray that ended on a step of length ``t`` into a cell of value
    ``c``: ``max_t`` beyond the range (or NaN) and at the border, else where it met
    the blocked cell (not before its entry into the grid, ``t0``)."""
    if not (t <= max_t) or c == _OUTSIDE:
        return max_t
    return t if t > t0 else t0


cdef inline bint _ray_step(const unsigned char* cells, double max_t,
                           _Ray* ray) noexcept nogil:
    """One cell further; True (and ``ray.result`` set) when the ray ends there.

    Which boundary comes next alternates irregularly along a slanted ray, so a step
    is taken without a branch on it: both axes are updated by a selected increment,
    the axis not crossed by an exact 0 (the same sums as branching). A ray crosses at
    most ``width + height + 2`` boundaries before it reaches the border, which ends
    it, so every ray ends.
    """
    cdef bint bx = ray.t_max_x < ray.t_max_y
    cdef double t = ray.t_max_x if bx else ray.t_max_y
    ray.cell = ray.cell + (ray.step_x if bx else ray.step_y)
    ray.t_max_x = ray.t_max_x + (ray.t_delta_x if bx else 0.0)
    ray.t_max_y = ray.t_max_y + (0.0 if bx else ray.t_delta_y)
    cdef unsigned char c = cells[ray.cell]
    if c or not (t <= max_t):
        ray.result = _range_at(t, c, ray.t0, max_t)
        return True
    return False


cdef inline bint _next_ray(const unsigned char* cells, Py_ssize_t height,
                           Py_ssize_t width, double gx, double gy, const double* dxs,
                           const double* dys, Py_ssize_t m, double max_t, double scale,
                           Py_ssize_t* nxt, double* out, _Ray* ray) noexcept nogil:
    """Start the next beam that needs a traversal in ``ray`` (False when none is left);
    the beams before it, which end at once, are written to ``out``."""
    while nxt[0] < m:
        ray.beam = nxt[0]
        nxt[0] += 1
        if _ray_start(cells, height, width, gx, gy, dxs[ray.beam], dys[ray.beam],
                      max_t, ray):
            return True
        out[ray.beam] = scale * ray.result
    return False


cdef inline void _finish(const unsigned char* cells, double max_t, double scale,
                         double* out, _Ray* ray) noexcept nogil:
    while not _ray_step(cells, max_t, ray):
        pass
    out[ray.beam] = scale * ray.result


cdef extern from *:
    """
    /* Four rays stepped side by side in AVX2 where the compiler and the processor have
       it. The lanes hold each ray's distances to its next cell boundaries, their
       increments and its cell index; a step is the scalar step of _ray_step in every
       lane (a compare, a blend, an and and an add per axis: the same sums), and the
       four cells are then read. The kernel returns, as a bit mask, the lanes whose ray
       ended on the step, with the lanes' state, the step's length and the cell read. */
    #include <stdint.h>
    #if defined(__GNUC__) && defined(__x86_64__)
    #include <immintrin.h>
    static int skb_cast_have_avx2(void) {
        __builtin_cpu_init();
        return __builtin_cpu_supports("avx2");
    }
    __attribute__((target("avx2")))
    static int skb_cast_step4(const unsigned char* cells, double max_t, double* tmx,
                              double* tmy, const double* tdx, const double* tdy,
                              int64_t* cell, const int64_t* sx, const int64_t* sy,
                              double* t_end, unsigned char* c_end) {
        __m256d vx = _mm256_loadu_pd(tmx), vy = _mm256_loadu_pd(tmy);
        const __m256d dx = _mm256_loadu_pd(tdx), dy = _mm256_loadu_pd(tdy);
        const __m256d mt = _mm256_set1_pd(max_t);
        const __m256d vsx = _mm256_castsi256_pd(_mm256_loadu_si256((const __m256i*) sx));
        const __m256d vsy = _mm256_castsi256_pd(_mm256_loadu_si256((const __m256i*) sy));
        __m256i vc = _mm256_loadu_si256((const __m256i*) cell);
        int64_t idx[4];
        for (;;) {
            const __m256d bx = _mm256_cmp_pd(vx, vy, _CMP_LT_OQ);
            const __m256d t = _mm256_blendv_pd(vy, vx, bx);
            vc = _mm256_add_epi64(vc, _mm256_castpd_si256(_mm256_blendv_pd(vsy, vsx, bx)));
            vx = _mm256_add_pd(vx, _mm256_and_pd(bx, dx));
            vy = _mm256_add_pd(vy, _mm256_andnot_pd(bx, dy));
            _mm256_storeu_si256((__m256i*) idx, vc);
            const unsigned char c0 = cells[idx[0]], c1 = cells[idx[1]];
            const unsigned char c2 = cells[idx[2]], c3 = cells[idx[3]];
            /* not (t <= max_t): beyond the range, or NaN */
            const int ended = _mm256_movemask_pd(_mm256_cmp_pd(t, mt, _CMP_NLE_UQ))
                | (c0 != 0) | ((c1 != 0) << 1) | ((c2 != 0) << 2) | ((c3 != 0) << 3);
            if (ended) {
                _mm256_storeu_pd(tmx, vx);
                _mm256_storeu_pd(tmy, vy);
                _mm256_storeu_si256((__m256i*) cell, vc);
                _mm256_storeu_pd(t_end, t);
                c_end[0] = c0; c_end[1] = c1; c_end[2] = c2; c_end[3] = c3;
                return ended;
            }
        }
    }
    #else
    static int skb_cast_have_avx2(void) { return 0; }
    static int skb_cast_step4(const unsigned char* cells, double max_t, double* tmx,
                              double* tmy, const double* tdx, const double* tdy,
                              int64_t* cell, const int64_t* sx, const int64_t* sy,
                              double* t_end, unsigned char* c_end) { return 0; }
    #endif
    """
    int skb_cast_have_avx2() nogil
    int skb_cast_step4(const unsigned char* cells, double max_t, double* tmx,
                       double* tmy, const double* tdx, const double* tdy,
                       int64_t* cell, const int64_t* sx, const int64_t* sy,
                       double* t_end, unsigned char* c_end) noexcept nogil


HAVE_AVX2 = bool(skb_cast_have_avx2())
cdef bint _avx2 = HAVE_AVX2


def _use_avx2(bint on):
    """Cast four rays at a time in AVX2 (when available) or one at a time; returns the
    previous choice. The ranges are the same either way."""
    global _avx2
    previous = _avx2
    _avx2 = on and HAVE_AVX2
    return previous


cdef inline bint _lane_start(const unsigned char* cells, Py_ssize_t height,
                             Py_ssize_t width, double gx, double gy, const double* dxs,
                             const double* dys, Py_ssize_t m, double max_t,
                             double scale, Py_ssize_t* nxt, double* out, int q,
                             Py_ssize_t* beam, double* tmx, double* tmy, double* tdx,
                             double* tdy, double* t0, int64_t* cell, int64_t* sx,
                             int64_t* sy) noexcept nogil:
    """Lane ``q`` takes the next beam that needs a traversal (False: none is left)."""
    cdef _Ray ray
    if not _next_ray(cells, height, width, gx, gy, dxs, dys, m, max_t, scale, nxt, out,
                     &ray):
        return False
    beam[q] = ray.beam
    tmx[q] = ray.t_max_x
    tmy[q] = ray.t_max_y
    tdx[q] = ray.t_delta_x
    tdy[q] = ray.t_delta_y
    t0[q] = ray.t0
    cell[q] = ray.cell
    sx[q] = ray.step_x
    sy[q] = ray.step_y
    return True


cdef void _cast_pose_avx2(const unsigned char* cells, Py_ssize_t height,
                          Py_ssize_t width, double gx, double gy, const double* dxs,
                          const double* dys, Py_ssize_t m, double max_t, double scale,
                          double* out) noexcept nogil:
    """:func:`_cast_pose` with four rays in flight in AVX2 while beams are left."""
    cdef double tmx[4]
    cdef double tmy[4]
    cdef double tdx[4]
    cdef double tdy[4]
    cdef double t0[4]
    cdef double t_end[4]
    cdef int64_t cell[4]
    cdef int64_t sx[4]
    cdef int64_t sy[4]
    cdef unsigned char c_end[4]
    cdef Py_ssize_t beam[4]
    cdef Py_ssize_t nxt = 0
    cdef int q, ended, live = 0
    cdef _Ray ray
    for q in range(4):
        beam[q] = -1
    for q in range(4):
        if not _lane_start(cells, height, width, gx, gy, dxs, dys, m, max_t, scale,
                           &nxt, out, q, beam, tmx, tmy, tdx, tdy, t0, cell, sx, sy):
            break
        live += 1
    while live == 4:
        ended = skb_cast_step4(cells, max_t, tmx, tmy, tdx, tdy, cell, sx, sy, t_end,
                               c_end)
        for q in range(4):
            if not (ended >> q) & 1:
                continue
            out[beam[q]] = scale * _range_at(t_end[q], c_end[q], t0[q], max_t)
            if not _lane_start(cells, height, width, gx, gy, dxs, dys, m, max_t, scale,
                               &nxt, out, q, beam, tmx, tmy, tdx, tdy, t0, cell, sx,
                               sy):
                beam[q] = -1
                live -= 1
    # no beam is left (or fewer than four needed a traversal): the rays still in
    # flight finish one by one
    for q in range(4):
        if beam[q] < 0:
            continue
        ray.beam = beam[q]
        ray.t_max_x = tmx[q]
        ray.t_max_y = tmy[q]
        ray.t_delta_x = tdx[q]
        ray.t_delta_y = tdy[q]
        ray.t0 = t0[q]
        ray.cell = cell[q]
        ray.step_x = sx[q]
        ray.step_y = sy[q]
        _finish(cells, max_t, scale, out, &ray)


cdef void _cast_pose(const unsigned char* cells, Py_ssize_t height, Py_ssize_t width,
                     double gx, double gy, const double* dxs, const double* dys,
                     Py_ssize_t m, double max_t, double scale,
                     double* out) noexcept nogil:
    """``out[k] = scale *`` the distance in cells from (gx, gy) along (dxs[k], dys[k])
    to the first blocked cell, for the m beams of one pose (``cells`` bordered)."""
    if _avx2:
        _cast_pose_avx2(cells, height, width, gx, gy, dxs, dys, m, max_t, scale, out)
        return
    cdef _Ray ray
    cdef Py_ssize_t k
    for k in range(m):
        ray.beam = k
        if _ray_start(cells, height, width, gx, gy, dxs[k], dys[k], max_t, &ray):
            _finish(cells, max_t, scale, out, &ray)
        else:
            out[k] = scale * ray.result


cdef void _cast_block(const unsigned char[:, ::1] bordered, const double[::1] gx,
                      const double[::1] gy, const double[::1] theta,
                      const double[::1] angles, double max_t, double scale,
                      Py_ssize_t start, Py_ssize_t stop, int n_threads,
                      const double[:, ::1] dirs, double[:, ::1] res) noexcept nogil:
    # poses start..stop; ``bordered`` is the grid with its border of _OUTSIDE cells
    cdef Py_ssize_t height = bordered.shape[0] - 2
    cdef Py_ssize_t width = bordered.shape[1] - 2
    cdef Py_ssize_t m = angles.shape[0]
    cdef Py_ssize_t i
    cdef const unsigned char* cells = &bordered[0, 0]
    if dirs.shape[0] == 2:
        # every pose of the block has the same heading: the directions of its beams
        # were computed once (with the same cos and sin of the same angles)
        if n_threads > 0:
            for i in prange(start, stop, schedule="dynamic", chunksize=1,
                            num_threads=n_threads):
                _cast_pose(cells, height, width, gx[i], gy[i], &dirs[0, 0],
                           &dirs[1, 0], m, max_t, scale, &res[i, 0])
        else:
            for i in prange(start, stop, schedule="dynamic", chunksize=1):
                _cast_pose(cells, height, width, gx[i], gy[i], &dirs[0, 0],
                           &dirs[1, 0], m, max_t, scale, &res[i, 0])
        return
    if n_threads > 0:
        for i in prange(start, stop, schedule="dynamic", chunksize=1,
                        num_threads=n_threads):
            _cast_heading(cells, height, width, gx[i], gy[i], theta[i], angles, max_t,
                          scale, &res[i, 0])
    else:
        for i in prange(start, stop, schedule="dynamic", chunksize=1):
            _cast_heading(cells, height, width, gx[i], gy[i], theta[i], angles, max_t,
                          scale, &res[i, 0])


cdef void _cast_heading(const unsigned char* cells, Py_ssize_t height, Py_ssize_t width,
                        double gx, double gy, double theta, const double[::1] angles,
                        double max_t, double scale, double* out) noexcept nogil:
    """The beams of one pose with its own heading: the directions ``cos`` and ``sin``
    of ``theta + angles[k]``, then :func:`_cast_pose`."""
    cdef Py_ssize_t m = angles.shape[0], k
    cdef double* buf = <double*> malloc(2 * m * sizeof(double))
    cdef double a, dx, dy
    if buf == NULL:
        # no memory for the directions: one beam at a time (the same ranges)
        for k in range(m):
            a = theta + angles[k]
            dx = cos(a)
            dy = sin(a)
            _cast_pose(cells, height, width, gx, gy, &dx, &dy, 1, max_t, scale, &out[k])
        return
    for k in range(m):
        a = theta + angles[k]
        buf[k] = cos(a)
        buf[m + k] = sin(a)
    _cast_pose(cells, height, width, gx, gy, buf, buf + m, m, max_t, scale, out)
    free(buf)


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
    # 1 on blocked cells, and a border of _OUTSIDE cells around the grid
    bordered = np.full((blocked.shape[0] + 2, blocked.shape[1] + 2), _OUTSIDE,
                       dtype=np.uint8)
    bordered[1:-1, 1:-1] = blocked != 0
    cdef const unsigned char[:, ::1] grid = bordered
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
    dirs_arr = np.empty((2 if np.all(theta == theta[0]) else 0, m))
    cdef double[:, ::1] dirs = dirs_arr
    if dirs.shape[0] == 2:
        for k in range(m):
            dirs[0, k] = cos(cth[0] + cang[k])
            dirs[1, k] = sin(cth[0] + cang[k])
    while start < n:
        stop = min(n, start + block)
        with nogil:
            _cast_block(grid, cgx, cgy, cth, cang, c_max_t, c_scale, start, stop,
                        n_threads, dirs, res)
        PyErr_CheckSignals()
        start = stop
    return out
