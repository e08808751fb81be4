import numpy as np
import pytest

from skboostrange.datasets import make_floor_plan
from skboostrange.maps import LabelledMap


def square_room(half=20, wall=1):
    """A free square of 2*half cells with walls, the centre on a cell corner."""
    n = 2 * half + 2 * wall
    occ = np.ones((n, n), dtype=np.uint8)
    occ[wall:-wall, wall:-wall] = 0
    return occ


@pytest.mark.parametrize("res", [0.05, 0.1])
def test_square_room_from_centre(res):
    half = 20
    m = LabelledMap(square_room(half), resolution=res, origin=(-(half + 1) * res,) * 2)
    scans = m.simulate_scans([[0.0, 0.0]], n_beams=360, max_range=100.0).ranges
    angles = -np.pi + 2 * np.pi * np.arange(360) / 360
    expected = half * res / np.maximum(np.abs(np.cos(angles)), np.abs(np.sin(angles)))
    np.testing.assert_allclose(scans[0], expected, rtol=1e-9)


def test_circular_room():
    radius_cells, res = 60, 0.05
    n = 2 * radius_cells + 10
    centre = n / 2
    yy, xx = np.mgrid[0:n, 0:n] + 0.5
    occ = (np.hypot(xx - centre, yy - centre) > radius_cells).astype(np.uint8)
    m = LabelledMap(occ, resolution=res)
    scans = m.simulate_scans([[centre * res, centre * res]], n_beams=720).ranges
    # the rasterised wall lies within one cell diagonal of the circle
    assert np.all(np.abs(scans[0] - radius_cells * res) <= np.sqrt(2) * res)
    assert abs(scans[0].mean() - radius_cells * res) < 0.5 * res


def test_ray_along_a_wall():
    # a corridor one cell high between two walls: beams along it reach its far end
    occ = np.ones((3, 50), dtype=np.uint8)
    occ[1, 1:-1] = 0
    m = LabelledMap(occ, resolution=0.1)
    x, y = m.cell_to_world(1, 10)
    # beams at 0, 90, 180, 270 deg
    scans = m.simulate_scans([[x, y]], n_beams=4, angle_min=0.0).ranges
    np.testing.assert_allclose(scans[0], [(49 - 10.5) * 0.1, 0.05, 9.5 * 0.1, 0.05])


def test_rotation_by_one_beam_shifts_the_scan():
    plan = make_floor_plan(n_rooms=3, clutter=1.0, random_state=0)
    poses = plan.sample_poses("random", n_poses=50, random_state=1)
    poses[:, 2] = np.random.RandomState(2).uniform(-np.pi, np.pi, len(poses))
    n = 180
    base = plan.simulate_scans(poses, n_beams=n).ranges
    turned = poses.copy()
    turned[:, 2] += 2 * np.pi / n
    rotated = plan.simulate_scans(turned, n_beams=n).ranges
    np.testing.assert_allclose(rotated, np.roll(base, -1, axis=1), rtol=1e-9, atol=1e-9)


def test_max_range_and_leaving_the_map():
    occ = np.zeros((40, 40), dtype=np.uint8)  # no walls at all: rays leave the map
    m = LabelledMap(occ, resolution=0.05)
    scans = m.simulate_scans([[1.0, 1.0]], n_beams=16, max_range=7.5).ranges
    assert np.all(scans == 7.5)
    # a wall beyond max_range is not seen
    occ[:, 39] = 1
    far = LabelledMap(occ, resolution=0.05).simulate_scans(
        [[0.025, 1.0]], n_beams=4, angle_min=0.0, max_range=1.0).ranges
    assert far[0, 0] == 1.0
    near = LabelledMap(occ, resolution=0.05).simulate_scans(
        [[0.025, 1.0]], n_beams=4, angle_min=0.0, max_range=5.0).ranges
    assert near[0, 0] == pytest.approx(39 * 0.05 - 0.025)


def test_origin_and_occupied_start():
    occ = square_room(10)
    a = LabelledMap(occ, resolution=0.1, origin=(0.0, 0.0))
    b = LabelledMap(occ, resolution=0.1, origin=(-3.0, 5.0))
    pa = a.sample_poses(stride=3)
    pb = pa + [-3.0, 5.0, 0.0]
    np.testing.assert_allclose(a.simulate_scans(pa, n_beams=32).ranges,
                               b.simulate_scans(pb, n_beams=32).ranges,
                               rtol=1e-9, atol=1e-12)
    # a pose inside a wall reads 0 on every beam
    assert np.all(a.simulate_scans([[0.05, 0.05]], n_beams=8).ranges == 0)


def test_threads_give_the_same_scans():
    plan = make_floor_plan(n_rooms=3, random_state=1)
    poses = plan.sample_poses(stride=15)
    np.testing.assert_array_equal(plan.simulate_scans(poses, n_jobs=1).ranges,
                                  plan.simulate_scans(poses, n_jobs=2).ranges)


def test_unknown_cells():
    occ = np.zeros((5, 30), dtype=np.uint8)
    occ[:, 20] = 2  # an unknown column
    m = LabelledMap(occ, resolution=1.0)
    blocked = m.simulate_scans([[5.5, 2.5]], n_beams=1, angle_min=0.0).ranges
    passed = m.simulate_scans([[5.5, 2.5]], n_beams=1, angle_min=0.0,
                              unknown_blocks=False).ranges
    assert blocked[0, 0] == pytest.approx(14.5)
    assert passed[0, 0] == 30.0


def test_bad_inputs():
    m = LabelledMap(square_room(5), resolution=0.1)
    with pytest.raises(ValueError, match="n_beams"):
        m.simulate_scans([[0.5, 0.5]], n_beams=0)
    with pytest.raises(ValueError, match="poses"):
        m.simulate_scans(np.zeros((3, 4)))
    with pytest.raises(ValueError, match="max_range"):
        m.simulate_scans([[0.5, 0.5]], max_range=-1)


def test_against_fine_ray_marching():
    """An independent reference: march along each ray in steps of 1/200 cell."""
    plan = make_floor_plan(n_rooms=3, clutter=2.0, random_state=4)
    poses = plan.sample_poses("random", n_poses=15, random_state=3)
    poses[:, 2] = np.random.RandomState(5).uniform(-np.pi, np.pi, len(poses))
    n_beams, max_range, res = 37, 6.0, plan.resolution
    scans = plan.simulate_scans(poses, n_beams=n_beams, max_range=max_range).ranges
    step = res / 200
    t = np.arange(1, int(max_range / step) + 1) * step
    blocked = plan.occupancy != 0
    for i, (x, y, theta) in enumerate(poses):
        ang = theta - np.pi + 2 * np.pi * np.arange(n_beams) / n_beams
        px = x + t[None, :] * np.cos(ang)[:, None]
        py = y + t[None, :] * np.sin(ang)[:, None]
        rows, cols = plan.world_to_cell(px, py)
        inside = (rows >= 0) & (rows < plan.shape[0]) & (cols >= 0) & (cols < plan.shape[1])
        hit = np.zeros_like(inside)
        hit[inside] = blocked[rows[inside], cols[inside]]
        stop = hit | ~inside
        k = np.argmax(stop, axis=1)
        # a ray that leaves the map before hitting anything reads max_range
        wall = stop.any(axis=1) & hit[np.arange(n_beams), k]
        first = np.where(wall, t[k], max_range)
        # the marcher overshoots the cell boundary by less than one step
        np.testing.assert_allclose(scans[i], np.minimum(first, max_range), atol=1.01 * step)
