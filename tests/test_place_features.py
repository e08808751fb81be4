import numpy as np
import pandas as pd
import pytest
from sklearn.utils._param_validation import InvalidParameterError

from skboostrange.features import PlaceScanFeatures
from skboostrange.features._polygon import polygon_moments
from skboostrange.datasets import make_floor_plan

N = 360
ANGLES = -np.pi + 2 * np.pi * np.arange(N) / N


def features(X, **params):
    t = PlaceScanFeatures(**params).set_output(transform="pandas")
    return t.fit_transform(np.atleast_2d(X))


def rectangle_scan(a, b, angles=ANGLES, cx=0.0, cy=0.0):
    """Ranges from (cx, cy) inside the axis-aligned a x b room centred at the origin."""
    c, s = np.cos(angles), np.sin(angles)
    with np.errstate(divide="ignore"):
        tx = np.where(c > 0, (a / 2 - cx) / c, np.where(c < 0, (-a / 2 - cx) / c, np.inf))
        ty = np.where(s > 0, (b / 2 - cy) / s, np.where(s < 0, (-b / 2 - cy) / s, np.inf))
    return np.minimum(tx, ty)


@pytest.fixture(scope="module")
def room_scans():
    plan = make_floor_plan(n_rooms=4, clutter=1.0, random_state=3)
    rng = np.random.RandomState(0)
    poses = plan.sample_poses("random", n_poses=40, random_state=0)
    poses[:, 2] = rng.uniform(-np.pi, np.pi, len(poses))
    scans = plan.simulate_scans(poses, max_range=8.0)
    # add measurement noise so that ties are as rare as in real data
    return scans + rng.normal(0, 0.01, scans.shape)


def test_names_and_count():
    f = features(np.full(N, 3.0))
    assert f.shape == (1, 302)
    names = list(f.columns)
    for name in ["B1_mean_diff", "B3_mean_diff_max4m", "B6_gaps_0.5m", "P6_fourier_k2",
                 "P6_fourier_k-100", "P6_fourier_k101", "P10_hu3", "P13_form_factor"]:
        assert name in names
    assert len(set(names)) == 302
    assert sum(n.startswith("B") for n in names) == 84


def test_circular_room_closed_forms():
    r = 4.0
    f = features(np.full(N, r)).iloc[0]
    assert f["B1_mean_diff"] == 0 and f["B2_std_diff"] == 0
    assert f[[c for c in f.index if c.startswith("B6")]].sum() == 0
    assert f["B4_mean_range"] == pytest.approx(r) and f["B5_std_range"] == pytest.approx(0)
    # regular 360-gon inscribed in the circle
    area = N * r**2 * np.sin(2 * np.pi / N) / 2
    perim = 2 * N * r * np.sin(np.pi / N)
    assert f["P1_area"] == pytest.approx(area, rel=1e-12)
    assert f["P2_perimeter"] == pytest.approx(perim, rel=1e-12)
    assert f["P3_area_perimeter_ratio"] == pytest.approx(area / perim, rel=1e-12)
    assert f["P4_mean_centroid_distance"] == pytest.approx(r, rel=1e-9)
    assert f["P5_std_centroid_distance"] == pytest.approx(0, abs=1e-9)
    assert f["P11_compactness"] == pytest.approx(1, abs=1e-3)
    assert f["P13_form_factor"] == pytest.approx(1, abs=1e-3)
    assert f["P12_eccentricity"] == pytest.approx(0, abs=1e-9)
    assert f["P10_hu1"] == pytest.approx(1 / (2 * np.pi), rel=1e-3)
    fourier = f[[c for c in f.index if c.startswith("P6")]]
    assert np.abs(fourier).max() < 1e-12
    assert f["P7_major_axis"] == pytest.approx(r) and f["P8_minor_axis"] == pytest.approx(r)
    assert f["P9_axis_ratio"] == pytest.approx(1)
    # no local minimum on a constant scan
    assert f["B8_minima_distance"] == 0 and f["B9_minima_angle"] == 0


def test_square_room_from_centre():
    f = features(rectangle_scan(4.0, 4.0)).iloc[0]
    # the corners are beams (360 is a multiple of 8): the polygon is the square itself
    assert f["P1_area"] == pytest.approx(16.0, rel=1e-12)
    assert f["P2_perimeter"] == pytest.approx(16.0, rel=1e-12)
    assert f["P12_eccentricity"] == pytest.approx(0, abs=1e-12)
    # square: mu00 = 16, mu20 = mu02 = a^4 / 12
    assert f["P11_compactness"] == pytest.approx(16**2 / (2 * np.pi * 2 * 4**4 / 12))
    assert f["P10_hu1"] == pytest.approx(1 / 6, rel=1e-12)
    assert f["B7_beams_on_lines"] == N
    # four minima of 2 m, 90 degrees apart
    assert f["B8_minima_distance"] == pytest.approx(2 * np.sqrt(2))
    assert f["B9_minima_angle"] == pytest.approx(np.pi / 2)


@pytest.mark.parametrize("a, b, off", [(4.0, 6.0, (0, 0)), (3.0, 10.0, (0.5, -2.0))])
def test_rectangle_area_perimeter(a, b, off):
    angles = -np.pi + 2 * np.pi * np.arange(3600) / 3600
    f = features(rectangle_scan(a, b, angles, *off)).iloc[0]
    assert f["P1_area"] == pytest.approx(a * b, rel=1e-3)
    assert f["P2_perimeter"] == pytest.approx(2 * (a + b), rel=1e-3)
    # the area centroid of the room is its centre, seen from the robot at -off
    mom = polygon_moments(*_xy(rectangle_scan(a, b, angles, *off), angles))
    assert mom["cx"][0] == pytest.approx(-off[0], abs=1e-3)
    assert mom["cy"][0] == pytest.approx(-off[1], abs=1e-3)
    assert mom["mu20"][0] == pytest.approx(b * a**3 / 12, rel=1e-3)
    assert mom["mu02"][0] == pytest.approx(a * b**3 / 12, rel=1e-3)
    assert mom["mu11"][0] == pytest.approx(0, abs=1e-3 * a * b * a * b)


def _xy(d, angles):
    d = np.atleast_2d(d)
    return d * np.cos(angles), d * np.sin(angles)


def test_b_features_against_plain_reference(room_scans):
    X = room_scans[:10]
    f = features(X, max_range=8.0).to_numpy()
    t = PlaceScanFeatures(max_range=8.0).fit(X)
    names = list(t.get_feature_names_out())
    for row, d in enumerate(X):
        d = [v if 0 < v <= 8.0 else 8.0 for v in d]  # no-returns read max_range
        diff = [abs(d[i] - d[(i + 1) % N]) for i in range(N)]
        assert f[row, names.index("B1_mean_diff")] == pytest.approx(np.mean(diff))
        assert f[row, names.index("B2_std_diff")] == pytest.approx(np.std(diff))
        for c in t.max_range_values_:
            dc = [min(v, c) for v in d]
            dd = [abs(dc[i] - dc[(i + 1) % N]) for i in range(N)]
            assert f[row, names.index(f"B3_mean_diff_max{c:g}m")] == pytest.approx(
                np.mean(dd), abs=1e-12)
            assert f[row, names.index(f"B3_std_diff_max{c:g}m")] == pytest.approx(
                np.std(dd), abs=1e-12)
        for thr in t.gap_thresholds_:
            assert f[row, names.index(f"B6_gaps_{thr:g}m")] == sum(g > thr for g in diff)
        # B.8/B.9: plain search over minima
        minima = [i for i in range(N) if d[i] <= d[i - 1] and d[i] < d[(i + 1) % N]]
        lo = sorted(minima, key=lambda i: d[i])[:2]
        i, j = lo
        gap = min(abs(i - j), N - abs(i - j)) * 2 * np.pi / N
        dist = np.hypot(d[i] * np.cos(ANGLES[i]) - d[j] * np.cos(ANGLES[j]),
                        d[i] * np.sin(ANGLES[i]) - d[j] * np.sin(ANGLES[j]))
        assert f[row, names.index("B9_minima_angle")] == pytest.approx(gap)
        assert f[row, names.index("B8_minima_distance")] == pytest.approx(dist)


def test_gap_thresholds_any_order():
    d = np.tile([1.0, 1.25, 2.0, 1.0], 90)
    f = features(d, gap_thresholds=[0.5, 0.1, 0.3]).iloc[0]
    # differences: 0.25, 0.75, 1.0, 0 per period of four beams
    assert f["B6_gaps_0.5m"] == 180
    assert f["B6_gaps_0.1m"] == 270
    assert f["B6_gaps_0.3m"] == 180


@pytest.mark.parametrize("shift", [1, 7, 180, 359])
def test_invariant_to_cyclic_shift(room_scans, shift):
    a = features(room_scans, max_range=8.0)
    b = features(np.roll(room_scans, shift, axis=1), max_range=8.0)
    pd.testing.assert_frame_equal(a, b, rtol=1e-9, atol=1e-9)


def test_fourier_invariant_to_scale_and_rotation(room_scans):
    X = room_scans[:10]
    base = features(X, max_range=100.0)
    scaled = features(2.5 * X, max_range=100.0)
    rotated = features(X, max_range=100.0, angle_min=0.3)
    cols = [c for c in base.columns if c.startswith("P6")] + ["P9_axis_ratio"]
    np.testing.assert_allclose(scaled[cols], base[cols], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(rotated[cols], base[cols], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(scaled["P7_major_axis"], 2.5 * base["P7_major_axis"])
    # every similarity-invariant feature is rotation and scale invariant
    inv = cols + [c for c in base.columns if c.startswith("P10")] + [
        "P11_compactness", "P12_eccentricity", "P13_form_factor"]
    np.testing.assert_allclose(scaled[inv], base[inv], rtol=1e-7, atol=1e-12)
    np.testing.assert_allclose(rotated[inv], base[inv], rtol=1e-7, atol=1e-12)


def test_hu_invariants_against_raster():
    rng = np.random.RandomState(1)
    m = 12
    angles = -np.pi + 2 * np.pi * np.arange(m) / m
    d = rng.uniform(1.0, 3.0, m)
    x, y = _xy(d, angles)
    mom = polygon_moments(x, y)
    # raster of the polygon: cell-centre sums approximate the region integrals
    from matplotlib.path import Path

    h = 0.004
    g = np.arange(-3.0, 3.0, h) + h / 2
    gx, gy = np.meshgrid(g, g)
    inside = Path(np.column_stack([x[0], y[0]])).contains_points(
        np.column_stack([gx.ravel(), gy.ravel()])).reshape(gx.shape)
    px, py = gx[inside], gy[inside]
    area = inside.sum() * h * h
    cx, cy = px.mean(), py.mean()
    assert mom["area"][0] == pytest.approx(area, rel=2e-3)
    assert mom["cx"][0] == pytest.approx(cx, abs=2e-3)
    assert mom["cy"][0] == pytest.approx(cy, abs=2e-3)
    u, v = px - cx, py - cy
    scale = area * 9
    for (p, q) in [(2, 0), (0, 2), (1, 1), (3, 0), (0, 3), (2, 1), (1, 2)]:
        raster = (u**p * v**q).sum() * h * h
        ours = mom[f"mu{p}{q}"][0]
        assert ours == pytest.approx(raster, abs=5e-3 * scale * 3 ** (p + q - 2))
    # the first two Hu invariants from the raster's normalised moments
    hu = features(d, line_min_points=3).filter(like="P10_hu").to_numpy().ravel()
    eta = {pq: (u**pq[0] * v**pq[1]).sum() * h * h / area ** (1 + sum(pq) / 2)
           for pq in [(2, 0), (0, 2), (1, 1)]}
    assert hu[0] == pytest.approx(eta[2, 0] + eta[0, 2], rel=2e-3)
    assert hu[1] == pytest.approx((eta[2, 0] - eta[0, 2]) ** 2 + 4 * eta[1, 1] ** 2,
                                  rel=2e-2, abs=1e-6)
    # all seven from OpenCV's contour moments (an independent implementation)
    cv2 = pytest.importorskip("cv2")
    contour = np.column_stack([x[0], y[0]]).astype(np.float32) * 1000
    hu_cv = cv2.HuMoments(cv2.moments(contour)).ravel()
    np.testing.assert_allclose(hu, hu_cv, rtol=1e-4, atol=1e-9 * np.abs(hu_cv).max())


def test_no_returns_become_max_range():
    base = np.full(N, 2.0)
    base[:40] = 10.0
    bad = base.copy()
    bad[:10] = np.nan
    bad[10:20] = np.inf
    bad[20:25] = -1.0
    bad[25:30] = 0.0
    bad[30:40] = 11.0  # beyond max_range
    a = features(base, max_range=10.0)
    b = features(bad, max_range=10.0)
    pd.testing.assert_frame_equal(a, b)


@pytest.mark.parametrize("scan", [
    np.full(N, 1.7),                       # all equal
    np.full(N, np.nan),                    # all no-return
    np.r_[np.full(N - 1, 1.0), 1e8],       # one beam far longer
    np.r_[np.full(N - 1, 1e-200), 1.0],    # nearly a point
])
def test_degenerate_scans_are_finite(scan):
    f = features(scan, max_range=1e9)
    assert np.isfinite(f.to_numpy()).all()


@pytest.mark.parametrize("m", [1, 2, 3, 5, 11])
def test_few_beams(m):
    rng = np.random.RandomState(m)
    X = rng.uniform(0.5, 5, (4, m))
    f = features(X)
    assert f.shape == (4, 302)
    assert np.isfinite(f.to_numpy()).all()
    if m < 3:
        assert (f["P1_area"] == 0).all()
    # frequencies a scan of m beams cannot represent have descriptor 0
    assert (f["P6_fourier_k101"] == 0).all()
    assert (f[f"P6_fourier_k{m // 2 + 1}"] == 0).all() if m // 2 + 1 >= 2 else True


def test_lines_closed_forms():
    # a large circle: each 10-point chord has a sagitta above 5 cm, so no lines
    assert features(np.full(N, 29.0))["B7_beams_on_lines"].iloc[0] == 0
    # a huge tolerance makes the whole scan one line
    loose = features(np.full(N, 29.0), line_tolerance=100.0)
    assert loose["B7_beams_on_lines"].iloc[0] == N
    # a rectangle with noise well above the tolerance: no lines at all
    rng = np.random.RandomState(0)
    noisy = rectangle_scan(4.0, 6.0) + rng.normal(0, 0.5, N)
    assert features(noisy)["B7_beams_on_lines"].iloc[0] < 50
    # room corner: two walls = every beam; one wall replaced by a circle arc
    half = rectangle_scan(4.0, 4.0)
    half[:N // 2] = 29.0
    n_lines = features(half)["B7_beams_on_lines"].iloc[0]
    assert N // 2 - 5 <= n_lines <= N // 2 + 5


def test_parameters_and_errors():
    with pytest.raises(InvalidParameterError, match="line_min_points"):
        PlaceScanFeatures(line_min_points=1).fit(np.ones((2, 8)))
    with pytest.raises(InvalidParameterError, match="max_range"):
        PlaceScanFeatures(max_range=0).fit(np.ones((2, 8)))
    with pytest.raises(ValueError, match="gap_thresholds"):
        PlaceScanFeatures(gap_thresholds=[0.1, -1]).fit(np.ones((2, 8)))
    t = PlaceScanFeatures(max_range_values=[2, 4], gap_thresholds=[1.0], n_fourier=4).fit(
        np.ones((2, 8)))
    assert t.n_features_out_ == 2 + 4 + 2 + 1 + 3 + 5 + 4 + 3 + 7 + 3
    assert list(t.get_feature_names_out()[12:16]) == [
        "P1_area", "P2_perimeter", "P3_area_perimeter_ratio", "P4_mean_centroid_distance"]
    assert [n for n in t.get_feature_names_out() if n.startswith("P6")] == [
        "P6_fourier_k2", "P6_fourier_k3", "P6_fourier_k-1", "P6_fourier_k-2"]
    with pytest.raises(ValueError, match="8 features"):
        t.transform(np.ones((2, 9)))


def test_chunked_batches_equal_single_rows(room_scans):
    X = np.tile(room_scans, (30, 1))[:1100]  # more than one internal chunk
    t = PlaceScanFeatures(max_range=8.0).fit(X)
    full = t.transform(X)
    np.testing.assert_allclose(full[1050:1060], t.transform(X[1050:1060]), rtol=1e-12)


def test_compiled_moments_match_numpy(room_scans):
    from reference.polygon import polygon_moments_numpy

    rng = np.random.RandomState(4)
    cases = [room_scans, rng.uniform(0.1, 5, (20, 7)), np.full((2, 2), 3.0),
             np.full((2, 1), 3.0)]
    for d in cases:
        ang = -np.pi + 2 * np.pi * np.arange(d.shape[1]) / d.shape[1]
        x, y = d * np.cos(ang), d * np.sin(ang)
        ref, fast = polygon_moments_numpy(x, y), polygon_moments(x, y)
        for key in ref:
            np.testing.assert_allclose(fast[key], ref[key], rtol=1e-9, atol=1e-12,
                                       err_msg=key)
    # a clockwise polygon: same area and moments as its counter-clockwise twin
    x, y = _xy(rng.uniform(1, 2, 9), -np.pi + 2 * np.pi * np.arange(9) / 9)
    ccw, cw = polygon_moments(x, y), polygon_moments(x[:, ::-1], y[:, ::-1])
    for key in ("area", "mu20", "mu02", "mu11", "mu30", "mu21"):
        np.testing.assert_allclose(cw[key], ccw[key], rtol=1e-12)


def test_in_a_pipeline_with_cross_validation():
    from sklearn.model_selection import cross_val_score
    from sklearn.pipeline import make_pipeline

    from skboostrange import StumpAdaBoost

    plan = make_floor_plan(n_rooms=4, random_state=7)
    scans = plan.labelled_scans(stride=8, n_beams=120, classes=["room", "corridor"])
    X, y = scans.ranges, scans.labels
    pipe = make_pipeline(PlaceScanFeatures(), StumpAdaBoost(n_estimators=20))
    scores = cross_val_score(pipe, X, y, cv=3)
    majority = max(np.mean(y == "room"), np.mean(y == "corridor"))
    # rooms and corridors differ in shape: clearly better than the majority class
    assert scores.mean() > majority + 0.5 * (1 - majority)


# ------------------------------------------------------------- cyclic shift and scale
def _corridor(rng, noise=0.005, n=N):
    angles = -np.pi + 2 * np.pi * np.arange(n) / n
    d = rectangle_scan(4.0, 14.0, angles, rng.uniform(-1.5, 1.5), rng.uniform(-6, 6))
    return d + rng.normal(0, noise, n)


def test_beams_on_lines_is_invariant_under_every_cyclic_shift():
    # noisy 4 x 14 m corridors with max_range=5 used to give e.g. 344 or 351 by roll
    rng = np.random.RandomState(12)
    scans = [_corridor(rng) for _ in range(6)]
    scans.append(rectangle_scan(4.0, 14.0))             # noise-free, symmetric: ties
    scans.append(rectangle_scan(4.0, 4.0))              # fourfold symmetric
    scans.append(np.full(N, 3.0))                       # every jump ties
    plan = make_floor_plan(n_rooms=3, clutter=1.0, random_state=5)
    poses = plan.sample_poses("random", n_poses=4, random_state=1)
    scans += list(plan.simulate_scans(poses, max_range=5.0)
                  + rng.normal(0, 0.005, (4, N)))
    for max_range in (5.0, 30.0):
        t = PlaceScanFeatures(max_range=max_range).fit(np.ones((1, N)))
        j = list(t.get_feature_names_out()).index("B7_beams_on_lines")
        for d in scans:
            rolled = np.array([np.roll(d, k) for k in range(N)])
            b7 = t.transform(rolled)[:, j]
            assert np.all(b7 == b7[0]), (max_range, np.unique(b7))


def test_huge_ranges_scale_exactly_or_raise():
    d = rectangle_scan(4.0, 6.0, ANGLES, 0.3, -0.2)
    base = features(d, max_range=30.0)
    s = 2.0 ** 400  # about 2.6e120: the third-order moments alone would overflow
    big = features(d * s, max_range=30.0 * s)
    length = ["P2_perimeter", "P4_mean_centroid_distance", "P7_major_axis",
              "B8_minima_distance", "B4_mean_range"]
    invariant = [c for c in base.columns if c.startswith(("P10", "P11", "P12", "P13",
                                                          "P9", "B9"))]
    np.testing.assert_allclose(big["P1_area"] / s ** 2, base["P1_area"], rtol=1e-12)
    np.testing.assert_allclose(big[length] / s, base[length], rtol=1e-12)
    np.testing.assert_allclose(big[invariant], base[invariant], rtol=1e-9, atol=1e-300)
    assert base["P10_hu1"].iloc[0] > 0 and base["P11_compactness"].iloc[0] > 0
    with pytest.raises(ValueError, match=r"ranges up to .*max_range=.*1e\+150"):
        features(d * 1e199, max_range=1e200)
    # no-returns read as a max_range beyond the limit: named as such
    with pytest.raises(ValueError, match=r"max_range=1e\+200"):
        features(np.r_[d[:-1], np.nan], max_range=1e200)
    assert np.isfinite(features(d, max_range=1e200).to_numpy()).all()


def test_huge_line_min_points_and_n_fourier_are_handled():
    # found by tests/test_fuzz_place.py: line_min_points=2**70 raised OverflowError and
    # n_fourier=2**31 built a list of 2**31 column names (no end in sight)
    X = np.ones((1, 10))
    t = PlaceScanFeatures(line_min_points=2**70).fit(X)
    j = list(t.get_feature_names_out()).index("B7_beams_on_lines")
    assert t.transform(X)[0, j] == 0
    with pytest.raises(ValueError, match="n_fourier"):
        PlaceScanFeatures(n_fourier=2**31).fit(X)


def test_centroid_distances_are_numpys_hypot():
    # the compiled distances of the end points to the centroid (features P.4, P.5)
    # repeat glibc's hypot: the same bits as np.hypot there, within an ulp elsewhere
    from reference.libm import assert_matches_libm_hypot

    from skboostrange.features._polygon_moments import centroid_distances

    rng = np.random.default_rng(3)
    x = rng.normal(size=(50, 361)) * 10.0 ** rng.uniform(-4, 2, (50, 1))
    y = rng.normal(size=(50, 361)) * 10.0 ** rng.uniform(-4, 2, (50, 1))
    x[0, :5] = [0.0, 1e-300, 1e300, np.inf, np.nan]
    cx, cy = rng.normal(size=50), rng.normal(size=50)
    cx[1] = x[1, 7]  # a point on the centroid: hypot(0, dy)
    got = centroid_distances(x, y, cx, cy)
    assert_matches_libm_hypot(got, np.hypot(x - cx[:, None], y - cy[:, None]))
    with pytest.raises(ValueError, match="same shape"):
        centroid_distances(x, np.ascontiguousarray(y[:, :5]), cx, cy)


# ------------------------------------------------------------- fill_dropouts
def _filled_by_loop(d, max_run, max_range, cyclic):
    """Short runs of no-returns filled, one run at a time (the reference)."""
    d = np.where(np.isfinite(d) & (d > 0) & (d < max_range), d, max_range).astype(float)
    out = d.copy()
    m = d.size
    ret = [i for i in range(m) if d[i] < max_range]
    if not ret:
        return out
    start = ret[0] if cyclic else 0
    order = [(start + k) % m for k in range(m)] if cyclic else list(range(m))
    run = []
    for k, i in enumerate(order + ([order[0]] if cyclic else [])):
        if d[i] >= max_range:
            run.append(i)
            continue
        if run and len(run) <= max_run and (cyclic or run[0] > 0):
            a, b = (run[0] - 1) % m, i
            for j, beam in enumerate(run, start=1):
                t = j / (len(run) + 1)
                out[beam] = d[a] * (1 - t) + d[b] * t
        run = []
    return out


@pytest.mark.parametrize("fov", [None, np.pi])
def test_fill_dropouts_against_a_loop(room_scans, fov):
    rng = np.random.RandomState(1)
    X = np.array(room_scans[:20])
    for row in X:  # runs of 1-12 beams, some at the ends
        for start in rng.randint(0, N, rng.randint(1, 8)):
            row[start:start + rng.randint(1, 13)] = np.nan
    X[0, :5] = X[0, -4:] = 8.0  # across the ends of the scan, and read as max_range
    X[1, :] = np.inf  # nothing to fill from
    X[2, :] = 8.0
    X[2, 100] = 3.0  # one return: a full scan fills a run of 359 only if allowed
    for max_run in (1, 4, 8, 400):
        ref = np.array([_filled_by_loop(row, max_run, 8.0, fov is None) for row in X])
        got = features(X, max_range=8.0, field_of_view=fov, fill_dropouts=max_run)
        want = features(ref, max_range=8.0, field_of_view=fov)
        pd.testing.assert_frame_equal(got, want, rtol=1e-12, atol=1e-12)
    assert not np.array_equal(features(X, max_range=8.0, fill_dropouts=4),
                              features(X, max_range=8.0))


def test_fill_dropouts_closed_forms():
    r = 4.0
    circle = features(np.full(N, r))
    holes = np.full(N, r)
    holes[10:13] = holes[200:208] = holes[-3:] = holes[:2] = np.nan  # 5 across the ends
    pd.testing.assert_frame_equal(features(holes, fill_dropouts=8), circle,
                                  rtol=1e-12, atol=1e-12)
    # a run of 9 stays: the scan keeps its 30 m spike there and nowhere else
    nine = np.full(N, r)
    nine[50:59] = np.nan
    spike = nine.copy()
    spike[50:59] = 30.0
    pd.testing.assert_frame_equal(features(nine, fill_dropouts=8), features(spike))
    # a front scan: runs at its first or last beam are not filled
    front = np.full(N, r)
    front[:3] = front[-3:] = front[100:103] = np.nan
    want = np.full(N, r)
    want[:3] = want[-3:] = 30.0
    pd.testing.assert_frame_equal(features(front, field_of_view=np.pi, fill_dropouts=8),
                                  features(want, field_of_view=np.pi))
    # interpolation between the two returns: 1 m then 3 m with a run of 3 between
    line = np.full(N, 2.0)
    line[20], line[21:24], line[24] = 1.0, np.nan, 3.0
    filled = line.copy()
    filled[21:24] = [1.5, 2.0, 2.5]
    pd.testing.assert_frame_equal(features(line, fill_dropouts=3), features(filled))


@pytest.mark.parametrize("shift", [1, 180, 359])
def test_fill_dropouts_keeps_the_cyclic_shift_invariance(room_scans, shift):
    X = np.array(room_scans[:10])
    X[:, 355:] = X[:, :3] = np.nan  # a run across beam 0
    X[:, 90:96] = 0.0
    a = features(X, max_range=8.0, fill_dropouts=8)
    b = features(np.roll(X, shift, axis=1), max_range=8.0, fill_dropouts=8)
    pd.testing.assert_frame_equal(a, b, rtol=1e-9, atol=1e-9)


def test_fill_dropouts_must_be_a_non_negative_int():
    for bad in (-1, 2.5, "8"):
        with pytest.raises(InvalidParameterError, match="fill_dropouts"):
            PlaceScanFeatures(fill_dropouts=bad).fit(np.ones((2, 8)))
