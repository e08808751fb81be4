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


# ------------------------------------------------------------ add_people_to_scans
def _legs_by_brute_force(ranges, rng_seed, **kw):
    """The same draws as add_people_to_scans, each beam intersected with each leg by
    solving |t u - c|^2 = r^2 for the smaller root t > 0 (the reference)."""
    from sklearn.utils import check_random_state

    n_people = kw.get("n_people", (0, 4))
    rng = check_random_state(rng_seed)
    R = np.array(ranges, dtype=float)
    n, m = R.shape
    angles = kw.get("angle_min", -np.pi) + kw.get("field_of_view", 2 * np.pi) * np.arange(m) / m
    count = rng.randint(n_people[0], n_people[1] + 1, size=n)
    people = []
    for _ in range(n_people[1]):
        d = rng.uniform(*kw.get("distance", (0.6, 4.0)), size=n)
        b = rng.uniform(-np.pi, np.pi, size=n)
        sep = rng.uniform(*kw.get("leg_spacing", (0.1, 0.35)), size=n)
        turn = rng.uniform(-np.pi, np.pi, size=n)
        radii = rng.uniform(*kw.get("leg_radius", (0.05, 0.08)), size=(2, n))
        people.append((d, b, sep, turn, radii))
    for i in range(n):
        for k in range(count[i]):
            d, b, sep, turn, radii = (p[i] if np.ndim(p) == 1 else p[:, i] for p in people[k])
            for j, side in enumerate((-0.5, 0.5)):
                c = np.array([d * np.cos(b) + side * sep * np.cos(turn),
                              d * np.sin(b) + side * sep * np.sin(turn)])
                for beam in range(m):
                    u = np.array([np.cos(angles[beam]), np.sin(angles[beam])])
                    # t^2 - 2 t (u.c) + |c|^2 - r^2 = 0
                    bq, cq = -2 * u @ c, c @ c - radii[j] ** 2
                    disc = bq * bq - 4 * cq
                    if disc <= 0:
                        continue
                    t = (-bq - np.sqrt(disc)) / 2
                    if u @ c > 0 and (not (np.isfinite(R[i, beam]) and R[i, beam] > 0)
                                      or t < R[i, beam]):
                        R[i, beam] = t
    return R


def test_add_people_against_brute_force():
    from skboostrange.datasets import add_people_to_scans

    rng = np.random.RandomState(0)
    X = rng.uniform(0.5, 6.0, (12, 90))
    X[:, ::7] = np.nan
    X[3] = 30.0
    for kw in ({}, {"n_people": (1, 2), "distance": (0.3, 1.5)},
               {"angle_min": -np.pi / 2, "field_of_view": np.pi, "leg_radius": (0.1, 0.2)}):
        got = add_people_to_scans(X, random_state=5, **kw)
        want = _legs_by_brute_force(X, 5, **kw)
        np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-12)
        assert np.all((got <= X) | ~np.isfinite(X))  # a leg never pushes a wall away
    assert (add_people_to_scans(X, random_state=5) < X).any()


def test_add_people_closed_forms():
    from skboostrange.datasets import add_people_to_scans

    # one person at 2 m, legs of radius 0.1 whose centres are 0.2 m apart: the leg
    # centres lie at sqrt(4.01 +- 0.4 cos(phi)) m, 1.9-2.1, so the nearest return is
    # the nearer leg's front, 1.8-1.9025 m, and each leg hides 2 asin(0.1 / its
    # distance) of the scan, 5.5-6.0 degrees (the two together up to 12.1)
    m = 3600
    X = np.full((400, m), 10.0)
    out = add_people_to_scans(X, n_people=(1, 1), distance=(2.0, 2.0),
                              leg_radius=(0.1, 0.1), leg_spacing=(0.2, 0.2),
                              random_state=0)
    width = (out < 10.0).sum(axis=1) * 360 / m
    assert np.all((width >= 5.4) & (width <= 12.2))
    nearest = out.min(axis=1)
    assert np.all((nearest >= 1.8 - 1e-9) & (nearest <= np.sqrt(4.01) - 0.1 + 1e-3))
    # behind a wall at 1 m nothing shows; with no people nothing changes
    wall = np.full((50, m), 1.0)
    np.testing.assert_array_equal(add_people_to_scans(wall, distance=(2, 3), random_state=1),
                                  wall)
    np.testing.assert_array_equal(add_people_to_scans(X, n_people=(0, 0)), X)
    # 0, 1, 2 or 3 people per scan, equally likely: a quarter of the scans see none
    many = add_people_to_scans(np.full((2000, 360), 30.0), n_people=(0, 3),
                               distance=(3, 3.5), random_state=2)
    assert abs(np.mean((many < 30).sum(axis=1) == 0) - 0.25) < 0.04


def test_add_people_is_seeded_and_checks_its_arguments():
    from skboostrange.datasets import add_people_to_scans

    X = np.full((5, 36), 3.0)
    np.testing.assert_array_equal(add_people_to_scans(X, random_state=3),
                                  add_people_to_scans(X, random_state=3))
    for kw, match in (({"n_people": (3, 1)}, "n_people"), ({"n_people": "two"}, "n_people"),
                      ({"n_people": (0.5, 2)}, "n_people"), ({"n_people": (True, 2)}, "n_people"),
                      ({"n_people": (0, 10**9)}, "1000"),
                      ({"distance": (0, 2)}, "distance"), ({"leg_radius": (-1, 1)}, "leg_radius"),
                      ({"leg_spacing": (0.3, 0.1)}, "leg_spacing"),
                      ({"field_of_view": np.inf}, "field_of_view")):
        with pytest.raises(ValueError, match=match):
            add_people_to_scans(X, **kw)
    with pytest.raises(ValueError, match="2-D"):
        add_people_to_scans(np.ones(5))
