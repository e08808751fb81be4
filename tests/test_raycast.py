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


# ------------------------------------------------------------------ hostile input
def ranges_of(scans):
    """The range array of simulated scans (an array or a LaserScans)."""
    return np.asarray(getattr(scans, "ranges", scans))


def cast(m, poses, **kwargs):
    return ranges_of(m.simulate_scans(poses, **kwargs))


def exact_ranges(blocked, gx, gy, angles, max_t):
    """Independent reference in cell units: the nearest entry of the ray into any
    blocked cell (slab intersection with every blocked cell's box), 0 inside one."""
    rows, cols = np.nonzero(blocked)
    lo_x, hi_x = cols.astype(float), cols + 1.0
    lo_y, hi_y = rows.astype(float), rows + 1.0
    out = np.full(len(angles), float(max_t))
    with np.errstate(divide="ignore", invalid="ignore"):
        for k, a in enumerate(angles):
            dx, dy = np.cos(a), np.sin(a)
            t1, t2 = (lo_x - gx) / dx, (hi_x - gx) / dx
            t3, t4 = (lo_y - gy) / dy, (hi_y - gy) / dy
            t_in = np.maximum(np.minimum(t1, t2), np.minimum(t3, t4))
            t_out = np.minimum(np.maximum(t1, t2), np.maximum(t3, t4))
            hit = (t_in <= t_out) & (t_out > 0)
            if hit.any():
                out[k] = min(max_t, max(0.0, t_in[hit].min()))
    return out


def test_pose_outside_the_map_sees_the_wall_in_front():
    # a wall in column 5 of a 2 m x 2 m map; the sensor stands 0.5 m left of the map
    occ = np.zeros((20, 20), dtype=np.uint8)
    occ[:, 5] = 1
    m = LabelledMap(occ, resolution=0.1)
    scans = cast(m, [[-0.5, 1.03, 0.0]], n_beams=4, angle_min=0.0, max_range=5.0)
    # facing +x: 0.5 m of outside, 0.5 m of free cells, then the wall at x = 0.5
    assert scans[0, 0] == pytest.approx(1.0, rel=1e-12)
    # the other three beams miss the map (or run along its outside) and read max_range
    np.testing.assert_array_equal(scans[0, 1:], 5.0)
    # the wall beyond max_range is not seen; an entry beyond it neither
    assert cast(m, [[-0.5, 1.03, 0.0]], n_beams=1, angle_min=0.0,
                max_range=0.9)[0, 0] == 0.9
    assert cast(m, [[-0.5, 1.03, 0.0]], n_beams=1, angle_min=0.0,
                max_range=0.4)[0, 0] == 0.4
    # entering straight into a blocked cell: the range is the distance to the map's edge
    occ[:, 0] = 1
    m = LabelledMap(occ, resolution=0.1)
    assert cast(m, [[-0.5, 1.03, 0.0]], n_beams=1, angle_min=0.0)[0, 0] == (
        pytest.approx(0.5, rel=1e-12))
    # from behind the map's right edge, looking back (-x): the wall at column 5
    scans = cast(m, [[2.7, 1.03, np.pi]], n_beams=1, angle_min=0.0)
    assert scans[0, 0] == pytest.approx(2.7 - 0.6, rel=1e-12)


def test_poses_far_outside_the_map():
    occ = square_room(5)
    m = LabelledMap(occ, resolution=0.1)  # 1.2 m square with walls
    far = 1e12
    scans = cast(m, [[-far, 0.55, 0.0]], n_beams=2, angle_min=0.0,
                 max_range=2 * far)
    assert scans[0, 0] == pytest.approx(far, rel=1e-12)  # the outer face of the wall
    assert scans[0, 1] == 2 * far  # facing away
    # finite but huge coordinates miss the map and terminate
    huge = cast(m, [[1e300, -1e300, 1.0]], n_beams=8, max_range=1e300)
    np.testing.assert_array_equal(huge, 1e300)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
@pytest.mark.parametrize("column", [0, 1, 2])
def test_non_finite_poses_raise(bad, column):
    m = LabelledMap(square_room(5), resolution=0.1)
    poses = np.array([[0.5, 0.5, 0.0], [0.6, 0.6, 0.1], [0.4, 0.5, 0.2]])
    poses[1, column] = bad
    with pytest.raises(ValueError, match="poses must be finite.*pose 1"):
        cast(m, poses, n_beams=8)


def test_nan_heading_with_infinite_range_raises_instead_of_hanging():
    m = LabelledMap(square_room(5), resolution=0.1)
    with pytest.raises(ValueError, match="poses must be finite"):
        cast(m, [[0.5, 0.5, np.nan]], n_beams=8, max_range=10.0)
    with pytest.raises(ValueError, match="max_range"):
        cast(m, [[0.5, 0.5, np.nan]], n_beams=8, max_range=np.inf)
    with pytest.raises(ValueError, match="max_range"):
        cast(m, [[0.5, 0.5, 0.0]], n_beams=8, max_range=np.inf)


@pytest.mark.parametrize("angle_min", [np.nan, np.inf])
def test_non_finite_angles_raise(angle_min):
    m = LabelledMap(square_room(5), resolution=0.1)
    with pytest.raises(ValueError, match="angles must be finite.*angle_min"):
        cast(m, [[0.5, 0.5, 0.0]], n_beams=8, angle_min=angle_min)


def test_cast_rays_validates_whatever_the_caller():
    from skboostrange.maps._raycast import cast_rays

    blocked = np.zeros((4, 4), dtype=np.uint8)
    ok = dict(gx=[1.5], gy=[1.5], theta=[0.0], angles=[0.0, 1.0], max_t=3.0, scale=0.1)
    np.testing.assert_allclose(cast_rays(blocked, **ok), 0.3)
    for key, value, match in [
        ("gx", [np.nan], "poses must be finite"),
        ("gy", [np.inf], "poses must be finite"),
        ("theta", [-np.inf], "poses must be finite"),
        ("angles", [0.0, np.nan], "angles must be finite.*beam 1"),
        ("max_t", np.inf, "max_range"),
        ("max_t", np.nan, "max_range"),
        ("max_t", -1.0, "max_range"),
        ("scale", np.nan, "resolution"),
        ("scale", 0.0, "resolution"),
        ("gy", [1.0, 2.0], "same length"),
        ("theta", [1.7e308], "overflows"),
    ]:
        args = dict(ok, **{key: value})
        if key == "theta" and value == [1.7e308]:
            args["angles"] = [1.7e308]
        with pytest.raises(ValueError, match=match):
            cast_rays(blocked, **args)
    with pytest.raises(ValueError, match="2-D"):
        cast_rays(np.zeros(4, dtype=np.uint8), **ok)
    # no poses or no beams: an empty result
    assert cast_rays(blocked, [], [], [], [0.0], 3.0, 1.0).shape == (0, 1)


def test_against_exact_reference_with_poses_outside():
    from skboostrange.maps._raycast import cast_rays

    rng = np.random.RandomState(0)
    blocked = (rng.uniform(size=(15, 23)) < 0.15).astype(np.uint8)
    blocked[5:10, 8:14] = 0  # some free space
    angles = 0.123 + 2 * np.pi * np.arange(29) / 29
    # inside, on the free block, and outside on every side and corner
    gx = np.array([10.3, 11.7, -3.2, 27.4, 11.1, 12.9, -4.4, 30.2, -0.6])
    gy = np.array([7.6, 6.2, 7.3, 8.8, -5.1, 19.7, -2.9, 17.3, 16.1])
    theta = rng.uniform(-np.pi, np.pi, len(gx))
    for max_t in (4.0, 60.0):
        got = cast_rays(blocked, gx, gy, theta, angles, max_t, 1.0, 1)
        for i in range(len(gx)):
            np.testing.assert_allclose(
                got[i], exact_ranges(blocked, gx[i], gy[i], theta[i] + angles, max_t),
                rtol=1e-10, atol=1e-10)
    assert 0.3 < (got < 60.0).mean() < 0.9  # hits and misses both occur


def test_long_cast_is_interruptible():
    import signal

    from skboostrange.maps._raycast import cast_rays

    class Interrupted(Exception):
        pass

    def handler(signum, frame):
        raise Interrupted

    blocked = np.zeros((3000, 3000), dtype=np.uint8)  # no walls: rays cross the grid
    n = 20000  # about 2e10 cell visits: minutes of work if it could not be stopped
    centre = np.full(n, 1500.5)
    angles = 0.1 + 2 * np.pi * np.arange(360) / 360
    old = signal.signal(signal.SIGALRM, handler)
    try:
        signal.setitimer(signal.ITIMER_REAL, 0.3)
        with pytest.raises(Interrupted):
            cast_rays(blocked, centre, centre, np.zeros(n), angles, 1e7, 1.0, 1)
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


@pytest.mark.parametrize("heading", [0.0, 1.234, -3.0])
def test_one_heading_for_all_poses_gives_the_per_ray_ranges(heading):
    # poses sharing a heading take the beams' directions computed once; one pose with
    # another heading sends the whole call through the per-ray cosines
    from skboostrange.maps import _raycast

    rng = np.random.default_rng(3)
    occ = (rng.random((50, 70)) < 0.08).astype(np.uint8)
    gx, gy = rng.uniform(-5, 75, 400), rng.uniform(-5, 55, 400)
    angles = np.concatenate([rng.uniform(-7, 7, 50), np.arange(8) * np.pi / 4])
    same = _raycast.cast_rays(occ, gx, gy, np.full(400, heading), angles, 90.0, 0.05, 2)
    theta = np.full(401, heading)
    theta[-1] = heading + 0.5
    mixed = _raycast.cast_rays(occ, np.r_[gx, 10.0], np.r_[gy, 10.0], theta, angles,
                               90.0, 0.05, 2)
    np.testing.assert_array_equal(same, mixed[:400])
    assert np.isfinite(same).all() and (same < 90 * 0.05).any()


def _reference_cast(blocked, gx, gy, angle, max_t):
    # the grid traversal of one ray in plain Python, with the kernel's floating-point
    # operations in the kernel's order: the ranges must agree to the bit
    h, w = blocked.shape
    dx, dy = np.cos(angle), np.sin(angle)
    t0 = 0.0
    if 0 <= gx < w and 0 <= gy < h:
        ix, iy = int(np.floor(gx)), int(np.floor(gy))
    else:
        slabs = []
        for g, d, size in ((gx, dx, w), (gy, dy, h)):
            if d > 0:
                slabs.append((-g / d, (size - g) / d))
            elif d < 0:
                slabs.append(((size - g) / d, -g / d))
            elif 0 <= g < size:
                slabs.append((-np.inf, np.inf))
            else:
                return max_t
        t0, t1 = max(slabs[0][0], slabs[1][0]), min(slabs[0][1], slabs[1][1])
        if not t0 < t1 or t1 <= 0:
            return max_t
        t0 = max(t0, 0.0)
        if t0 >= max_t:
            return max_t
        ex, ey = gx + t0 * dx, gy + t0 * dy
        ix = 0 if ex < 0 else (w - 1 if ex >= w else int(np.floor(ex)))
        iy = 0 if ey < 0 else (h - 1 if ey >= h else int(np.floor(ey)))
    if blocked[iy, ix]:
        return t0

    def axis(g, i, d):
        if d > 0:
            return 1, 1.0 / d, (i + 1 - g) * (1.0 / d)
        if d < 0:
            return -1, -1.0 / d, (g - i) * (-1.0 / d)
        return 0, np.inf, np.inf

    sx, tdx, tmx = axis(gx, ix, dx)
    sy, tdy, tmy = axis(gy, iy, dy)
    while True:
        if tmx < tmy:
            t, ix, tmx = tmx, ix + sx, tmx + tdx
        else:
            t, iy, tmy = tmy, iy + sy, tmy + tdy
        if not t <= max_t or not (0 <= ix < w and 0 <= iy < h):
            return max_t
        if blocked[iy, ix]:
            return max(t, t0)


@pytest.mark.parametrize("avx2", [True, False], ids=["four-rays", "one-ray"])
def test_ranges_equal_a_plain_traversal_to_the_bit(avx2):
    # four rays in flight (AVX2) or one at a time: every range equals the traversal of
    # its ray alone, for poses inside, on the edge of and outside the grid, rays that
    # end at once (a blocked start, missing the grid) and beams along the axes
    from skboostrange.maps import _raycast

    rng = np.random.default_rng(11)
    blocked = (rng.random((23, 31)) < 0.06).astype(np.uint8)
    blocked[5:9, 12] = 7  # any non-zero value blocks
    gx = np.r_[rng.uniform(-10, 41, 60), 0.0, 31.0, 12.5, 15.0]
    gy = np.r_[rng.uniform(-10, 33, 60), 0.0, 23.0, 6.5, 11.0]
    angles = np.r_[rng.uniform(-4, 4, 37), np.arange(4) * np.pi / 2]
    previous = _raycast._use_avx2(avx2)
    try:
        for theta in (np.zeros(len(gx)), rng.uniform(-3, 3, len(gx))):
            got = _raycast.cast_rays(blocked, gx, gy, theta, angles, 25.0, 0.5, 2)
            for i in range(len(gx)):
                expected = [_reference_cast(blocked, gx[i], gy[i], theta[i] + a, 25.0)
                            for a in angles]
                np.testing.assert_array_equal(got[i], 0.5 * np.asarray(expected))
    finally:
        _raycast._use_avx2(previous)
    assert (got < 12.5).any() and (got == 12.5).any() and (got == 0).any()


def test_four_rays_at_a_time_give_the_ranges_of_one_at_a_time():
    from skboostrange.maps import _raycast

    if not _raycast.HAVE_AVX2:
        pytest.skip("the four-ray traversal needs AVX2")
    rng = np.random.default_rng(2)
    blocked = (rng.random((300, 400)) < 0.01).astype(np.uint8)
    blocked[:, 200] = 1
    blocked[150, :] = 1
    gx, gy = rng.uniform(-20, 420, 500), rng.uniform(-20, 320, 500)
    angles = -np.pi + 2 * np.pi * np.arange(361) / 361
    out = []
    for on in (True, False):
        previous = _raycast._use_avx2(on)
        try:
            out.append(_raycast.cast_rays(blocked, gx, gy, np.zeros(500), angles, 250.0,
                                          0.05, 2))
        finally:
            _raycast._use_avx2(previous)
    np.testing.assert_array_equal(out[0], out[1])
    assert (out[0] < 250 * 0.05).mean() > 0.5
