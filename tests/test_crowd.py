"""The social-force model and the crowd mode of make_leader_tracks."""

import numpy as np
import pytest

from skboostrange.datasets import make_leader_tracks
from skboostrange.datasets import _crowd, _leader
from skboostrange.datasets._crowd import CROWD_ROLES, SocialForce, snap
from skboostrange.features import LeaderTrackFeatures


def test_free_walker_relaxes_exponentially():
    sf = SocialForce(tau=0.5)
    pos, vel = np.zeros((1, 2)), np.zeros((1, 2))
    desired = np.array([[1.2, 0.0]])
    h = 0.001
    for _ in range(int(1.0 / h)):
        pos, vel = sf.step(pos, vel, desired, np.array([0.3]), h)
    expected = 1.2 * (1 - np.exp(-1.0 / 0.5))
    assert vel[0, 0] == pytest.approx(expected, rel=2e-3)
    # the distance walked integrates the same law
    walked = 1.2 * (1.0 - 0.5 * (1 - np.exp(-1.0 / 0.5)))
    assert pos[0, 0] == pytest.approx(walked, rel=3e-3)


def test_isotropic_repulsion_is_symmetric_and_exponential():
    sf = SocialForce(anisotropy=1.0, strength=2.1, reach=0.3)
    pos = np.array([[0.0, 0.0], [0.6, 0.8]])  # distance 1
    radius = np.array([0.25, 0.3])
    acc = sf.acceleration(pos, np.zeros((2, 2)), np.zeros((2, 2)), radius)
    np.testing.assert_allclose(acc[0], -acc[1])
    mag = 2.1 * np.exp((0.55 - 1.0) / 0.3)
    np.testing.assert_allclose(acc[1], mag * np.array([0.6, 0.8]))


def test_anisotropy_weakens_people_behind():
    sf = SocialForce(anisotropy=0.35)
    vel = np.array([[1.0, 0.0], [0.0, 0.0]])
    radius = np.full(2, 0.3)
    ahead = sf.acceleration(np.array([[0.0, 0.0], [1.0, 0.0]]), vel, vel, radius)[0]
    behind = sf.acceleration(np.array([[0.0, 0.0], [-1.0, 0.0]]), vel, vel, radius)[0]
    assert abs(behind[0]) == pytest.approx(0.35 * abs(ahead[0]))


def test_walls_and_groups():
    sf = SocialForce()
    acc = sf.acceleration(np.array([[0.0, -1.2]]), np.zeros((1, 2)), np.zeros((1, 2)),
                          np.array([0.3]), walls=(-1.5, 1.5))
    assert acc[0, 1] > 0  # pushed away from the near (lower) wall
    far = np.array([[0.0, 0.0], [3.0, 0.0]])
    acc = sf.acceleration(far, np.zeros((2, 2)), np.zeros((2, 2)), np.full(2, 0.3),
                          groups=np.array([0, 0]))
    alone = sf.acceleration(far, np.zeros((2, 2)), np.zeros((2, 2)), np.full(2, 0.3))
    pull = acc - alone
    np.testing.assert_allclose(pull[0], [1.5 * (1.5 - 0.6), 0.0])
    np.testing.assert_allclose(pull[1], -pull[0])


def test_counter_walkers_avoid_each_other():
    sf = SocialForce()
    pos = np.array([[0.0, 0.05], [10.0, -0.05]])
    vel = np.array([[1.2, 0.0], [-1.2, 0.0]])
    desired = vel.copy()
    closest = np.inf
    for _ in range(250):
        pos, vel = sf.step(pos, vel, desired, np.full(2, 0.25), 0.05, walls=(-2, 2))
        closest = min(closest, np.hypot(*(pos[0] - pos[1])))
    assert closest > 0.5  # they pass without touching (radii 0.25)
    assert pos[0, 0] > 8 and pos[1, 0] < 2


@pytest.fixture(scope="module")
def crowd():
    return make_leader_tracks(n_runs=6, crowd=True, corridor_width=(3, 6),
                              crossing_rate=0.3, random_state=1)


def test_crowd_labels_and_roles(crowd):
    assert set(crowd["role"]) <= set(CROWD_ROLES)
    assert {"leader", "counter_flow", "same_direction"} <= set(crowd["role"])
    good = crowd["label"] == "good"
    assert crowd.loc[good, "is_leader"].all()
    assert (crowd["is_leader"] == (crowd["role"] == "leader")).all()
    # leaders are good before their transition in following situations
    assert good.any() and (~good).sum() > good.sum()
    assert set(crowd["situation"]) <= {"gd", "as", "fr", "st"}


def test_crowd_sensor_limits(crowd):
    dx = crowd["x"] - crowd["robot_x"]
    dy = crowd["y"] - crowd["robot_y"]
    dist = np.hypot(dx, dy)
    assert dist.max() <= 8.0 + 0.3
    bearing = np.angle(np.exp(1j * (np.arctan2(dy, dx) - crowd["robot_theta"])))
    far = dist > 1.5  # the measurement noise moves the bearing of close people
    assert np.abs(bearing[far]).max() <= 0.75 * np.pi + 0.1


def test_track_breaks(crowd):
    # inside a track no gap exceeds max_gap; a person's consecutive tracks are apart
    dt = 0.1
    for _, track in crowd.groupby("track_id"):
        assert np.diff(track["t"].to_numpy()).max(initial=0) <= 0.5 + 1e-9 + dt / 2
    per = crowd.groupby(["run", "ped_id"])["track_id"].nunique()
    assert (per > 1).any()  # occlusions and leaving the view break some tracks
    for (run, ped), n in per[per > 1].items():
        rows = crowd[(crowd["run"] == run) & (crowd["ped_id"] == ped)]
        spans = rows.groupby("track_id")["t"].agg(["min", "max"]).sort_values("min")
        gaps = spans["min"].to_numpy()[1:] - spans["max"].to_numpy()[:-1]
        assert (gaps > 0.5).all()


def test_crowd_is_deterministic_and_has_features(crowd):
    again = make_leader_tracks(n_runs=6, crowd=True, corridor_width=(3, 6),
                               crossing_rate=0.3, random_state=1)
    np.testing.assert_allclose(again[["x", "y"]].to_numpy(), crowd[["x", "y"]].to_numpy())
    X = LeaderTrackFeatures().fit_transform(crowd)
    assert X.shape == (len(crowd), 24) and np.isfinite(X).all()


class _OtherLibm:
    """numpy, with exp, hypot and the trigonometric functions one ulp off.

    Stands in for another machine whose numpy or libm rounds these functions
    differently (every call, the worst case); everything else is numpy's.
    """

    _OFF = ("exp", "hypot", "arctan2", "arcsin", "cos", "sin", "sqrt")

    def __getattr__(self, name):
        fn = getattr(np, name)
        if name not in self._OFF:
            return fn

        def off(*args, **kwargs):
            out = fn(*args, **kwargs)
            return np.nextafter(out, np.inf) if np.ndim(out) else \
                np.float64(np.nextafter(out, np.inf))
        return off


def test_snap_is_an_exact_grid():
    x = np.array([0.0, 1e-7, 0.3, -12.345678901, 40.0 + 2.0 ** -21])
    s = snap(x)
    np.testing.assert_array_equal(s * 2.0 ** 20, np.rint(s * 2.0 ** 20))
    assert np.abs(s - x).max() <= 2.0 ** -21
    np.testing.assert_array_equal(snap(s), s)


@pytest.mark.parametrize("crowd_mode", [True, False])
def test_seeded_runs_do_not_follow_the_last_bits(monkeypatch, crowd_mode):
    # the social-force crowd is chaotic: without the state grid, one ulp of exp or
    # hypot per call sends a seeded run elsewhere (more rows, other positions)
    kwargs = dict(n_runs=2, crowd=crowd_mode, random_state=99)
    here = make_leader_tracks(**kwargs)
    monkeypatch.setattr(_crowd, "np", _OtherLibm())
    monkeypatch.setattr(_leader, "np", _OtherLibm())
    elsewhere = make_leader_tracks(**kwargs)
    assert len(elsewhere) == len(here)
    cols = ["t", "x", "y", "robot_x", "robot_y", "robot_theta", "robot_vx", "robot_vy"]
    np.testing.assert_array_equal(elsewhere[cols].to_numpy(), here[cols].to_numpy())
    assert (elsewhere["label"] == here["label"]).all()


def test_crowd_bad_parameters():
    with pytest.raises(ValueError, match="following situation"):
        make_leader_tracks(n_runs=2, crowd=True, situations=["nm"])
    with pytest.raises(ValueError, match="corridor_width"):
        make_leader_tracks(n_runs=2, crowd=True, corridor_width=(5, 3))
    with pytest.raises(ValueError, match="field_of_view"):
        make_leader_tracks(n_runs=2, crowd=True, field_of_view=7.0)
