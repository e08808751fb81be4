"""Property-based tests of PlaceScanFeatures on random and hostile 360-degree scans.

The number of examples comes from the active hypothesis profile (tests/conftest.py).
Scans are ray-cast rooms and corridors (with noise, clipping at ``max_range``, ties
from quantised ranges) or random ranges, with hostile values (0, negative, NaN, inf,
huge, tiny, denormal) written over some beams.
"""

import concurrent.futures

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from skboostrange.features import PlaceScanFeatures  # noqa: E402
from skboostrange.features._polygon import polygon_moments  # noqa: E402
from skboostrange.scans import LaserScans  # noqa: E402

from reference.polygon import polygon_moments_numpy  # noqa: E402

SETTINGS = settings(deadline=None, suppress_health_check=[HealthCheck.too_slow])
SPECIAL = [0.0, -0.0, -1.0, np.nan, np.inf, -np.inf, 1e300, 1e-300, 5e-324, 2.5e-310,
           1e150, 1e151]


def _box_ranges(angles, w, h, px, py):
    """Ranges from (px, py) inside the box [0, w] x [0, h] along ``angles``."""
    c, s = np.cos(angles), np.sin(angles)
    with np.errstate(divide="ignore", invalid="ignore"):
        tx = np.where(c > 0, (w - px) / c, np.where(c < 0, -px / c, np.inf))
        ty = np.where(s > 0, (h - py) / s, np.where(s < 0, -py / s, np.inf))
    return np.minimum(tx, ty)


@st.composite
def scan_arrays(draw, max_beams=400, max_scans=3, hostile=True, min_beams=1):
    m = draw(st.integers(min_beams, max_beams))
    n = draw(st.integers(1, max_scans))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    kind = draw(st.sampled_from(["box", "box", "random", "constant", "quantised"]))
    angles = -np.pi + 2 * np.pi * np.arange(m) / m
    if kind == "box":
        rows = []
        for _ in range(n):
            w, h = rng.uniform(0.5, 15.0, 2)
            px, py = rng.uniform(0.05, 0.95, 2) * (w, h)
            theta = rng.uniform(-np.pi, np.pi)
            rows.append(_box_ranges(angles + theta, w, h, px, py))
        d = np.array(rows) + rng.normal(0, draw(st.sampled_from([0.0, 0.005, 0.05])),
                                        (n, m))
    elif kind == "random":
        d = rng.uniform(0.0, 10.0, (n, m))
    elif kind == "constant":
        d = np.full((n, m), rng.uniform(0.5, 5.0))
    else:
        d = np.round(rng.uniform(0.5, 5.0, (n, m)), 0)
    d = d * draw(st.sampled_from([1.0, 1.0, 1e-3, 1e3]))
    if hostile:
        frac = draw(st.sampled_from([0.0, 0.01, 0.1, 1.0]))
        palette = draw(st.lists(st.sampled_from(SPECIAL), min_size=1, max_size=3))
        mask = rng.random((n, m)) < frac
        d[mask] = rng.choice(np.array(palette), mask.sum())
    return d


thresholds = st.one_of(st.none(), st.lists(st.floats(1e-3, 20.0), min_size=0, max_size=6))
params = st.fixed_dictionaries({
    "max_range": st.one_of(st.sampled_from([30.0, 5.0, 8.0]), st.floats(1e-3, 1e4)),
    "max_range_values": thresholds,
    "gap_thresholds": thresholds,
    "line_min_points": st.integers(2, 40),
    "line_tolerance": st.one_of(st.floats(0.0, 1.0), st.just(0.05)),
    "n_fourier": st.one_of(st.just(200), st.integers(0, 30)),
})


def _transform(X, kw):
    """Features, or None when X holds ranges beyond the documented limit (1e150)."""
    t = PlaceScanFeatures(**kw)
    try:
        out = t.fit_transform(X)
    except ValueError as exc:
        d = np.where((X > 0) & (X <= kw.get("max_range", 30.0)), X, kw.get("max_range",
                                                                         30.0))
        assert "X holds ranges" in str(exc) and d.max() > 1e150, str(exc)
        return t, None
    return t, out


def _close(names, got, ref):
    """Column-wise comparison: counts exact, the rest to rounding of reordered sums.

    Hu's invariants (P10) of a sliver (a polygon much longer than wide: a few beams
    reaching far out of a small room, or one no-return read as 30 m among millimetre
    ranges) are ratios of central moments that Green's sums compute with a relative
    error growing with the elongation, and phi_5..phi_7 are sums of products of them
    that cancel; the rounding error scales with those products, ``(phi_3 + phi_4)^2``
    (phi_5, phi_7) and ``sqrt(phi_2) phi_4`` (phi_6), not with the result. They are
    compared where the form factor P13 (``4 pi area / perimeter^2``, 1 for a disc) is
    at least 0.01, and only checked to be finite on thinner polygons.
    """
    names = list(names)
    hu = {i: ref[:, names.index(f"P10_hu{i}")] for i in range(1, 8)
          if f"P10_hu{i}" in names}
    round_ = ref[:, names.index("P13_form_factor")] >= 1e-2
    for j, name in enumerate(names):
        if name.startswith(("B6_", "B7_")):
            np.testing.assert_array_equal(got[:, j], ref[:, j], err_msg=name)
            continue
        scale = np.maximum(1.0, np.abs(ref[:, j]))
        keep = np.ones(len(ref), dtype=bool)
        if name.startswith("P10_"):
            keep = round_
            if name in ("P10_hu5", "P10_hu7"):
                scale = np.maximum(scale, (np.abs(hu[3]) + np.abs(hu[4])) ** 2)
            elif name == "P10_hu6":
                scale = np.maximum(scale, np.sqrt(np.abs(hu[2])) * np.abs(hu[4]))
        assert np.isfinite(got[:, j]).all(), name
        np.testing.assert_array_less(np.abs(got[keep, j] - ref[keep, j]),
                                     1e-9 * scale[keep] + 1e-300, err_msg=name)


@SETTINGS
@given(X=scan_arrays(), kw=params, k=st.integers(-1000, 1000))
def test_every_feature_is_invariant_to_a_cyclic_shift(X, kw, k):
    t, ref = _transform(X, kw)
    if ref is None:
        return
    got = t.transform(np.roll(X, k, axis=1))
    _close(t.get_feature_names_out(), got, ref)


@SETTINGS
@given(X=scan_arrays(hostile=False, min_beams=12), k=st.integers(1, 1000),
       noise=st.sampled_from([0.001, 0.005, 0.02]), seed=st.integers(0, 2**32 - 1),
       max_range=st.sampled_from([5.0, 30.0]))
def test_beams_on_lines_is_exactly_shift_invariant_on_noisy_corridors(X, k, noise, seed,
                                                                      max_range):
    # the case of the bug report: a 4 x 14 m corridor-like box, millimetre noise,
    # clipping at max_range; here with random boxes and shifts
    rng = np.random.default_rng(seed)
    m = X.shape[1]
    angles = -np.pi + 2 * np.pi * np.arange(m) / m
    w, h = rng.uniform(1.0, 4.0), rng.uniform(8.0, 20.0)
    d = _box_ranges(angles + rng.uniform(-np.pi, np.pi), w, h,
                    *(rng.uniform(0.1, 0.9, 2) * (w, h)))
    d = (d + rng.normal(0, noise, m))[None]
    t = PlaceScanFeatures(max_range=max_range, n_fourier=0).fit(d)
    j = list(t.get_feature_names_out()).index("B7_beams_on_lines")
    assert t.transform(np.roll(d, k, axis=1))[0, j] == t.transform(d)[0, j]


@SETTINGS
@given(X=scan_arrays(), kw=params, data=st.data())
def test_rows_are_independent_and_permute_with_the_input(X, kw, data):
    t, ref = _transform(X, kw)
    if ref is None:
        return
    perm = list(data.draw(st.permutations(range(len(X)))))
    np.testing.assert_array_equal(t.transform(X[perm]), ref[perm])
    for i in range(len(X)):
        np.testing.assert_array_equal(t.transform(X[i:i + 1]), ref[i:i + 1])


@SETTINGS
@given(X=scan_arrays(max_beams=300), kw=params)
def test_set_b_matches_closed_forms(X, kw):
    t, out = _transform(X, kw)
    if out is None:
        return
    assert out.shape == (len(X), t.n_features_out_) and np.isfinite(out).all()
    names = list(t.get_feature_names_out())
    mr = t.max_range
    with np.errstate(invalid="ignore"):
        d = np.where((X > 0) & (X <= mr), X, mr)
    diff = np.abs(d - np.roll(d, -1, axis=1))

    def col(name):
        return out[:, names.index(name)]

    def close(a, b):
        np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-12 * max(1.0, np.abs(b).max()))

    close(col("B1_mean_diff"), diff.mean(axis=1))
    close(col("B2_std_diff"), diff.std(axis=1))
    close(col("B4_mean_range"), d.mean(axis=1))
    close(col("B5_std_range"), d.std(axis=1))
    fmt = "{:g}".format
    for c in t.max_range_values_:
        dc = np.minimum(d, c)
        dd = np.abs(dc - np.roll(dc, -1, axis=1))
        close(col(f"B3_mean_diff_max{fmt(c)}m"), dd.mean(axis=1))
        close(col(f"B3_std_diff_max{fmt(c)}m"), dd.std(axis=1))
    for g in t.gap_thresholds_:
        np.testing.assert_array_equal(col(f"B6_gaps_{fmt(g)}m"), (diff > g).sum(axis=1))
    b9 = col("B9_minima_angle")
    assert ((b9 >= 0) & (b9 <= np.pi + 1e-12)).all()
    for name in ("P1_area", "P2_perimeter", "P7_major_axis", "P8_minor_axis",
                 "B7_beams_on_lines", "B8_minima_distance"):
        assert (col(name) >= 0).all(), name
    assert (col("B7_beams_on_lines") <= X.shape[1]).all()
    assert ((col("P9_axis_ratio") >= 0) & (col("P9_axis_ratio") <= 1)).all()


hostile_values = st.one_of(
    st.sampled_from([0, 1, -1, 2**31, 2**63, 2**70, 0.0, -0.5, np.nan, np.inf, -np.inf,
                     1e300, 1e-300, True, None, "3", [], [np.nan], [-1.0], [[1.0]],
                     ["a"], [1e300]]),
    st.floats(allow_nan=True, allow_infinity=True), st.integers(-2**80, 2**80))


@SETTINGS
@given(X=scan_arrays(max_beams=60), value=hostile_values,
       name=st.sampled_from(["max_range", "angle_min", "max_range_values",
                             "gap_thresholds", "line_min_points", "line_tolerance",
                             "n_fourier"]))
def test_hostile_parameters_raise_errors_naming_them(X, value, name):
    t = PlaceScanFeatures(**{name: value})
    try:
        out = t.fit_transform(X)
    except (ValueError, TypeError) as exc:
        msg = str(exc)
        assert name in msg or ("X holds ranges" in msg and "max_range" in msg), msg
        return
    assert out.shape == (len(X), t.n_features_out_)
    assert np.isfinite(out).all()


@SETTINGS
@given(data=st.data(), n=st.integers(0, 3), m=st.integers(0, 50),
       how=st.sampled_from(["array", "list", "1d", "3d", "strings", "object"]))
def test_hostile_inputs_raise_errors_naming_the_input(data, n, m, how):
    X = data.draw(scan_arrays(max_beams=max(m, 1), max_scans=max(n, 1)))[:n, :m]
    if how == "list":
        X = X.tolist()
    elif how == "1d":
        X = X.ravel()
    elif how == "3d":
        X = X[..., None]
    elif how == "strings":
        X = X.astype(str)
    elif how == "object":
        X = np.array([[None] * m] * n, dtype=object)
    try:
        out = PlaceScanFeatures().fit_transform(X)
    except (ValueError, TypeError) as exc:
        msg = str(exc)
        assert any(w in msg for w in ("X holds ranges", "array", "sample", "feature",
                                      "float", "convert")), msg
        return
    assert np.isfinite(out).all()


@SETTINGS
@given(X=scan_arrays(max_beams=300), kw=params,
       range_min=st.sampled_from([0.0, 0.5]))
def test_a_laser_scans_batch_gives_the_features_of_its_ranges(X, kw, range_min):
    m = X.shape[1]
    kw = dict(kw, max_range=max(kw["max_range"], range_min + 1e-3))
    scans = LaserScans(X, -np.pi, 2 * np.pi / m, range_min=range_min,
                       range_max=kw["max_range"])
    t, ref = _transform(np.where(scans.valid_mask(), X, np.nan), kw)
    if ref is None:
        return
    np.testing.assert_array_equal(PlaceScanFeatures(**kw).fit_transform(scans), ref)


@SETTINGS
@given(X=scan_arrays(max_beams=300), n_threads=st.integers(2, 4))
def test_concurrent_transforms_in_threads_agree_with_a_serial_one(X, n_threads):
    # the transformer has no thread-count parameter; calls from several threads at
    # once must give the serial result
    t, ref = _transform(X, {})
    if ref is None:
        return
    with concurrent.futures.ThreadPoolExecutor(n_threads) as pool:
        outs = list(pool.map(lambda _: t.transform(X), range(2 * n_threads)))
    for out in outs:
        np.testing.assert_array_equal(out, ref)


@SETTINGS
@given(data=st.data(), n=st.integers(1, 5), m=st.integers(1, 300),
       shape=st.sampled_from(["star", "random", "degenerate"]),
       scale=st.sampled_from([1e-3, 1.0, 1e3]))
def test_compiled_polygon_moments_match_the_numpy_reference(data, n, m, shape, scale):
    rng = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1)))
    if shape == "star":
        ang = -np.pi + 2 * np.pi * np.arange(m) / m
        d = rng.uniform(0.1, 10.0, (n, m))
        x, y = d * np.cos(ang), d * np.sin(ang)
    elif shape == "random":   # self-intersecting, either orientation
        x, y = rng.normal(0, 5, (n, m)), rng.normal(0, 5, (n, m))
    else:                     # collinear or coincident vertices
        t = rng.uniform(-1, 1, (n, m))
        x, y = t * rng.normal(), t * rng.normal()
    x, y = x * scale, y * scale
    got, ref = polygon_moments(x, y), polygon_moments_numpy(x, y)
    size = scale * 10
    order = {"area": 2, "perimeter": 1, "cx": 1, "cy": 1, "valid": 0, "mu00": 2,
             "mu20": 4, "mu02": 4, "mu11": 4, "mu30": 5, "mu03": 5, "mu21": 5, "mu12": 5}
    for key in ref:
        if key == "valid":
            np.testing.assert_array_equal(got[key], ref[key])
            continue
        np.testing.assert_allclose(got[key], ref[key], rtol=1e-9,
                                   atol=1e-12 * size ** order[key] * max(m, 1),
                                   err_msg=key)
