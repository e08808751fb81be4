"""The randomised people simulator: sensor models, mounting, scenes."""

import numpy as np
import pytest

from skboostrange.datasets import make_people_scans
from skboostrange.datasets._people import PEOPLE_SENSORS
from skboostrange.features import segment_features
from skboostrange.scans import label_segments, segment_scans


@pytest.mark.parametrize("name", list(PEOPLE_SENSORS))
def test_presets_honour_the_sensor_geometry(name):
    spec = PEOPLE_SENSORS[name]
    scans = make_people_scans(n_scans=16, n_sequences=4, sensor=name, randomize=True,
                              max_people=4, random_state=1)
    assert scans.n_beams == spec["n_beams"]
    assert scans.frame_id == name
    fov = np.radians(spec["fov"])
    assert scans.n_beams * scans.angle_increment == pytest.approx(fov)
    # beams symmetric about the sensor's axis, counter-clockwise
    a = scans.angles
    assert a[0] == pytest.approx(-fov / 2)
    assert np.all(np.diff(a) > 0)
    assert scans.range_max == spec["range_max"]
    fin = scans.ranges[np.isfinite(scans.ranges)]
    assert fin.size and fin.max() <= spec["range_max"] and fin.min() > 0
    assert scans.is_full_circle == (spec["fov"] == 360.0)
    dt = np.diff(scans.timestamps[scans.sequence == 0])
    np.testing.assert_allclose(dt, spec["scan_period"])
    # no-return beams are never labelled as legs; there are legs
    assert np.all(scans.beam_labels[~scans.valid_mask()] == 0)
    assert scans.beam_labels.sum() > 0


def test_random_geometry_within_the_documented_ranges():
    for seed in range(6):
        scans, info = make_people_scans(n_scans=4, n_sequences=2, sensor="random",
                                        randomize=True, return_info=True,
                                        random_state=seed)
        fov = np.degrees(scans.n_beams * scans.angle_increment)
        assert 86.0 - 1e-9 <= fov <= 360.0 + 1e-9
        res = fov / scans.n_beams
        assert 0.25 - 0.01 <= res <= 1.0 + 0.01
        assert 5.6 <= scans.range_max <= 30.0
        assert (info["sensor"] == "random").all()


def test_explicit_parameters_override_the_preset():
    scans = make_people_scans(n_scans=4, n_sequences=1, sensor="hokuyo_utm30",
                              n_beams=100, fov=np.pi, range_max=4.0, random_state=0)
    assert scans.n_beams == 100
    assert scans.n_beams * scans.angle_increment == pytest.approx(np.pi)
    fin = scans.ranges[np.isfinite(scans.ranges)]
    assert fin.max() <= 4.0


def test_range_noise_statistics():
    # same seed, noise on and off: on beams valid in both, the difference is the
    # Gaussian noise alone (the preset has no range-proportional noise)
    kw = dict(n_scans=40, n_sequences=2, sensor="sick_270_05deg", dropout=0.0,
              random_state=3)
    sigma = 0.03
    clean = make_people_scans(noise=0.0, **kw).ranges
    noisy = make_people_scans(noise=sigma, **kw).ranges
    both = np.isfinite(clean) & np.isfinite(noisy)
    d = noisy[both] - clean[both]
    assert d.size > 10000
    assert abs(d.mean()) < 4 * sigma / np.sqrt(d.size)
    assert d.std() == pytest.approx(sigma, rel=0.03)
    # and the noiseless ranges are exact: a second noiseless call is identical
    np.testing.assert_array_equal(clean, make_people_scans(noise=0.0, **kw).ranges)


def test_leg_radii_within_the_requested_range():
    lo, hi = 0.06, 0.07
    scans = make_people_scans(n_scans=60, n_sequences=4, sensor="hokuyo_utm30",
                              noise=1e-4, leg_radius=(lo, hi), random_state=2)
    segs = segment_scans(scans)
    y = label_segments(segs, beam_labels=scans.beam_labels)
    n, width, radius = segment_features(segs, ["n_points", "width", "radius"]).T
    # well-sampled single legs (a skirt is wider, two merged legs wider still)
    legs = (y == 1) & (n >= 12) & (width < 2 * hi + 0.01)
    assert legs.sum() > 30
    q = np.quantile(radius[legs], [0.25, 0.75])
    # the legs' radii are drawn in [lo, hi] and scaled by 0.9-1.1 per leg
    assert 0.9 * lo - 0.005 <= q[0] and q[1] <= 1.1 * hi + 0.005


def test_randomize_draws_per_sequence_within_ranges():
    scans, info = make_people_scans(n_scans=60, n_sequences=12, sensor="leg_tracker",
                                    randomize=True, return_info=True, random_state=0)
    assert len(info) == 12 and list(info.index) == list(range(12))
    for col in ("noise", "mixed_pixels", "edge_dropout", "dropout", "robot_speed"):
        assert info[col].nunique() > 3, col
    radii = np.array(info["leg_radius"].tolist())
    assert np.all(radii[:, 0] >= 0.04) and np.all(radii[:, 1] <= 0.09)
    assert np.all(radii[:, 0] <= radii[:, 1])
    assert (info["robot_speed"] == 0).any() and (info["robot_speed"] > 0).any()
    # without randomize the nuisances stay at the preset's values
    _, fixed = make_people_scans(n_scans=12, n_sequences=3, sensor="leg_tracker",
                                 return_info=True, random_state=0)
    assert (fixed["noise"] == PEOPLE_SENSORS["leg_tracker"]["noise"]).all()
    assert (fixed["robot_speed"] == 0).all()


def test_a_moving_robot_moves_the_background():
    # the noise does not grow with the lag between two scans, the robot's motion
    # does: on background beams, the change over 15 scans against the change over one
    scans, info = make_people_scans(n_scans=120, n_sequences=6, sensor="sick_270_05deg",
                                    randomize=True, return_info=True, random_state=6)
    assert (info["robot_speed"] == 0).any() and (info["robot_speed"] > 0).any()
    for q, speed in info["robot_speed"].items():
        r = scans.ranges[scans.sequence == q]
        bg = scans.beam_labels[scans.sequence == q] == 0

        def change(lag):
            ok = np.isfinite(r[lag:]) & np.isfinite(r[:-lag]) & bg[lag:] & bg[:-lag]
            return np.median(np.abs(r[lag:][ok] - r[:-lag][ok]))

        ratio = change(15) / change(1)
        if speed == 0:
            assert 0.8 < ratio < 1.25
        else:
            assert ratio > 1.8


def test_missing_returns_and_mixed_pixels():
    kw = dict(n_scans=30, n_sequences=3, sensor="lidar360_05deg", random_state=4)
    base = make_people_scans(**kw)
    assert 0.05 < 1 - base.valid_mask().mean() < 0.6
    # no dropouts at all: only beams that see nothing within range_max are missing
    clean = make_people_scans(dropout=0.0, **kw)
    assert clean.valid_mask().mean() > base.valid_mask().mean()


def test_default_behaviour_unchanged():
    a = make_people_scans(n_scans=12, n_beams=200, n_sequences=2, random_state=7)
    b = make_people_scans(n_scans=12, n_beams=200, fov=1.5 * np.pi, n_sequences=2,
                          range_max=11.0, noise=0.01, dropout=0.02, scan_period=0.1,
                          leg_radius=(0.045, 0.07), random_state=7)
    np.testing.assert_array_equal(a.ranges, b.ranges)
    assert a.frame_id == "laser" and a.range_max == 11.0


def test_deterministic_and_errors():
    a = make_people_scans(n_scans=10, n_sequences=2, sensor="random", randomize=True,
                          random_state=9)
    b = make_people_scans(n_scans=10, n_sequences=2, sensor="random", randomize=True,
                          random_state=9)
    np.testing.assert_array_equal(a.ranges, b.ranges)
    np.testing.assert_array_equal(a.annotation_points, b.annotation_points)
    with pytest.raises(ValueError, match="sensor"):
        make_people_scans(n_scans=4, sensor="nope")
    with pytest.raises(ValueError, match="leg_radius"):
        make_people_scans(n_scans=4, sensor="leg_tracker", leg_radius=(0.1, 0.05))
    with pytest.raises(ValueError, match="fov"):
        make_people_scans(n_scans=4, sensor="leg_tracker", fov=7.0)
    with pytest.raises(ValueError, match="n_sequences"):
        make_people_scans(n_scans=2, n_sequences=3, randomize=True)
