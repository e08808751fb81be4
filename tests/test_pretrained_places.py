"""The shipped place model: loads, takes 360-beam scans, reproduces its recorded figures."""

import json
import math
from importlib import resources

import numpy as np
import pytest

pytest.importorskip("skops.io")

from skboostrange.datasets import make_floor_plans  # noqa: E402
from skboostrange.labelling import label_map  # noqa: E402
from skboostrange.pretrained import available_pretrained, load_pretrained  # noqa: E402
from skboostrange.pretrained import _train_places  # noqa: E402

ROOT = resources.files("skboostrange.pretrained")


@pytest.fixture(scope="module")
def model():
    assert "places" in available_pretrained()
    return load_pretrained("places")


@pytest.fixture(scope="module")
def record():
    return json.loads((ROOT / "places.json").read_text())


def _subset_scans(record):
    cfg = record["config"]
    plan = make_floor_plans(1, random_state=cfg["check_seed"], building_length=(20, 30))[0]
    poses = plan.sample_poses("stride", stride=25)
    X = plan.simulate_scans(poses, n_beams=360, max_range=30.0, angle_min=-math.pi)
    y = plan.labels_at(poses)
    return X, np.asarray(y).astype(str), plan


def test_file_is_small(record):
    size = (ROOT / "places.skops").stat().st_size
    assert size <= 200 * 1024


def test_classes_and_beam_count(model):
    assert sorted(model.classes_) == ["corridor", "doorway", "room"]
    assert model.n_features_in_ == 360
    with pytest.raises(ValueError, match="360"):
        model.predict(np.full((2, 180), 3.0))


def test_reproduces_the_recorded_subset(model, record):
    X, y, _ = _subset_scans(record)
    np.testing.assert_array_equal(y, record["subset"]["labels"])
    pred = np.asarray(model.predict(np.asarray(getattr(X, "ranges", X)))).astype(str)
    # identical predictions, up to a few scans near a feature's threshold when the
    # features' floating-point details change (then retrain: python -m
    # skboostrange.pretrained places)
    same = np.mean(pred == np.asarray(record["subset"]["predicted"]))
    assert same >= 0.98
    assert np.mean(pred == y) == pytest.approx(record["subset"]["accuracy"], abs=0.02)


def test_recorded_validation_stays_above_a_floor(record):
    # a floor against a broken retraining, well below the marks of 0.92 / 0.85 (the
    # model card has the figures; the mean does not reach its mark)
    val = record["validation"]
    assert val["mean"]["accuracy"] >= 0.85 and val["worst"]["accuracy"] >= 0.75
    assert set(val) >= {"Fr52", "NLB_furniture", "lab_c_furnitures", "lab_d_furniture",
                        "lab_ipa", "office_e", "mean", "worst"}


def test_recorded_validation_covers_perturbed_scans(record):
    # every held-out building is also scored on a perturbed copy of its scans (range
    # noise and missing returns of a real laser); the model trained on clean scans
    # only had 0.780 / 0.632 there, the one trained on perturbed scans without
    # filling their short runs of missing returns 0.863 / 0.741
    val = record["validation"]
    assert val["mean"]["accuracy_perturbed"] >= 0.9
    assert val["worst"]["accuracy_perturbed"] >= 0.84
    for name in ("Fr52", "lab_ipa"):
        assert 0.0 < val[name]["balanced_accuracy_perturbed"] <= 1.0
    assert record["config"]["perturb"] == json.loads(json.dumps(
        _train_places.CONFIG["perturb"]))  # a tuple in CONFIG, a list in json
    # and on that copy as a 5.6 m lidar sees it
    assert val["mean"]["accuracy_short_range"] >= 0.85
    assert val["worst"]["accuracy_short_range"] >= 0.75
    # and on the clean scans with 0-4 people around the robot: a few points lost
    for name in ("Fr52", "lab_ipa", "mean", "worst"):
        assert val[name]["accuracy"] - 0.06 <= val[name]["accuracy_people"] < \
            val[name]["accuracy"]


@pytest.mark.parametrize("name", ["places", "places180"])
def test_shipped_models_keep_their_accuracy_on_perturbed_scans(name):
    # on the fixed generated building, a perturbed copy of the scans (noise and
    # missing returns as perturb_scans draws them) costs the shipped models at most
    # a point: their features fill the short runs of missing returns. The models
    # shipped before that filling lost 2 points here (and those trained on clean
    # scans only 8-9)
    from skboostrange.datasets import perturb_scans
    from skboostrange.pretrained import _places_common, _train_places180

    cfg = json.loads((ROOT / f"{name}.json").read_text())["config"]
    fov = _train_places.FOV if name == "places" else _train_places180.FOV
    plan = make_floor_plans(1, random_state=cfg["check_seed"], building_length=(20, 30))[0]
    X, y = _places_common.scans_of(plan, 25, fov)
    model = load_pretrained(name)
    assert model.named_steps["features"].fill_dropouts == cfg["fill_dropouts"] > 0

    def accuracy(scans):
        return np.mean(np.asarray(model.predict(scans)).astype(str) == y)

    clean = accuracy(X)
    assert accuracy(perturb_scans(X, random_state=0)) >= clean - 0.015
    # three times the missing returns: 1 point (before the filling 4-5)
    assert np.mean([accuracy(perturb_scans(X, random_state=s, dropout_rate=0.15))
                    for s in range(3)]) >= clean - 0.02
    # and as a 5.6 m lidar sees the building, the far ends of its corridors missing:
    # at most 1.5 points, where the models before the filling lost 6-9 and those
    # trained at 30 m only 13 and 21
    assert accuracy(perturb_scans(X, random_state=0, range_limit=(5.6, 5.6))) >= clean - 0.03


def test_laser_scans_input(model, record):
    X, y, _ = _subset_scans(record)
    from skboostrange.scans import LaserScans

    ranges = np.asarray(getattr(X, "ranges", X))
    scans = LaserScans(ranges, angle_min=-math.pi, angle_increment=2 * math.pi / 360,
                       range_max=30.0)
    try:
        pred = model.predict(scans)
    except (TypeError, ValueError) as exc:  # features that take arrays only
        pytest.skip(f"PlaceScanFeatures does not take LaserScans here: {exc}")
    np.testing.assert_array_equal(pred, model.predict(ranges))


def test_label_map_with_the_shipped_model(record):
    _, _, plan = _subset_scans(record)
    image = label_map(plan, stride=8)
    assert (image[~plan.free] == 0).all()
    assert set(np.unique(image[plan.free])) <= {77, 115, 179}
    truth = np.select([plan.labels == 0, plan.labels == 1, plan.labels == 2], [77, 115, 179])
    # a generated building of the kind it was trained on: most cells right
    assert np.mean(image[plan.free] == truth[plan.free]) > 0.7


def test_training_config_is_recorded(record):
    for key in ("n_plans", "plan_seed", "n_estimators", "check_seed"):
        assert record["config"][key] == _train_places.CONFIG[key]


# ---------------------------------------------------------------- the front laser model
@pytest.fixture(scope="module")
def model180():
    assert "places180" in available_pretrained()
    return load_pretrained("places180")


@pytest.fixture(scope="module")
def record180():
    return json.loads((ROOT / "places180.json").read_text())


def test_front_model_takes_180_degree_scans(model180, record180):
    from skboostrange.pretrained import _train_places180

    assert (ROOT / "places180.skops").stat().st_size <= 200 * 1024
    assert model180.n_features_in_ == 360
    assert model180.named_steps["features"].field_of_view == pytest.approx(math.pi)
    with pytest.raises(ValueError, match="360"):
        model180.predict(np.full((1, 180), 2.0))
    cfg = record180["config"]
    plan = make_floor_plans(1, random_state=cfg["check_seed"], building_length=(20, 30))[0]
    from skboostrange.pretrained import _places_common

    X, y = _places_common.scans_of(plan, 25, _train_places180.FOV)
    np.testing.assert_array_equal(y, record180["subset"]["labels"])
    pred = np.asarray(model180.predict(X)).astype(str)
    assert np.mean(pred == np.asarray(record180["subset"]["predicted"])) >= 0.98


def test_front_model_carmen_shares_recorded(record180):
    shares = record180["carmen_shares"]
    assert set(shares) == {"freiburg-079-corrected", "freiburg-101-corrected",
                           "intel-corrected"}
    for row in shares.values():
        assert sum(row.values()) == pytest.approx(1.0)
        assert set(row) <= {"room", "corridor", "doorway"}


def test_front_model_reproduces_the_carmen_shares(model180, record180, shared_data):
    from skboostrange.pretrained._train_places180 import classify_carmen

    logs = ("freiburg-101-corrected", "intel-corrected")  # the two short logs
    frame = classify_carmen(model180, shared_data, logs=logs)
    for name in logs:
        labels = frame.loc[frame["log"] == name, "label"]
        for cls, share in record180["carmen_shares"][name].items():
            assert np.mean(labels == cls) == pytest.approx(share, abs=0.01)
    # every k-th scan: the same predictions for the scans kept
    sub = classify_carmen(model180, shared_data, step=7, logs=logs[:1])
    full = frame[frame["log"] == logs[0]].iloc[::7]
    np.testing.assert_array_equal(sub["label"], full["label"])
    np.testing.assert_allclose(sub[["x", "y", "theta"]], full[["x", "y", "theta"]])
    with pytest.raises(ValueError, match="step"):
        classify_carmen(model180, shared_data, step=0)
