"""LaserScans.resample: nearest-beam sampling to another beam geometry."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from skboostrange import LaserScans


def reference(ranges, amin, inc, n, new_amin, new_inc):
    """Brute force: every new beam takes the nearest old beam by circular distance
    (None when no old beam is within half an old increment and the scan is partial)."""
    old = amin + inc * np.arange(ranges.shape[1])
    full = abs(abs(inc) * ranges.shape[1] - 2 * np.pi) <= 0.5 * abs(inc)
    out = np.full((ranges.shape[0], n), np.nan)
    for j in range(n):
        t = new_amin + j * new_inc
        dist = np.abs(np.angle(np.exp(1j * (old - t))))
        k = int(np.argmin(dist))
        if full or dist[k] <= 0.5 * abs(inc) * (1 - 1e-6):
            out[:, j] = ranges[:, k]
    return out


@given(n_old=st.integers(3, 400), fov_deg=st.floats(20, 360), clockwise=st.booleans(),
       amin=st.floats(-4, 4), n_new=st.integers(1, 500), new_fov=st.floats(10, 360),
       new_amin=st.floats(-4, 4), new_clockwise=st.booleans())
def test_matches_the_nearest_beam_by_angle(n_old, fov_deg, clockwise, amin, n_new,
                                           new_fov, new_amin, new_clockwise):
    inc = np.deg2rad(fov_deg) / n_old * (-1 if clockwise else 1)
    new_inc = np.deg2rad(new_fov) / n_new * (-1 if new_clockwise else 1)
    ranges = np.random.RandomState(n_old).uniform(0.1, 10, (2, n_old))
    scans = LaserScans(ranges, angle_min=amin, angle_increment=inc)
    got = scans.resample(n_new, angle_min=new_amin, angle_increment=new_inc)
    want = reference(ranges, amin, inc, n_new, new_amin, new_inc)
    # a new beam halfway between two old ones (or at the edge of the field of view)
    # may go either way: compare the beams that are not such a tie
    old = amin + inc * np.arange(n_old)
    t = new_amin + new_inc * np.arange(n_new)
    dist = np.sort(np.abs(np.angle(np.exp(1j * (old[None, :] - t[:, None])))), axis=1)
    clear = (dist[:, 1] - dist[:, 0] > 1e-7) & (np.abs(dist[:, 0] - 0.5 * abs(inc)) > 1e-7)
    np.testing.assert_array_equal(got.ranges[:, clear], want[:, clear])
    assert got.n_beams == n_new
    assert got.angle_min == new_amin and got.angle_increment == new_inc


def test_same_geometry_and_rotation_of_a_full_circle():
    ranges = np.random.RandomState(0).uniform(0.5, 5, (3, 360))
    scans = LaserScans(ranges, angle_min=-np.pi, angle_increment=2 * np.pi / 360)
    np.testing.assert_array_equal(scans.resample(360, -np.pi, 2 * np.pi / 360).ranges,
                                  ranges)
    # beam 0 forward instead of backward: the same beams, rolled by half a turn
    forward = scans.resample(360, 0.0, 2 * np.pi / 360)
    np.testing.assert_array_equal(forward.ranges, np.roll(ranges, -180, axis=1))
    # stored clockwise: the same beams in reverse order
    cw = scans.resample(360, np.pi - 2 * np.pi / 360, -2 * np.pi / 360)
    np.testing.assert_array_equal(cw.ranges, ranges[:, ::-1])


def test_upsampling_repeats_and_downsampling_drops_beams():
    ranges = np.arange(1.0, 181.0)[None]
    scans = LaserScans(ranges, angle_min=-np.pi / 2, angle_increment=np.pi / 180)
    up = scans.resample(360, -np.pi / 2, np.pi / 360)
    np.testing.assert_array_equal(up.ranges, np.repeat(ranges, 2, axis=1))
    down = scans.resample(90, -np.pi / 2, np.pi / 90)
    np.testing.assert_array_equal(down.ranges, ranges[:, ::2])


def test_beams_outside_the_field_of_view_are_no_returns_and_fields_follow():
    rng = np.random.RandomState(1)
    scans = LaserScans(rng.uniform(1, 4, (2, 270)), angle_min=np.deg2rad(-135),
                       angle_increment=np.deg2rad(1.0), range_max=8.0,
                       timestamps=[0.0, 0.1], poses=rng.normal(size=(2, 3)),
                       sequence=[4, 4], labels=["room", "corridor"],
                       annotations=[np.zeros((1, 2)), np.ones((2, 2))],
                       beam_labels=np.ones((2, 270), dtype=int),
                       intensities=np.full((2, 270), 7.0), frame_id="laser")
    full = scans.resample(360, -np.pi, 2 * np.pi / 360)
    angles = np.rad2deg(full.angles)
    behind = (angles < -135.5) | (angles > 134.5)   # beams at -135 ... 134 degrees
    assert behind.sum() == 90
    assert np.isnan(full.ranges[:, behind]).all()
    assert not full.valid_mask()[:, behind].any() and full.valid_mask()[:, ~behind].all()
    assert (full.beam_labels[:, behind] == 0).all() and (full.beam_labels[:, ~behind] == 1).all()
    assert np.isnan(full.intensities[:, behind]).all()
    assert (full.intensities[:, ~behind] == 7.0).all()
    for name in ("timestamps", "poses", "sequence", "labels", "annotation_points",
                 "annotation_offsets"):
        np.testing.assert_array_equal(getattr(full, name), getattr(scans, name))
    assert full.range_max == 8.0 and full.frame_id == "laser"
    full.poses[0, 0] = 99.0  # a copy, not a view of the original's fields
    assert scans.poses[0, 0] != 99.0


def test_shipped_front_laser_geometry_from_a_270_degree_lidar():
    # a 270-degree, 0.25-degree lidar brought to places180's 360 beams over 180 degrees
    scans = LaserScans(np.linspace(1, 5, 1081)[None], angle_min=np.deg2rad(-135),
                       angle_increment=np.deg2rad(0.25))
    front = scans.resample(360, -np.pi / 2, np.pi / 360)
    np.testing.assert_array_equal(front.ranges[0], scans.ranges[0, 180:900:2])


@pytest.mark.parametrize("kwargs, match", [
    (dict(n_beams=0, angle_min=0.0, angle_increment=0.1), "n_beams"),
    (dict(n_beams=2.5, angle_min=0.0, angle_increment=0.1), "n_beams"),
    (dict(n_beams=True, angle_min=0.0, angle_increment=0.1), "n_beams"),
    (dict(n_beams=4, angle_min=np.nan, angle_increment=0.1), "angle_min"),
    (dict(n_beams=4, angle_min=0.0, angle_increment=np.inf), "angle_increment"),
    (dict(n_beams=4, angle_min=0.0, angle_increment=0.0), "angle_increment"),
    (dict(n_beams=4, angle_min="0", angle_increment=0.1), "angle_min"),
])
def test_bad_parameters_are_named(kwargs, match):
    scans = LaserScans(np.ones((1, 5)), angle_min=0.0, angle_increment=0.1)
    with pytest.raises(ValueError, match=match):
        scans.resample(**kwargs)
