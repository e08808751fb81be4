"""The 14 segment features of Arras, Martinez Mozos & Burgard (ICRA 2007)."""

from __future__ import annotations

import numbers
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike
from sklearn.base import BaseEstimator, TransformerMixin, _fit_context
from sklearn.utils._param_validation import Interval, StrOptions
from sklearn.utils.validation import check_is_fitted

from skboostrange._doc_link import DocLinkMixin
from skboostrange.features._segment_kernels import (GEOMETRY_COLUMNS,
                                                    segment_context_kernel,
                                                    segment_features_kernel,
                                                    segment_geometry_kernel)
from skboostrange.scans._segments import Segments

__all__ = ["SegmentFeatures", "segment_features", "segment_context_features",
           "SEGMENT_FEATURE_NAMES", "CONTEXT_FEATURE_NAMES"]

_RCOND = 1e-10

SEGMENT_FEATURE_NAMES = (
    "n_points",
    "std",
    "mad_from_median",
    "jump_prev",
    "jump_next",
    "width",
    "linearity",
    "circularity",
    "radius",
    "boundary_length",
    "boundary_regularity",
    "mean_curvature",
    "mean_angular_difference",
    "mean_speed",
)

#: The optional context features of ``SegmentFeatures(context=True)``: what the other
#: segments of the same scan say about a segment (see :func:`segment_context_features`).
CONTEXT_FEATURE_NAMES = (
    "pair_distance",
    "pair_width_ratio",
    "n_near",
    "line_support",
    "neighbour_line_offset",
    "pair_jump",
    "n_legs_near",
    "max_jump",
    "min_jump",
    "max_far_jump",
    "min_far_jump",
)

# constants of the context features (metres)
_LEG_WIDTH = 0.25      # a leg-like segment is narrower
_NEAR = 0.6            # radius of n_near
_LEGS_RADIUS = 1.0     # radius of n_legs_near
_FRONT_JUMP = -0.1     # a leg stands this far in front of a neighbour
_LINE_TOL = 0.05       # line_support: distance to the chord line
_LINE_REACH = 1.0      # line_support: along the chord line, from the centroid
_CAP_DISTANCE = 3.0    # pair_distance without a leg-like segment nearer
_CAP_OFFSET = 2.0      # neighbour_line_offset and pair_jump are clipped to +-this


def _resolve_features(features):
    """Names of the selected features, in the paper's order of the selection."""
    if features is None:
        return list(SEGMENT_FEATURE_NAMES)
    if isinstance(features, (str, numbers.Integral)):
        features = [features]
    out = []
    for f in features:
        if isinstance(f, str):
            if f not in SEGMENT_FEATURE_NAMES:
                raise ValueError(
                    f"features contains the unknown name {f!r}; known: "
                    f"{', '.join(SEGMENT_FEATURE_NAMES)}.")
            out.append(f)
        elif isinstance(f, numbers.Integral) and not isinstance(f, bool):
            if not 1 <= f <= 14:
                raise ValueError(
                    f"features contains {f!r}: feature numbers run from 1 to 14.")
            out.append(SEGMENT_FEATURE_NAMES[f - 1])
        else:
            raise ValueError(
                f"features must hold names or numbers 1..14; got {f!r}.")
    if not out:
        raise ValueError("features selects no feature; give at least one.")
    if len(set(out)) != len(out):
        raise ValueError(f"features lists a feature twice: {list(features)!r}.")
    return out


def segment_features(segments, features=None, *, max_radius=100.0, beam_order="index"):
    """Compute the segment features of Arras et al. (2007) for every segment at once.

    A compiled kernel makes one pass per segment over the flat point arrays (the
    tests compare it with an independent implementation in whole-batch numpy segment
    reductions). See :class:`SegmentFeatures` for the definitions.

    Parameters
    ----------
    segments : Segments
        The segments.
    features : list of str or int, default=None
        Names (see ``SEGMENT_FEATURE_NAMES``) or numbers 1..14 of the features to
        compute, in the order wanted; None means all 14.
    max_radius : float, default=100.0
        Cap on the fitted circle radius (metres) for near-collinear segments.
    beam_order : {"index", "counter-clockwise"}, default="index"
        The order in which ``jump_prev``, ``jump_next`` and
        ``mean_angular_difference`` walk a segment's points: "index", the beam
        index order (the definitions of the paper); "counter-clockwise", the order of
        increasing bearing, whichever way the scan counts (see
        :class:`SegmentFeatures`).

    Returns
    -------
    X : ndarray of shape (n_segments, n_selected)
        The features, always finite.

    Examples
    --------
    >>> from skboostrange.datasets import make_people_scans
    >>> from skboostrange.scans import segment_scans
    >>> from skboostrange.features import segment_features
    >>> segs = segment_scans(make_people_scans(n_scans=2, n_sequences=1,
    ...                                      random_state=0))
    >>> segment_features(segs, ["n_points", "width"]).shape[1]
    2
    """
    _check_segments(segments)
    names = _resolve_features(features)
    _check_max_radius(max_radius)
    _check_beam_order(beam_order)
    return _selected_features(segments, names, max_radius, beam_order)


def _check_segments(segments):
    if not isinstance(segments, Segments):
        raise TypeError(
            f"segments must be a Segments (see segment_scans); got "
            f"{type(segments).__name__}.")


def _check_max_radius(max_radius):
    if not (isinstance(max_radius, numbers.Real) and max_radius > 0):
        raise ValueError(f"max_radius must be a positive number; got {max_radius!r}.")


def _check_beam_order(beam_order):
    if beam_order not in _BEAM_ORDERS:
        raise ValueError(f"beam_order must be one of {_BEAM_ORDERS}; got {beam_order!r}.")


def _selected_features(segments, names, max_radius, beam_order="index", out=None,
                       geometry=None):
    """The features ``names`` (already resolved) of every segment, checked finite.

    Written into ``out`` (n_segments, len(names)) when given, which may be columns of
    a wider array; with ``geometry`` (n_segments, 6), that is filled as
    :func:`_segment_geometry` fills it, on the way (in index order: the context
    features do not depend on the direction of the walk).
    """
    if out is None:
        out = np.empty((len(segments), len(names)))
    if len(segments) == 0:
        X = out
    else:
        # all 14 in the kernel's order (the shipped model): written in place
        in_place = list(names) == list(SEGMENT_FEATURE_NAMES)
        full = _features_compiled(segments, max_radius, out=out if in_place else None,
                                  geometry=geometry)
        # an exact fit (three points always lie on a circle, two on a line) leaves a
        # rounding residue of 1e-32 or so that differs between a scan and its mirror
        # or between machines; a boosted stump could split on it, so it is 0
        fits = full[:, _FITS]
        fits[fits < _ZERO_RESIDUAL] = 0.0
        full[:, _FITS] = fits
        if beam_order == "counter-clockwise":
            _to_counter_clockwise(full, _clockwise(segments))
        if not in_place:
            np.take(full, [SEGMENT_FEATURE_NAMES.index(k) for k in names], axis=1,
                    out=out)
        X = out
    # the spec wants finite outputs; anything non-finite here would be a bug upstream
    # (e.g. infinite coordinates), so it is reported rather than hidden
    if not np.all(np.isfinite(X)):
        bad = [names[j] for j in np.flatnonzero(~np.all(np.isfinite(X), axis=0))]
        hint = "check the input points"
        if {"jump_prev", "jump_next"} & set(bad):
            hint += (" and the neighbour ranges (Segments.prev_range / next_range, which "
                     "segment_scans takes from the scans' range_max or, when range_max "
                     "is infinite, from the largest valid range of the scan)")
        raise ValueError(f"non-finite segment features {bad}: {hint}.")
    return X


_BEAM_ORDERS = ("index", "counter-clockwise")
#: linearity and circularity below this (m^2: residuals of 1e-10 m) are rounding of
#: an exact fit and read 0
_ZERO_RESIDUAL = 1e-20
_FITS = [SEGMENT_FEATURE_NAMES.index(k) for k in ("linearity", "circularity")]
_JP, _JN, _MAD = (SEGMENT_FEATURE_NAMES.index(k) for k in
                  ("jump_prev", "jump_next", "mean_angular_difference"))


def _clockwise(segments):
    """Per segment, whether its scan counts its beams clockwise.

    From the scans' ``angle_increment`` when the segments know their scans (one
    geometry); else from the points: the sign of the bearing step from the first
    point to the second, two valid beams at most ``max_gap_beams + 1`` apart (a
    one-point segment counts as counter-clockwise)."""
    inc = getattr(segments.scans, "angle_increment", None)
    if isinstance(inc, numbers.Real):
        return np.full(len(segments), inc < 0)
    p, start = segments.points, segments.offsets[:-1]
    two = segments.n_points > 1
    a, b = p[start], p[np.where(two, start + 1, start)]
    return two & (a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0] < 0)


def _to_counter_clockwise(X, cw):
    """Rows of all 14 features as if the clockwise segments were walked backwards:
    the two jumps trade places and the turning angles change sign (every other
    feature does not depend on the direction of the walk)."""
    if cw.any():
        X[cw, _JP], X[cw, _JN] = X[cw, _JN], X[cw, _JP]  # both sides are copies
        X[cw, _MAD] = -X[cw, _MAD]


def segment_context_features(segments: Segments) -> np.ndarray:
    """Context features of every segment, from the other segments of its scan.

    Single-segment shape hardly tells a leg seen with 3-6 points from a short wall
    piece, a pole or a table leg; the segments around it do: a leg usually has the
    other leg nearby, stands in front of what surrounds it, and does not lie on a
    line running through other segments. Every value is computed from the segments
    of ``segments`` with the same ``scan_index`` (so a scan's segments must be passed
    together: a subset gives other values) and is invariant to rotations about the
    sensor. With ``c`` the centroid, ``w`` the width ``||x_n - x_1||`` and ``u`` the
    chord direction ``(x_n - x_1) / w`` of a segment, a segment being *leg-like* when
    ``w < 0.25`` m:

    1. ``pair_distance``: distance from ``c`` to the nearest centroid of another
       leg-like segment (the *partner*), capped at 3 m (3 without a partner).
    2. ``pair_width_ratio``: smaller over larger width of the segment and its
       partner (0 without a partner).
    3. ``n_near``: other segments with their centroid within 0.6 m of ``c``.
    4. ``line_support``: points of other segments lying within 5 cm of the line
       through ``c`` along ``u`` and within 1 m of ``c`` along it (a wall piece has
       the rest of its wall there); only segments whose centroid is within 1.5 m of
       ``c`` are looked at.
    5. ``neighbour_line_offset``: signed distance from ``c`` to the line through the
       last point of the previous segment and the first point of the next one (beam
       order within the scan), positive on the sensor's side, clipped to +-2 m; 2
       for the first and last segment of a scan. On a scan covering the full circle
       (``Segments.full_circle``) there is no first or last segment: the segments
       on either side of beam 0 are each other's neighbours, so the value does not
       depend on where the lidar starts counting nor on the direction it counts in.
    6. ``pair_jump``: the partner's smaller range jump ``min(jump_prev, jump_next)``
       (clipped to +-2 m; 2 without a partner).
    7. ``n_legs_near``: other leg-like segments within 1 m whose smaller jump is
       below -0.1 m (they stand in front of a neighbour).
    8. ``max_jump``: the larger of the segment's own ``jump_prev`` and ``jump_next``
       (negative: nearer than both neighbours, as a leg in front of a wall).
    9. ``min_jump``: the smaller of them.
    10. ``max_far_jump``: the larger of the two *far jumps*, the range of an end point
        minus ``Segments.prev_far_range`` / ``next_far_range``: the nearest valid beam
        within ``far_reach`` (40) beams beyond that end, whatever lies between
        (see :func:`~skboostrange.scans.segment_scans`).
    11. ``min_far_jump``: the smaller of them.

    Features 8-11 depend on no other segment, only on the beams beside the segment;
    they are here because the stumps of a boosted classifier cannot combine the two
    jumps, and "in front on both sides" or "behind on one side" is what tells a leg
    from a wall piece beside it. Unlike the jumps themselves they do not depend on the
    direction in which the beams are counted. The far jumps differ from the jumps only
    next to a run of more than ``max_gap_beams`` no-returns (a dark surface, glass, a
    dropped edge), where the jump compares the end point with ``range_max``: a piece
    of wall cut out by such runs then looks like an object in front of open space,
    as a leg does, while its far jumps, to the same wall across the gaps, are near 0.
    A leg's far jumps stay negative: what lies behind it is farther away.

    Parameters
    ----------
    segments : Segments
        The segments (all segments of each scan).

    Returns
    -------
    features : ndarray of shape (n_segments, 11)
        Columns in the order of ``CONTEXT_FEATURE_NAMES``.
    """
    if not isinstance(segments, Segments):
        raise TypeError(
            f"segment_context_features takes a Segments (see segment_scans); got "
            f"{type(segments).__name__}.")
    return _context_features(segments, _segment_geometry(segments))


def _segment_geometry(segments):
    """What the context features need of every segment: (n_segments, 6) with the
    columns ``GEOMETRY_COLUMNS`` (centroid, reach, width, jumps)."""
    geometry = np.empty((len(segments), len(GEOMETRY_COLUMNS)))
    if len(segments):
        f64 = np.float64
        segment_geometry_kernel(
            np.ascontiguousarray(segments.points, dtype=f64),
            np.ascontiguousarray(segments.ranges, dtype=f64),
            np.ascontiguousarray(segments.offsets, dtype=np.int64),
            np.ascontiguousarray(segments.prev_range, dtype=f64),
            np.ascontiguousarray(segments.next_range, dtype=f64), geometry)
    return geometry


def _scan_order(segments):
    """The segments scan by scan in beam order, for the per-scan kernels.

    Returns ``order`` (int64), ``starts`` (int64: ``order[starts[g]:starts[g + 1]]``
    are the segments of the ``g``-th scan present, in beam order) and ``wrap``
    (uint8, one per scan: 1 when it covers the full circle, so that its first and
    last segment are neighbours). ``segments`` must not be empty.
    """
    n = len(segments)
    scan = np.asarray(segments.scan_index, dtype=np.int64)
    first_beam = np.asarray(segments.first_beam, dtype=np.int64)
    # beam order within each scan: segment_scans' output already is (a cheap check)
    key = scan * (int(first_beam.max()) + 1) + first_beam
    order = (np.arange(n, dtype=np.int64) if np.all(key[1:] > key[:-1])
             else np.argsort(key, kind="stable").astype(np.int64))
    s_sorted = scan[order]
    starts = np.r_[0, np.flatnonzero(s_sorted[1:] != s_sorted[:-1]) + 1, n].astype(np.int64)
    wrap = np.ascontiguousarray(segments.full_circle[order[starts[:-1]]], dtype=np.uint8)
    return order, starts, wrap


def _context_features(segments, geometry, out=None):
    """The context features from the segments and their geometry, into ``out``
    (n_segments, 11; possibly columns of a wider array) when given."""
    n = len(segments)
    if out is None:
        out = np.empty((n, len(CONTEXT_FEATURE_NAMES)))
    if out.shape != (n, len(CONTEXT_FEATURE_NAMES)):
        raise ValueError(f"out must have shape {(n, len(CONTEXT_FEATURE_NAMES))}; got "
                         f"{out.shape}.")
    if n == 0:
        return out
    f64 = np.float64
    order, starts, wrap = _scan_order(segments)
    segment_context_kernel(
        np.ascontiguousarray(segments.points, dtype=f64),
        np.ascontiguousarray(segments.offsets, dtype=np.int64),
        np.ascontiguousarray(geometry, dtype=f64),
        order, starts, wrap, _LEG_WIDTH, _NEAR, _LINE_REACH + 0.5, _LEGS_RADIUS, _FRONT_JUMP,
        _LINE_TOL, _LINE_REACH, _CAP_DISTANCE, _CAP_OFFSET, out[:, :7])
    # the kernel fills the first seven columns; the last two are the jumps of the
    # geometry, as the paper's kernel computes them (range of the end beam minus that
    # of its neighbour, in index order: their larger and smaller do not depend on it)
    jump_prev = geometry[:, GEOMETRY_COLUMNS.index("jump_prev")]
    jump_next = geometry[:, GEOMETRY_COLUMNS.index("jump_next")]
    np.maximum(jump_prev, jump_next, out=out[:, 7])
    np.minimum(jump_prev, jump_next, out=out[:, 8])
    # the far jumps, from the end points in the stored (index or angular) order
    far_prev = segments.ranges[segments.offsets[:-1]] - segments.prev_far_range
    far_next = segments.ranges[segments.offsets[1:] - 1] - segments.next_far_range
    np.maximum(far_prev, far_next, out=out[:, 9])
    np.minimum(far_prev, far_next, out=out[:, 10])
    # segment_scans keeps every neighbour range finite; Segments built by hand might
    # not, and an infinite jump would pass unseen into a model
    if not np.isfinite(out[:, 7:]).all():
        raise ValueError(
            "non-finite context features from the neighbour ranges: Segments.prev_range, "
            "next_range, prev_far_range and next_far_range must be finite (segment_scans "
            "gives range_max or, when that is infinite, the scan's largest valid range).")
    return out


def _features_compiled(segments, max_radius, out=None, geometry=None):
    """All 14 features with the compiled one-pass-per-segment kernel, into ``out``
    (n_segments, 14; possibly columns of a wider array) when given; ``geometry``:
    an (n_segments, 6) array the kernel fills as :func:`_segment_geometry` does."""
    if out is None:
        out = np.empty((len(segments), len(SEGMENT_FEATURE_NAMES)))
    f64 = np.float64
    segment_features_kernel(
        np.ascontiguousarray(segments.points, dtype=f64),
        np.ascontiguousarray(segments.ranges, dtype=f64),
        np.ascontiguousarray(segments.prev_scan_ranges, dtype=f64),
        np.ascontiguousarray(segments.offsets, dtype=np.int64),
        np.ascontiguousarray(segments.prev_range, dtype=f64),
        np.ascontiguousarray(segments.next_range, dtype=f64),
        np.ascontiguousarray(segments.dt, dtype=f64),
        float(max_radius), _RCOND, out, geometry)
    return out


class SegmentFeatures(DocLinkMixin, TransformerMixin, BaseEstimator):
    """The 14 segment features of Arras, Martinez Mozos & Burgard (2007).

    Input is a :class:`~skboostrange.scans.Segments` collection (from
    :func:`~skboostrange.scans.segment_scans`), one sample per segment; output one row
    of features per segment. With points ``x_1..x_n`` in beam order:

    1. ``n_points``: n.
    2. ``std``: ``sqrt(sum ||x_j - mean||^2 / (n - 1))`` (0 for n = 1).
    3. ``mad_from_median``: ``mean ||x_j - med||``, med the per-axis median.
    4. ``jump_prev``: ``r(first beam) - r(previous valid beam)``, the previous beam
       taken within ``max_gap_beams + 1`` beams; without one (scan edge, run of
       no-returns) the scans' ``range_max``, or the largest valid range of the scan
       when ``range_max`` is infinite (see :func:`~skboostrange.scans.segment_scans`).
    5. ``jump_next``: the same after the last beam.
    6. ``width``: ``||x_n - x_1||``.
    7. ``linearity``: sum of squared orthogonal distances to the total-least-squares
       line.
    8. ``circularity``: ``sum (r_c - ||x_j - c||)^2`` for the Kasa circle fit.
    9. ``radius``: ``r_c``; near-collinear segments get ``max_radius`` (with the
       matching circularity), never NaN or inf.
    10. ``boundary_length``: sum of the n - 1 distances between consecutive points.
    11. ``boundary_regularity``: their standard deviation (ddof=1; 0 with < 2 steps).
    12. ``mean_curvature``: mean Menger curvature ``4A / (|ab| |bc| |ca|)`` over the
        n - 2 interior points (0 with fewer than 3 points).
    13. ``mean_angular_difference``: mean signed turning angle at the interior points,
        positive for a segment bulging toward the sensor in counter-clockwise beam
        order.
    14. ``mean_speed``: mean over the beams of ``(r_j(k) - r_j(k-1)) / dt`` against the
        previous scan of the sequence; beams that were no-returns there are left out;
        0 without a previous scan or usable beam, and when the time step is not a
        positive number (timestamps that repeat, go back or are not finite: no speed
        can be read from them).

    Parameters
    ----------
    features : list of str or int, default=None
        Subset (names or numbers 1..14) and order of the output columns; None = all.
    max_radius : float, default=100.0
        Cap on the circle radius in metres (feature 9) for near-collinear or
        coincident points.
    context : bool, default=False
        Append the eleven context features of :func:`segment_context_features`
        (``CONTEXT_FEATURE_NAMES``), computed from the other segments of each
        segment's scan, after the selected ones. Not part of the paper: they are
        for the few-point legs of coarse or distant scans, where the shape features
        alone hardly separate legs from short wall pieces and poles. A scan's
        segments must then be transformed together.
    beam_order : {"index", "counter-clockwise"}, default="index"
        How features 4, 5 and 13 walk a segment. "index": in beam index order, as
        the paper defines them. "counter-clockwise": in the order of increasing
        bearing, so that a scan stored clockwise (a negative ``angle_increment``, as
        some lidars and drivers give) has the features of the same scan stored
        counter-clockwise: for its segments ``jump_prev`` and ``jump_next`` trade
        places and ``mean_angular_difference`` changes sign, so a segment bulging
        toward the sensor stays positive. The direction is taken from the
        segments' scans (``Segments.scans``), or, without them, from the bearings
        of each segment's first and last point. Models meant for any lidar (the
        shipped people model) use "counter-clockwise"; on counter-clockwise scans
        both give the same values.

    Attributes
    ----------
    feature_names_ : list of str
        The output columns: the selected features, then the context features.
    n_features_out_ : int
        Number of output columns.

    See Also
    --------
    segment_scans : Produce the Segments this transformer takes.
    segment_features : The function behind ``transform``.

    Notes
    -----
    The input is not a 2-D array, so ``n_features_in_`` is not defined and sklearn's
    generic estimator checks are skipped (``input_tags.two_d_array = False``).

    Choices where the paper is not explicit (they reproduce the values printed in its
    Fig. 3): ``std`` is the square root of the paper's formula; the median of
    ``mad_from_median`` is taken per Cartesian axis, which makes that one feature
    invariant to quarter turns only (all other geometric features are invariant to
    any rotation about the sensor); the sign of ``mean_angular_difference`` assumes
    counter-clockwise beam order (a negative ``angle_increment`` flips it, and swaps
    the two jumps, unless ``beam_order="counter-clockwise"``).
    ``linearity`` and ``circularity`` below 1e-20 m^2 (residuals of 1e-10 m: the
    rounding of an exact fit, as for three points on their circle) are reported as
    0, so that no classifier can split on rounding noise.

    References
    ----------
    .. [1] K. O. Arras, O. Martinez Mozos and W. Burgard, "Using boosted features for
       the detection of people in 2D range data", ICRA 2007.

    Examples
    --------
    A leg detector: two features of the labelled segments of simulated scans, then
    boosted stumps.

    >>> from sklearn.pipeline import make_pipeline
    >>> from skboostrange.datasets import make_people_scans
    >>> from skboostrange.ensemble import StumpAdaBoost
    >>> from skboostrange.features import SegmentFeatures
    >>> from skboostrange.scans import label_segments, segment_scans
    >>> segs = segment_scans(make_people_scans(n_scans=20, random_state=0))
    >>> model = make_pipeline(SegmentFeatures(features=["width", "radius"]),
    ...                       StumpAdaBoost(n_estimators=5))
    >>> model.fit(segs, label_segments(segs))[0].get_feature_names_out().tolist()
    ['width', 'radius']
    >>> model[0].transform(segs).shape == (len(segs), 2)
    True
    """

    _parameter_constraints = {
        "features": [list, tuple, str, Interval(numbers.Integral, 1, 14, closed="both"),
                     None],
        "max_radius": [Interval(numbers.Real, 0, None, closed="neither")],
        "context": ["boolean"],
        "beam_order": [StrOptions(set(_BEAM_ORDERS))],
    }

    def __init__(self, features: Sequence[str | int] | None = None,
                 max_radius: float = 100.0, context: bool = False,
                 beam_order: str = "index") -> None:
        self.features = features
        self.max_radius = max_radius
        self.context = context
        self.beam_order = beam_order

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.input_tags.two_d_array = False
        tags.requires_fit = True
        return tags

    @_fit_context(prefer_skip_nested_validation=True)
    def fit(self, X: Segments, y: ArrayLike | None = None) -> SegmentFeatures:
        """Check the parameters and the input.

        Parameters
        ----------
        X : Segments
            The segments.
        y : None
            Ignored.

        Returns
        -------
        self : SegmentFeatures
        """
        if not isinstance(X, Segments):
            raise TypeError(
                f"SegmentFeatures takes a Segments (see segment_scans); got "
                f"{type(X).__name__}.")
        self.feature_names_ = _resolve_features(self.features)
        if self.context:
            self.feature_names_ += list(CONTEXT_FEATURE_NAMES)
        self.n_features_out_ = len(self.feature_names_)
        return self

    def transform(self, X: Segments) -> np.ndarray:
        """Compute the selected features of every segment.

        Parameters
        ----------
        X : Segments
            The segments.

        Returns
        -------
        features : ndarray of shape (n_segments, n_columns)
            One column per name of ``get_feature_names_out()`` (``n_features_out_``
            columns: the selected paper features, then the context features).
        """
        check_is_fitted(self, "feature_names_")
        # a model unpickled from before beam_order existed walks in index order
        order = getattr(self, "beam_order", "index")
        if not self.context:
            return segment_features(X, self.feature_names_, max_radius=self.max_radius,
                                    beam_order=order)
        _check_segments(X)
        _check_max_radius(self.max_radius)
        _check_beam_order(order)
        # the same columns as np.hstack([segment_features(X, own names),
        # segment_context_features(X)]), written in place into one array, the context
        # features reusing the centroids, widths and jumps of the segment features
        context = [n for n in self.feature_names_ if n in CONTEXT_FEATURE_NAMES]
        n_own = len(self.feature_names_) - len(context)
        out = np.empty((len(X), len(self.feature_names_)))
        geometry = np.empty((len(X), len(GEOMETRY_COLUMNS)))
        _selected_features(X, self.feature_names_[:n_own], self.max_radius, order,
                           out=out[:, :n_own], geometry=geometry)
        if context == list(CONTEXT_FEATURE_NAMES):
            _context_features(X, geometry, out=out[:, n_own:])
        else:
            # fitted by a version with fewer context features (a saved model): its
            # columns, by name, so that it sees what it was trained on
            every = _context_features(X, geometry)
            out[:, n_own:] = every[:, [CONTEXT_FEATURE_NAMES.index(n) for n in context]]
        return out

    def get_feature_names_out(self, input_features=None):
        """Names of the output columns.

        Parameters
        ----------
        input_features : None
            Ignored (the input has no columns).

        Returns
        -------
        names : ndarray of str
        """
        check_is_fitted(self, "feature_names_")
        return np.asarray(self.feature_names_, dtype=object)
