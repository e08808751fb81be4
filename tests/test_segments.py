"""segment_scans, Segments (sequence semantics, sklearn splitting) and label_segments."""

import numpy as np
import pytest
from sklearn.model_selection import GroupKFold, train_test_split
from sklearn.utils import _safe_indexing

from skboostrange.datasets import make_people_scans
from skboostrange.scans import LaserScans, Segments, label_segments, segment_scans

from reference.segmentation import segment_scans_numpy


def _reference_segments(r, angles, valid, jd, gap, min_points, full, range_max):
    """Plain per-scan walk over the valid beams (the spec's rule, written as a loop)."""
    idx = [i for i in range(len(r)) if valid[i]]
    if not idx:
        return []
    B = len(r)

    def pt(i):
        return np.array([r[i] * np.cos(angles[i]), r[i] * np.sin(angles[i])])

    def joined(i, j):  # j follows i
        nb = (j - i) % B if full else j - i
        return nb - 1 <= gap and np.linalg.norm(pt(j) - pt(i)) <= jd

    segs = [[idx[0]]]
    for i, j in zip(idx, idx[1:]):
        if joined(i, j):
            segs[-1].append(j)
        else:
            segs.append([j])
    if full and len(segs) > 1 and len(idx) > 1 and joined(idx[-1], idx[0]):
        segs[0] = segs.pop() + segs[0]
    out = []
    for s in segs:
        if len(s) < min_points:
            continue
        pos = idx.index(s[0])
        if pos > 0 or full:
            p = idx[pos - 1]
            nb = (s[0] - p) % B if full else s[0] - p
            prev = r[p] if nb <= gap + 1 and (len(idx) > 1) else range_max
        else:
            prev = range_max
        pos = idx.index(s[-1])
        if pos < len(idx) - 1 or full:
            q = idx[(pos + 1) % len(idx)]
            nb = (q - s[-1]) % B if full else q - s[-1]
            nxt = r[q] if nb <= gap + 1 and (len(idx) > 1) else range_max
        else:
            nxt = range_max
        out.append((s, prev, nxt))
    return out


def _random_scans(rng, n_scans, n_beams, full):
    inc = 2 * np.pi / n_beams if full else np.deg2rad(0.5)
    # piecewise-constant ranges with jumps, noise and scattered no-returns
    base = np.repeat(rng.uniform(0.5, 6, size=(n_scans, n_beams // 4 + 1)), 4, axis=1)
    r = base[:, :n_beams] + 0.01 * rng.randn(n_scans, n_beams)
    r[rng.rand(n_scans, n_beams) < 0.15] = np.nan
    r[rng.rand(n_scans, n_beams) < 0.03] = 20.0  # beyond range_max
    return LaserScans(r, angle_min=-1.0, angle_increment=inc, range_max=10.0,
                      timestamps=0.1 * np.arange(n_scans))


@pytest.mark.parametrize("full", [False, True])
@pytest.mark.parametrize("params", [dict(jump_distance=0.15, max_gap_beams=3, min_points=3),
                                    dict(jump_distance=0.3, max_gap_beams=0, min_points=1),
                                    dict(jump_distance=0.5, max_gap_beams=5, min_points=4)])
def test_segmentation_matches_reference_walk(full, params):
    rng = np.random.RandomState(1 + full)
    scans = _random_scans(rng, 12, 90, full)
    assert scans.is_full_circle == full
    segs = segment_scans(scans, **params)
    valid = scans.valid_mask()
    got = {}
    for k in range(len(segs)):
        beams = segs.beams[segs.offsets[k]:segs.offsets[k + 1]].tolist()
        got.setdefault(int(segs.scan_index[k]), []).append(
            (beams, segs.prev_range[k], segs.next_range[k]))
    for s in range(scans.n_scans):
        ref = _reference_segments(scans.ranges[s], scans.angles, valid[s],
                                  params["jump_distance"], params["max_gap_beams"],
                                  params["min_points"], full, scans.range_max)
        mine = got.get(s, [])
        assert [m[0] for m in mine] == [x[0] for x in ref]
        np.testing.assert_allclose([m[1] for m in mine], [x[1] for x in ref])
        np.testing.assert_allclose([m[2] for m in mine], [x[2] for x in ref])
    # points, ranges and the link back to the scans agree
    np.testing.assert_allclose(segs.ranges, scans.ranges[segs.scan_index[segs.segment_id],
                                                         segs.beams])
    np.testing.assert_allclose(segs.points, scans.to_points()[
        segs.scan_index[segs.segment_id], segs.beams])
    assert np.array_equal(segs.first_beam, segs.beams[segs.offsets[:-1]])
    assert np.array_equal(segs.last_beam, segs.beams[segs.offsets[1:] - 1])


def test_small_segments_still_separate_and_gaps_are_bridged():
    r = np.array([[2.0, 2.0, 2.0, 5.0, 2.0, 2.0, 2.0, np.nan, np.nan, 2.0, 2.0, 9.0]])
    scans = LaserScans(r, 0.0, 0.005, range_max=10.0)
    segs = segment_scans(scans, min_points=2, max_gap_beams=2)
    # the single beam at 5 m is dropped but splits the 2 m run; the 2-beam gap is bridged
    assert segs.beams.tolist() == [0, 1, 2, 4, 5, 6, 9, 10]
    assert segs.n_points.tolist() == [3, 5]
    assert segs.next_range[0] == 5.0 and segs.prev_range[1] == 5.0
    assert segs.next_range[1] == 9.0
    assert segs.prev_range[0] == 10.0  # scan edge: range_max
    assert segment_scans(scans, min_points=2, max_gap_beams=1).n_points.tolist() == [3, 3, 2]
    assert segment_scans(scans, min_points=2, max_points=4).n_points.tolist() == [3]


def test_far_ranges_look_across_runs_of_no_returns():
    # a wall at 3 m (0.5-degree beams) broken by 10 no-returns, then a piece of it,
    # 12 more no-returns, and its end at 2.5 m; range_max 8 m
    r = np.r_[np.full(6, 3.0), np.full(10, np.nan), np.full(5, 3.0), np.full(12, np.nan),
              np.full(4, 2.5)][None]
    scans = LaserScans(r, 0.0, np.radians(0.5), range_max=8.0)
    segs = segment_scans(scans)
    assert segs.n_points.tolist() == [6, 5, 4]
    # the near neighbours: none (more than 3 no-returns), so range_max
    np.testing.assert_array_equal(segs.prev_range, [8.0, 8.0, 8.0])
    np.testing.assert_array_equal(segs.next_range, [8.0, 8.0, 8.0])
    # across the gaps (11 and 13 beams away): the wall, then range_max at the scan edges
    np.testing.assert_array_equal(segs.prev_far_range, [8.0, 3.0, 3.0])
    np.testing.assert_array_equal(segs.next_far_range, [3.0, 2.5, 8.0])
    # a reach of 12 beams sees across the first gap only, of 10 across none; a reach
    # below max_gap_beams + 1 is raised to it
    short = segment_scans(scans, far_reach=12)
    np.testing.assert_array_equal(short.prev_far_range, [8.0, 3.0, 8.0])
    np.testing.assert_array_equal(short.next_far_range, [3.0, 8.0, 8.0])
    none = segment_scans(scans, far_reach=10)
    np.testing.assert_array_equal(none.prev_far_range, none.prev_range)
    bridged = np.r_[np.full(6, 3.0), [np.nan, np.nan], np.full(5, 2.0)][None]
    one = segment_scans(LaserScans(bridged, 0.0, np.radians(0.5), range_max=8.0),
                        max_gap_beams=2, far_reach=1)
    np.testing.assert_array_equal(one.next_far_range, [2.0, 8.0])
    # an unknown range_max: the farthest return of the scan, as for the near ones
    inf = segment_scans(LaserScans(r, 0.0, np.radians(0.5)))
    np.testing.assert_array_equal(inf.prev_far_range, [3.0, 3.0, 3.0])
    with pytest.raises(ValueError, match="far_reach"):
        segment_scans(scans, far_reach=0)


@pytest.mark.parametrize("full", [False, True])
def test_far_ranges_are_the_first_valid_beam_within_reach(full):
    # a plain loop over each segment's next far_reach beams, wrapping on a full circle
    rng = np.random.RandomState(5)
    r = _random_scans(rng, 6, 360, full).ranges.copy()
    r[:, 100:150] = np.nan  # runs of no-returns longer than the reach
    r[:, 200:215] = np.nan
    scans = LaserScans(r, -np.pi, (2 * np.pi if full else 3.0) / 360, range_max=10.0)
    assert scans.is_full_circle == full
    valid = scans.valid_mask()
    for reach in (4, 25, 40):
        segs = segment_scans(scans, far_reach=reach)
        for k in range(len(segs)):
            s = segs.scan_index[k]
            for end, step, got in ((segs.first_beam[k], -1, segs.prev_far_range[k]),
                                   (segs.last_beam[k], 1, segs.next_far_range[k])):
                want = 10.0
                for j in range(1, reach + 1):
                    b = end + step * j
                    if full:
                        b %= 360
                    elif not 0 <= b < 360:
                        break
                    if valid[s, b]:
                        want = r[s, b]
                        break
                assert got == want, (k, step, reach)


def test_full_circle_seam_joins_one_segment():
    B = 36
    r = np.full((1, B), 3.0)
    r[0, 10:20] = 1.0  # an object in front; the wall runs across the seam
    scans = LaserScans(r, 0.0, 2 * np.pi / B, range_max=10.0)
    segs = segment_scans(scans, jump_distance=0.6)
    assert len(segs) == 2
    seam = int(np.flatnonzero(segs.first_beam > segs.last_beam)[0])
    beams = segs.beams[segs.offsets[seam]:segs.offsets[seam + 1]].tolist()
    assert beams == list(range(20, 36)) + list(range(0, 10))
    # a closed loop (round room) is one segment
    loop = segment_scans(LaserScans(np.full((1, B), 3.0), 0.0, 2 * np.pi / B),
                         jump_distance=0.6)
    assert loop.n_points.tolist() == [B]


def test_degenerate_scans():
    # all no-returns, one beam, empty results
    none = segment_scans(LaserScans(np.full((3, 10), np.nan), 0.0, 0.1))
    assert len(none) == 0 and none.points.shape == (0, 2)
    one = segment_scans(LaserScans(np.array([[1.0]]), 0.0, 0.1), min_points=1)
    assert one.n_points.tolist() == [1]
    with pytest.raises(ValueError, match="jump_distance"):
        segment_scans(LaserScans(np.ones((1, 3)), 0.0, 0.1), jump_distance=-1)
    with pytest.raises(ValueError, match="min_points"):
        segment_scans(LaserScans(np.ones((1, 3)), 0.0, 0.1), min_points=0)
    with pytest.raises(TypeError, match="LaserScans"):
        segment_scans(np.ones((1, 3)))


def test_previous_scan_ranges_and_streaming():
    scans = make_people_scans(n_scans=12, n_beams=200, n_sequences=2, random_state=3)
    segs = segment_scans(scans)
    vr = np.where(scans.valid_mask(), scans.ranges, np.nan)
    k = segs.scan_index[segs.segment_id]
    first_of_seq = np.r_[True, scans.sequence[1:] != scans.sequence[:-1]]
    expect = np.where(first_of_seq[k], np.nan, vr[np.maximum(k - 1, 0), segs.beams])
    np.testing.assert_allclose(segs.prev_scan_ranges, expect, equal_nan=True)
    # streaming: the second half with the first half as ``previous`` matches
    second = segment_scans(scans[3:], previous=scans[:3])
    whole = segs[segs.scan_index >= 3]
    np.testing.assert_allclose(second.prev_scan_ranges, whole.prev_scan_ranges,
                               equal_nan=True)
    np.testing.assert_allclose(second.dt, whole.dt, equal_nan=True)


# ------------------------------------------------------------------------- collection
@pytest.fixture(scope="module")
def segs():
    return segment_scans(make_people_scans(n_scans=20, n_beams=400, random_state=0))


def _same(a, b):
    for name in Segments._per_segment + Segments._per_point + ("offsets",):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))


def test_indexing_returns_segments(segs):
    n = len(segs)
    idx = np.array([5, 0, n - 1, 5])
    sub = segs[idx]
    assert isinstance(sub, Segments) and len(sub) == 4 and sub.shape == (4,)
    for j, i in enumerate(idx):
        np.testing.assert_array_equal(sub.points_of(j), segs.points_of(i))
        assert sub.scan_index[j] == segs.scan_index[i]
    _same(segs[3], segs[[3]])
    _same(segs[-1], segs[[n - 1]])
    _same(segs[2:7], segs[np.arange(2, 7)])
    mask = np.zeros(n, bool)
    mask[[1, 4]] = True
    _same(segs[mask], segs[[1, 4]])
    _same(segs[np.arange(3), ...], segs[:3])
    assert len(segs[np.array([], dtype=int)]) == 0
    assert sum(1 for _ in segs[:3]) == 3
    with pytest.raises(IndexError):
        segs[n]
    with pytest.raises(IndexError):
        segs[np.array([0.5])]


def test_sklearn_indexing_and_splits(segs):
    idx = np.array([2, 4, 6])
    _same(_safe_indexing(segs, idx), segs[idx])
    y = np.arange(len(segs)) % 2
    a, b, ya, yb = train_test_split(segs, y, test_size=0.25, random_state=0)
    assert isinstance(a, Segments) and isinstance(b, Segments)
    assert len(a) + len(b) == len(segs) and len(a) == len(ya)
    groups = segs.scan_index
    for train, test in GroupKFold(n_splits=4).split(segs, y, groups):
        tr, te = segs[train], segs[test]
        assert not set(tr.scan_index) & set(te.scan_index)


def test_concatenate(segs):
    both = Segments.concatenate([segs[:5], segs[5:]])
    _same(both, segs) if segs.scans is None else None
    np.testing.assert_array_equal(both.points, segs.points)
    scans = segs.scans
    two = Segments.concatenate([segs, segs])
    assert two.scans.n_scans == 2 * scans.n_scans
    np.testing.assert_array_equal(two.scan_index[len(segs):], segs.scan_index + scans.n_scans)


# ---------------------------------------------------------------------------- labels
def test_label_segments_radius_rule():
    r = np.array([[2.0] * 5 + [6.0] * 5 + [3.0] * 5])
    scans = LaserScans(r, -0.02, 0.003, range_max=10.0)
    segs = segment_scans(scans)
    cent = segs.centroids
    ann = [np.array([cent[0] + [0.05, 0.0], cent[2] + [0.0, 0.2]])]
    assert label_segments(segs, ann, radius=0.1).tolist() == [1, 0, 0]
    assert label_segments(segs, ann, radius=0.25).tolist() == [1, 0, 1]
    with_ann = LaserScans(r, -0.02, 0.003, range_max=10.0, annotations=ann)
    assert label_segments(segment_scans(with_ann)).tolist() == [1, 0, 0]
    # per-beam labels: positive when at least half of the beams are labelled
    lab = np.zeros_like(r, dtype=int)
    lab[0, 5:8] = 1
    lab[0, 10:12] = 1
    assert label_segments(segs, beam_labels=lab).tolist() == [0, 1, 0]
    with pytest.raises(ValueError, match="radius"):
        label_segments(segs, ann, radius=0)
    with pytest.raises(ValueError, match="neither"):
        label_segments(segs)


def test_simulated_labels_agree(segs):
    y_pos = label_segments(segs)
    y_beam = label_segments(segs, beam_labels=segs.scans.beam_labels)
    assert y_pos.sum() > 0
    assert np.mean(y_pos == y_beam) > 0.97


@pytest.mark.parametrize("full", [False, True])
def test_compiled_and_numpy_segmentation_agree(full):
    rng = np.random.RandomState(7)
    scans = _random_scans(rng, 30, 120, full)
    for params in (dict(), dict(jump_distance=0.4, max_gap_beams=1, min_points=1),
                   dict(min_points=2, max_points=6)):
        _same(segment_scans(scans, **params), segment_scans_numpy(scans, **params))


def _edge_case_scans():
    """Scans that exercise every branch of the walk: empty, single beams, seams, gaps."""
    B = 36
    wall = np.full((1, B), 3.0)
    wall[0, 10:20] = 1.0
    rng = np.random.RandomState(3)
    sparse = np.where(rng.rand(5, 40) < 0.7, np.nan, rng.uniform(1, 3, (5, 40)))
    return [
        (LaserScans(np.full((3, 10), np.nan), 0.0, 0.1), {}),
        (LaserScans(np.zeros((0, 10)), 0.0, 0.1), {}),
        (LaserScans(np.array([[1.0]]), 0.0, 0.1), dict(min_points=1)),
        (LaserScans(np.array([[1.0, np.nan]]), 0.0, np.pi), dict(min_points=1)),
        (LaserScans(wall, 0.0, 2 * np.pi / B, range_max=10.0), dict(jump_distance=0.6)),
        (LaserScans(np.full((2, B), 3.0), 0.0, 2 * np.pi / B), dict(jump_distance=0.6)),
        (LaserScans(np.array([[2.0, 2.0, 2.0, 5.0, 2.0, 2.0, 2.0, np.nan, np.nan, 2.0,
                               2.0, 9.0]]), 0.0, 0.005, range_max=10.0),
         dict(min_points=2, max_gap_beams=2)),
        (LaserScans(sparse, 0.0, 2 * np.pi / 40), dict(max_gap_beams=10, min_points=1)),
        (LaserScans(sparse, 0.0, 0.01), dict(max_gap_beams=2**62, min_points=1,
                                               jump_distance=5.0)),
        (LaserScans(sparse, 0.0, 0.01), dict(min_points=2**62)),
        # range_max unknown (the default): no-neighbour edges use the farthest return
        (LaserScans(_random_scans(rng, 6, 50, False).ranges, -1.0, np.deg2rad(0.5)), {}),
        (LaserScans(_random_scans(rng, 6, 48, True).ranges, -1.0, 2 * np.pi / 48), {}),
    ]


def test_compiled_and_numpy_segmentation_agree_on_edge_cases():
    for scans, params in _edge_case_scans():
        _same(segment_scans(scans, **params), segment_scans_numpy(scans, **params))
    # streaming with a previous batch
    scans = make_people_scans(n_scans=12, n_beams=200, n_sequences=2, random_state=3)
    _same(segment_scans(scans[3:], previous=scans[:3]),
          segment_scans_numpy(scans[3:], previous=scans[:3]))


def test_numpy_reference_matches_python_walk():
    # the numpy reference itself against the beam-by-beam walk of this file
    for full in (False, True):
        rng = np.random.RandomState(11 + full)
        scans = _random_scans(rng, 12, 90, full)
        segs = segment_scans_numpy(scans, jump_distance=0.3, max_gap_beams=2, min_points=2)
        valid = scans.valid_mask()
        for s in range(scans.n_scans):
            ref = _reference_segments(scans.ranges[s], scans.angles, valid[s], 0.3, 2, 2,
                                      full, scans.range_max)
            mine = [segs.beams[segs.offsets[k]:segs.offsets[k + 1]].tolist()
                    for k in np.flatnonzero(segs.scan_index == s)]
            assert mine == [x[0] for x in ref]


def test_segments_pickle_round_trip(segs):
    import pickle

    back = pickle.loads(pickle.dumps(segs))
    _same(back, segs)
    np.testing.assert_array_equal(back.scans.ranges, segs.scans.ranges)


def test_segments_pickled_without_far_ranges_load_with_the_near_ones(segs):
    import pickle

    from skboostrange.features import segment_context_features

    old = pickle.loads(pickle.dumps(segs))
    del old.prev_far_range, old.next_far_range  # as pickled before they existed
    back = pickle.loads(pickle.dumps(old))
    np.testing.assert_array_equal(back.prev_far_range, segs.prev_range)
    np.testing.assert_array_equal(back.next_far_range, segs.next_range)
    ctx = segment_context_features(back[:5])
    np.testing.assert_array_equal(ctx[:, 9:], ctx[:, 7:9])


def test_full_circle_simulation_compiled_and_numpy_agree():
    scans = make_people_scans(n_scans=8, n_beams=720, fov=2 * np.pi, n_sequences=2,
                              random_state=11)
    assert scans.is_full_circle
    fast = segment_scans(scans)
    assert np.any(fast.first_beam > fast.last_beam)  # some segment crosses the seam
    _same(fast, segment_scans_numpy(scans))


# ------------------------------------------------------------------ hostile parameters
@pytest.mark.parametrize("name", ["min_points", "max_gap_beams", "max_points"])
@pytest.mark.parametrize("value", [2**63, 2**64 + 5, np.uint64(2**63)])
def test_integer_parameters_beyond_int64_raise_value_error(name, value):
    scans = LaserScans(np.ones((1, 5)), 0.0, 0.1)
    with pytest.raises(ValueError, match=name):
        segment_scans(scans, **{name: value})


def test_huge_but_representable_integer_parameters_work():
    r = np.array([[2.0, 2.0, np.nan, np.nan, 2.0, 5.0, 5.0]])
    scans = LaserScans(r, 0.0, 0.01, range_max=10.0)
    big = 2**63 - 1
    # no segment has that many points
    assert len(segment_scans(scans, min_points=big)) == 0
    # every gap is bridged; jump neighbours are found however far
    segs = segment_scans(scans, max_gap_beams=big, min_points=1, max_points=big)
    assert segs.n_points.tolist() == [3, 2]
    assert segs.next_range[0] == 5.0 and segs.prev_range[1] == 2.0
    assert segs.prev_range[0] == 10.0 and segs.next_range[1] == 10.0


def test_label_segments_rejects_wrongly_shaped_beam_labels():
    r = np.array([[2.0] * 5 + [6.0] * 5 + [3.0] * 5] * 2)
    segs = segment_scans(LaserScans(r, -0.02, 0.003, range_max=10.0))
    for bad in (np.zeros((2, 14), int), np.zeros((1, 15), int), np.zeros((3, 15), int),
                np.zeros(30, int), np.zeros((2, 15, 1), int)):
        with pytest.raises(ValueError, match=r"beam_labels must be shape \(2, 15\)"):
            label_segments(segs, beam_labels=bad)
    assert label_segments(segs, beam_labels=np.ones((2, 15), int)).tolist() == [1] * 6
    # segments without their scans: at least the rows and columns they refer to
    bare = Segments(points=segs.points, offsets=segs.offsets, scan_index=segs.scan_index,
                    first_beam=segs.first_beam, last_beam=segs.last_beam,
                    ranges=segs.ranges, beams=segs.beams,
                    prev_scan_ranges=segs.prev_scan_ranges, prev_range=segs.prev_range,
                    next_range=segs.next_range, dt=segs.dt)
    with pytest.raises(ValueError, match="beam_labels.*at least 2 rows.*15 columns"):
        label_segments(bare, beam_labels=np.ones((2, 14), int))
    assert label_segments(bare, beam_labels=np.ones((3, 20), int)).tolist() == [1] * 6


# ------------------------------------------------------------- unknown maximum range
def test_no_neighbour_with_infinite_range_max_uses_the_farthest_return():
    r = np.array([[np.nan, 2.0, 2.0, 2.0, np.nan, np.nan, np.nan, np.nan, np.nan,
                   5.0, 5.0, 5.0, 4.0, 4.0, 4.0],
                  [3.0, 3.0, 3.0, np.nan, np.nan, np.nan, np.nan, np.nan, 1.0, 1.0, 1.0,
                   np.nan, np.nan, np.nan, np.nan]])
    scans = LaserScans(r, 0.0, 0.01)  # range_max defaults to inf
    assert scans.range_max == np.inf
    segs = segment_scans(scans, jump_distance=0.5)
    assert segs.n_points.tolist() == [3, 3, 3, 3, 3]
    # scan 0: farthest return 5 m; scan edge before beam 1, long gap after beam 3
    np.testing.assert_array_equal(segs.prev_range, [5.0, 5.0, 5.0, 3.0, 3.0])
    np.testing.assert_array_equal(segs.next_range, [5.0, 4.0, 5.0, 3.0, 3.0])
    assert np.all(np.isfinite(segs.prev_range)) and np.all(np.isfinite(segs.next_range))
    # a finite range_max keeps the paper's rule
    finite = segment_scans(LaserScans(r, 0.0, 0.01, range_max=8.0), jump_distance=0.5)
    np.testing.assert_array_equal(finite.prev_range, [8.0, 8.0, 5.0, 8.0, 8.0])
    np.testing.assert_array_equal(finite.next_range, [8.0, 4.0, 8.0, 8.0, 8.0])


def test_label_segments_names_hostile_arguments():
    # found by tests/test_fuzz_segments.py: these raised OverflowError, a bare
    # TypeError or a numpy ufunc error, or (min_fraction=nan) silently gave all 0
    segs = segment_scans(LaserScans(np.full((1, 6), 2.0), 0.0, 0.01, range_max=5.0))
    labels = np.ones((1, 6), dtype=int)
    for bad in (np.nan, -0.1, 1.5, "3", None, True):
        with pytest.raises(ValueError, match="min_fraction"):
            label_segments(segs, beam_labels=labels, min_fraction=bad)
    for bad in (0, 3.0, [1e300], [[1.0, 2.0, 3.0]], "ab"):
        with pytest.raises(ValueError, match="positions"):
            label_segments(segs, bad)
    for bad in (np.full((1, 6), "a"), np.full((1, 6), None)):
        with pytest.raises(ValueError, match="beam_labels"):
            label_segments(segs, beam_labels=bad)
    # a radius whose square overflows float64 is infinite, not an OverflowError
    assert label_segments(segs, [np.zeros((1, 2))], radius=1e300).tolist() == [1]
    assert label_segments(segs, [np.zeros((1, 2))], radius=np.inf).tolist() == [1]
    assert label_segments(segs, [np.zeros((0, 2))], radius=1e300).tolist() == [0]
    # the limits of min_fraction are kept
    assert label_segments(segs, beam_labels=0 * labels, min_fraction=0.0).tolist() == [1]
    assert label_segments(segs, beam_labels=labels, min_fraction=1.0).tolist() == [1]


def test_centroids_of_a_subset_without_taking_it():
    from skboostrange.scans._segments import _centroids_of

    segs = segment_scans(make_people_scans(n_scans=6, random_state=4), min_points=1)
    rng = np.random.default_rng(0)
    for idx in (np.arange(len(segs)), rng.permutation(len(segs))[:17],
                np.array([3, 3, 0]), np.zeros(0, dtype=np.int64)):
        got = _centroids_of(segs, idx)
        np.testing.assert_array_equal(got, segs.take(idx).centroids)
        assert got.shape == (len(idx), 2)
        # and they are the mean points
        want = np.array([segs.points_of(i).mean(axis=0) for i in idx]).reshape(-1, 2)
        np.testing.assert_allclose(got, want, rtol=1e-12)


def test_per_segment_arrays_hold_no_room_for_every_beam():
    # the kernel reserves room for every beam; what a Segments keeps per segment must
    # be its own, not a view of that room
    scans = make_people_scans(n_scans=20, n_sequences=1, random_state=0)
    segs = segment_scans(scans)
    n = len(segs)
    assert n < scans.ranges.size // 10
    for name in ("offsets", *Segments._per_segment):
        a = getattr(segs, name)
        held = a if a.base is None else a.base
        assert held.nbytes <= (n + 1) * a.itemsize, name


def test_a_repeated_first_direction_still_wraps_the_segments():
    # 361 beams from -pi to pi with both ends (beam 360 looks where beam 0 does) and
    # a post across that direction, on beams 357..360 and 0..3; a 2 m wall elsewhere
    n = 361
    r = np.full(n, 2.0)
    r[[357, 358, 359, 360, 0, 1, 2, 3]] = 1.0
    inclusive = LaserScans(r[None], angle_min=-np.pi, angle_increment=2 * np.pi / 360)
    assert inclusive.is_full_circle
    segs = segment_scans(inclusive, jump_distance=0.15, min_points=3)
    assert segs.full_circle.all()
    # one segment over the post, across the seam, and one for the wall
    assert len(segs) == 2
    sizes = sorted(int(k) for k in np.diff(segs.offsets))
    assert sizes == [8, n - 8]
    # the same scan as a partial one (half a degree less round) cuts the post in two
    partial = LaserScans(r[None], angle_min=-np.pi, angle_increment=np.deg2rad(0.99))
    assert not partial.is_full_circle
    assert len(segment_scans(partial, jump_distance=0.15, min_points=3)) == 3


def test_infinite_timestamps_give_no_time_step_and_no_warning():
    import warnings

    r = np.full((3, 30), 2.0)
    r[:, 10:14] = 1.0
    stamps = np.array([np.inf, np.inf, 5.0])
    with warnings.catch_warnings():
        warnings.simplefilter("error")   # inf - inf must not warn
        segs = segment_scans(LaserScans(r, 0.0, 0.01, timestamps=stamps))
    dt = segs.dt.reshape(3, -1)[:, 0]   # one value per scan
    assert np.isnan(dt[0]) and np.isnan(dt[1])   # no predecessor; inf - inf
    assert dt[2] == -np.inf   # 5 - inf: a real (if absurd) difference is kept
