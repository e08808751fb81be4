"""Property-based tests of the ray caster on random grids, poses and angles.

The number of examples comes from the active hypothesis profile.
"""

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, assume, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402
from hypothesis.extra.numpy import arrays  # noqa: E402

from skboostrange.maps import LabelledMap  # noqa: E402
from skboostrange.maps._raycast import cast_rays  # noqa: E402

from test_raycast import exact_ranges, ranges_of  # noqa: E402

SETTINGS = settings(deadline=None, suppress_health_check=[HealthCheck.too_slow])


@st.composite
def grids(draw, max_side=12):
    h = draw(st.integers(1, max_side))
    w = draw(st.integers(1, max_side))
    return draw(arrays(np.uint8, (h, w), elements=st.sampled_from([0, 0, 0, 1])))


def generic(draw, lo, hi):
    """A float in [lo, hi] moved off the simple values (integers, halves) that put
    rays exactly through cell corners, where either neighbour is a correct answer."""
    return draw(st.floats(lo, hi, allow_nan=False)) + 0.0123456789 * np.sqrt(2)


any_float = st.floats(allow_nan=True, allow_infinity=True)


@SETTINGS
@given(blocked=grids(), gx=any_float, gy=any_float, theta=any_float,
       angle=any_float, max_t=any_float)
def test_only_value_errors_and_bounded_finite_ranges(blocked, gx, gy, theta, angle,
                                                     max_t):
    try:
        out = cast_rays(blocked, [gx], [gy], [theta], [angle, angle + 1.0], max_t, 0.5)
    except ValueError as exc:
        assert any(word in str(exc) for word in ("poses", "angles", "max_range"))
        return
    assert np.isfinite([gx, gy, theta, angle, max_t]).all() and max_t > 0
    assert out.shape == (1, 2)
    assert np.isfinite(out).all()
    assert (out >= 0).all() and (out <= 0.5 * max_t).all()


@SETTINGS
@given(data=st.data(), blocked=grids(), n_beams=st.integers(3, 40),
       max_t=st.floats(0.5, 40.0))
def test_matches_the_exact_reference_inside_and_outside(data, blocked, n_beams, max_t):
    h, w = blocked.shape
    gx = generic(data.draw, -10.0, w + 10.0)
    gy = generic(data.draw, -10.0, h + 10.0)
    theta = generic(data.draw, -4.0, 4.0)
    angles = 2 * np.pi * np.arange(n_beams) / n_beams
    got = cast_rays(blocked, [gx], [gy], [theta], angles, max_t, 1.0, 1)[0]
    expected = exact_ranges(blocked, gx, gy, theta + angles, max_t)
    np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-9)


@SETTINGS
@given(data=st.data(), blocked=grids(), n_beams=st.integers(3, 60),
       k=st.integers(-70, 70), res=st.sampled_from([0.05, 0.1, 1.0]))
def test_rotating_the_heading_by_k_beams_rolls_the_scan(data, blocked, n_beams, k, res):
    h, w = blocked.shape
    m = LabelledMap(blocked, resolution=res)
    x = res * generic(data.draw, -3.0, w + 3.0)
    y = res * generic(data.draw, -3.0, h + 3.0)
    theta = generic(data.draw, -3.2, 3.2)
    turned = theta + 2 * np.pi * k / n_beams
    base = ranges_of(m.simulate_scans([[x, y, theta]], n_beams=n_beams, max_range=30 * res))
    rot = ranges_of(m.simulate_scans([[x, y, turned]], n_beams=n_beams, max_range=30 * res))
    np.testing.assert_allclose(rot[0], np.roll(base[0], -k), rtol=1e-9, atol=1e-9)


@SETTINGS
@given(data=st.data(), blocked=grids(), n_threads=st.sampled_from([1, 2]))
def test_thread_count_does_not_change_the_ranges(data, blocked, n_threads):
    h, w = blocked.shape
    n = data.draw(st.integers(1, 30))
    gx = np.array([generic(data.draw, -2.0, w + 2.0) for _ in range(n)])
    gy = np.array([generic(data.draw, -2.0, h + 2.0) for _ in range(n)])
    theta = np.array([generic(data.draw, -4.0, 4.0) for _ in range(n)])
    angles = np.linspace(-np.pi, np.pi, 17, endpoint=False)
    serial = cast_rays(blocked, gx, gy, theta, angles, 25.0, 1.0, 1)
    np.testing.assert_array_equal(
        cast_rays(blocked, gx, gy, theta, angles, 25.0, 1.0, n_threads), serial)


@SETTINGS
@given(blocked=grids(max_side=6),
       pos=st.tuples(st.floats(-1e300, 1e300), st.floats(-1e300, 1e300)),
       theta=st.floats(-1e6, 1e6), max_t=st.floats(1e-300, 1e300))
def test_extreme_finite_poses_terminate_with_bounded_ranges(blocked, pos, theta, max_t):
    assume(max_t > 0)
    out = cast_rays(blocked, [pos[0]], [pos[1]], [theta], [0.0, 2.0, 4.0], max_t, 1.0)
    assert np.isfinite(out).all() and (out >= 0).all() and (out <= max_t).all()
