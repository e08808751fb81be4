"""The shipped people detector: loads safely, small, reproduces its recorded figures."""

import importlib.util
import json
from importlib import resources

import numpy as np
import pytest
from sklearn.pipeline import Pipeline

pytest.importorskip("skops")

from skboostrange.datasets import make_people_scans  # noqa: E402
from skboostrange.features import CONTEXT_FEATURE_NAMES, SegmentFeatures  # noqa: E402
from skboostrange.pretrained import available_pretrained, load_pretrained  # noqa: E402
from skboostrange.pretrained import _train_people as tp  # noqa: E402
from skboostrange.scans import LaserScans, segment_scans  # noqa: E402

RECORD = json.loads((resources.files("skboostrange.pretrained")
                     / "people_validation.json").read_text())


@pytest.fixture(scope="module")
def model():
    return load_pretrained("people")


def test_recorded_validation_is_consistent():
    ap = RECORD["leave_one_domain_out"]["average_precision"]
    per = [v for k, v in ap.items() if k not in ("mean", "worst")]
    assert ap["mean"] == pytest.approx(np.mean(per))
    assert ap["worst"] == pytest.approx(min(per))
    assert 0 < RECORD["threshold"] < 1
    assert tp.shipped_threshold() == RECORD["threshold"]


def test_model_carries_its_threshold(model):
    assert model.detection_threshold_ == RECORD["threshold"]


def test_shipped_file_is_small_and_listed():
    assert "people" in available_pretrained()
    size = (resources.files("skboostrange.pretrained") / "people.skops").stat().st_size
    assert size <= 200_000


def test_model_is_the_documented_pipeline(model):
    assert isinstance(model, Pipeline)
    assert isinstance(model[0], SegmentFeatures)
    assert list(model[0].feature_names_) == RECORD["features"]
    assert list(model[0].features) == tp.PEOPLE_FEATURES
    assert model[0].context == tp.PEOPLE_CONTEXT
    assert model[0].beam_order == "counter-clockwise"
    own = list(tp.PEOPLE_FEATURES) + (list(CONTEXT_FEATURE_NAMES) if tp.PEOPLE_CONTEXT else [])
    assert RECORD["features"] == own
    assert model[-1].n_estimators == RECORD["n_estimators"]
    assert type(model[-1]).__name__ == RECORD["learner"]
    assert {k: model[-1].get_params()[k] for k in RECORD["learner_params"]} == \
        RECORD["learner_params"]
    assert isinstance(model[-1], type(tp.make_people_model()[-1]))
    assert list(model.classes_) == [0, 1]


def test_reproduces_the_recorded_figures_on_the_simulated_subsets(model):
    subsets = tp.check_subsets(data_home=None)
    from sklearn.metrics import average_precision_score
    for name in ("sim:lidar360_05deg", "sim:hokuyo_86deg"):
        segs, y = subsets[name]
        rec = RECORD["check_subsets"][name]
        assert len(y) == rec["n_segments"] and int(y.sum()) == rec["n_positive"]
        p = model.predict_proba(segs)[:, 1]
        assert average_precision_score(y, p) == pytest.approx(rec["average_precision"],
                                                              abs=1e-9)
        assert int((p >= RECORD["threshold"]).sum()) == rec["n_detected"]
        assert p.sum() == pytest.approx(rec["sum_proba"], rel=1e-9)


@pytest.mark.skipif(importlib.util.find_spec("rosbags") is None,
                    reason="the optional 'rosbags' package is not installed")
def test_reproduces_the_recorded_figures_on_a_real_bag(model, shared_data):
    segs, y = tp.check_subsets(shared_data)["positive_2"]
    rec = RECORD["check_subsets"]["positive_2"]
    from sklearn.metrics import average_precision_score
    assert len(y) == rec["n_segments"] and int(y.sum()) == rec["n_positive"]
    p = model.predict_proba(segs)[:, 1]
    assert average_precision_score(y, p) == pytest.approx(rec["average_precision"],
                                                          abs=1e-9)


@pytest.mark.parametrize("n_beams, fov, range_max", [
    (245, np.radians(86), 20.0), (720, 2 * np.pi, 12.0), (1080, 1.5 * np.pi, 30.0),
    (181, np.pi, np.inf)])
def test_takes_segments_of_any_lidar(model, n_beams, fov, range_max):
    sim = make_people_scans(n_scans=6, n_sequences=1, sensor="random", n_beams=n_beams,
                            fov=fov, range_max=min(range_max, 30.0), random_state=0)
    scans = LaserScans(sim.ranges, sim.angle_min, sim.angle_increment,
                       range_max=range_max, timestamps=sim.timestamps)
    segs = segment_scans(scans)
    p = model.predict_proba(segs)
    assert p.shape == (len(segs), 2) and np.all(np.isfinite(p))
    np.testing.assert_array_equal(model.predict(segs), (p[:, 1] > 0.5).astype(int))
    d = model.decision_function(segs)
    assert d.shape == (len(segs),)


@pytest.mark.parametrize("sensor", ["hokuyo_utm30", "sick_180_1deg", "lidar360_05deg"])
def test_a_lidar_counting_clockwise_gets_the_same_scores(model, sensor):
    sim = make_people_scans(n_scans=10, n_sequences=1, sensor=sensor, random_state=5)
    n_beams = sim.ranges.shape[1]
    last = sim.angle_min + sim.angle_increment * (n_beams - 1)
    back = LaserScans(sim.ranges[:, ::-1].copy(), last, -sim.angle_increment,
                      range_max=sim.range_max, timestamps=sim.timestamps)
    a, b = segment_scans(sim), segment_scans(back)
    key = {k: i for i, k in enumerate(zip(b.scan_index, b.first_beam, b.last_beam))}
    match = [key[(s, n_beams - 1 - e, n_beams - 1 - f)]
             for s, f, e in zip(a.scan_index, a.first_beam, a.last_beam)]
    F, F_back = model[0].transform(a), model[0].transform(b)[match]
    np.testing.assert_allclose(F_back, F, rtol=1e-9, atol=1e-9)
    # the points of the two copies differ by rounding, which may move a feature that
    # sits on a split's threshold to its other side: every other segment has the
    # very same score
    boost = model[-1]
    used = boost.tree_features_ >= 0
    f, t = boost.tree_features_[used], boost.tree_thresholds_[used]
    flipped = np.any((F[:, f] > t) != (F_back[:, f] > t), axis=1)
    assert flipped.mean() < 0.05
    p, p_back = model.predict_proba(a)[:, 1], model.predict_proba(b)[match, 1]
    assert np.mean(p > RECORD["threshold"]) > 0.05
    np.testing.assert_allclose(p_back[~flipped], p[~flipped], rtol=0, atol=1e-12)
