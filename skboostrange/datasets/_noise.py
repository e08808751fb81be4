"""Measurement noise and missing returns for simulated range scans."""

import numbers

import numpy as np
from numpy.typing import ArrayLike
from sklearn.utils import check_random_state

from skboostrange.scans import LaserScans

__all__ = ["perturb_scans"]


def _check_interval(name, value):
    try:
        lo, hi = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a pair (low, high) of floats; got {value!r}.")
    if not (0.0 <= lo <= hi) or not np.isfinite(hi):
        raise ValueError(f"{name} must satisfy 0 <= low <= high < inf; got {value!r}.")
    return lo, hi


def cut_at_range(ranges, limit, max_range):
    """``ranges`` with every return beyond ``limit`` (a scalar or one per scan, shape
    (n, 1)) made a no-return (``max_range``); no-returns stay as they are."""
    with np.errstate(invalid="ignore"):  # NaN compares False: stays as it is
        return np.where((ranges > limit) & (ranges < max_range), max_range, ranges)


def perturb_scans(ranges: ArrayLike | LaserScans, *,
                  range_noise: tuple[float, float] = (0.005, 0.015),
                  dropout_rate: float = 0.05, dropout_run: float = 4.0,
                  max_range: float = 30.0,
                  range_limit: tuple[float, float] | None = None,
                  random_state: int | np.random.RandomState | None = None
                  ) -> np.ndarray | LaserScans:
    """Ray-cast scans with the noise and the missing returns of a real laser.

    A ray caster returns the exact distance to the map's walls on every beam; a real
    laser adds range noise and returns nothing on glass, black or specular surfaces
    and through open doors to the outside. Per scan this draws a noise level
    ``sigma`` uniformly from ``range_noise`` and adds ``N(0, sigma**2)`` to every
    beam with a return, and draws a share of missing returns from an exponential
    distribution of mean ``dropout_rate`` (capped at 0.5), placed in runs of
    consecutive beams (cut at the last beam) whose lengths are geometric with mean
    ``dropout_run`` beams. With ``range_limit``, each scan also gets a maximum range
    drawn log-uniformly from it, beyond which its beams are no-returns, as a lidar of
    shorter range would see the same place.
    The defaults follow the CARMEN logs of the place experiment (SICK lasers at 0.5
    or 1 degree): noise on flat surfaces of 0.6-1.2 cm (from the second differences
    of neighbouring beams), missing returns in runs of 3.4-5 beams on average, 2-12 %
    of the beams per log with a skewed distribution over scans (median 0-9 %).

    Parameters
    ----------
    ranges : array-like of shape (n_scans, n_beams) or LaserScans
        Ranges in metres; values ``>= max_range``, NaN, inf and ``<= 0`` are
        no-returns and stay as they are.
    range_noise : (float, float), default=(0.005, 0.015)
        Bounds of the per-scan noise standard deviation, metres.
    dropout_rate : float, default=0.05
        Mean share of beams per scan without a return; 0 for none.
    dropout_run : float, default=4.0
        Mean length of a run of missing returns, in beams (>= 1).
    max_range : float, default=30.0
        The range written for a missing return, and the cap of noisy ranges.
    range_limit : (float, float) or None, default=None
        Bounds of the per-scan maximum range of the sensor, metres (e.g. ``(5.6,
        30)`` from a Hokuyo URG-04LX to a UTM-30LX; equal bounds for one range);
        beams measuring more become no-returns (``max_range``). Drawn after the
        noise and the missing returns, so the other draws of a seed do not change.
        None: no limit.
    random_state : int, RandomState instance or None, default=None
        Seeds the draws.

    Returns
    -------
    ranges : ndarray of shape (n_scans, n_beams) or LaserScans
        A perturbed copy (float64), a LaserScans with the same geometry, poses,
        labels and times when given one. Noisy ranges stay in ``(0, max_range]``; in
        a LaserScans, those beyond its ``range_max`` read as no-returns.
    """
    lo, hi = _check_interval("range_noise", range_noise)
    if not isinstance(dropout_rate, numbers.Real) or not 0.0 <= dropout_rate <= 0.5:
        raise ValueError(f"dropout_rate must be a float in [0, 0.5]; got {dropout_rate!r}.")
    if not isinstance(dropout_run, numbers.Real) or not dropout_run >= 1.0:
        raise ValueError(f"dropout_run must be a float >= 1; got {dropout_run!r}.")
    if not isinstance(max_range, numbers.Real) or not 0.0 < max_range < np.inf:
        raise ValueError(f"max_range must be a positive finite float; got {max_range!r}.")
    if range_limit is not None:
        limit_lo, limit_hi = _check_interval("range_limit", range_limit)
        if not 0.0 < limit_lo:
            raise ValueError(f"range_limit must be positive; got {range_limit!r}.")
    try:
        R = np.array(np.asarray(ranges), dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"ranges must be numeric (metres); got {exc}") from None
    if R.ndim != 2:
        raise ValueError(f"ranges must be 2-D (n_scans, n_beams); got shape {R.shape}.")
    rng = check_random_state(random_state)
    n, m = R.shape
    valid = np.isfinite(R) & (R > 0) & (R < max_range)
    sigma = rng.uniform(lo, hi, size=(n, 1))
    noisy = R + sigma * rng.standard_normal((n, m))
    tiny = min(1e-3, max_range)
    R = np.where(valid, np.clip(noisy, tiny, max_range), R)
    if dropout_rate > 0 and m:
        share = np.minimum(rng.exponential(dropout_rate, size=n), 0.5)
        n_runs = rng.poisson(share * m / dropout_run)
        p = 1.0 / dropout_run
        for i in np.flatnonzero(n_runs):
            starts = rng.randint(0, m, size=n_runs[i])
            lengths = rng.geometric(p, size=n_runs[i])
            for s, k in zip(starts, lengths):
                R[i, s:s + k] = max_range
    if range_limit is not None:
        limit = np.exp(rng.uniform(np.log(limit_lo), np.log(limit_hi), size=(n, 1)))
        R = cut_at_range(R, limit, max_range)
    if isinstance(ranges, LaserScans):
        out = ranges[:]  # a copy with everything but the ranges
        out.ranges = R
        return out
    return R
