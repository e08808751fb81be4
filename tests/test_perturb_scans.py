"""perturb_scans: range noise and runs of missing returns on simulated scans."""

import numpy as np
import pytest

from skboostrange import perturb_scans


def _runs(row_mask):
    x = np.diff(np.concatenate([[0], row_mask.astype(int), [0]]))
    return np.flatnonzero(x == -1) - np.flatnonzero(x == 1)


def test_noise_level_is_the_drawn_standard_deviation():
    # with a fixed level and no dropouts the residual is N(0, sigma^2) on every beam
    # with a return, and the no-returns (NaN, inf, 0, >= max_range) are left alone
    rng = np.random.default_rng(0)
    R = rng.uniform(0.5, 20.0, size=(400, 360))
    R[:, 0], R[:, 1], R[:, 2], R[:, 3] = np.nan, np.inf, 0.0, 30.0
    out = perturb_scans(R, range_noise=(0.01, 0.01), dropout_rate=0.0, random_state=1)
    np.testing.assert_array_equal(np.isnan(out[:, 0]), True)
    np.testing.assert_array_equal(out[:, 1:4], R[:, 1:4])
    res = out[:, 4:] - R[:, 4:]
    assert abs(res.std() - 0.01) < 2e-4
    assert abs(res.mean()) < 1e-4
    assert out.dtype == np.float64 and out is not R
    assert np.isfinite(R[:, 4:]).all()  # the input is not modified


def test_noise_levels_are_drawn_per_scan_within_the_bounds():
    R = np.full((300, 2000), 5.0)
    out = perturb_scans(R, range_noise=(0.002, 0.02), dropout_rate=0.0, random_state=3)
    per_scan = (out - R).std(axis=1)
    assert per_scan.min() > 0.002 * 0.9 and per_scan.max() < 0.02 * 1.1
    # uniform over the interval: its quartiles
    q = np.quantile(per_scan, [0.25, 0.75])
    np.testing.assert_allclose(q, [0.0065, 0.0155], atol=0.0015)


def test_missing_returns_come_in_runs_of_the_given_mean_length_and_share():
    # exponential shares of mean dropout_rate and geometric runs of mean dropout_run;
    # at a low rate the runs rarely touch, so the measured runs are the drawn ones
    R = np.full((2000, 1000), 4.0)
    out = perturb_scans(R, range_noise=(0.0, 0.0), dropout_rate=0.02, dropout_run=4.0,
                        max_range=30.0, random_state=5)
    dropped = out == 30.0
    np.testing.assert_array_equal(out[~dropped], 4.0)
    assert abs(dropped.mean() - 0.02) < 0.002
    runs = np.concatenate([_runs(row) for row in dropped[:300]])
    assert abs(runs.mean() - 4.0) < 0.3
    assert abs(np.mean(runs == 1) - 0.25) < 0.04  # geometric: P(1) = 1 / mean
    # the share per scan is exponential: with many beams per scan (little Poisson
    # graininess) its median is ln 2 of its mean and its standard deviation the mean
    long = perturb_scans(np.full((400, 20000), 4.0), range_noise=(0.0, 0.0),
                         dropout_rate=0.02, random_state=6)
    share = (long == 30.0).mean(axis=1)
    assert abs(np.median(share) / share.mean() - np.log(2)) < 0.06
    assert abs(share.std() / share.mean() - 1.0) < 0.1


def test_noisy_ranges_stay_in_range_and_draws_are_seeded():
    R = np.array([[0.001, 29.999, 10.0] * 50] * 40)
    a = perturb_scans(R, range_noise=(0.05, 0.05), random_state=7)
    b = perturb_scans(R, range_noise=(0.05, 0.05), random_state=7)
    c = perturb_scans(R, range_noise=(0.05, 0.05), random_state=8)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    assert (a > 0).all() and (a <= 30.0).all()


@pytest.mark.parametrize("kwargs, name", [
    (dict(range_noise=(0.02, 0.01)), "range_noise"),
    (dict(range_noise=0.01), "range_noise"),
    (dict(range_noise=(-0.01, 0.01)), "range_noise"),
    (dict(dropout_rate=0.7), "dropout_rate"),
    (dict(dropout_rate=-0.1), "dropout_rate"),
    (dict(dropout_run=0.5), "dropout_run"),
    (dict(max_range=np.inf), "max_range"),
    (dict(max_range=0), "max_range"),
    (dict(range_limit=(10.0, 5.0)), "range_limit"),
    (dict(range_limit=(0.0, 5.0)), "range_limit"),
    (dict(range_limit=8.0), "range_limit"),
])
def test_bad_parameters_are_named(kwargs, name):
    with pytest.raises(ValueError, match=name):
        perturb_scans(np.ones((2, 10)), **kwargs)


def test_ranges_must_be_two_dimensional_and_numeric():
    with pytest.raises(ValueError, match="2-D"):
        perturb_scans(np.ones(10))
    with pytest.raises(ValueError, match="ranges must be numeric"):
        perturb_scans([["1.0", "far"]])


def test_empty_and_no_return_scans_pass_through():
    assert perturb_scans(np.empty((0, 360)), random_state=0).shape == (0, 360)
    assert perturb_scans(np.empty((3, 0)), random_state=0).shape == (3, 0)
    R = np.full((2, 10), np.nan)
    R[1] = np.inf
    out = perturb_scans(R, dropout_rate=0.0, random_state=0)
    assert np.isnan(out[0]).all() and np.isinf(out[1]).all()


def test_laser_scans_in_laser_scans_out():
    # the geometry, poses and labels are kept; the ranges are those of the array form
    from skboostrange.datasets import make_floor_plan

    scans = make_floor_plan(n_rooms=2, random_state=0).labelled_scans(stride=40)
    out = perturb_scans(scans, random_state=2)
    np.testing.assert_array_equal(out.ranges,
                                  perturb_scans(scans.ranges, random_state=2))
    assert out.angle_increment == scans.angle_increment
    assert out.range_max == scans.range_max
    np.testing.assert_array_equal(out.poses, scans.poses)
    np.testing.assert_array_equal(out.labels, scans.labels)
    assert not np.array_equal(out.ranges, scans.ranges)


def test_range_limit_cuts_each_scan_at_a_log_uniform_range():
    rng = np.random.default_rng(3)
    R = rng.uniform(0.3, 29.0, size=(3000, 200))
    R[:, 0], R[:, 1] = np.nan, np.inf
    plain = perturb_scans(R, random_state=4)
    cut = perturb_scans(R, random_state=4, range_limit=(5.6, 30.0))
    # the other draws are those of the same seed without the limit: every beam is
    # the unlimited one or, beyond the scan's limit, a no-return
    lost = (cut != plain) & ~np.isnan(plain)
    # no-returns stay as they are (NaN, inf and the dropouts' 30 m)
    np.testing.assert_array_equal(cut[:, :2], plain[:, :2])
    assert (cut[lost] == 30.0).all()
    kept = np.where((plain < 30.0) & ~lost, plain, -np.inf).max(axis=1)
    gone = np.where(lost, plain, np.inf).min(axis=1)
    assert (kept < gone).all()  # one threshold per scan
    # the limit lies between the farthest kept and the nearest lost return;
    # log-uniform on [5.6, 30]: its log is uniform, so a quarter of the scans lie
    # below exp(log 5.6 + (log 30 - log 5.6) / 4) = 8.16 m
    bounded = np.isfinite(gone)
    assert bounded.mean() > 0.9
    assert gone[bounded].min() >= 5.6 and kept.max() <= 30.0
    share = np.mean(gone[bounded] < 8.16)
    assert 0.2 < share < 0.3
    # equal bounds: one range for every scan
    fixed = perturb_scans(R, random_state=4, range_limit=(8.0, 8.0))
    np.testing.assert_array_equal(fixed, np.where((plain > 8.0) & (plain < 30.0), 30.0,
                                                  plain))
