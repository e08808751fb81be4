"""The shipped people detectors: load safely, small, reproduce their recorded figures."""

import functools
import importlib.util
import json
from importlib import resources

import numpy as np
import pytest

pytest.importorskip("skops")

from skboostrange.datasets import make_people_scans  # noqa: E402
from skboostrange.ensemble import AutoContextClassifier  # noqa: E402
from skboostrange.ensemble._auto_context import (SCORE_CONTEXT_NAMES,  # noqa: E402
                                                 temporal_context_names)
from skboostrange.features import CONTEXT_FEATURE_NAMES, SegmentFeatures  # noqa: E402
from skboostrange.pretrained import available_pretrained, load_pretrained  # noqa: E402
from skboostrange.pretrained import _train_people as tp  # noqa: E402
from skboostrange.scans import LaserScans, segment_scans  # noqa: E402

NAMES = ("people", "people_fast")


def _record(name):
    return json.loads((resources.files("skboostrange.pretrained")
                       / f"{name}_validation.json").read_text())


RECORD = _record("people")
_load = functools.lru_cache(load_pretrained)


@pytest.fixture(scope="module")
def model():
    return _load("people")


@pytest.mark.parametrize("name", NAMES)
def test_recorded_validation_is_consistent(name):
    rec = _record(name)
    ap = rec["leave_one_domain_out"]["average_precision"]
    per = [v for k, v in ap.items() if k not in ("mean", "worst")]
    assert ap["mean"] == pytest.approx(np.mean(per))
    assert ap["worst"] == pytest.approx(min(per))
    assert 0 < rec["threshold"] < 1
    assert tp.shipped_threshold(name) == rec["threshold"]
    assert _load(name).detection_threshold_ == rec["threshold"]


@pytest.mark.parametrize("name", NAMES)
def test_shipped_file_is_small_and_listed(name):
    assert name in available_pretrained()
    size = (resources.files("skboostrange.pretrained") / f"{name}.skops").stat().st_size
    assert size <= 200_000


def test_model_is_the_documented_auto_context_model(model):
    assert isinstance(model, AutoContextClassifier)
    assert type(model).__name__ == RECORD["model"]
    assert model.cv == tp.AUTO_CONTEXT_CV
    feats = model.features_
    assert isinstance(feats, SegmentFeatures)
    assert list(feats.feature_names_) == RECORD["features"]
    assert list(feats.features) == tp.PEOPLE_FEATURES
    assert feats.context == tp.PEOPLE_CONTEXT
    assert feats.beam_order == "counter-clockwise"
    own = list(tp.PEOPLE_FEATURES) + (list(CONTEXT_FEATURE_NAMES) if tp.PEOPLE_CONTEXT else [])
    assert RECORD["features"] == own
    assert model.temporal_lags == tp.TEMPORAL_LAGS == (1, 3)
    assert model.temporal_radius == tp.TEMPORAL_RADIUS
    second = list(SCORE_CONTEXT_NAMES) + temporal_context_names(tp.TEMPORAL_LAGS)
    assert model.feature_names_ == own + second
    for stage, n_in in ((model.first_estimator_, len(own)),
                        (model.estimator_, len(own) + len(second))):
        assert stage.n_estimators == RECORD["n_estimators"]
        assert type(stage).__name__ == RECORD["learner"]
        assert {k: stage.get_params()[k] for k in RECORD["learner_params"]} == \
            RECORD["learner_params"]
        assert stage.n_features_in_ == n_in
    assert list(model.classes_) == [0, 1]
    # the training function builds the same configuration
    fresh = tp.make_people_model()
    for key in ("cv", "temporal_lags", "temporal_radius"):
        assert fresh.get_params(deep=False)[key] == getattr(model, key)
    assert fresh.estimator.get_params() == model.estimator.get_params()


def test_fast_model_is_the_first_stage_configuration_alone():
    fast, rec = _load("people_fast"), _record("people_fast")
    assert [name for name, _ in fast.steps] == ["features", "boost"]
    assert list(fast[0].features) == tp.PEOPLE_FEATURES
    assert list(fast[0].get_feature_names_out()) == rec["features"] == RECORD["features"]
    assert type(fast[-1]).__name__ == rec["learner"] == RECORD["learner"]
    assert fast[-1].n_estimators == rec["n_estimators"]
    assert fast[-1].get_params() == _load("people").first_estimator_.get_params()
    assert tp.make_people_model(learner=tp.FAST_LEARNER)[-1].get_params() == \
        fast[-1].get_params()


@pytest.mark.parametrize("name", NAMES)
def test_reproduces_the_recorded_figures_on_the_simulated_subsets(name):
    model, record = _load(name), _record(name)
    subsets = tp.check_subsets(data_home=None)
    from sklearn.metrics import average_precision_score
    for sub in ("sim:lidar360_05deg", "sim:hokuyo_86deg"):
        segs, y = subsets[sub]
        rec = record["check_subsets"][sub]
        assert len(y) == rec["n_segments"] and int(y.sum()) == rec["n_positive"]
        p = model.predict_proba(segs)[:, 1]
        assert average_precision_score(y, p) == pytest.approx(rec["average_precision"],
                                                              abs=1e-9)
        assert int((p >= record["threshold"]).sum()) == rec["n_detected"]
        assert p.sum() == pytest.approx(rec["sum_proba"], rel=1e-9)


@pytest.mark.skipif(importlib.util.find_spec("rosbags") is None,
                    reason="the optional 'rosbags' package is not installed")
@pytest.mark.parametrize("name", NAMES)
def test_reproduces_the_recorded_figures_on_a_real_bag(name, shared_data):
    segs, y = tp.check_subsets(shared_data)["positive_2"]
    rec = _record(name)["check_subsets"]["positive_2"]
    from sklearn.metrics import average_precision_score
    assert len(y) == rec["n_segments"] and int(y.sum()) == rec["n_positive"]
    p = _load(name).predict_proba(segs)[:, 1]
    assert average_precision_score(y, p) == pytest.approx(rec["average_precision"],
                                                          abs=1e-9)


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("n_beams, fov, range_max", [
    (245, np.radians(86), 20.0), (720, 2 * np.pi, 12.0), (1080, 1.5 * np.pi, 30.0),
    (181, np.pi, np.inf)])
def test_takes_segments_of_any_lidar(name, n_beams, fov, range_max):
    model = _load(name)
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
    F, F_back = model.features_.transform(a), model.features_.transform(b)[match]
    np.testing.assert_allclose(F_back, F, rtol=1e-9, atol=1e-9)
    # the points of the two copies differ by rounding, which may move a feature that
    # sits on a split's threshold to its other side: every other segment has the
    # very same score, in both stages (the second stage's input is the features and
    # the score context, which neighbours' flipped first-stage scores may change)
    A, A_back = model._second_stage_input(a), model._second_stage_input(b)[match]

    def crossed(boost, X, X_back):
        used = boost.tree_features_ >= 0
        f, t = boost.tree_features_[used], boost.tree_thresholds_[used]
        return np.any((X[:, f] > t) != (X_back[:, f] > t), axis=1)

    flipped = crossed(model.estimator_, A, A_back)
    assert flipped.mean() < 0.05
    p, p_back = model.predict_proba(a)[:, 1], model.predict_proba(b)[match, 1]
    assert np.mean(p > RECORD["threshold"]) > 0.05
    np.testing.assert_allclose(p_back[~flipped], p[~flipped], rtol=0, atol=1e-12)
