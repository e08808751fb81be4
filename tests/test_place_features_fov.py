"""PlaceScanFeatures on partial fields of view (a 180-degree front laser)."""

import numpy as np
import pytest

from skboostrange.features import PlaceScanFeatures


def _square_half_scan(m=360, side=4.0):
    angles = -np.pi / 2 + np.pi * np.arange(m) / m
    with np.errstate(divide="ignore"):
        d = np.minimum(side / 2 / np.abs(np.cos(angles)), side / 2 / np.abs(np.sin(angles)))
    return angles, d


def _features(d, **kw):
    f = PlaceScanFeatures(**kw).set_output(transform="pandas")
    return f.fit_transform(np.atleast_2d(d)).iloc[0]


def test_full_circle_is_the_default():
    rng = np.random.default_rng(0)
    X = rng.uniform(0.5, 8.0, size=(5, 90))
    a = PlaceScanFeatures().fit_transform(X)
    b = PlaceScanFeatures(field_of_view=2 * np.pi).fit_transform(X)
    np.testing.assert_array_equal(a, b)


def test_half_scan_against_numpy():
    angles, d = _square_half_scan()
    feats = _features(d, angle_min=-np.pi / 2, field_of_view=np.pi)
    diff = np.abs(np.diff(d))
    assert feats["B1_mean_diff"] == pytest.approx(diff.mean())
    assert feats["B2_std_diff"] == pytest.approx(diff.std())
    c = 1.0
    dc = np.abs(np.diff(np.minimum(d, c)))
    assert feats["B3_mean_diff_max1m"] == pytest.approx(dc.mean())
    assert feats["B6_gaps_0.1m"] == np.sum(diff > 0.1)
    # the polygon closes through the sensor: shoelace of end points + origin
    x = np.r_[d * np.cos(angles), 0.0]
    y = np.r_[d * np.sin(angles), 0.0]
    area = 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))
    perim = np.hypot(np.diff(np.r_[x, x[0]]), np.diff(np.r_[y, y[0]])).sum()
    assert feats["P1_area"] == pytest.approx(area)
    assert feats["P1_area"] == pytest.approx(8.0, abs=0.05)  # half the 4 m x 4 m room
    assert feats["P2_perimeter"] == pytest.approx(perim)


def test_a_full_scan_formula_would_differ():
    _, d = _square_half_scan()
    full = _features(d, angle_min=-np.pi / 2)  # read as 360 degrees: wrong shape
    half = _features(d, angle_min=-np.pi / 2, field_of_view=np.pi)
    assert abs(full["P1_area"] - half["P1_area"]) > 1.0
    assert np.isfinite(half.to_numpy()).all()


def test_bad_field_of_view():
    with pytest.raises(ValueError, match="field_of_view"):
        PlaceScanFeatures(field_of_view=7.0).fit(np.ones((1, 10)))
