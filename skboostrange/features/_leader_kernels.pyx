# cython: language_level=3
"""Sequential per-track passes of LeaderTrackFeatures over rows sorted by (track, t)."""

import numpy as np

from libc.math cimport sqrt, fmod, M_PI

ctypedef Py_ssize_t intp


cdef inline double _wrap(double a) noexcept nogil:
    """Wrap an angle to (-pi, pi]."""
    a = fmod(a + M_PI, 2.0 * M_PI)
    if a < 0:
        a += 2.0 * M_PI
    a -= M_PI
    if a == -M_PI:
        a = M_PI
    return a


def window_start(const double[::1] ts, const intp[::1] start_of, double window, double tol):
    """First row j of the track of row i with ``ts[j] >= ts[i] - window - tol``."""
    cdef intp n = ts.shape[0], i, j = 0
    out_arr = np.empty(n, dtype=np.intp)
    cdef intp[::1] out = out_arr
    cdef double limit
    with nogil:
        for i in range(n):
            if start_of[i] == i:
                j = i
            limit = ts[i] - window - tol
            while ts[j] < limit:
                j += 1
            out[i] = j
    return out_arr


def kalman_cv(const double[::1] ts, const double[::1] zx, const double[::1] zy,
              const intp[::1] start_of, double q, double r, double v0_var):
    """Constant-velocity Kalman filter along each track; the filtered velocities.

    The axes are independent with the same noise, so they share one covariance.
    """
    cdef intp n = ts.shape[0], i
    vx_arr = np.empty(n)
    vy_arr = np.empty(n)
    cdef double[::1] vx_out = vx_arr, vy_out = vy_arr
    cdef double px = 0, py = 0, vx = 0, vy = 0, p00 = 0, p01 = 0, p11 = 0
    cdef double dt, dt2, s, k0, k1, ix, iy
    with nogil:
        for i in range(n):
            if start_of[i] == i:
                px = zx[i]
                py = zy[i]
                vx = 0.0
                vy = 0.0
                p00 = r
                p01 = 0.0
                p11 = v0_var
            else:
                dt = ts[i] - ts[i - 1]
                px = px + vx * dt
                py = py + vy * dt
                dt2 = dt * dt
                p00 = p00 + 2.0 * dt * p01 + dt2 * p11 + q * dt2 * dt / 3.0
                p01 = p01 + dt * p11 + q * dt2 / 2.0
                p11 = p11 + q * dt
                s = p00 + r
                k0 = p00 / s
                k1 = p01 / s
                ix = zx[i] - px
                iy = zy[i] - py
                px = px + k0 * ix
                py = py + k0 * iy
                vx = vx + k1 * ix
                vy = vy + k1 * iy
                p11 = p11 - k1 * p01
                p01 = (1.0 - k0) * p01
                p00 = (1.0 - k0) * p00
            vx_out[i] = vx
            vy_out[i] = vy
    return vx_arr, vy_arr


def derivatives_and_stds(const double[:, ::1] base, const double[::1] ts,
                         const intp[::1] start_of, const intp[::1] win_start,
                         const unsigned char[::1] is_angle, const intp[::1] dest,
                         double[:, ::1] out):
    """Fill ``out[dest[i]]`` with the base features, derivatives and window stds.

    ``base`` is (n, m) in (track, t) order; ``out`` is (n, 3 m) in the caller's row
    order. Derivatives are backward differences over the time step (angle differences
    wrapped; 0 on a track's first row). Window stds (ddof=0) use running sums,
    restarted on every track, of the values centred on the track's first value
    (angles: the sum of the wrapped differences, i.e. the unwrapped angle).
    """
    cdef intp n = base.shape[0], m = base.shape[1], i, k, s0, j, r
    p1_arr = np.empty((n, m))
    p2_arr = np.empty((n, m))
    g_arr = np.zeros(m)
    cdef double[:, ::1] p1 = p1_arr, p2 = p2_arr
    cdef double[::1] g = g_arr
    cdef double f, d, inv_dt, a1, a2, w1, w2, cnt, mean, var
    cdef bint first
    with nogil:
        for i in range(n):
            s0 = start_of[i]
            j = win_start[i]
            first = s0 == i
            r = dest[i]
            inv_dt = 0.0 if first else 1.0 / (ts[i] - ts[i - 1])
            cnt = <double>(i - j + 1)
            for k in range(m):
                f = base[i, k]
                out[r, k] = f
                if first:
                    d = 0.0
                    g[k] = 0.0
                    a1 = 0.0
                    a2 = 0.0
                else:
                    d = f - base[i - 1, k]
                    if is_angle[k]:
                        d = _wrap(d)
                        g[k] = g[k] + d
                    else:
                        g[k] = f - base[s0, k]
                    a1 = p1[i - 1, k] + g[k]
                    a2 = p2[i - 1, k] + g[k] * g[k]
                p1[i, k] = a1
                p2[i, k] = a2
                out[r, m + k] = d * inv_dt
                if j > s0:
                    w1 = a1 - p1[j - 1, k]
                    w2 = a2 - p2[j - 1, k]
                else:
                    w1 = a1
                    w2 = a2
                mean = w1 / cnt
                var = w2 / cnt - mean * mean
                out[r, 2 * m + k] = sqrt(var) if var > 0 else 0.0
    return out
