"""Property-based tests of segmentation (segment_scans, label_segments) and of
SegmentFeatures on random and hostile scans and parameters.

The number of examples comes from the active hypothesis profile (tests/conftest.py).
Ranges are drawn with numpy from a drawn seed (fast for scans of ~1000 beams), then
hostile values (0, negative, NaN, inf, 1e300, 1e-300, denormals, the range limits)
are written over a drawn fraction of the beams.
"""

import concurrent.futures

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, event, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from skboostrange.features import SEGMENT_FEATURE_NAMES, SegmentFeatures  # noqa: E402
from skboostrange.features import segment_features  # noqa: E402
from skboostrange.scans import LaserScans, Segments, label_segments, segment_scans  # noqa: E402

from reference.segment_features import features_numpy  # noqa: E402
from reference.segmentation import segment_scans_numpy  # noqa: E402

SETTINGS = settings(deadline=None, suppress_health_check=[HealthCheck.too_slow])
NAMES = list(SEGMENT_FEATURE_NAMES)
# features that depend on the points only through their distances and angles (the
# spec: all but n, the jumps and the speed; those three depend on the ranges only,
# which a rotation keeps too), except mad_from_median (per-axis median: quarter turns)
ROTATION_INVARIANT = [k for k in NAMES if k != "mad_from_median"]
# the power of length of each feature (1 where not listed)
UNIT_POWER = {"n_points": 0, "linearity": 2, "circularity": 2, "mean_curvature": 0,
              "mean_angular_difference": 0}

SPECIAL = [0.0, -0.0, -1.0, -1e300, np.nan, np.inf, -np.inf, 1e300, 1e-300, 5e-324,
           2.5e-310, 1e154, 1e-154]


@st.composite
def rarely(draw, usual, unusual, odds=6):
    """``usual`` mostly; ``unusual`` about once in ``odds`` draws."""
    return draw(unusual if draw(st.integers(0, odds - 1)) == 0 else usual)


@st.composite
def geometries(draw, max_beams=1000, full=None):
    """(n_beams, angle_min, angle_increment): any field of view up to 2 pi, either
    sign of the increment, sometimes exactly the full circle."""
    n_beams = draw(rarely(st.integers(min(100, max_beams), max_beams),
                          st.integers(1, max_beams)))
    if full is None:
        full = draw(st.booleans())
    sign = draw(st.sampled_from([1.0, -1.0]))
    if full:
        inc = sign * 2 * np.pi / n_beams
    else:
        fov = draw(rarely(st.floats(np.pi / 4, 2 * np.pi), st.floats(1e-6, 2 * np.pi)))
        inc = sign * fov / n_beams
    angle_min = draw(st.one_of(st.floats(-4.0, 4.0), st.floats(-1e6, 1e6),
                               st.sampled_from([0.0, -np.pi, np.pi / 2])))
    return n_beams, angle_min, inc


@st.composite
def range_arrays(draw, n_scans, n_beams, hostile=True, scale=None):
    """Ranges of objects in front of a background, with dropouts and hostile values."""
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    if scale is None:
        scale = draw(rarely(st.just(1.0), st.sampled_from([1e-3, 10.0, 1e3])))
    kind = draw(rarely(st.just("objects"), st.sampled_from(["uniform", "constant", "quantised"]), odds=2))
    shape = (n_scans, n_beams)
    if kind == "objects":
        # piecewise constant runs (objects), plus small noise
        n_cuts = max(1, n_beams // max(1, int(rng.integers(2, 40))))
        level = rng.uniform(0.2, 8.0, (n_scans, n_cuts + 1))
        where = np.sort(rng.integers(0, n_beams, (n_scans, n_cuts)), axis=1)
        seg = (np.arange(n_beams)[None, :, None] >= where[:, None, :]).sum(axis=2)
        r = np.take_along_axis(level, seg, axis=1) + rng.normal(0, 0.01, shape)
    elif kind == "uniform":
        r = rng.uniform(0.0, 10.0, shape)
    elif kind == "constant":
        r = np.full(shape, rng.uniform(0.5, 5.0))
    else:
        r = np.round(rng.uniform(0.5, 5.0, shape), 1)
    r = r * scale
    if hostile:
        frac = draw(rarely(st.sampled_from([0.0, 0.01, 0.1]), st.sampled_from([0.5, 1.0])))
        palette = draw(st.lists(st.sampled_from(SPECIAL), min_size=1, max_size=4))
        mask = rng.random(shape) < frac
        r[mask] = rng.choice(np.array(palette), mask.sum())
    return r


@st.composite
def scan_batches(draw, max_beams=1000, max_scans=4, hostile=True, full=None,
                 finite_range_max=None):
    n_beams, angle_min, inc = draw(geometries(max_beams, full))
    n_scans = draw(rarely(st.integers(1, max_scans), st.integers(0 if hostile else 1, 1)))
    scale = draw(rarely(st.just(1.0), st.sampled_from([1e-3, 10.0, 1e3])))
    ranges = draw(range_arrays(n_scans, n_beams, hostile, scale))
    range_min = draw(rarely(st.sampled_from([0.0, 0.05]), st.sampled_from([1.0, 1e-300])))
    if finite_range_max is None:
        finite_range_max = draw(st.booleans())
    if finite_range_max:
        range_max = range_min + draw(rarely(st.sampled_from([5.0 * scale, 30.0 * scale]),
                                            st.sampled_from([1e300, 0.5])))
    else:
        range_max = np.inf
    kind = draw(st.sampled_from(["none", "increasing", "hostile"]))
    if kind == "none":
        timestamps = None
    elif kind == "increasing":
        timestamps = np.cumsum(draw(st.lists(st.floats(1e-3, 1.0), min_size=n_scans,
                                             max_size=n_scans)))
    else:
        timestamps = draw(st.lists(st.sampled_from([0.0, 1.0, -5.0, np.nan, np.inf,
                                                    1e300, -1e300]),
                                   min_size=n_scans, max_size=n_scans))
    sequence = None
    if draw(st.booleans()):
        sequence = draw(st.lists(st.integers(0, 2), min_size=n_scans, max_size=n_scans))
        sequence = sorted(sequence)
    return LaserScans(ranges, angle_min, inc, range_min=range_min, range_max=range_max,
                      timestamps=timestamps, sequence=sequence)


def _same(a, b):
    for name in Segments._per_segment + Segments._per_point + ("offsets",):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)


seg_params = st.fixed_dictionaries({
    "jump_distance": rarely(st.floats(0.05, 1.0),
                            st.one_of(st.floats(1e-4, 5.0),
                                      st.sampled_from([1e-300, 1e300, np.inf]))),
    "max_gap_beams": rarely(st.integers(0, 5), st.integers(0, 2**62)),
    "min_points": rarely(st.integers(1, 5), st.integers(1, 2000)),
    "max_points": rarely(st.none(), st.integers(5, 2000), odds=3),
    "far_reach": rarely(st.integers(1, 60), st.integers(1, 2**62)),
})


def _previous(draw, scans):
    """None, or a batch before ``scans`` with the same beams (maybe another sequence)."""
    if not draw(st.booleans()) or scans.n_scans == 0:
        return None
    n_prev = draw(st.integers(0, 2))
    r = draw(range_arrays(n_prev, scans.n_beams))
    seq = None
    if scans.sequence is not None:
        seq = [draw(st.sampled_from([scans.sequence[0], 7]))] * n_prev
    return LaserScans(r, scans.angle_min, scans.angle_increment,
                      range_min=scans.range_min, range_max=scans.range_max, sequence=seq)


# --------------------------------------------------------------------------- segmentation
@SETTINGS
@given(scans=scan_batches(), params=seg_params, data=st.data())
def test_compiled_segmentation_equals_the_numpy_reference(scans, params, data):
    if params["max_points"] is not None and params["max_points"] < params["min_points"]:
        params["max_points"] = params["min_points"]
    previous = _previous(data.draw, scans)
    got = segment_scans(scans, previous=previous, **params)
    _same(got, segment_scans_numpy(scans, previous=previous, **params))


@SETTINGS
@given(scans=scan_batches(), params=seg_params)
def test_segments_are_runs_of_valid_beams_with_finite_neighbour_ranges(scans, params):
    if params["max_points"] is not None and params["max_points"] < params["min_points"]:
        params["max_points"] = params["min_points"]
    segs = segment_scans(scans, **params)
    n = segs.n_points
    assert (n >= params["min_points"]).all()
    if params["max_points"] is not None:
        assert (n <= params["max_points"]).all()
    valid = scans.valid_mask()
    point_scan = segs.scan_index[segs.segment_id]
    assert valid[point_scan, segs.beams].all()
    np.testing.assert_array_equal(segs.ranges, scans.ranges[point_scan, segs.beams])
    assert np.isfinite(segs.points).all()
    # no beam belongs to two segments
    flat = point_scan * scans.n_beams + segs.beams
    assert len(np.unique(flat)) == len(flat)
    # the documented neighbour ranges: a valid range, range_max, or (range_max = inf)
    # the largest valid range of the scan, so always finite
    assert np.isfinite(segs.prev_range).all() and np.isfinite(segs.next_range).all()
    far = np.max(scans.ranges, axis=1, where=valid, initial=0.0)
    if np.isfinite(scans.range_max):
        limit = scans.range_max
    else:
        limit = far[segs.scan_index]
    assert (segs.prev_range <= limit).all() and (segs.next_range <= limit).all()
    # the far neighbours follow the same rules, and are the near ones where those exist
    for far, near in ((segs.prev_far_range, segs.prev_range),
                      (segs.next_far_range, segs.next_range)):
        assert np.isfinite(far).all() and (far <= limit).all()
        has_near = near != limit
        np.testing.assert_array_equal(far[has_near], near[has_near])
    assert np.array_equal(segs.first_beam, segs.beams[segs.offsets[:-1]])
    assert np.array_equal(segs.last_beam, segs.beams[segs.offsets[1:] - 1])
    # ordered by scan then beam
    assert (np.diff(segs.scan_index) >= 0).all()


hostile_values = st.one_of(
    st.sampled_from([0, -1, -2**63, 2**63, 2**70, 0.0, -0.5, np.nan, np.inf, -np.inf,
                     1e300, 2.5, True, None, "3", [3]]),
    st.floats(allow_nan=True, allow_infinity=True), st.integers(-2**80, 2**80))


@SETTINGS
@given(scans=scan_batches(max_beams=200, hostile=False), value=hostile_values,
       name=st.sampled_from(["jump_distance", "max_gap_beams", "min_points",
                             "max_points", "far_reach"]))
def test_hostile_parameters_raise_errors_naming_them(scans, value, name):
    try:
        segs = segment_scans(scans, **{name: value})
    except (ValueError, TypeError) as exc:
        assert name in str(exc), str(exc)
        return
    assert np.isfinite(segs.prev_range).all() and np.isfinite(segs.next_range).all()
    X = SegmentFeatures(context=True).fit_transform(segs)
    assert np.isfinite(X).all()


@SETTINGS
@given(scans=scan_batches(max_beams=50), data=st.data())
def test_a_previous_batch_of_another_geometry_or_type_is_named(scans, data):
    other = data.draw(st.one_of(st.integers(1, 60).filter(lambda b: b != scans.n_beams),
                                st.sampled_from(["x", 3.0, np.ones((2, 3))])))
    if isinstance(other, int):
        other = LaserScans(np.ones((1, other)), 0.0, 0.01)
    with pytest.raises((ValueError, TypeError), match="previous"):
        segment_scans(scans, previous=other)


@SETTINGS
@given(data=st.data(), n_beams=st.integers(1, 1000),
       angle_min=st.one_of(st.floats(allow_nan=True, allow_infinity=True),
                           st.sampled_from([0.0, "0", None])),
       inc=st.one_of(st.floats(allow_nan=True, allow_infinity=True),
                     st.sampled_from([0.0, -0.0, 1e-300, 5e-324, 1e300])),
       range_min=st.sampled_from([0.0, -1.0, 1.0, np.nan, np.inf, -np.inf, 1e300]),
       range_max=st.sampled_from([np.inf, 5.0, 0.0, -np.inf, np.nan, 1e300, 1e-300]))
def test_hostile_scan_geometry_is_refused_by_name_or_segments_with_finite_features(
        data, n_beams, angle_min, inc, range_min, range_max):
    ranges = data.draw(range_arrays(data.draw(st.integers(0, 3)), n_beams))
    try:
        scans = LaserScans(ranges, angle_min, inc, range_min=range_min,
                           range_max=range_max)
    except (ValueError, TypeError) as exc:
        assert any(k in str(exc) for k in ("angle_min", "angle_increment", "range_min",
                                           "range_max")), str(exc)
        return
    min_points = data.draw(st.integers(1, 4))
    segs = segment_scans(scans, min_points=min_points)
    _same(segs, segment_scans_numpy(scans, min_points=min_points))
    _check_features(segs)


def _check_features(segs):
    """Finite features, or (for coordinates so large that squares overflow) a
    ValueError that names the non-finite features and the input points."""
    try:
        X = SegmentFeatures().fit_transform(segs)
    except ValueError as exc:
        assert "non-finite segment features" in str(exc) and "input points" in str(exc)
        assert np.abs(segs.points).max() > 1e75, str(exc)
        event("features: overflow refused")
        return None
    event(f"features: {'no' if not len(segs) else 'some'} segments")
    assert X.shape == (len(segs), 14)
    assert np.isfinite(X).all()
    return X


# ----------------------------------------------------------------------- SegmentFeatures
@SETTINGS
@given(scans=scan_batches(), params=seg_params, data=st.data())
def test_features_are_finite_and_match_the_numpy_reference(scans, params, data):
    if params["max_points"] is not None and params["max_points"] < params["min_points"]:
        params["max_points"] = params["min_points"]
    segs = segment_scans(scans, previous=_previous(data.draw, scans), **params)
    X = _check_features(segs)
    if X is None:
        return
    ref = features_numpy(segs, NAMES, 100.0)
    scale = max(1.0, float(np.abs(segs.points).max())) if len(segs) else 1.0
    for j, name in enumerate(NAMES):
        # the absolute tolerance in the feature's unit: sums of squares (linearity,
        # circularity) are ill-conditioned to eps times the squared extent
        atol = 1e-9 * min(scale, 1e150) ** UNIT_POWER.get(name, 1)
        np.testing.assert_allclose(X[:, j], ref[:, j], rtol=1e-7, atol=atol,
                                   err_msg=name)


@SETTINGS
@given(scans=scan_batches(), data=st.data())
def test_permuting_the_segments_permutes_the_rows(scans, data):
    segs = segment_scans(scans, min_points=1)
    X = _check_features(segs)
    if X is None:
        return
    perm = np.asarray(data.draw(st.permutations(range(len(segs)))), dtype=np.int64)
    np.testing.assert_array_equal(SegmentFeatures().fit_transform(segs[perm]), X[perm])
    # a boolean selection keeps the order of the kept rows
    keep = np.asarray(data.draw(st.lists(st.booleans(), min_size=len(segs),
                                         max_size=len(segs))), dtype=bool)
    np.testing.assert_array_equal(SegmentFeatures().fit_transform(segs[keep]), X[keep])


def _rotated(scans, angle):
    return LaserScans(scans.ranges, scans.angle_min + angle, scans.angle_increment,
                      range_min=scans.range_min, range_max=scans.range_max,
                      timestamps=scans.timestamps, sequence=scans.sequence)


def _assert_close_features(got, ref, names, scale):
    for j, name in enumerate(names):
        tol = 1e-7 if name != "circularity" else 1e-6
        atol = tol * min(scale, 1e150) ** UNIT_POWER.get(name, 1)
        np.testing.assert_allclose(got[:, j], ref[:, j], rtol=tol, atol=atol,
                                   err_msg=name)


@SETTINGS
@given(scans=scan_batches(max_beams=400, finite_range_max=True), k=st.integers(-500, 500),
       jump=st.floats(0.05, 1.0))
def test_rotating_the_scan_about_the_sensor_keeps_the_invariant_features(scans, k, jump):
    # rotation by k beam increments: the same beams are valid and (up to rounding of
    # the coordinates) at the same distances, so the same segments come out
    base = segment_scans(scans, jump_distance=jump)
    turned = segment_scans(_rotated(scans, k * scans.angle_increment), jump_distance=jump)
    X, Y = _check_features(base), _check_features(turned)
    if X is None or Y is None or not np.array_equal(base.offsets, turned.offsets) \
            or not np.array_equal(base.beams, turned.beams):
        # a distance within rounding of the jump distance may split differently;
        # then the segmentation must still agree with the reference on both
        _same(turned, segment_scans_numpy(_rotated(scans, k * scans.angle_increment),
                                          jump_distance=jump))
        event("rotation: segmentation differs")
        return
    event("rotation: same segments")
    cols = [NAMES.index(c) for c in ROTATION_INVARIANT]
    scale = max(1.0, float(np.abs(base.points).max())) if len(base) else 1.0
    capped = (X[:, NAMES.index("radius")] >= 50) | (Y[:, NAMES.index("radius")] >= 50)
    ok = ~capped  # near-collinear fits: ill-conditioned, compared below only loosely
    _assert_close_features(Y[ok][:, cols], X[ok][:, cols], ROTATION_INVARIANT, scale)
    # the features that read the ranges only are exact
    for c in ("n_points", "jump_prev", "jump_next", "mean_speed"):
        np.testing.assert_array_equal(Y[:, NAMES.index(c)], X[:, NAMES.index(c)])
    assert np.isfinite(Y).all()


@SETTINGS
@given(scans=scan_batches(max_beams=400, finite_range_max=True),
       quarter=st.integers(-3, 3))
def test_quarter_turns_keep_mad_from_median(scans, quarter):
    base = segment_scans(scans)
    turned = segment_scans(_rotated(scans, quarter * np.pi / 2))
    if not np.array_equal(base.beams, turned.beams) or \
            not np.array_equal(base.offsets, turned.offsets):
        return  # a split within rounding of the jump distance (see above)
    X, Y = _check_features(base), _check_features(turned)
    if X is None or Y is None:
        return
    j = NAMES.index("mad_from_median")
    scale = max(1.0, float(np.abs(base.points).max())) if len(base) else 1.0
    np.testing.assert_allclose(Y[:, j], X[:, j], rtol=1e-9, atol=1e-12 * scale)


@SETTINGS
@given(scans=scan_batches(max_beams=300), n_threads=st.integers(2, 4))
def test_concurrent_transforms_in_threads_agree_with_a_serial_one(scans, n_threads):
    # neither segment_scans nor the feature kernel has a thread-count parameter; they
    # must still give the same results when called from several threads at once
    segs = segment_scans(scans, min_points=1)
    X = _check_features(segs)
    if X is None:
        return
    sf = SegmentFeatures().fit(segs)
    with concurrent.futures.ThreadPoolExecutor(n_threads) as pool:
        outs = list(pool.map(lambda _: sf.transform(segs), range(2 * n_threads)))
        seg_outs = list(pool.map(lambda _: segment_scans(scans, min_points=1),
                                 range(n_threads)))
    for out in outs:
        np.testing.assert_array_equal(out, X)
    for other in seg_outs:
        _same(other, segs)


@SETTINGS
@given(data=st.data(), n_seg=st.integers(1, 30), max_radius=st.floats(1e-3, 1e6))
def test_random_point_sets_match_the_numpy_reference(data, n_seg, max_radius):
    # segments straight from random points (arcs, walks, lines, coincident points),
    # bypassing the segmentation
    rng = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1)))
    polys = []
    for _ in range(n_seg):
        n = int(rng.integers(1, 40))
        kind = rng.integers(4)
        c = rng.uniform(-20, 20, 2)
        if kind == 0:
            phi = np.sort(rng.uniform(0, 3, n)) + rng.uniform(0, 6)
            p = c + rng.uniform(0.05, 2) * np.column_stack([np.cos(phi), np.sin(phi)])
        elif kind == 1:
            p = c + np.cumsum(rng.normal(0, 0.05, (n, 2)), axis=0)
        elif kind == 2:
            p = c + np.outer(np.linspace(0, 1, n), rng.normal(0, 1, 2))
        else:
            p = np.tile(c, (n, 1))
        polys.append(p + rng.normal(0, data.draw(st.sampled_from([0.0, 1e-3])), p.shape))
    n = np.array([len(p) for p in polys])
    pts = np.concatenate(polys)
    r = np.hypot(pts[:, 0], pts[:, 1])
    prev_scan = np.where(rng.random(len(r)) < 0.3, np.nan, r + rng.normal(0, .05, len(r)))
    segs = Segments(points=pts, offsets=np.r_[0, np.cumsum(n)], scan_index=np.zeros(n_seg, int),
                    first_beam=np.zeros(n_seg, int), last_beam=n - 1, ranges=r,
                    beams=np.concatenate([np.arange(k) for k in n]),
                    prev_scan_ranges=prev_scan, prev_range=rng.uniform(0, 10, n_seg),
                    next_range=rng.uniform(0, 10, n_seg),
                    dt=rng.choice([0.1, 0.0, np.nan], n_seg))
    try:
        X = segment_features(segs, max_radius=max_radius)
    except ValueError as exc:
        # dt = 0 with a usable previous beam: the speed is not finite
        assert "mean_speed" in str(exc), str(exc)
        return
    assert np.isfinite(X).all()
    ref = features_numpy(segs, NAMES, max_radius)
    for j, name in enumerate(NAMES):
        np.testing.assert_allclose(X[:, j], ref[:, j], rtol=1e-7, atol=1e-9, err_msg=name)


@SETTINGS
@given(value=hostile_values)
def test_hostile_max_radius_and_features_are_named(value):
    segs = segment_scans(LaserScans(np.full((1, 8), 2.0), 0.0, 0.01, range_max=5.0))
    for name, kw in (("max_radius", {"max_radius": value}),
                     ("features", {"features": value})):
        try:
            X = SegmentFeatures(**kw).fit_transform(segs)
        except (ValueError, TypeError) as exc:
            assert name in str(exc), str(exc)
            continue
        assert np.isfinite(X).all()


# ------------------------------------------------------------------------ label_segments
@SETTINGS
@given(scans=scan_batches(max_beams=300, hostile=True), data=st.data())
def test_labels_follow_the_radius_and_beam_fraction_rules(scans, data):
    segs = segment_scans(scans, min_points=1)
    S, B = scans.shape
    rng = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1)))
    # positions near some segment centroids, plus hostile ones
    radius = data.draw(st.floats(1e-3, 5.0))
    positions = []
    for s in range(S):
        own = segs.centroids[segs.scan_index == s]
        m = int(rng.integers(0, 4))
        p = rng.normal(0, 10, (m, 2))
        if len(own):
            p = np.vstack([p, own[rng.integers(0, len(own), 2)] + rng.normal(0, radius, (2, 2))])
        if data.draw(st.booleans()):
            p = np.vstack([p, [[np.nan, 0.0], [np.inf, 1.0]]])
        positions.append(p)
    y = label_segments(segs, positions, radius=radius)
    expected = np.zeros(len(segs), dtype=np.int64)
    for i, c in enumerate(segs.centroids):
        p = positions[segs.scan_index[i]]
        with np.errstate(invalid="ignore", over="ignore"):
            expected[i] = int(np.any(np.sum((p - c) ** 2, axis=1) <= radius ** 2))
    np.testing.assert_array_equal(y, expected)
    lab = rng.integers(-1, 3, (S, B))
    frac = data.draw(st.floats(0.0, 1.0))
    y = label_segments(segs, beam_labels=lab, min_fraction=frac)
    expected = [int(np.mean(lab[segs.scan_index[i], segs.beams[segs.offsets[i]:segs.offsets[i + 1]]] > 0) >= frac)
                for i in range(len(segs))]
    np.testing.assert_array_equal(y, np.asarray(expected, dtype=np.int64))


@SETTINGS
@given(scans=scan_batches(max_beams=100, hostile=False), value=hostile_values,
       name=st.sampled_from(["radius", "min_fraction", "beam_labels", "positions"]))
def test_hostile_label_arguments_raise_errors_naming_them(scans, value, name):
    segs = segment_scans(scans, min_points=1)
    S, B = scans.shape
    kw = {"beam_labels": np.ones((S, B), int)} if name in ("min_fraction",) else \
        {"positions": [np.zeros((1, 2))] * S} if name == "radius" else {}
    kw[name] = value
    try:
        y = label_segments(segs, **kw)
    except (ValueError, TypeError) as exc:
        assert name in str(exc), str(exc)
        return
    assert y.shape == (len(segs),) and set(np.unique(y)) <= {0, 1}
