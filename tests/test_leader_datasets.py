import numpy as np
import pandas as pd
import pytest

from skboostrange.datasets import (
    LEADER_SITUATION_NAMES,
    LEADER_SITUATIONS,
    load_pedestrian_tracks,
    make_leader_tracks,
)
from skboostrange.features import LeaderTrackFeatures


def test_simulator_structure_and_labels():
    frame = make_leader_tracks(n_runs=12, random_state=0)
    assert list(frame.columns) == [
        "run", "track_id", "situation", "t", "x", "y", "robot_x", "robot_y",
        "robot_theta", "robot_vx", "robot_vy", "label",
    ]
    assert np.isfinite(frame.select_dtypes("number").to_numpy()).all()
    per_run = frame.groupby("run")
    assert per_run["situation"].nunique().eq(1).all()
    assert (frame.groupby("run")["situation"].first().to_numpy()
            == np.array([LEADER_SITUATIONS[r % 6] for r in range(12)])).all()
    # times increase within a run, first observation at t = 0
    assert per_run["t"].apply(lambda t: (np.diff(t) > 0).all()).all()
    assert (per_run["t"].min() == 0).all()
    labels = frame.groupby("situation")["label"]
    assert (labels.apply(set)["gd"] == {"good"})
    for s in ("nm", "od"):
        assert labels.apply(set)[s] == {"bad"}
    # one scripted good -> bad transition, never back
    for s in ("as", "fr", "st"):
        for _, run in frame[frame["situation"] == s].groupby("run"):
            good = (run["label"] == "good").to_numpy()
            assert good[0] and not good[-1]
            assert np.all(np.diff(good.astype(int)) <= 0)
    bad = (frame["label"] == "bad").mean()
    assert 0.25 < bad < 0.5  # the paper has 37 %


def test_simulator_reproducible_and_seeded():
    a = make_leader_tracks(n_runs=6, random_state=3)
    b = make_leader_tracks(n_runs=6, random_state=3)
    c = make_leader_tracks(n_runs=6, random_state=4)
    pd.testing.assert_frame_equal(a, b)
    assert not a[["x", "y"]].equals(c[["x", "y"]])


def test_simulator_robot_velocity_matches_poses_and_heading():
    frame = make_leader_tracks(n_runs=6, dropout=0.0, random_state=1)
    for _, run in frame.groupby("run"):
        dt = np.diff(run["t"])
        vx = np.diff(run["robot_x"]) / dt
        vy = np.diff(run["robot_y"]) / dt
        # Euler integration: the step from k to k+1 uses the speed and heading after
        # the update, equal to the next row's velocity for a constant step
        np.testing.assert_allclose(vx, run["robot_vx"].to_numpy()[1:], atol=0.2)
        np.testing.assert_allclose(vy, run["robot_vy"].to_numpy()[1:], atol=0.2)
        speed = np.hypot(run["robot_vx"], run["robot_vy"])
        assert speed.max() <= 1.4 + 1e-9


def test_simulator_situations_have_their_geometry():
    frame = make_leader_tracks(n_runs=24, position_noise=0.0, dropout=0.0, random_state=2)
    feats = LeaderTrackFeatures(smoother="diff").set_output(transform="pandas")
    F = feats.fit_transform(frame)
    F["situation"], F["label"], F["t"] = frame["situation"], frame["label"], frame["t"]
    good = F[F["label"] == "good"]
    # a good leader is ahead, near, and walks the robot's way
    assert good["distance"].between(0.5, 3.5).mean() > 0.95
    assert (good["relative_heading"].abs() < np.pi / 4).mean() > 0.95
    od = F[F["situation"] == "od"]
    assert (od["relative_heading"].abs() > 3 * np.pi / 4).mean() > 0.9
    nm = F[(F["situation"] == "nm") & (F["t"] > 0.15)]
    assert nm["speed"].max() < 0.1
    last = F.groupby(frame["run"]).tail(5)
    aside = last[last["situation"] == "as"]
    assert (aside["lateral_displacement"].abs() > 0.5).mean() > 0.8
    stopped = last[last["situation"] == "st"]
    assert stopped["speed"].median() < 0.1
    fast = F[(F["situation"] == "fr") & (F["label"] == "bad")].groupby(frame["run"]).tail(3)
    assert fast["speed"].min() > 1.7


def test_simulator_noise_level():
    clean = make_leader_tracks(n_runs=6, position_noise=0.0, dropout=0.0, random_state=5)
    noisy = make_leader_tracks(n_runs=6, position_noise=0.05, dropout=0.0, random_state=5)
    # same seed, same scripted motion: the difference is the noise
    assert clean.shape == noisy.shape
    err = np.hypot(noisy["x"] - clean["x"], noisy["y"] - clean["y"])
    assert 0.04 < np.sqrt(np.mean(err**2) / 2) < 0.08  # white 0.05 plus bias 0.025


def test_simulator_dropout_gives_gaps():
    frame = make_leader_tracks(n_runs=6, dropout=0.2, random_state=0)
    gaps = frame.groupby("run")["t"].diff().dropna()
    assert (gaps > 0.15).mean() > 0.1


@pytest.mark.parametrize("kwargs", [
    {"n_runs": 0}, {"situations": ["zz"]}, {"dt": 0.0}, {"dropout": 1.0},
    {"position_noise": -1.0}, {"corridor_width": 1.0},
])
def test_simulator_bad_parameters(kwargs):
    with pytest.raises(ValueError):
        make_leader_tracks(**kwargs)


def test_simulator_subset_of_situations():
    frame = make_leader_tracks(n_runs=4, situations=["od", "gd"], random_state=0)
    assert list(frame.groupby("run")["situation"].first()) == ["od", "gd", "od", "gd"]


def _write_scene(root, name, rows, groups=""):
    d = root / "tracks" / name
    d.mkdir(parents=True)
    np.savetxt(d / "obsmat.txt", np.asarray(rows, dtype=float))
    (d / "groups.txt").write_text(groups)


def test_pedestrian_loader_follower_rule(tmp_path):
    # pedestrian 1 walks +x at 1 m/s for 8 s; pedestrian 2 stands; 3 walks with 1
    rows = []
    for k in range(21):
        f = 10 * k
        rows.append([f, 1, 1.0 * 0.4 * k, 0, 0.0, 1.0, 0, 0.0])
        rows.append([f, 2, 5.0, 0, 2.0, 0.0, 0, 0.0])
        rows.append([f, 3, 1.0 * 0.4 * k, 0, 0.5, 1.0, 0, 0.0])
    _write_scene(tmp_path, "ucy_zara01", rows, groups="1 3\n")
    frame = load_pedestrian_tracks(tmp_path, scenes="ucy_zara01", delay=1.2, radius=10.0)
    runs = frame.groupby("leader_id")["run"].first()
    assert sorted(runs.index) == [1, 3]  # 2 stands still: not a leader
    lead = frame[(frame["leader_id"] == 1) & frame["is_leader"]]
    # the robot is the leader's position 3 steps (1.2 s) earlier, facing +x
    np.testing.assert_allclose(lead["x"] - lead["robot_x"], 1.2)
    np.testing.assert_allclose(lead["robot_theta"], 0.0)
    np.testing.assert_allclose(lead["robot_vx"], 1.0)
    assert lead["t"].min() == pytest.approx(1.2) and len(lead) == 18
    grp = frame[(frame["leader_id"] == 1) & (frame["ped_id"] == 3)]
    assert grp["same_group"].all()
    assert not frame.loc[frame["ped_id"] == 2, "same_group"].any()
    F = LeaderTrackFeatures().set_output(transform="pandas").fit_transform(frame)
    assert np.isfinite(F.to_numpy()).all()
    lf = F[(frame["leader_id"] == 1) & frame["is_leader"]]
    np.testing.assert_allclose(lf["distance"], 1.2, atol=1e-9)


def test_pedestrian_loader_errors(tmp_path):
    with pytest.raises(ValueError, match="scenes"):
        load_pedestrian_tracks(tmp_path, scenes=["nowhere"])
    with pytest.raises(FileNotFoundError):
        load_pedestrian_tracks(tmp_path, scenes=["eth_hotel"])


def test_pedestrian_loader_real_data(shared_data):
    frame = load_pedestrian_tracks(shared_data, scenes=["ucy_zara01"])
    assert len(frame) > 1000
    assert frame["is_leader"].any() and frame["same_group"].any()
    assert frame.groupby("track_id")["t"].apply(lambda t: t.is_unique).all()
    F = LeaderTrackFeatures(smoother="given").set_output(transform="pandas").fit_transform(frame)
    assert np.isfinite(F.to_numpy()).all()
    # the followed pedestrian walks ahead of the follower, in its direction
    lead = F[frame["is_leader"].to_numpy()]
    assert lead["sagittal_displacement"].median() > 0.5
    assert lead["relative_heading"].abs().median() < 0.3


def test_every_situation_has_a_name():
    assert tuple(LEADER_SITUATION_NAMES) == LEADER_SITUATIONS
    assert LEADER_SITUATION_NAMES["gd"] == "good leader"
    assert len(set(LEADER_SITUATION_NAMES.values())) == len(LEADER_SITUATIONS)
