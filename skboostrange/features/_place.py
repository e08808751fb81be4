"""PlaceScanFeatures: the 302 features of Martinez Mozos, Stachniss & Burgard (2005)."""

from __future__ import annotations

import numbers
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike
from sklearn.base import BaseEstimator, TransformerMixin, _fit_context
from sklearn.utils._param_validation import Interval
from sklearn.utils.validation import _check_feature_names_in, check_is_fitted, validate_data

from skboostrange._doc_link import DocLinkMixin
from skboostrange.features._line_extraction import beams_on_lines
from skboostrange.features._polygon import hu_invariants, polygon_moments
from skboostrange.features._polygon_moments import centroid_distances
from skboostrange.features._range_differences import capped_diff_stats, gap_counts
from skboostrange.features._range_minima import minima_pair
from skboostrange.scans import LaserScans

__all__ = ["PlaceScanFeatures"]

_DEFAULT_MAX_RANGES = tuple(float(c) for c in range(1, 15))
_DEFAULT_GAPS = tuple(round(0.1 * i, 1) for i in range(1, 50))
# scans per pass of the vectorised features: a chunk's arrays (a few of 512 x 360
# doubles, 1.5 MB each) stay in the caches; 1024 scans a pass take 1.4x as long
_CHUNK = 512
# ranges up to this keep every feature finite (the area is about pi r^2 < 1e302)
_RANGE_LIMIT = 1e150


def _fmt(value):
    return f"{float(value):g}"


def _as_thresholds(name, values, default):
    if values is None:
        return np.asarray(default, dtype=np.float64)
    arr = np.asarray(values, dtype=np.float64)
    if arr.ndim == 0:
        arr = arr.reshape(1)
    if arr.ndim != 1 or not np.all(np.isfinite(arr)) or np.any(arr <= 0):
        raise ValueError(
            f"{name} must be a 1D sequence of positive finite numbers, got {values!r}."
        )
    return arr


class PlaceScanFeatures(DocLinkMixin, TransformerMixin, BaseEstimator):
    """The 302 single-scan features for place classification (Martinez Mozos et al.).

    Turns 360-degree range scans into the features of sets B (raw beams) and P (the
    polygon of the beam end points) of Martinez Mozos, Stachniss & Burgard (2005).
    ``X`` is a :class:`~skboostrange.LaserScans` (e.g. from
    :meth:`LabelledMap.simulate_scans <skboostrange.LabelledMap.simulate_scans>`) or
    an array of shape ``(n_scans, n_beams)``, one scan per row: ``n_beams`` ranges
    evenly spaced over the full circle, beam ``k`` at angle
    ``angle_min + 2 pi k / n_beams``. The beams of a ``LaserScans`` must have that
    geometry (``angle_increment = 2 pi / n_beams`` and the transformer's
    ``angle_min``, both to a thousandth of an increment) and, once fitted, the number
    of beams seen in :meth:`fit`, else a ``ValueError`` says what differs and how
    :meth:`LaserScans.resample <skboostrange.LaserScans.resample>` brings the scans
    of another lidar to that geometry; its ranges then give the same features as the array of its ranges,
    except that its own no-returns (see :class:`~skboostrange.LaserScans`, e.g. beams
    below ``range_min``) are no-returns here too. A no-return (NaN, inf, a value
    ``<= 0`` or ``> max_range``) is read as ``max_range``. Every feature is
    invariant to a cyclic shift of the beams (a rotation of the robot by a multiple of
    the beam increment). With the defaults the columns are:

    - B.1/B.2 ``B1_mean_diff``, ``B2_std_diff``: mean and standard deviation of
      ``|d_i - d_{i+1}|`` (cyclic);
    - B.3 ``B3_mean_diff_max{c}m``, ``B3_std_diff_max{c}m``: the same on
      ``min(d, c)`` for each ``c`` in ``max_range_values`` (28 columns);
    - B.4/B.5 ``B4_mean_range``, ``B5_std_range``;
    - B.6 ``B6_gaps_{t}m``: number of ``|d_i - d_{i+1}| > t`` for each ``t`` in
      ``gap_thresholds`` (49 columns);
    - B.7 ``B7_beams_on_lines``: beams on lines extracted by split-and-merge;
    - B.8/B.9 ``B8_minima_distance``, ``B9_minima_angle``: Euclidean distance and
      angle (in [0, pi]) between the beams at the two smallest local minima;
    - P.1-P.5 ``P1_area``, ``P2_perimeter``, ``P3_area_perimeter_ratio``,
      ``P4_mean_centroid_distance``, ``P5_std_centroid_distance``;
    - P.6 ``P6_fourier_k{k}``: ``|c_k| / |c_1|`` for k = 2..101 and -1..-100;
    - P.7-P.9 ``P7_major_axis``, ``P8_minor_axis``, ``P9_axis_ratio``;
    - P.10 ``P10_hu1`` .. ``P10_hu7``: Hu invariants of the polygon region;
    - P.11-P.13 ``P11_compactness``, ``P12_eccentricity``, ``P13_form_factor``.

    Parameters
    ----------
    max_range : float, default=30.0
        Maximum range of the (simulated) sensor; no-returns read this value.
    angle_min : float, default=-pi
        Angle of beam 0 in the robot frame (the features do not depend on it, except
        through the orientation of the end points, which none of them uses).
    max_range_values : sequence of float, default=None
        The caps ``c`` of B.3; None means 1, 2, ..., 14 m.
    gap_thresholds : sequence of float, default=None
        The thresholds of B.6; None means 0.1, 0.2, ..., 4.9 m.
    line_min_points : int, default=10
        B.7: least number of points of a line.
    line_tolerance : float, default=0.05
        B.7: largest distance of a point to its line, metres.
    n_fourier : int, default=200
        Number of Fourier descriptors (P.6): ``n_fourier - n_fourier // 2`` for
        ``k = 2, 3, ...`` and ``n_fourier // 2`` for ``k = -1, -2, ...``. Descriptors of
        frequencies a scan of ``n_beams`` cannot represent are 0. At most 100,000 (a
        scan of ``m`` beams has ``m - 2`` non-zero descriptors).
    field_of_view : float, default=None
        Angle covered by the beams, radians: beam ``k`` is at
        ``angle_min + field_of_view * k / n_beams``. None (or ``2 pi``) is a full
        scan. A partial scan (e.g. ``pi`` for a 180-degree front laser) changes the
        features as listed in the Notes.
    fill_dropouts : int, default=0
        Runs of at most this many consecutive no-returns with a return on either side
        are filled before the features are computed, each beam with the range
        interpolated linearly (in beam index) between those two returns; longer runs,
        and for a partial scan runs that reach its first or last beam, stay
        no-returns. 0 keeps every beam as measured (the paper's features). A real
        laser returns nothing on glass, black or specular surfaces in short runs
        (3-5 beams on average on the CARMEN logs), and each such run reads as a
        ``max_range`` spike that changes the differences, the mean range and the
        polygon; filling the short runs makes such a scan look like the place
        without them (the shipped place models use 24, chosen by validation, see
        the model card). A beam that reads exactly ``max_range`` counts as a no-return
        here, since a missing return is written as ``max_range`` by many drivers
        and simulators.

    Attributes
    ----------
    n_features_in_ : int
        Number of beams per scan seen in :meth:`fit`.
    feature_names_in_ : ndarray of str
        Column names of ``X`` when it was a DataFrame with string column names.
    max_range_values_ : ndarray of float
        The caps of B.3 in use.
    gap_thresholds_ : ndarray of float
        The thresholds of B.6 in use.
    n_features_out_ : int
        Number of output columns (302 with the defaults).

    See Also
    --------
    skboostrange.LabelledMap.simulate_scans : Scans ray-cast from a labelled map.

    Notes
    -----
    Choices where the definitions leave room:

    - B.7: the scan's end points, taken in beam order from the beam after the largest
      range jump, are split recursively at the point farthest from the chord while
      that distance exceeds ``line_tolerance``; neighbouring pieces are then merged
      (left to right) while every point of the union lies within ``line_tolerance`` of
      its total-least-squares line. The beams of pieces with at least
      ``line_min_points`` points are counted (a split point shared by two pieces counts
      once). When several jumps share the largest value, the walk starts at the one
      whose rotation of the ranges is lexicographically smallest, and the end points
      are computed in the frame of the starting beam: the count depends only on the
      cyclic sequence of ranges, so every cyclic shift gives exactly the same value.
    - B.8/B.9: a local minimum is ``d_i <= d_{i-1}`` and ``d_i < d_{i+1}``. When several
      beams share one of the two smallest minimum values, the pair closest in angle is
      used (the result is then independent of the starting beam).
    - P.4/P.5 use the area centroid; P.9 is ``minor / major`` (in [0, 1], 0 when the
      major axis is 0).
    - Ranges (after no-returns read as ``max_range``) up to ``1e150`` are accepted;
      larger ones raise a ValueError, since the area would overflow float64. The
      polygon moments are computed on the end points divided by a power of two per
      scan (an exact scaling), so the scale-invariant features (P.10-P.13) do not
      lose precision or overflow at any accepted scale.
    - Degenerate polygons (fewer than three beams, or zero area) give 0 for the
      features that divide by the area or perimeter (P.3, P.10-P.13) and the vertex
      mean as the centroid. Fourier descriptors with ``|c_1| = 0`` are 0.

    Partial fields of view (``field_of_view < 2 pi``), feature by feature:

    - B.1-B.3, B.6: the differences are taken between neighbouring beams only
      (``n_beams - 1`` of them; no difference between the last and the first beam,
      which look in different directions).
    - B.4, B.5: unchanged (over the beams there are).
    - B.7, B.8, B.9: computed as for a full scan on the beams there are (the line
      extraction and the local minima treat the beam sequence as closed; the two
      ends of a front scan are far apart, so a line or a minimum across the ends is
      rare).
    - P.1-P.3, P.6-P.13: the polygon is closed through the sensor: its vertices are
      the beam end points followed by the origin, so the area is that of the visible
      sector and the Fourier descriptors describe that closed contour.
    - P.4, P.5: over the beam end points, with the centroid of that polygon.

    These features are not invariant to a rotation of the robot (a partial scan sees
    a different part of the place); a model for a front laser is trained on scans
    of that field of view.

    References
    ----------
    .. [1] O. Martinez Mozos, C. Stachniss and W. Burgard, "Supervised learning of
       places from range data using AdaBoost", ICRA 2005.
    .. [2] M.-K. Hu, "Visual pattern recognition by moment invariants", IRE Trans.
       Information Theory, 1962.
    .. [3] D. Sack and W. Burgard, "A comparison of methods for line extraction from
       range data", IFAC Symposium on Intelligent Autonomous Vehicles, 2004.

    Examples
    --------
    >>> import numpy as np
    >>> from skboostrange.features import PlaceScanFeatures
    >>> angles = -np.pi + 2 * np.pi * np.arange(360) / 360
    >>> # a 4 m x 4 m room seen from its centre (the corners are beam end points)
    >>> with np.errstate(divide="ignore"):
    ...     d = np.minimum(2 / np.abs(np.cos(angles)), 2 / np.abs(np.sin(angles)))
    >>> feats = PlaceScanFeatures().set_output(transform="pandas").fit_transform(d[None])
    >>> feats.shape
    (1, 302)
    >>> print(round(feats["P1_area"].iloc[0], 6), round(feats["P2_perimeter"].iloc[0], 6))
    16.0 16.0
    >>> int(feats["B7_beams_on_lines"].iloc[0])
    360

    The same from a :class:`~skboostrange.LaserScans` of that geometry:

    >>> from skboostrange.scans import LaserScans
    >>> scans = LaserScans(d[None], angle_min=-np.pi, angle_increment=2 * np.pi / 360)
    >>> bool(np.array_equal(PlaceScanFeatures().fit_transform(scans),
    ...                     PlaceScanFeatures().fit_transform(d[None])))
    True
    """

    _parameter_constraints = {
        "max_range": [Interval(numbers.Real, 0, None, closed="neither")],
        "angle_min": [Interval(numbers.Real, None, None, closed="neither")],
        "max_range_values": ["array-like", None],
        "gap_thresholds": ["array-like", None],
        "line_min_points": [Interval(numbers.Integral, 2, None, closed="left")],
        "line_tolerance": [Interval(numbers.Real, 0, None, closed="left")],
        "n_fourier": [Interval(numbers.Integral, 0, 100_000, closed="both")],
        "field_of_view": [Interval(numbers.Real, 0, 2 * np.pi, closed="right"), None],
        "fill_dropouts": [Interval(numbers.Integral, 0, None, closed="left")],
    }

    def __init__(self, *, max_range: float = 30.0, angle_min: float = -np.pi,
                 max_range_values: Sequence[float] | None = None,
                 gap_thresholds: Sequence[float] | None = None,
                 line_min_points: int = 10, line_tolerance: float = 0.05,
                 n_fourier: int = 200, field_of_view: float | None = None,
                 fill_dropouts: int = 0) -> None:
        self.max_range = max_range
        self.angle_min = angle_min
        self.max_range_values = max_range_values
        self.gap_thresholds = gap_thresholds
        self.line_min_points = line_min_points
        self.line_tolerance = line_tolerance
        self.n_fourier = n_fourier
        self.field_of_view = field_of_view
        self.fill_dropouts = fill_dropouts

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.input_tags.allow_nan = True  # NaN and inf are no-returns
        return tags

    @_fit_context(prefer_skip_nested_validation=True)
    def fit(self, X: LaserScans | ArrayLike,
            y: ArrayLike | None = None) -> PlaceScanFeatures:
        """Check the parameters and record the number of beams.

        Parameters
        ----------
        X : LaserScans or array-like of shape (n_scans, n_beams)
            Range scans over the full circle.
        y : None
            Ignored.

        Returns
        -------
        self : PlaceScanFeatures
            The fitted transformer.
        """
        validate_data(self, self._ranges(X), dtype=np.float64, ensure_all_finite=False)
        self.max_range_values_ = _as_thresholds(
            "max_range_values", self.max_range_values, _DEFAULT_MAX_RANGES)
        self.gap_thresholds_ = _as_thresholds(
            "gap_thresholds", self.gap_thresholds, _DEFAULT_GAPS)
        self.n_features_out_ = len(self._names())
        return self

    def transform(self, X: LaserScans | ArrayLike) -> np.ndarray:
        """Compute the features of each scan.

        Parameters
        ----------
        X : LaserScans or array-like of shape (n_scans, n_beams)
            Range scans with the number of beams seen in :meth:`fit`.

        Returns
        -------
        features : ndarray of shape (n_scans, `n_features_out_`)
            The features, always finite, in the order of
            :meth:`get_feature_names_out`.
        """
        check_is_fitted(self)
        X = validate_data(self, self._ranges(X), dtype=np.float64, ensure_all_finite=False,
                          reset=False)
        out = np.empty((X.shape[0], self.n_features_out_), dtype=np.float64)
        for start in range(0, X.shape[0], _CHUNK):
            stop = min(start + _CHUNK, X.shape[0])
            out[start:stop] = self._features(X[start:stop])
        return out

    def get_feature_names_out(self, input_features=None):
        """Names of the output features.

        Parameters
        ----------
        input_features : array-like of str, default=None
            Only checked against the input's names; the output names do not depend on
            them.

        Returns
        -------
        names : ndarray of str
            ``B1_mean_diff``, ..., ``P13_form_factor``.
        """
        check_is_fitted(self)
        _check_feature_names_in(self, input_features, generate_names=False)
        return np.asarray(self._names(), dtype=object)

    # ------------------------------------------------------------------ internals
    def _ranges(self, X):
        """The ranges of a LaserScans (its no-returns as NaN), after a geometry check."""
        if not isinstance(X, LaserScans):
            return X
        fov = self.field_of_view
        full = fov is None or fov >= 2.0 * np.pi
        span = 2.0 * np.pi if full else float(fov)
        fitted = getattr(self, "n_features_in_", None)
        # scans of another geometry: say how to bring them to the one expected
        n = X.n_beams if fitted is None else fitted
        hint = (f" scans.resample({n}, angle_min={self.angle_min:.6g}, angle_increment="
                f"{span / n:.6g}) brings scans of another geometry to it (nearest beams).")
        if fitted is not None and X.n_beams != fitted:
            raise ValueError(
                f"PlaceScanFeatures was fitted on scans of {fitted} beams; got "
                f"{X.n_beams}.{hint}"
            )
        inc = span / X.n_beams
        tol = 1e-3 * inc
        if abs(X.angle_increment - inc) * X.n_beams > tol:
            what = ("cover the full circle counter-clockwise (angle_increment = 2 pi / "
                    "n_beams" if full else
                    f"cover field_of_view={span:.6g} rad counter-clockwise (angle_increment"
                    " = field_of_view / n_beams")
            raise ValueError(
                f"PlaceScanFeatures needs scans whose {X.n_beams} beams {what} = "
                f"{inc:.6g}); got angle_increment={X.angle_increment:.6g}.{hint}"
            )
        offset = (X.angle_min - self.angle_min + np.pi) % (2.0 * np.pi) - np.pi
        if abs(offset) > tol:
            raise ValueError(
                f"the scans' angle_min={X.angle_min:.6g} differs from the transformer's "
                f"angle_min={self.angle_min:.6g}; set PlaceScanFeatures(angle_min="
                f"{X.angle_min:.6g}) before fitting, or resample:{hint}"
            )
        return np.where(X.valid_mask(), X.ranges, np.nan)

    def _fourier_ks(self):
        n_pos = self.n_fourier - self.n_fourier // 2
        n_neg = self.n_fourier // 2
        return list(range(2, n_pos + 2)) + [-k for k in range(1, n_neg + 1)]

    def _names(self):
        names = ["B1_mean_diff", "B2_std_diff"]
        for c in self.max_range_values_:
            names += [f"B3_mean_diff_max{_fmt(c)}m", f"B3_std_diff_max{_fmt(c)}m"]
        names += ["B4_mean_range", "B5_std_range"]
        names += [f"B6_gaps_{_fmt(t)}m" for t in self.gap_thresholds_]
        names += ["B7_beams_on_lines", "B8_minima_distance", "B9_minima_angle"]
        names += ["P1_area", "P2_perimeter", "P3_area_perimeter_ratio",
                  "P4_mean_centroid_distance", "P5_std_centroid_distance"]
        names += [f"P6_fourier_k{k}" for k in self._fourier_ks()]
        names += ["P7_major_axis", "P8_minor_axis", "P9_axis_ratio"]
        names += [f"P10_hu{i}" for i in range(1, 8)]
        names += ["P11_compactness", "P12_eccentricity", "P13_form_factor"]
        return names

    def _features(self, X):
        n, m = X.shape
        max_range = float(self.max_range)
        d = np.array(X, dtype=np.float64, order="C")
        with np.errstate(invalid="ignore"):
            d[~(d > 0) | ~(d <= max_range)] = max_range  # NaN, inf, <= 0, > max_range
        if d.size and not d.max() <= _RANGE_LIMIT:
            raise ValueError(
                f"X holds ranges up to {d.max():g} (max_range={max_range:g}): the "
                f"features (the polygon area P1_area, squared ranges) overflow float64 "
                f"beyond {_RANGE_LIMIT:g}; give the ranges in a larger unit or a "
                f"max_range below {_RANGE_LIMIT:g}.")
        cols = []
        fov = self.field_of_view
        full = fov is None or fov >= 2.0 * np.pi
        # a transformer saved before fill_dropouts existed has no such attribute
        fill = int(getattr(self, "fill_dropouts", 0))
        if fill > 0:
            _fill_dropouts(d, fill, max_range, cyclic=full)
        # ---- set B
        if full:
            diff = np.abs(d - np.roll(d, -1, axis=1))
            cols += [diff.mean(axis=1), diff.std(axis=1)]
            cols += list(capped_diff_stats(d, self.max_range_values_).T)
        else:  # neighbouring beams only
            diff = np.abs(np.diff(d, axis=1)) if m > 1 else np.zeros((n, 1))
            cols += [diff.mean(axis=1), diff.std(axis=1)]
            for c in self.max_range_values_:
                dc = np.minimum(d, c)
                dd = np.abs(np.diff(dc, axis=1)) if m > 1 else np.zeros((n, 1))
                cols += [dd.mean(axis=1), dd.std(axis=1)]
        cols += [d.mean(axis=1), d.std(axis=1)]
        cols += list(_gap_counts(diff, self.gap_thresholds_).T)
        span = 2.0 * np.pi if full else float(fov)
        angles = self.angle_min + span * np.arange(m) / m
        x = d * np.cos(angles)
        y = d * np.sin(angles)
        # no line has more than m points: larger values count none (and fit a C int)
        cols.append(beams_on_lines(d, span / m, min(int(self.line_min_points), m + 1),
                                   float(self.line_tolerance)))
        pair = minima_pair(d)
        cols += [pair[:, 0], pair[:, 1]]
        # ---- set P
        px, py = x, y
        if not full:  # the visible sector: closed through the sensor
            px = np.ascontiguousarray(np.column_stack([x, np.zeros(n)]))
            py = np.ascontiguousarray(np.column_stack([y, np.zeros(n)]))
        # the moments grow with up to the 5th power of the ranges: they are computed on
        # the end points divided by a power of two per scan (exact, so the values are
        # those of the unscaled polygon) and the features that carry a length are
        # scaled back; the others are invariant to the scale
        scale = np.exp2(np.ceil(np.log2(d.max(axis=1))))[:, None]
        mom = polygon_moments(px / scale, py / scale)
        valid = mom["valid"]
        scale = scale[:, 0]
        area, perim = mom["area"] * scale ** 2, mom["perimeter"] * scale
        unit_perim = mom["perimeter"]
        safe_p = np.where(perim > 0, perim, 1.0)
        cols += [area, perim, np.where(perim > 0, area / safe_p, 0.0)]
        # np.hypot's values (glibc's), compiled and two at a time: 3x faster
        dist = centroid_distances(np.ascontiguousarray(x), np.ascontiguousarray(y),
                                  mom["cx"] * scale, mom["cy"] * scale)
        cols += [dist.mean(axis=1), dist.std(axis=1)]
        coef = np.fft.fft(px + 1j * py, axis=1) / px.shape[1]
        cols += list(_fourier(coef, self._fourier_ks()).T)
        cols += list(_ellipse(coef).T)
        cols += list(hu_invariants(mom).T)
        mu00, mu20, mu02, mu11 = mom["mu00"], mom["mu20"], mom["mu02"], mom["mu11"]
        trace = mu20 + mu02
        ok = valid & (trace > 0)
        safe_t = np.where(ok, trace, 1.0)
        cols.append(np.where(ok, mu00 ** 2 / (2.0 * np.pi * safe_t), 0.0))
        cols.append(np.where(ok, np.sqrt((mu20 - mu02) ** 2 + 4 * mu11 ** 2) / safe_t, 0.0))
        safe_u = np.where(unit_perim > 0, unit_perim, 1.0)
        cols.append(np.where(valid, 4.0 * np.pi * mom["area"] / safe_u ** 2, 0.0))
        out = np.column_stack(cols)
        return out


def _gap_counts(diff, thresholds):
    """``(n, T)`` counts of ``diff > t`` for each threshold (compiled, O(n m log T))."""
    n_t = thresholds.size
    if n_t == 0:
        return np.zeros((diff.shape[0], 0))
    order = np.argsort(thresholds, kind="stable")
    out = np.empty((diff.shape[0], n_t), dtype=np.float64)
    out[:, order] = gap_counts(np.ascontiguousarray(diff, dtype=np.float64),
                               np.ascontiguousarray(thresholds[order], dtype=np.float64))
    return out


def _has_frequency(k, m):
    """Whether the DFT of a scan of ``m`` beams represents frequency ``k``."""
    return (k >= 0 and k <= m // 2) or (k < 0 and -k <= (m - 1) // 2)


def _coef(c, k):
    """Column ``c_k`` when a scan of ``m`` beams represents frequency ``k``, else None."""
    m = c.shape[1]
    return c[:, k % m] if _has_frequency(k, m) else None


def _fourier(c, ks):
    """Descriptors ``|c_k| / |c_1|`` from the DFT coefficients ``c`` (already / m)."""
    out = np.zeros((c.shape[0], len(ks)))
    if not ks:
        return out
    c1 = _coef(c, 1)
    if c1 is None:
        return out
    m = c.shape[1]
    # the frequencies a scan of m beams represents, and their columns of c
    have = [j for j, k in enumerate(ks) if _has_frequency(k, m)]
    if not have:
        return out
    cols = np.array([ks[j] % m for j in have])
    a1 = np.abs(c1)
    ok = a1 > 0
    safe = np.where(ok, a1, 1.0)
    out[:, have] = np.where(ok[:, None], np.abs(c[:, cols]) / safe[:, None], 0.0)
    return out


def _ellipse(c):
    """Major axis, minor axis and their ratio of the ellipse of ``c_1`` and ``c_-1``."""
    n = c.shape[0]
    c1, cm1 = _coef(c, 1), _coef(c, -1)
    a1 = np.zeros(n) if c1 is None else np.abs(c1)
    am1 = np.zeros(n) if cm1 is None else np.abs(cm1)
    major = a1 + am1
    minor = np.abs(a1 - am1)
    ratio = np.where(major > 0, minor / np.where(major > 0, major, 1.0), 0.0)
    return np.column_stack([major, minor, ratio])


def _fill_dropouts(d, max_run, max_range, cyclic):
    """Fill, in place, runs of at most ``max_run`` beams ``>= max_range`` that have a
    return on either side (across the ends too when ``cyclic``) by linear
    interpolation between those two returns.

    Vectorised over the scans that have a no-return at all (ray-cast scans seldom
    do, so a map's scans cost one comparison each); the previous and the next
    return of every beam come from running maxima and minima of the returns'
    indices, over three copies of the scan when it is cyclic.
    """
    gap = d >= max_range
    rows = np.flatnonzero(gap.any(axis=1) & ~gap.all(axis=1))
    if rows.size == 0:
        return d
    D, G = d[rows], gap[rows]
    m = D.shape[1]
    if cyclic:
        D, G, offset = np.tile(D, 3), np.tile(G, 3), m
    else:
        offset = 0
    width = D.shape[1]
    idx = np.arange(width)
    prev = np.maximum.accumulate(np.where(G, -1, idx), axis=1)
    nxt = np.minimum.accumulate(np.where(G, width, idx)[:, ::-1], axis=1)[:, ::-1]
    prev, nxt = prev[:, offset:offset + m], nxt[:, offset:offset + m]
    fill = G[:, offset:offset + m] & (prev >= 0) & (nxt < width) & (nxt - prev - 1 <= max_run)
    r, c = np.nonzero(fill)
    p, q = prev[r, c], nxt[r, c]
    t = (c + offset - p) / (q - p)
    d[rows[r], c] = D[r, p] * (1.0 - t) + D[r, q] * t
    return d
