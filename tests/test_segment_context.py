"""Context features of SegmentFeatures(context=True): a loop reference, closed forms,
rotation invariance, per-scan independence, and the unchanged default output."""

import numpy as np
import pytest

from skboostrange.datasets import make_people_scans
from skboostrange.features import (CONTEXT_FEATURE_NAMES, SEGMENT_FEATURE_NAMES,
                                   SegmentFeatures, segment_context_features,
                                   segment_features)
from skboostrange.scans import LaserScans, Segments, segment_scans


def _reference(segs):
    """Plain per-segment loops over the segments of the same scan."""
    out = np.zeros((len(segs), 11))
    pts = [segs.points_of(i) for i in range(len(segs))]
    c = [p.mean(axis=0) for p in pts]
    w = [float(np.linalg.norm(p[-1] - p[0])) for p in pts]
    jm = []
    for i, p in enumerate(pts):
        r = segs.ranges[segs.offsets[i]:segs.offsets[i + 1]]
        jm.append(float(np.clip(min(r[0] - segs.prev_range[i], r[-1] - segs.next_range[i]),
                                -2, 2)))
    for i, p in enumerate(pts):
        u = (p[-1] - p[0]) / max(w[i], 1e-12)
        same = [j for j in range(len(segs)) if segs.scan_index[j] == segs.scan_index[i]]
        same.sort(key=lambda j: segs.first_beam[j])
        best, partner, n_near, n_legs, line = np.inf, None, 0, 0, 0
        for j in same:
            if j == i:
                continue
            d = float(np.linalg.norm(c[j] - c[i]))
            n_near += d < 0.6
            if w[j] < 0.25:
                if d < best:
                    best, partner = d, j
                n_legs += (d < 1.0) and jm[j] < -0.1
            if d < 1.5:
                for q in pts[j]:
                    v = q - c[i]
                    line += abs(v[0] * u[1] - v[1] * u[0]) < 0.05 and abs(v @ u) < 1.0
        if partner is None:
            out[i, [0, 1, 5]] = 3.0, 0.0, 2.0
        else:
            out[i, 0] = min(best, 3.0)
            out[i, 1] = min(w[i], w[partner]) / max(w[i], w[partner], 1e-12)
            out[i, 5] = jm[partner]
        out[i, 2], out[i, 3], out[i, 6] = n_near, line, n_legs
        r = segs.ranges[segs.offsets[i]:segs.offsets[i + 1]]
        jumps = (r[0] - segs.prev_range[i], r[-1] - segs.next_range[i])
        out[i, 7], out[i, 8] = max(jumps), min(jumps)
        far = (r[0] - segs.prev_far_range[i], r[-1] - segs.next_far_range[i])
        out[i, 9], out[i, 10] = max(far), min(far)
        k = same.index(i)
        # on a full circle the first and the last segment are neighbours
        ring = bool(segs.full_circle[i]) and len(same) > 1
        if ring or 0 < k < len(same) - 1:
            a, b = pts[same[k - 1]][-1], pts[same[(k + 1) % len(same)]][0]
            n = np.array([-(b - a)[1], (b - a)[0]]) / np.linalg.norm(b - a)
            side = np.sign(n @ (0 - a))  # the sensor's side of the line is positive
            out[i, 4] = np.clip(side * (n @ (c[i] - a)), -2, 2)
        else:
            out[i, 4] = 2.0
    return out


def _segments(point_lists, scan_index):
    """Hand-made Segments: one list of (x, y) points per segment, in beam order."""
    pts = np.concatenate([np.asarray(p, float) for p in point_lists])
    n = np.array([len(p) for p in point_lists])
    offsets = np.r_[0, np.cumsum(n)]
    r = np.hypot(pts[:, 0], pts[:, 1])
    beams = np.arange(len(pts))  # beam order follows the list order
    # neighbours: the first / last point of the adjacent segments of the scan
    prev_r = np.array([r[offsets[i] - 1] if i > 0 and scan_index[i - 1] == scan_index[i]
                       else 10.0 for i in range(len(n))])
    next_r = np.array([r[offsets[i + 1]] if i + 1 < len(n)
                       and scan_index[i + 1] == scan_index[i] else 10.0
                       for i in range(len(n))])
    return Segments(pts, offsets, np.asarray(scan_index), beams[offsets[:-1]],
                    beams[offsets[1:] - 1], r, beams, np.full(len(pts), np.nan), prev_r,
                    next_r, np.full(len(n), np.nan))


def _sim(n_scans=30, seed=0, sensor="sick_270_05deg"):
    return make_people_scans(n_scans=n_scans, n_sequences=2, sensor=sensor, randomize=True,
                             max_people=5, random_state=seed)


def test_closed_form_on_a_hand_made_scan():
    # scan 0: a wall piece on y = 2 between two legs at x = -0.5 and 0.5, a leg far off
    # scan 1: one lone leg (no partner, no neighbours)
    leg1 = [(-0.55, 1.5), (-0.5, 1.45), (-0.45, 1.5)]
    wall = [(-0.1, 2.0), (0.0, 2.0), (0.1, 2.0)]
    leg2 = [(0.45, 1.5), (0.5, 1.45), (0.55, 1.5)]
    wall2 = [(0.8, 2.0), (0.9, 2.0)]  # the wall's continuation, 0.8-0.9 m from its centre
    lone = [(3.0, 0.0), (3.0, 0.1), (3.05, 0.2)]
    segs = _segments([leg1, wall, leg2, wall2, lone], [0, 0, 0, 0, 1])
    F = segment_context_features(segs)
    c = np.array([np.mean(p, axis=0) for p in (leg1, wall, leg2, wall2)])
    # wall: nearest leg-like segment is a leg (all widths < 0.25 here: legs 0.1, wall
    # 0.2, wall2 0.1), pair width ratio 0.1 / 0.2
    d = np.linalg.norm(c - c[1], axis=1)
    assert F[1, 0] == pytest.approx(np.min(d[[0, 2, 3]]))
    assert F[1, 1] == pytest.approx(0.5)
    # line support of the wall: wall2's two points lie on y = 2, 0.8 and 0.9 m along
    assert F[1, 3] == 2
    # leg1's chord line (y = 1.5 through its centroid (-0.5, 1.4833)) passes within
    # 5 cm of leg2's points; only (0.45, 1.5) is nearer than 1 m along it (0.95 m);
    # the same for leg2
    assert F[0, 3] == 1 and F[2, 3] == 1
    # neighbour line of the wall: through (-0.45, 1.5) and (0.45, 1.5), the wall 0.5 m
    # behind it (away from the sensor): -0.5
    assert F[1, 4] == pytest.approx(-0.5)
    # leg2: line through the wall's last point (0.1, 2) and wall2's first (0.8, 2);
    # leg2's centroid y = 1.4833 lies 0.5167 m in front of it
    assert F[2, 4] == pytest.approx(2.0 - c[2, 1])
    # first and last segment of a scan, and the lone leg: no neighbour line, no partner
    assert F[0, 4] == 2.0 and F[3, 4] == 2.0 and F[4, 4] == 2.0
    assert F[4, :7].tolist() == [3.0, 0.0, 0.0, 0.0, 2.0, 2.0, 0.0]
    # its jumps: both ends 10 m in front of the (made-up) neighbours' ranges
    assert F[4, 7:9] == pytest.approx([np.hypot(3.05, 0.2) - 10.0, 3.0 - 10.0])
    # hand-made Segments without far ranges: the far jumps are the jumps
    np.testing.assert_array_equal(F[:, 9:], F[:, 7:9])
    # the wall piece stands behind both legs: both jumps positive
    assert F[1, 7] == F[1, 8] == pytest.approx(np.hypot(0.1, 2.0) - np.hypot(0.45, 1.5))
    # n_near (0.6 m): leg1 - wall distance
    assert F[0, 2] == np.sum(np.linalg.norm(c[1:] - c[0], axis=1) < 0.6)
    np.testing.assert_allclose(F, _reference(segs), atol=1e-12)


def test_matches_the_loop_reference_on_simulated_scans():
    for sensor in ("sick_270_05deg", "lidar360_1deg"):
        segs = segment_scans(_sim(8, sensor=sensor))
        np.testing.assert_allclose(segment_context_features(segs), _reference(segs),
                                   atol=1e-9)


def test_invariant_to_rotating_the_scan():
    sim = _sim()
    segs = segment_scans(sim)
    F = segment_context_features(segs)
    for turn in (0.7, -2.0, np.pi):
        rot = LaserScans(sim.ranges, sim.angle_min + turn, sim.angle_increment,
                         range_max=sim.range_max, timestamps=sim.timestamps)
        rsegs = segment_scans(rot)
        assert len(rsegs) == len(segs)
        np.testing.assert_allclose(segment_context_features(rsegs), F, atol=1e-9)


def test_scans_are_independent_and_order_does_not_matter():
    segs = segment_scans(_sim())
    F = segment_context_features(segs)
    for s in np.unique(segs.scan_index)[:5]:
        sel = np.flatnonzero(segs.scan_index == s)
        np.testing.assert_allclose(segment_context_features(segs[sel]), F[sel])
    perm = np.random.RandomState(0).permutation(len(segs))
    np.testing.assert_allclose(segment_context_features(segs[perm]), F[perm])


def test_transformer_default_unchanged_and_context_appended():
    segs = segment_scans(_sim(10))
    plain = SegmentFeatures().fit(segs)
    np.testing.assert_array_equal(plain.transform(segs), segment_features(segs))
    assert list(plain.get_feature_names_out()) == list(SEGMENT_FEATURE_NAMES)
    ctx = SegmentFeatures(features=["width", "n_points"], context=True).fit(segs)
    X = ctx.transform(segs)
    assert list(ctx.get_feature_names_out()) == ["width", "n_points",
                                                 *CONTEXT_FEATURE_NAMES]
    assert X.shape == (len(segs), 2 + 11) == (len(segs), ctx.n_features_out_)
    np.testing.assert_array_equal(X[:, :2], segment_features(segs, ["width", "n_points"]))
    np.testing.assert_array_equal(X[:, 2:], segment_context_features(segs))
    assert np.isfinite(X).all()


def test_bad_input():
    with pytest.raises(TypeError, match="Segments"):
        segment_context_features(np.zeros((3, 2)))
    with pytest.raises(ValueError, match="context"):
        SegmentFeatures(context="yes").fit(segment_scans(_sim(2)))
    assert segment_context_features(segment_scans(_sim(2))[:0]).shape == (0, 11)


def test_max_and_min_jump_are_the_paper_jumps_sorted():
    segs = segment_scans(_sim(3))
    own = segment_features(segs, ["jump_prev", "jump_next"])
    ctx = segment_context_features(segs)
    k = [CONTEXT_FEATURE_NAMES.index(n) for n in ("max_jump", "min_jump")]
    np.testing.assert_array_equal(ctx[:, k], np.sort(own, axis=1)[:, ::-1])
    assert np.any(own[:, 0] > own[:, 1]) and np.any(own[:, 0] < own[:, 1])


def test_far_jumps_see_the_wall_across_runs_of_no_returns():
    # a straight wall at x = 2 m (0.5-degree beams, range_max 10 m) with two runs of
    # 8 no-returns, and a leg (5 cm round) 1 m in front of it at bearing 0
    a = np.radians(np.arange(-30.0, 30.0, 0.5))
    r = 2.0 / np.cos(a)
    r[10:18] = np.nan
    r[26:34] = np.nan
    leg = np.abs(a) < 0.03
    r[leg] = 1.0 - 0.05 * np.cos(np.arcsin(np.clip(np.sin(a[leg]) / 0.05, -1, 1)))
    scans = LaserScans(r[None], a[0], np.radians(0.5), range_max=10.0)
    segs = segment_scans(scans)
    ctx = segment_context_features(segs)
    jmax, jmin, fmax, fmin = (ctx[:, CONTEXT_FEATURE_NAMES.index(n)] for n in
                              ("max_jump", "min_jump", "max_far_jump", "min_far_jump"))
    first, last = segs.first_beam, segs.last_beam
    piece = np.flatnonzero((first == 18) & (last == 25))[0]
    # the piece between the runs: 8 m in front of range_max on both sides ...
    np.testing.assert_allclose([jmax[piece], jmin[piece]],
                               np.sort([r[18] - 10.0, r[25] - 10.0])[::-1])
    # ... but level with its wall across them (ranges 9 beams away on either side)
    np.testing.assert_allclose([fmax[piece], fmin[piece]],
                               np.sort([r[18] - r[9], r[25] - r[34]])[::-1])
    assert abs(fmax[piece]) < 0.1 and abs(fmin[piece]) < 0.1
    # the leg has its wall right beside it: far jumps and jumps are one and the same
    k = np.flatnonzero(segs.first_beam == np.flatnonzero(leg)[0])[0]
    assert jmax[k] < -0.9 and fmax[k] == jmax[k] and fmin[k] == jmin[k]


def test_infinite_neighbour_ranges_are_refused_by_name():
    segs = segment_scans(_sim(2))
    for name in ("prev_range", "next_far_range"):
        parts = {k: getattr(segs, k) for k in Segments._per_segment + Segments._per_point}
        parts[name] = parts[name].copy()
        parts[name][0] = np.inf
        broken = Segments(offsets=segs.offsets, scans=segs.scans, **parts)
        with pytest.raises(ValueError, match="prev_far_range and next_far_range"):
            segment_context_features(broken)
        with pytest.raises(ValueError, match="non-finite"):
            SegmentFeatures(features=["width"], context=True).fit_transform(broken)


def test_a_model_fitted_with_the_first_nine_context_features_keeps_its_columns():
    # SegmentFeatures fitted before the far jumps existed (a saved model) names nine
    # context features: transform gives those columns, by name
    segs = segment_scans(_rough_scans(3, 30.0), min_points=1)
    model = SegmentFeatures(context=True).fit(segs)
    full = model.transform(segs)
    old = SegmentFeatures(context=True).fit(segs)
    old.feature_names_ = old.feature_names_[:-2]
    old.n_features_out_ = len(old.feature_names_)
    X = old.transform(segs)
    assert X.shape == (len(segs), 14 + 9)
    np.testing.assert_array_equal(X, full[:, :-2])
    assert list(old.get_feature_names_out()) == list(SEGMENT_FEATURE_NAMES) + list(
        CONTEXT_FEATURE_NAMES[:9])


def _rough_scans(seed, range_max, clockwise=False):
    """Simulated scans with every kind of bad beam: NaN, +-inf, 0, negative, beyond
    range_max, runs of no-returns, and a scan without any return; ``clockwise``: the
    same scans stored with a negative angle increment."""
    sim = make_people_scans(n_scans=12, n_sequences=2, sensor="sick_270_05deg",
                            randomize=True, max_people=4, random_state=seed)
    rng = np.random.default_rng(seed)
    r = sim.ranges.copy()
    bad = rng.random(r.shape) < 0.08
    r[bad] = rng.choice([np.nan, np.inf, -np.inf, 0.0, -1.0, 1e3], size=bad.sum())
    r[:, 100:130] = np.nan  # a run of no-returns
    r[3] = np.nan           # a scan without returns: no segments
    angle_min, inc = sim.angle_min, sim.angle_increment
    if clockwise:
        r, angle_min, inc = r[:, ::-1], angle_min + (r.shape[1] - 1) * inc, -inc
    return LaserScans(r, angle_min, inc, range_max=range_max,
                      timestamps=sim.timestamps, sequence=sim.sequence)


@pytest.mark.parametrize("range_max", [30.0, np.inf])
@pytest.mark.parametrize("min_points", [1, 3])
@pytest.mark.parametrize("clockwise", [False, True])
@pytest.mark.parametrize("beam_order", ["index", "counter-clockwise"])
def test_transformer_fills_one_array_to_the_bit(range_max, min_points, clockwise,
                                                beam_order):
    # transform(context=True) writes the paper features and the context features
    # into one array, the context kernel taking the centroids, widths and jumps from
    # the feature kernel: exactly the columns of the two public functions
    segs = segment_scans(_rough_scans(7, range_max, clockwise), min_points=min_points)
    assert len(np.unique(segs.scan_index)) < segs.scans.n_scans  # the empty scan
    selections = [None, list(SEGMENT_FEATURE_NAMES),
                  ["width", "n_points", "mean_speed"], list(SEGMENT_FEATURE_NAMES)[::-1]]
    for features in selections:
        model = SegmentFeatures(features=features, context=True, beam_order=beam_order)
        X = model.fit(segs).transform(segs)
        n_own = X.shape[1] - len(CONTEXT_FEATURE_NAMES)
        own = segment_features(segs, features, beam_order=beam_order)
        assert X.flags.c_contiguous and n_own == own.shape[1]
        np.testing.assert_array_equal(X[:, :n_own], own)
        np.testing.assert_array_equal(X[:, n_own:], segment_context_features(segs))


def test_geometry_of_the_feature_kernel_equals_the_standalone_one():
    from skboostrange.features._segment import _features_compiled, _segment_geometry

    for seed, range_max in ((1, 30.0), (2, np.inf)):
        segs = segment_scans(_rough_scans(seed, range_max), min_points=1)
        alone = _segment_geometry(segs)
        geometry = np.full_like(alone, np.nan)
        _features_compiled(segs, 100.0, geometry=geometry)
        np.testing.assert_array_equal(geometry, alone)
        # and what it holds: centroid, largest point distance to it, width, jumps
        first, last = segs.offsets[:-1], segs.offsets[1:] - 1
        np.testing.assert_allclose(alone[:, :2], segs.centroids, rtol=1e-12)
        dist = np.hypot(*(segs.points - segs.centroids[segs.segment_id]).T)
        np.testing.assert_allclose(alone[:, 2], np.maximum.reduceat(dist, first),
                                   rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(
            alone[:, 3], np.hypot(*(segs.points[last] - segs.points[first]).T),
            rtol=1e-12)
        np.testing.assert_array_equal(alone[:, 4], segs.ranges[first] - segs.prev_range)
        np.testing.assert_array_equal(alone[:, 5], segs.ranges[last] - segs.next_range)


def test_transformer_on_no_segments():
    segs = segment_scans(_sim(2))
    model = SegmentFeatures(features=["width"], context=True).fit(segs)
    X = model.transform(segs[:0])
    assert X.shape == (0, 1 + len(CONTEXT_FEATURE_NAMES)) and X.dtype == np.float64
    with pytest.raises(TypeError, match="Segments"):
        model.transform(np.zeros((3, 2)))


def test_kernels_refuse_outputs_of_the_wrong_shape():
    # they write without bounds checks, so a wrong shape is refused before
    from skboostrange.features._segment import (_context_features, _features_compiled,
                                                _segment_geometry)

    segs = segment_scans(_sim(2))
    n = len(segs)
    with pytest.raises(ValueError, match=r"out must have shape \(%d, 14\)" % n):
        _features_compiled(segs, 100.0, out=np.empty((n, 13)))
    with pytest.raises(ValueError, match=r"geometry must have shape \(%d, 6\)" % n):
        _features_compiled(segs, 100.0, geometry=np.empty((n - 1, 6)))
    with pytest.raises(ValueError, match=r"out must have shape \(%d, 11\)" % n):
        _context_features(segs, _segment_geometry(segs), out=np.empty((n, 7)))
    with pytest.raises(ValueError, match=r"geometry must have shape \(%d, 6\)" % n):
        _context_features(segs, np.empty((n, 5)))


@pytest.mark.parametrize("sensor", ["lidar360_05deg", "lidar360_1deg"])
def test_full_circle_features_do_not_depend_on_where_the_lidar_starts_counting(sensor):
    # the same scans with beam 0 moved round the circle: the same points in the
    # sensor frame, but other segments beside the cut at beam 0 (and another one
    # across it); every feature of every segment must be the same
    sim = _sim(12, sensor=sensor, seed=4)
    n_beams = sim.ranges.shape[1]
    segs = segment_scans(sim)
    fe = SegmentFeatures(context=True, beam_order="counter-clockwise")
    F = fe.fit_transform(segs)
    for k in (1, n_beams // 3, n_beams // 2 + 7):
        moved = LaserScans(np.roll(sim.ranges, k, axis=1),
                           sim.angle_min - k * sim.angle_increment, sim.angle_increment,
                           range_max=sim.range_max, timestamps=sim.timestamps,
                           sequence=sim.sequence)
        msegs = segment_scans(moved)
        assert msegs.full_circle.all() and len(msegs) == len(segs)
        key = {(s, f, e): i for i, (s, f, e) in
               enumerate(zip(msegs.scan_index, msegs.first_beam, msegs.last_beam))}
        match = [key[(s, (f + k) % n_beams, (e + k) % n_beams)]
                 for s, f, e in zip(segs.scan_index, segs.first_beam, segs.last_beam)]
        np.testing.assert_allclose(fe.transform(msegs)[match], F, rtol=1e-9, atol=1e-9)


def test_a_partial_scan_has_ends():
    # the same simulated scans cut to 270 degrees: not a full circle, so the first
    # and the last segment of every scan keep the "no neighbour" value
    sim = _sim(6, sensor="lidar360_1deg", seed=5)
    cut = LaserScans(sim.ranges[:, :270], sim.angle_min, sim.angle_increment,
                     range_max=sim.range_max, timestamps=sim.timestamps)
    segs = segment_scans(cut)
    assert not segs.full_circle.any()
    F = segment_context_features(segs)
    col = CONTEXT_FEATURE_NAMES.index("neighbour_line_offset")
    ends = np.r_[True, segs.scan_index[1:] != segs.scan_index[:-1]]
    ends |= np.r_[segs.scan_index[1:] != segs.scan_index[:-1], True]
    assert np.all(F[ends, col] == 2.0)
    # uncut, the scans' first and last segments have neighbours round the circle
    whole = segment_scans(sim)
    ends = np.r_[True, whole.scan_index[1:] != whole.scan_index[:-1]]
    ends |= np.r_[whole.scan_index[1:] != whole.scan_index[:-1], True]
    assert np.all(segment_context_features(whole)[ends, col] != 2.0)


def test_the_full_circle_flag_survives_joining_other_geometries():
    a = segment_scans(_sim(4, sensor="lidar360_1deg", seed=6))
    b = segment_scans(_sim(4, sensor="sick_270_05deg", seed=7))
    joined = Segments.concatenate([a, b])
    assert joined.scans is None  # two geometries: nothing but the flag tells them apart
    np.testing.assert_array_equal(joined.full_circle, np.r_[a.full_circle, b.full_circle])
    assert a.full_circle.all() and not b.full_circle.any()
    np.testing.assert_array_equal(segment_context_features(joined),
                                  np.vstack([segment_context_features(a),
                                             segment_context_features(b)]))
    np.testing.assert_array_equal(joined[len(a) - 3:len(a) + 3].full_circle,
                                  [True] * 3 + [False] * 3)
