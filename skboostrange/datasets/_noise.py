"""Measurement noise and missing returns for simulated range scans."""

import numbers

import numpy as np
from numpy.typing import ArrayLike
from sklearn.utils import check_random_state

from skboostrange.scans import LaserScans

__all__ = ["perturb_scans", "add_people_to_scans"]


def _check_interval(name, value):
    try:
        lo, hi = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a pair (low, high) of floats; got {value!r}.")
    if not (0.0 <= lo <= hi) or not np.isfinite(hi):
        raise ValueError(f"{name} must satisfy 0 <= low <= high < inf; got {value!r}.")
    return lo, hi


#: The largest number of people per scan that add_people_to_scans accepts.
_MAX_PEOPLE = 1000


def _as_ranges(ranges):
    """A float64 copy of ``ranges``, checked to be a 2-D numeric array."""
    try:
        R = np.array(np.asarray(ranges), dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"ranges must be numeric (metres); got {exc}") from None
    if R.ndim != 2:
        raise ValueError(f"ranges must be 2-D (n_scans, n_beams); got shape {R.shape}.")
    return R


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
    R = _as_ranges(ranges)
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


def add_people_to_scans(ranges: ArrayLike, *, n_people: tuple[int, int] = (0, 4),
                        distance: tuple[float, float] = (0.6, 4.0),
                        leg_radius: tuple[float, float] = (0.05, 0.08),
                        leg_spacing: tuple[float, float] = (0.1, 0.35),
                        angle_min: float = -np.pi, field_of_view: float = 2 * np.pi,
                        random_state: int | np.random.RandomState | None = None
                        ) -> np.ndarray:
    """Ray-cast scans with people standing around the robot, seen at leg height.

    A map holds the walls and the furniture, not the people a robot meets. Per scan
    this draws a number of people uniformly from ``n_people`` (both ends included),
    each at a distance drawn uniformly from ``distance`` in a uniformly drawn
    direction, as two legs (circles of radii drawn from ``leg_radius``, their centres
    ``leg_spacing`` apart, at a random orientation). A beam that meets a leg reads
    the distance to it when that is nearer than what it read; a leg behind a wall
    is hidden by the wall. Beam ``k`` looks along ``angle_min + field_of_view * k /
    n_beams`` from the sensor at the origin.

    Parameters
    ----------
    ranges : array-like of shape (n_scans, n_beams)
        Ranges in metres; no-returns (NaN, inf, ``<= 0`` or the simulator's maximum
        range) are replaced where a leg is hit and stay as they are elsewhere.
    n_people : (int, int), default=(0, 4)
        Bounds of the number of people per scan.
    distance : (float, float), default=(0.6, 4.0)
        Bounds of a person's distance from the sensor (the middle between the legs),
        metres.
    leg_radius : (float, float), default=(0.05, 0.08)
        Bounds of a leg's radius at the height of the beams, metres.
    leg_spacing : (float, float), default=(0.1, 0.35)
        Bounds of the distance between the centres of a person's legs, metres.
    angle_min : float, default=-pi
        Angle of beam 0.
    field_of_view : float, default=2 pi
        Angle covered by the beams (``2 pi``: a full scan).
    random_state : int, RandomState instance or None, default=None
        Seeds the draws.

    Returns
    -------
    ranges : ndarray of shape (n_scans, n_beams)
        A copy (float64) with the legs in it.
    """
    try:
        lo_n, hi_n = n_people
        ints = all(isinstance(v, numbers.Integral) and not isinstance(v, bool)
                   for v in (lo_n, hi_n))
    except (TypeError, ValueError):
        ints = False
    if not ints:
        raise ValueError(f"n_people must be a pair (low, high) of ints; got {n_people!r}.")
    lo_n, hi_n = int(lo_n), int(hi_n)
    # each person is a pass over the scans: a bound keeps a typo from running for
    # hours (a thousand people within a few metres hide every beam many times over)
    if not 0 <= lo_n <= hi_n <= _MAX_PEOPLE:
        raise ValueError(f"n_people must satisfy 0 <= low <= high <= {_MAX_PEOPLE}; got "
                         f"{n_people!r}.")
    dist = _check_interval("distance", distance)
    radius = _check_interval("leg_radius", leg_radius)
    spacing = _check_interval("leg_spacing", leg_spacing)
    if not dist[0] > 0 or not radius[0] > 0:
        raise ValueError(f"distance and leg_radius must be positive; got {distance!r} "
                         f"and {leg_radius!r}.")
    for name, value in (("angle_min", angle_min), ("field_of_view", field_of_view)):
        if not (isinstance(value, numbers.Real) and np.isfinite(value)):
            raise ValueError(f"{name} must be a finite float; got {value!r}.")
    R = _as_ranges(ranges)
    rng = check_random_state(random_state)
    n, m = R.shape
    angles = angle_min + field_of_view * np.arange(m) / max(m, 1)
    ux, uy = np.cos(angles), np.sin(angles)
    count = rng.randint(lo_n, hi_n + 1, size=n)
    # every scan draws hi_n people, of which the first ``count`` stand there: the
    # draws of a scan do not depend on how many people the others have
    for k in range(hi_n if n else 0):
        d = rng.uniform(*dist, size=n)
        bearing = rng.uniform(-np.pi, np.pi, size=n)
        sep = rng.uniform(*spacing, size=n)
        turn = rng.uniform(-np.pi, np.pi, size=n)
        radii = rng.uniform(*radius, size=(2, n))
        rows = np.flatnonzero(count > k)
        if rows.size == 0:
            continue
        for j, side in enumerate((-0.5, 0.5)):
            cx = d * np.cos(bearing) + side * sep * np.cos(turn)
            cy = d * np.sin(bearing) + side * sep * np.sin(turn)
            cx, cy, r = cx[rows, None], cy[rows, None], radii[j, rows, None]
            along = cx * ux + cy * uy  # distance along the beam to the closest point
            off2 = cx * cx + cy * cy - along * along  # squared distance of the beam
            hit = (along > 0) & (off2 < r * r)
            near = np.where(hit, along - np.sqrt(np.maximum(r * r - off2, 0.0)), np.inf)
            block = R[rows]
            valid = np.isfinite(block) & (block > 0)
            R[rows] = np.where(hit & (~valid | (near < block)), near, block)
    return R
