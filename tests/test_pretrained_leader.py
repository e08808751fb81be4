"""The shipped leader model: a pipeline from the track table to good/bad leader."""

import json
from importlib import resources

import numpy as np
import pytest

pytest.importorskip("skops.io")

from skboostrange.datasets import load_pedestrian_tracks, make_leader_tracks  # noqa: E402
from skboostrange.pretrained import available_pretrained, load_pretrained  # noqa: E402
from skboostrange.pretrained import _train_leader  # noqa: E402

ROOT = resources.files("skboostrange.pretrained")


@pytest.fixture(scope="module")
def model():
    assert "leader" in available_pretrained()
    return load_pretrained("leader")


@pytest.fixture(scope="module")
def record():
    return json.loads((ROOT / "leader.json").read_text())


def test_file_is_small():
    assert (ROOT / "leader.skops").stat().st_size <= 200 * 1024


def test_predicts_good_or_bad_with_probabilities(model):
    sim = make_leader_tracks(n_runs=6, random_state=3)
    sim = sim.assign(extra_column="ignored", another=1.5)  # extra columns are ignored
    proba = model.predict_proba(sim)
    pred = model.predict(sim)
    assert sorted(model.classes_) == ["bad", "good"]
    assert set(pred) <= {"good", "bad"}
    np.testing.assert_allclose(proba.sum(axis=1), 1.0)
    good = list(model.classes_).index("good")
    np.testing.assert_array_equal(pred == "good", proba[:, good] > 0.5)
    # scripted runs of the kind it was trained on: most rows right
    assert np.mean(pred == sim["label"].to_numpy()) > 0.85


def test_input_without_its_columns_is_named(model):
    import pandas as pd

    # a frame without the columns, with numbered columns, missing one, and an array:
    # errors from the features that name what is missing, not from inside sklearn
    sim = make_leader_tracks(n_runs=1, random_state=3)
    for X, error, message in (
            (pd.DataFrame(), ValueError, "missing the column.*track_id"),
            (pd.DataFrame(np.ones((3, 9))), ValueError, "missing the column.*robot_vy"),
            (sim.drop(columns=["robot_theta"]), ValueError, "robot_theta='robot_theta'"),
            (np.ones((3, 9)), TypeError, "needs named columns")):
        for method in (model.predict, model.predict_proba):
            with pytest.raises(error, match=message):
                method(X)


def test_reproduces_the_recorded_real_scene_figures(model, record, shared_data):
    # the real tracks are read from files, so the shipped model must give its
    # recorded figures to the last digits on any machine
    got = _train_leader.real_auc(model, load_pedestrian_tracks(shared_data))
    assert sorted(got.index) == sorted(record["validation"])
    for scene in got.index:
        for col in got.columns:
            assert got.loc[scene, col] == pytest.approx(
                record["validation"][scene][f"with crowds: {col}"], abs=1e-9)


def test_classifies_the_simulated_check_subset(model, record):
    # the crowd simulator rounds its state to a grid, so that a seeded run is the
    # same run on every machine (test_crowd): the check subset's rows and figures
    # are the recorded ones
    got = _train_leader.check_subset(model, record["config"])
    rec = record["subset"]
    assert got["n_rows"] == rec["n_rows"]
    assert got["predicted_good"] == rec["predicted_good"]
    assert got["accuracy"] == pytest.approx(rec["accuracy"], abs=1e-12)
    assert got["mean_proba_good"] == pytest.approx(rec["mean_proba_good"], rel=1e-9)


def test_recorded_real_scene_figures(record):
    val = record["validation"]
    for scene in ("ucy_zara01", "ucy_zara02", "eth_hotel", "mean", "worst"):
        assert val[scene]["with crowds: roc_auc"] > 0.8
        assert 0.0 <= val[scene]["without crowds: roc_auc"] <= 1.0


def test_missing_column_is_named(model):
    sim = make_leader_tracks(n_runs=2, random_state=0).drop(columns=["robot_theta"])
    with pytest.raises(ValueError, match="robot_theta"):
        model.predict(sim)


def test_training_twice_gives_the_same_files(tmp_path, shared_data):
    # the whole chain, crowd simulation to skops bytes, is deterministic (a small
    # configuration of the shipped trainer; the full one is checked the same way
    # by rerunning python -m skboostrange.pretrained leader)
    small = dict(n_runs=6, n_crowd_runs=4, n_estimators=20)
    for name in ("a", "b"):
        _train_leader.train(tmp_path / name, data_home=shared_data, config=small)
    for suffix in ("skops", "json"):
        first = (tmp_path / "a" / f"leader.{suffix}").read_bytes()
        assert first == (tmp_path / "b" / f"leader.{suffix}").read_bytes()
    record = json.loads((tmp_path / "a" / "leader.json").read_text())
    assert record["config"]["n_crowd_runs"] == 4
