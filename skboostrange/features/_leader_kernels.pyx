# cython: language_level=3
"""Sequential per-track passes of LeaderTrackFeatures over rows sorted by (track, t)."""

import numpy as np

from libc.math cimport atan2, cos, fabs, fmod, isfinite, sin, sqrt, M_PI

cdef extern from "_skb_hypot.h":
    # hypot as glibc (>= 2.35) computes it, inlined: the same bits on every libm
    double skb_hypot(double x, double y) noexcept nogil

ctypedef Py_ssize_t intp

# rows between two exact recomputations of a sliding window's mean and squared
# deviations (also at least the window's length, so the cost stays O(1) per row)
cdef intp _REFRESH = 64


cdef inline double _wrap(double a) noexcept nogil:
    """Wrap an angle to (-pi, pi]."""
    if -M_PI < a <= M_PI:
        return a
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


def base_features(const double[::1] x, const double[::1] y, const double[::1] rx,
                  const double[::1] ry, const double[::1] th, const double[::1] vx,
                  const double[::1] vy, const double[::1] rvx, const double[::1] rvy,
                  const intp[::1] win_start, bint track_frame):
    """The 8 base features, (8, n), of rows in (track, t) order.

    Norms use ``hypot``, so distances and speeds do not overflow before their value
    does. Robot frame x forward, y left: speed, relative heading (0 for a zero velocity),
    relative velocity (x, y), bearing, distance, lateral and sagittal displacement
    (robot frame, or along/across the candidate's heading at the window's first row
    when ``track_frame``; the robot's heading there if that velocity is zero).
    """
    cdef intp n = x.shape[0], i, j
    out_arr = np.empty((8, n))
    cdef double[:, ::1] out = out_arr
    cdef double c, s, sp, dvx, dvy, dx, dy, lat, sag, ch, sh, spj, h
    with nogil:
        for i in range(n):
            c = cos(th[i])
            s = sin(th[i])
            sp = skb_hypot(vx[i], vy[i])
            out[0, i] = sp
            if sp > 0:
                h = atan2(c * vy[i] - s * vx[i], c * vx[i] + s * vy[i])
                out[1, i] = M_PI if h == -M_PI else h
            else:
                out[1, i] = 0.0
            dvx = vx[i] - rvx[i]
            dvy = vy[i] - rvy[i]
            out[2, i] = c * dvx + s * dvy
            out[3, i] = c * dvy - s * dvx
            dx = x[i] - rx[i]
            dy = y[i] - ry[i]
            sag = c * dx + s * dy
            lat = c * dy - s * dx
            h = atan2(lat, sag)
            out[4, i] = M_PI if h == -M_PI else h
            out[5, i] = skb_hypot(dx, dy)
            if track_frame:
                j = win_start[i]
                spj = skb_hypot(vx[j], vy[j])
                if spj > 0:
                    ch = vx[j] / spj
                    sh = vy[j] / spj
                else:
                    ch = cos(th[j])
                    sh = sin(th[j])
                dx = x[i] - x[j]
                dy = y[i] - y[j]
                sag = ch * dx + sh * dy
                lat = ch * dy - sh * dx
            out[6, i] = lat
            out[7, i] = sag
    return out_arr


cdef double _scaled_std(const double[:, ::1] vals, intp j, intp i, intp k,
                        double* mean_out, double* m2_out) noexcept nogil:
    """Population std of ``vals[j:i + 1, k]`` without overflow, for windows whose
    squared deviations exceed the float range: halved values (their differences stay
    finite), deviations divided by the largest one. Also the window's mean and sum
    of squared deviations (inf when that does not fit a float)."""
    cdef intp q, n = i - j + 1
    cdef double mu_h = 0.0, scale = 0.0, ssum = 0.0, d
    for q in range(j, i + 1):
        mu_h += (0.5 * vals[q, k]) / n
    for q in range(j, i + 1):
        d = fabs(0.5 * vals[q, k] - mu_h)
        if d > scale:
            scale = d
    mean_out[0] = 2.0 * mu_h
    if scale == 0.0:
        m2_out[0] = 0.0
        return 0.0
    for q in range(j, i + 1):
        d = (0.5 * vals[q, k] - mu_h) / scale
        ssum += d * d
    m2_out[0] = 4.0 * scale * scale * ssum
    return 2.0 * (scale * sqrt(ssum / n))


def derivatives_and_stds(const double[:, ::1] base, const double[::1] ts,
                         const intp[::1] start_of, const intp[::1] win_start,
                         const unsigned char[::1] is_angle, const intp[::1] dest,
                         double[:, ::1] out):
    """Fill ``out[dest[i]]`` with the base features, derivatives and window stds.

    ``base`` is (m, n), its columns in (track, t) order; ``out`` is (n, 3 m) in the caller's row
    order. Derivatives are backward differences over the time step (angle differences
    wrapped; 0 on a track's first row). Window stds (ddof=0) come from a sliding
    Welford update (add the new row, remove the rows that left the window), restarted
    on every track; angles enter unwrapped (the running sum of wrapped differences).
    The update works with deviations from the window's mean, and every
    ``max(64, window rows)`` rows the mean and squared deviations are recomputed
    exactly (two passes over the window), so rounding cannot drift along long tracks;
    a window holding one row has std exactly 0. When the squared deviations overflow
    (a spread above ~1e154), that window is recomputed with scaled values instead.
    """
    cdef intp n = base.shape[1], m = base.shape[0], i, k, s0, j, r, jprev = 0
    cdef intp n_in = 0, since = 0, q
    cdef double ref, acc, mu
    vals_arr = np.empty((n, m))
    mean_arr = np.zeros(m)
    m2_arr = np.zeros(m)
    cdef double[:, ::1] vals = vals_arr
    cdef double[::1] mean = mean_arr, m2 = m2_arr
    cdef double f, d, inv_dt, v, delta, new_mean, var, inv_n
    cdef bint first
    with nogil:
        for i in range(n):
            s0 = start_of[i]
            j = win_start[i]
            first = s0 == i
            r = dest[i]
            inv_dt = 0.0 if first else 1.0 / (ts[i] - ts[i - 1])
            for k in range(m):
                f = base[k, i]
                out[r, k] = f
                if first:
                    d = 0.0
                    v = f
                else:
                    d = f - base[k, i - 1]
                    if is_angle[k]:
                        d = _wrap(d)
                        v = vals[i - 1, k] + d
                    else:
                        v = f
                vals[i, k] = v
                out[r, m + k] = d * inv_dt
            if first:
                for k in range(m):
                    mean[k] = vals[i, k]
                    m2[k] = 0.0
                n_in = 1
                jprev = i
                since = 0
            else:
                n_in += 1
                inv_n = 1.0 / n_in
                for k in range(m):
                    v = vals[i, k]
                    delta = v - mean[k]
                    mean[k] += delta * inv_n
                    m2[k] += delta * (v - mean[k])
                while jprev < j:
                    n_in -= 1
                    inv_n = 1.0 / n_in
                    for k in range(m):
                        v = vals[jprev, k]
                        delta = v - mean[k]
                        new_mean = mean[k] - delta * inv_n
                        m2[k] -= delta * (v - new_mean)
                        mean[k] = new_mean
                    jprev += 1
                since += 1
                if n_in == 1:
                    for k in range(m):
                        mean[k] = vals[i, k]
                        m2[k] = 0.0
                elif since >= _REFRESH and since >= n_in:
                    # two-pass recomputation over the window: stops the slow drift
                    # of the updates (amortised O(1) per row)
                    for k in range(m):
                        ref = vals[j, k]
                        acc = 0.0
                        for q in range(j, i + 1):
                            acc += vals[q, k] - ref
                        mu = ref + acc / n_in
                        acc = 0.0
                        for q in range(j, i + 1):
                            acc += (vals[q, k] - mu) * (vals[q, k] - mu)
                        mean[k] = mu
                        m2[k] = acc
                    since = 0
            inv_n = 1.0 / n_in
            for k in range(m):
                var = m2[k] * inv_n
                if isfinite(var) and isfinite(mean[k]):
                    out[r, 2 * m + k] = sqrt(var) if var > 0 else 0.0
                else:  # overflow: exact scaled recomputation, which also resets the state
                    out[r, 2 * m + k] = _scaled_std(vals, j, i, k, &mean[k], &m2[k])
    return out
