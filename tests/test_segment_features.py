"""SegmentFeatures: Fig. 3 of Arras et al. (2007), closed forms, invariances, a plain
per-segment reference, degenerate segments and the sklearn contract."""

import pickle

import numpy as np
import pandas as pd
import pytest
from scipy import linalg
from sklearn.base import clone
from sklearn.model_selection import GridSearchCV, GroupKFold, cross_val_score
from sklearn.pipeline import Pipeline

from skboostrange.datasets import make_people_scans
from skboostrange.features import SEGMENT_FEATURE_NAMES, SegmentFeatures, segment_features
from skboostrange.scans import LaserScans, Segments, segment_scans

from reference.libm import assert_matches_libm_hypot
from reference.segment_features import features_numpy

NAMES = list(SEGMENT_FEATURE_NAMES)


def _segments_from_polylines(polys, prev_range=None, next_range=None, prev_scan=None,
                             dt=None):
    polys = [np.asarray(p, dtype=float) for p in polys]
    n = np.array([len(p) for p in polys])
    pts = np.concatenate(polys)
    m = len(polys)
    return Segments(
        points=pts, offsets=np.r_[0, np.cumsum(n)], scan_index=np.arange(m),
        first_beam=np.zeros(m, int), last_beam=n - 1, ranges=np.hypot(*pts.T),
        beams=np.concatenate([np.arange(k) for k in n]),
        prev_scan_ranges=np.full(len(pts), np.nan) if prev_scan is None else prev_scan,
        prev_range=np.full(m, 10.0) if prev_range is None else prev_range,
        next_range=np.full(m, 10.0) if next_range is None else next_range,
        dt=np.full(m, np.nan) if dt is None else dt)


def _reference(p, prev_range, next_range, prev_scan, dt, cap=100.0):
    """The 14 features of one segment, written plainly (SVD line, lstsq circle)."""
    n = len(p)
    r = np.hypot(p[:, 0], p[:, 1])
    c = p - p.mean(axis=0)
    out = {"n_points": n}
    out["std"] = np.sqrt(np.sum(c ** 2) / (n - 1)) if n > 1 else 0.0
    out["mad_from_median"] = np.mean(np.linalg.norm(p - np.median(p, axis=0), axis=1))
    out["jump_prev"] = r[0] - prev_range
    out["jump_next"] = r[-1] - next_range
    out["width"] = np.linalg.norm(p[-1] - p[0])
    sv = linalg.svd(c, compute_uv=False)
    out["linearity"] = sv[-1] ** 2 if len(sv) == 2 else 0.0
    A = np.column_stack([-2 * p[:, 0], -2 * p[:, 1], np.ones(n)])
    sol = np.linalg.lstsq(A, -(p[:, 0] ** 2 + p[:, 1] ** 2), rcond=None)[0]
    rc = np.sqrt(sol[0] ** 2 + sol[1] ** 2 - sol[2])
    out["radius"] = rc
    out["circularity"] = np.sum((rc - np.linalg.norm(p - sol[:2], axis=1)) ** 2)
    steps = [np.linalg.norm(p[j] - p[j - 1]) for j in range(1, n)]
    out["boundary_length"] = sum(steps)
    out["boundary_regularity"] = np.std(steps, ddof=1) if len(steps) > 1 else 0.0
    curv, turn = [], []
    for j in range(1, n - 1):
        a, b, cc = p[j - 1], p[j], p[j + 1]
        la, lb, lc = (np.linalg.norm(b - a), np.linalg.norm(cc - b),
                      np.linalg.norm(cc - a))
        s = (la + lb + lc) / 2
        area = np.sqrt(max(s * (s - la) * (s - lb) * (s - lc), 0.0))  # Heron
        curv.append(4 * area / (la * lb * lc))
        z1, z2 = complex(*(b - a)), complex(*(cc - b))
        turn.append(-np.angle(z2 / z1))
    out["mean_curvature"] = np.mean(curv) if curv else 0.0
    out["mean_angular_difference"] = np.mean(turn) if turn else 0.0
    ok = np.isfinite(prev_scan)
    if ok.any() and np.isfinite(dt) and dt > 0:
        out["mean_speed"] = np.mean((r[ok] - prev_scan[ok]) / dt)
    else:
        out["mean_speed"] = 0.0
    return np.array([out[k] for k in NAMES], dtype=float)


# ---------------------------------------------------------------------------- Fig. 3
@pytest.fixture(scope="module")
def fig3(shared_data):
    frame = pd.read_csv(shared_data / "people" / "arras2007_fig3_segment.csv", comment="#")
    # the file lists the points by increasing x, i.e. clockwise: reverse to beam order
    return frame[["x", "y"]].to_numpy()[::-1]


def test_fig3_values(fig3):
    X = pd.Series(segment_features(_segments_from_polylines([fig3]))[0], index=NAMES)
    # values recomputed in the spec from the six digitised points, with the paper's
    # printed values as a second, looser check (the digitisation is +-3 mm)
    spec = {"width": 0.570, "mad_from_median": 0.1931, "boundary_length": 0.794,
            "boundary_regularity": 0.0613, "radius": 0.2660, "mean_curvature": 2.592,
            "mean_angular_difference": 0.3815}
    paper = {"width": 0.56931, "mad_from_median": 0.19294, "boundary_length": 0.79191,
             "boundary_regularity": 0.061545, "radius": 0.26603, "mean_curvature": 2.5883,
             "mean_angular_difference": 0.38145}
    for k, v in spec.items():
        assert X[k] == pytest.approx(v, rel=2e-3, abs=6e-4), k
        assert X[k] == pytest.approx(paper[k], rel=0.01), k
    assert X["n_points"] == 6
    assert X["std"] ** 2 == pytest.approx(0.0555, abs=1e-4)
    assert X["std"] ** 2 == pytest.approx(0.055436, rel=0.01)


# ------------------------------------------------------------------- closed forms
@pytest.mark.parametrize("radius, center", [(0.06, (2.0, 0.3)), (0.5, (-3.0, 1.0)),
                                            (2.0, (0.5, -6.0))])
def test_circle_arc_known_answers(radius, center):
    # the near half of a circle seen from the origin, sampled densely, in CCW beam order
    c = np.array(center)
    toward = np.arctan2(-c[1], -c[0])
    phi = toward + np.linspace(-1.2, 1.2, 60)[::-1]
    arc = c + radius * np.column_stack([np.cos(phi), np.sin(phi)])
    order = np.argsort(np.arctan2(arc[:, 1], arc[:, 0]))
    arc = arc[order]
    X = pd.Series(segment_features(_segments_from_polylines([arc]))[0], index=NAMES)
    assert X["radius"] == pytest.approx(radius, rel=1e-9)
    assert X["circularity"] == pytest.approx(0.0, abs=1e-18 + 1e-12 * radius)
    assert X["mean_curvature"] == pytest.approx(1 / radius, rel=1e-6)
    assert X["mean_angular_difference"] > 0  # bulges toward the sensor
    assert X["width"] == pytest.approx(2 * radius * np.sin(1.2), rel=1e-9)
    assert X["boundary_length"] == pytest.approx(
        59 * 2 * radius * np.sin(1.2 / 59), rel=1e-9)
    assert X["boundary_regularity"] == pytest.approx(0.0, abs=1e-12)
    # turning: the arc turns by 2.4 rad over 58 interior points
    assert X["mean_angular_difference"] == pytest.approx(2.4 / 59, rel=1e-9)


def test_line_known_answers():
    t = np.linspace(0, 2.0, 21)
    wall = np.column_stack([3.0 + 0 * t, -1.0 + t])  # x = 3, y increasing: CCW order
    X = pd.Series(segment_features(_segments_from_polylines([wall]))[0], index=NAMES)
    assert X["linearity"] == pytest.approx(0.0, abs=1e-20)
    assert X["width"] == pytest.approx(2.0)
    assert X["boundary_length"] == pytest.approx(2.0)
    assert X["std"] == pytest.approx(np.std(t, ddof=1))
    assert X["mean_curvature"] == pytest.approx(0.0, abs=1e-12)
    assert X["mean_angular_difference"] == pytest.approx(0.0, abs=1e-12)
    assert X["radius"] == 100.0 and X["circularity"] >= 0  # the documented cap
    assert segment_features(_segments_from_polylines([wall]), ["radius"],
                            max_radius=7.0)[0, 0] == 7.0


def test_rotation_invariance():
    scans = make_people_scans(n_scans=6, n_beams=500, random_state=2)
    segs = segment_scans(scans)
    base = segment_features(segs)
    # mad_from_median uses the per-axis (Cartesian) median, as the spec and the Fig. 3
    # values require; that median is only invariant to quarter turns, so it is checked
    # at multiples of 90 degrees, the other features at any angle
    for ang in (0.3, -1.1, 2.5, np.pi / 2, -np.pi, 1.5 * np.pi):
        quarter = np.isclose(np.mod(ang, np.pi / 2), 0) or np.isclose(
            np.mod(ang, np.pi / 2), np.pi / 2)
        rot = np.array([[np.cos(ang), -np.sin(ang)], [np.sin(ang), np.cos(ang)]])
        turned = Segments(points=segs.points @ rot.T, offsets=segs.offsets,
                          **{k: getattr(segs, k) for k in Segments._per_segment},
                          ranges=segs.ranges, beams=segs.beams,
                          prev_scan_ranges=segs.prev_scan_ranges)
        other = segment_features(turned)
        invariant = [k for k in NAMES if k not in ("n_points", "jump_prev", "jump_next",
                                                   "mean_speed")]
        if not quarter:
            invariant.remove("mad_from_median")
        for k in invariant:
            j = NAMES.index(k)
            np.testing.assert_allclose(other[:, j], base[:, j], rtol=1e-6, atol=1e-9,
                                       err_msg=k)
    # rotating the scan itself (shifting angle_min) changes none of them either
    # (a quarter turn, so mad_from_median is included)
    shifted = LaserScans(scans.ranges, scans.angle_min + np.pi / 2, scans.angle_increment,
                         range_max=scans.range_max, timestamps=scans.timestamps,
                         sequence=scans.sequence)
    np.testing.assert_allclose(segment_features(segment_scans(shifted)), base,
                               rtol=1e-6, atol=1e-9)


def test_against_plain_reference_on_random_segments():
    rng = np.random.RandomState(0)
    polys, prev, nxt, prev_scan, dts = [], [], [], [], []
    for _ in range(150):
        n = rng.randint(3, 40)
        kind = rng.randint(3)
        if kind == 0:   # noisy arc
            c = rng.uniform(-5, 5, 2)
            phi = np.sort(rng.uniform(0, 3, n)) + rng.uniform(0, 6)
            p = c + rng.uniform(0.05, 1) * np.column_stack([np.cos(phi), np.sin(phi)])
        elif kind == 1:  # random walk
            p = rng.uniform(-5, 5, 2) + np.cumsum(rng.normal(0, 0.05, (n, 2)), axis=0)
        else:            # noisy line
            p = rng.uniform(-5, 5, 2) + np.outer(np.linspace(0, 1, n), rng.normal(0, 1, 2))
        p = p + rng.normal(0, 0.003, p.shape)
        polys.append(p)
        prev.append(rng.uniform(0, 10))
        nxt.append(rng.uniform(0, 10))
        ps = np.hypot(*p.T) + rng.normal(0, 0.05, n)
        ps[rng.rand(n) < 0.3] = np.nan
        prev_scan.append(ps)
        dts.append(rng.choice([0.1, 0.25, np.nan]))
    segs = _segments_from_polylines(polys, np.array(prev), np.array(nxt),
                                    np.concatenate(prev_scan), np.array(dts))
    X = segment_features(segs)
    for i, p in enumerate(polys):
        ref = _reference(p, prev[i], nxt[i], prev_scan[i], dts[i])
        mine = X[i]
        for j, k in enumerate(NAMES):
            if k in ("radius", "circularity") and ref[NAMES.index("radius")] > 100:
                assert mine[NAMES.index("radius")] == 100.0
                continue
            np.testing.assert_allclose(mine[j], ref[j], rtol=1e-6, atol=1e-9,
                                       err_msg=f"segment {i} feature {k}")


def test_degenerate_segments_are_finite():
    polys = [
        [[1, 0], [1, 0], [1, 0]],                  # duplicate points
        [[1, 0], [2, 0], [3, 0], [4, 0]],          # exactly collinear
        [[1, 0], [1, 0.1], [1.05, 0.2]],            # three points
        [[2, 2], [2, 2], [2.1, 2], [2.1, 2]],       # pairs of duplicates
        [[3, 1]],                                    # one point
        [[3, 1], [3, 1.1]],                          # two points
    ]
    X = segment_features(_segments_from_polylines(polys))
    assert np.all(np.isfinite(X))
    f = pd.DataFrame(X, columns=NAMES)
    assert f.loc[0, "radius"] == 100.0 and f.loc[0, "circularity"] == pytest.approx(0.0)
    assert f.loc[1, "radius"] == 100.0
    assert f.loc[4, ["std", "width", "boundary_length", "mean_curvature"]].tolist() == [0] * 4
    # scans: all no-returns, one beam
    empty = segment_scans(LaserScans(np.full((2, 5), np.nan), 0.0, 0.1))
    assert segment_features(empty).shape == (0, 14)
    one = segment_scans(LaserScans([[2.0]], 0.0, 0.1, range_max=5.0), min_points=1)
    X1 = segment_features(one)
    assert X1.shape == (1, 14) and np.all(np.isfinite(X1))
    assert X1[0, NAMES.index("jump_prev")] == pytest.approx(2.0 - 5.0)
    with pytest.raises(ValueError, match="non-finite"):
        segment_features(_segments_from_polylines([[[1, 0], [np.inf, 0], [2, 0]]]))


def test_motion_feature():
    p = np.column_stack([np.full(5, 2.0), np.linspace(-0.1, 0.1, 5)])
    r = np.hypot(*p.T)
    prev = r + 0.05
    prev[1] = np.nan
    segs = _segments_from_polylines([p, p, p], prev_scan=np.concatenate([prev, prev, prev]),
                                    dt=np.array([0.1, np.nan, 0.5]))
    speed = segment_features(segs, ["mean_speed"])[:, 0]
    np.testing.assert_allclose(speed, [-0.5, 0.0, -0.1])
    # a time step that is not a positive number reads no speed: repeated, backwards
    # and infinite timestamps
    for dt in (0.0, -0.1, np.inf, -np.inf):
        segs = _segments_from_polylines([p], prev_scan=prev, dt=np.array([dt]))
        assert segment_features(segs, ["mean_speed"])[0, 0] == 0.0, dt


# ------------------------------------------------------------------ sklearn contract
@pytest.fixture(scope="module")
def data():
    scans = make_people_scans(n_scans=60, n_beams=400, random_state=0)
    from skboostrange.scans import label_segments
    segs = segment_scans(scans)
    return segs, label_segments(segs), scans.sequence[segs.scan_index]


def test_transformer_basics(data):
    segs, y, _ = data
    sf = SegmentFeatures()
    assert sf.__sklearn_tags__().input_tags.two_d_array is False
    X = sf.fit_transform(segs)
    np.testing.assert_array_equal(X, segment_features(segs))
    assert sf.get_feature_names_out().tolist() == NAMES
    sub = SegmentFeatures(features=[6, "radius", "n_points"]).fit(segs)
    assert sub.get_feature_names_out().tolist() == ["width", "radius", "n_points"]
    np.testing.assert_array_equal(sub.transform(segs), X[:, [5, 8, 0]])
    frame = SegmentFeatures(features=["width"]).set_output(transform="pandas") \
        .fit_transform(segs)
    assert isinstance(frame, pd.DataFrame) and list(frame.columns) == ["width"]
    c = clone(sub)
    assert c.get_params()["features"] == [6, "radius", "n_points"]
    c.set_params(max_radius=5.0)
    assert c.max_radius == 5.0
    back = pickle.loads(pickle.dumps(sub))
    np.testing.assert_array_equal(back.transform(segs), sub.transform(segs))
    for key in (7, np.arange(5), np.arange(len(segs)) % 3 == 0):
        np.testing.assert_array_equal(sf.transform(segs[key]), X[key].reshape(-1, 14))


@pytest.mark.parametrize("features, match", [
    (["nope"], "unknown name"), ([0], "1 to 14"), ([], "no feature"),
    (["width", 6], "twice")])
def test_bad_feature_selection(data, features, match):
    with pytest.raises(ValueError, match=match):
        SegmentFeatures(features=features).fit(data[0])


def test_not_segments_is_an_error():
    with pytest.raises(TypeError, match="Segments"):
        SegmentFeatures().fit(np.zeros((3, 14)))
    with pytest.raises(ValueError, match="max_radius"):
        SegmentFeatures(max_radius=-1).fit(None)


def test_pipeline_cross_validation_and_grid_search(data):
    from skboostrange.ensemble import StumpAdaBoost

    segs, y, groups = data
    pipe = Pipeline([("features", SegmentFeatures()),
                     ("boost", StumpAdaBoost(n_estimators=20, n_jobs=1, random_state=0))])
    scores = cross_val_score(pipe, segs, y, groups=groups, cv=GroupKFold(n_splits=3))
    assert scores.shape == (3,) and np.all(scores > 0.8)
    grid = GridSearchCV(pipe, {"features__features": [None, ["width", "n_points"]]},
                        cv=GroupKFold(n_splits=2))
    grid.fit(segs, y, groups=groups)
    assert grid.best_params_["features__features"] in (None, ["width", "n_points"])
    assert grid.predict(segs[:10]).shape == (10,)


def test_compiled_kernel_matches_numpy():
    from skboostrange.features._segment import _features_compiled

    segs = segment_scans(make_people_scans(n_scans=30, n_beams=500, random_state=5),
                         min_points=1)
    degenerate = _segments_from_polylines([[[1, 0], [1, 0], [1, 0]], [[1, 0], [2, 0]],
                                           [[3, 1]], [[1, 0], [2, 0], [3, 0], [4, 0]]])
    for s in (segs, degenerate):
        np.testing.assert_allclose(_features_compiled(s, 100.0),
                                   features_numpy(s, NAMES, 100.0), rtol=1e-7, atol=1e-9)


def test_default_infinite_range_max_gives_finite_jumps(tmp_path):
    from skboostrange.scans import read_scan_csv, write_scan_csv

    people = make_people_scans(n_scans=6, n_beams=300, random_state=2)
    # the same ranges with the sensor's maximum range unknown (LaserScans' default)
    scans = LaserScans(people.ranges, people.angle_min, people.angle_increment,
                       timestamps=people.timestamps)
    assert scans.range_max == np.inf
    segs = segment_scans(scans)
    X = SegmentFeatures().fit_transform(segs)
    assert np.all(np.isfinite(X))
    jp = X[:, NAMES.index("jump_prev")]
    jn = X[:, NAMES.index("jump_next")]
    r = np.where(scans.valid_mask(), scans.ranges, -np.inf)
    far = r.max(axis=1)[segs.scan_index]
    first = segs.ranges[segs.offsets[:-1]]
    last = segs.ranges[segs.offsets[1:] - 1]
    # no neighbour: the jump to the farthest return of the scan (never positive)
    edge_prev = segs.prev_range == far
    assert edge_prev.any()
    np.testing.assert_array_equal(jp[edge_prev], first[edge_prev] - far[edge_prev])
    np.testing.assert_array_equal(jn, last - segs.next_range)
    assert np.all(jp[edge_prev] <= 0)
    # read_scan_csv's default (range_max=inf) goes through as well
    path = tmp_path / "scans.csv"
    write_scan_csv(scans, path)
    back = read_scan_csv(path)
    assert back.range_max == np.inf
    assert np.all(np.isfinite(SegmentFeatures().fit_transform(segment_scans(back))))


def test_non_finite_jump_error_names_range_max():
    segs = segment_scans(LaserScans(np.array([[2.0, 2.0, 2.0]]), 0.0, 0.01, range_max=5.0))
    broken = Segments(points=segs.points, offsets=segs.offsets, scan_index=segs.scan_index,
                      first_beam=segs.first_beam, last_beam=segs.last_beam,
                      ranges=segs.ranges, beams=segs.beams,
                      prev_scan_ranges=segs.prev_scan_ranges,
                      prev_range=np.full(1, np.inf), next_range=segs.next_range, dt=segs.dt)
    with pytest.raises(ValueError, match="jump_prev.*range_max"):
        SegmentFeatures().fit_transform(broken)


def test_kernel_matches_numpy_with_unknown_range_max():
    from skboostrange.features._segment import _features_compiled

    people = make_people_scans(n_scans=10, n_beams=240, random_state=8)
    segs = segment_scans(LaserScans(people.ranges, people.angle_min,
                                    people.angle_increment), min_points=1)
    np.testing.assert_allclose(_features_compiled(segs, 100.0),
                               features_numpy(segs, NAMES, 100.0), rtol=1e-7, atol=1e-9)


@pytest.mark.parametrize("value", [2**63, [1, 2**63], [-2**63]])
def test_huge_feature_numbers_raise_value_error(value):
    segs = segment_scans(LaserScans(np.array([[2.0, 2.0, 2.0]]), 0.0, 0.01, range_max=5.0))
    with pytest.raises(ValueError, match="features"):
        SegmentFeatures(features=value).fit_transform(segs)
    with pytest.raises(ValueError, match="features"):
        segment_features(segs, value)



@pytest.mark.parametrize("scale", [1e-200, 1e-160, 1e160, 1e200])
def test_lengths_scale_without_underflow_or_overflow(scale):
    # found by tests/test_fuzz_segments.py: distances were sqrt(dx^2 + dy^2), which is
    # 0 for steps below 1e-154 and inf above 1e154 (then a ValueError)
    phi = np.linspace(0.2, 1.4, 9)
    arc = np.column_stack([np.cos(phi), np.sin(phi)]) + [0.3, 0.1]
    names = ["width", "boundary_length"]
    ref = segment_features(_segments_from_polylines([arc]), names)[0]
    got = segment_features(_segments_from_polylines([arc * scale]), names)[0]
    np.testing.assert_allclose(got, ref * scale, rtol=1e-12)


def test_tiny_ranges_between_ordinary_ones_match_the_reference():
    # the scan the fuzz tests found: steps of 1e-300 m made the kernel's triangle
    # sides 0 (curvature 0) where the reference's were not
    r = np.array([[6.369616873214543e-03, 1e-300, 4.0973523936194692e-04, 1e-300,
                   8.132702392002724e-03, 1e-300, 6.0663577576717991e-03,
                   7.2949656098399845e-03, 1e-300, 1e-300]])
    segs = segment_scans(LaserScans(r, 0.0, 2 * np.pi / 10), jump_distance=1.0,
                         max_gap_beams=0, min_points=1)
    np.testing.assert_allclose(segment_features(segs), features_numpy(segs, NAMES, 100.0),
                               rtol=1e-7, atol=1e-9)


def _stored_clockwise(scans):
    """The same scans with their beams stored in the opposite order (a lidar or
    driver that counts clockwise)."""
    last = scans.angle_min + scans.angle_increment * (scans.ranges.shape[1] - 1)
    return LaserScans(scans.ranges[:, ::-1].copy(), last, -scans.angle_increment,
                      range_min=scans.range_min, range_max=scans.range_max,
                      timestamps=scans.timestamps, sequence=scans.sequence)


def _matching_segments(segs, back, n_beams):
    """For each segment of ``segs``, the index of the same beams in ``back``."""
    key = {(s, f, last): i for i, (s, f, last) in
           enumerate(zip(back.scan_index, back.first_beam, back.last_beam))}
    return np.array([key[(s, n_beams - 1 - last, n_beams - 1 - f)] for s, f, last in
                     zip(segs.scan_index, segs.first_beam, segs.last_beam)])


@pytest.mark.parametrize("sensor", [None, "lidar360_05deg"])
def test_counter_clockwise_order_makes_a_clockwise_scan_give_the_same_features(sensor):
    scans = make_people_scans(n_scans=8, n_sequences=2, sensor=sensor, random_state=3)
    back = _stored_clockwise(scans)
    segs, segs_back = segment_scans(scans), segment_scans(back)
    assert len(segs) == len(segs_back) > 20
    match = _matching_segments(segs, segs_back, scans.ranges.shape[1])
    jp, jn, mad = (NAMES.index(k) for k in ("jump_prev", "jump_next",
                                             "mean_angular_difference"))
    ccw = SegmentFeatures(beam_order="counter-clockwise", context=True)
    same = ccw.fit_transform(segs)
    np.testing.assert_allclose(ccw.transform(segs_back)[match], same, rtol=1e-9,
                               atol=1e-12)
    # on counter-clockwise scans both orders agree
    np.testing.assert_array_equal(SegmentFeatures(context=True).fit_transform(segs), same)
    # index order (the paper's definitions) walks the other way: the jumps trade places
    # and the turning angles change sign, the rest is unchanged
    idx = segment_features(segs_back)[match]
    base = segment_features(segs)
    assert np.any(idx[:, jp] != idx[:, jn]) and np.any(base[:, mad] != 0)
    np.testing.assert_allclose(idx[:, [jp, jn]], base[:, [jn, jp]], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(idx[:, mad], -base[:, mad], rtol=1e-9, atol=1e-12)
    rest = [j for j in range(14) if j not in (jp, jn, mad)]
    np.testing.assert_allclose(idx[:, rest], base[:, rest], rtol=1e-9, atol=1e-12)


def test_counter_clockwise_order_without_the_scans_reads_the_points():
    # two lidars of different geometry, one counting clockwise: the joined Segments
    # have no scans, so each segment's direction comes from its points
    a = segment_scans(make_people_scans(n_scans=4, sensor="lidar360_05deg",
                                        random_state=4))
    b = segment_scans(_stored_clockwise(make_people_scans(n_scans=4, sensor="hokuyo_utm30",
                                                          random_state=5)))
    joined = Segments.concatenate([a, b])
    assert joined.scans is None
    np.testing.assert_array_equal(
        segment_features(joined, beam_order="counter-clockwise"),
        np.vstack([segment_features(a, beam_order="counter-clockwise"),
                   segment_features(b, beam_order="counter-clockwise")]))
    assert not np.array_equal(segment_features(b, beam_order="counter-clockwise"),
                              segment_features(b))


def test_bad_beam_order():
    segs = segment_scans(make_people_scans(n_scans=4, random_state=0))
    with pytest.raises(ValueError, match="beam_order"):
        segment_features(segs, beam_order="clockwise")
    with pytest.raises(ValueError, match="beam_order"):
        SegmentFeatures(beam_order="ccw").fit(segs)


def test_exact_fits_read_zero_not_rounding_noise():
    segs = segment_scans(make_people_scans(n_scans=6, n_sequences=2, random_state=6))
    X = segment_features(segs, ["n_points", "linearity", "circularity"])
    three = X[:, 0] == 3
    assert three.sum() > 5
    # three points always lie on a circle: the residual is 0, not 1e-32 of rounding
    assert np.all(X[three, 2] == 0.0)
    # fits that are not exact keep their value: the reference gives the same
    ref = features_numpy(segs, ["linearity", "circularity"], 100.0)
    real = ref >= 1e-20
    assert real[~three].mean() > 0.5
    np.testing.assert_allclose(X[:, 1:][real], ref[real], rtol=1e-6)
    assert np.all(X[:, 1:][~real] == 0.0)


def _hypot_arguments():
    """Differences of every scale the kernel meets and the edges of its fast path: equal
    arguments, one negligible against the other, zeros, the limits of the range whose
    squares neither overflow nor underflow, subnormals, inf and NaN."""
    rng = np.random.default_rng(11)
    n = 400_000
    x = rng.uniform(-1, 1, n) * 10.0 ** rng.uniform(-6, 3, n)
    y = rng.uniform(-1, 1, n) * 10.0 ** rng.uniform(-6, 3, n)
    y[::7] = x[::7] * (1 + rng.uniform(-1e-3, 1e-3, len(x[::7])))  # near-equal sides
    y[1::11] = x[1::11] * rng.uniform(0, 1e-15, len(x[1::11]))     # y negligible
    edges = np.array([0.0, -0.0, 2.0 ** -511, 2.0 ** -512, 2.0 ** 511, 2.0 ** 512,
                      5e-324, 1e-310, 1e300, -1e300, np.inf, -np.inf, np.nan, 1.0, 3.0])
    ex, ey = np.meshgrid(edges, edges)
    return np.concatenate([x, ex.ravel()]), np.concatenate([y, ey.ravel()])


def test_inline_hypot_one_and_two_at_a_time_agree_bit_for_bit():
    from skboostrange.features._segment_kernels import _hypot

    x, y = _hypot_arguments()
    one, many = _hypot(x, y)
    np.testing.assert_array_equal(one.view(np.int64), many.view(np.int64))
    # the edges in every position of a pair (an odd count puts them in both lanes)
    one, many = _hypot(x[1:], y[1:])
    np.testing.assert_array_equal(one.view(np.int64), many.view(np.int64))


def test_inline_hypot_matches_libm():
    # the kernels' hypot repeats glibc's (2.35 and later) operations: on such a system
    # the features are the same to the bit as with libm's hypot (which np.hypot
    # calls); elsewhere libm rounds its own way, within an ulp
    from skboostrange.features._segment_kernels import _hypot

    x, y = _hypot_arguments()
    ref = np.hypot(x, y)
    for got in _hypot(x, y):
        assert_matches_libm_hypot(got, ref)
