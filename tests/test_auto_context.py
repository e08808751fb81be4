"""AutoContextClassifier and score_context: checked against by-hand refits and loops."""

import numpy as np
import pytest
from sklearn.metrics import average_precision_score
from sklearn.model_selection import GroupKFold

from skboostrange.datasets import make_people_scans
from skboostrange.ensemble import (AutoContextClassifier, GentleTreeBoost, scan_blocks,
                                   score_context)
from skboostrange.features import SegmentFeatures
from skboostrange.pretrained import load_model
from skboostrange.scans import Segments, label_segments, segment_scans


def _people(sensor="hokuyo_utm30", n_scans=60, seed=0):
    scans = make_people_scans(n_scans=n_scans, n_sequences=6, sensor=sensor, randomize=True,
                              max_people=5, random_state=seed)
    segs = segment_scans(scans)
    return scans, segs, label_segments(segs, beam_labels=scans.beam_labels)


@pytest.fixture(scope="module")
def data():
    return _people()


def _reference_context(segs, s, radius):
    """score_context by loops over the segments of every scan."""
    c = segs.centroids
    out = np.zeros((len(segs), 4))
    for scan in np.unique(segs.scan_index):
        idx = np.flatnonzero(segs.scan_index == scan)
        idx = idx[np.argsort(segs.first_beam[idx], kind="stable")]
        ring = bool(segs.full_circle[idx[0]]) and len(idx) > 1
        for k, i in enumerate(idx):
            near = [s[j] for j in idx if j != i
                    and np.hypot(*(c[j] - c[i])) <= radius]
            nb = []
            for kk in (k - 1, k + 1):
                if 0 <= kk < len(idx):
                    nb.append(s[idx[kk]])
                elif ring:
                    nb.append(s[idx[kk % len(idx)]])
                else:
                    nb.append(-1.0)
            out[i] = [s[i], max(near, default=0.0), max(nb), min(nb)]
    return out


@pytest.mark.parametrize("sensor", ["hokuyo_utm30", "lidar360_1deg"])
@pytest.mark.parametrize("radius", [0.3, 0.6, 2.0])
def test_score_context_matches_loops(sensor, radius):
    scans, segs, _ = _people(sensor, n_scans=8, seed=3)
    assert segs.full_circle.any() == (sensor == "lidar360_1deg")
    s = np.random.RandomState(1).rand(len(segs))
    np.testing.assert_array_equal(score_context(segs, s, radius),
                                  _reference_context(segs, s, radius))


def test_score_context_does_not_depend_on_the_segment_order():
    _, segs, _ = _people("lidar360_05deg", n_scans=6, seed=4)
    s = np.random.RandomState(2).rand(len(segs))
    perm = np.random.RandomState(3).permutation(len(segs))
    np.testing.assert_array_equal(score_context(segs[perm], s[perm]),
                                  score_context(segs, s)[perm])


def test_score_context_edges_and_errors(data):
    _, segs, _ = data
    assert score_context(segs[np.zeros(len(segs), dtype=bool)], np.empty(0)).shape == (0, 4)
    one = segs[[0]]
    np.testing.assert_array_equal(score_context(one, [0.7]), [[0.7, 0.0, -1.0, -1.0]])
    with pytest.raises(ValueError, match=r"scores must have shape \(1,\)"):
        score_context(one, [0.1, 0.2])
    with pytest.raises(TypeError, match="takes a Segments"):
        score_context(np.zeros((3, 2)), np.zeros(3))


def _by_hand(segs, y, w, groups, est, cv):
    """The documented fit, written out: cross-fitted scores, then both stages."""
    from sklearn.base import clone
    feats = SegmentFeatures(context=True)
    Z = feats.fit(segs).transform(segs)
    fitted = w > 0
    s = np.empty(len(y))
    for tr, te in GroupKFold(cv).split(Z, y, groups):
        tr = tr[fitted[tr]]
        s[te] = clone(est).fit(Z[tr], y[tr], sample_weight=w[tr]).predict_proba(Z[te])[:, 1]
    first = clone(est).fit(Z[fitted], y[fitted], sample_weight=w[fitted])
    A = np.hstack([Z, score_context(segs, s)])
    second = clone(est).fit(A[fitted], y[fitted], sample_weight=w[fitted])
    return feats, first, second


def test_fit_is_the_documented_two_stage_fit(data):
    scans, segs, y = data
    est = GentleTreeBoost(n_estimators=15, class_weight="balanced", random_state=0)
    w = np.random.RandomState(0).uniform(0.5, 2.0, len(y))
    w[::7] = 0.0  # context only
    groups = scans.sequence[segs.scan_index]
    model = AutoContextClassifier(estimator=est, cv=3).fit(segs, y, sample_weight=w,
                                                           groups=groups)
    feats, first, second = _by_hand(segs, y, w, groups, est, 3)
    Z = feats.transform(segs)
    A = np.hstack([Z, score_context(segs, first.predict_proba(Z)[:, 1])])
    np.testing.assert_array_equal(model.predict_proba(segs), second.predict_proba(A))
    np.testing.assert_array_equal(model.decision_function(segs), second.decision_function(A))
    np.testing.assert_array_equal(model.predict(segs), second.predict(A))
    assert model.feature_names_ == list(feats.get_feature_names_out()) + [
        "score", "max_score_near", "max_score_neighbour", "min_score_neighbour"]


def test_zero_weight_segments_are_context_only(data):
    # weight 0 must equal leaving the segment out of the fits while keeping it in
    # its scan: fitting with weights 1/0 equals fitting the by-hand model on the
    # weighted segments with the features of whole scans
    scans, segs, y = data
    est = GentleTreeBoost(n_estimators=10, class_weight="balanced", random_state=0)
    w = np.ones(len(y))
    w[np.random.RandomState(5).rand(len(y)) < 0.3] = 0.0
    groups = scans.sequence[segs.scan_index]
    model = AutoContextClassifier(estimator=est, cv=2).fit(segs, y, sample_weight=w,
                                                           groups=groups)
    _, first, _ = _by_hand(segs, y, w, groups, est, 2)
    Z = model.features_.transform(segs)
    np.testing.assert_array_equal(model.first_estimator_.predict_proba(Z),
                                  first.predict_proba(Z))
    assert model.first_estimator_.n_features_in_ == Z.shape[1]


def test_default_groups_are_interleaved_blocks_of_scans(data):
    _, segs, y = data
    est = GentleTreeBoost(n_estimators=5, class_weight="balanced", random_state=0)
    a = AutoContextClassifier(estimator=est, cv=3).fit(segs, y)
    folds = scan_blocks(segs.scan_index, 3)
    b = AutoContextClassifier(estimator=est, cv=3).fit(segs, y, groups=folds)
    np.testing.assert_array_equal(a.predict_proba(segs), b.predict_proba(segs))
    # 60 scans in 15 blocks of 4, dealt to the folds in turn
    scans = np.unique(segs.scan_index)
    assert len(scans) == 60
    per_scan = {s: f for s, f in zip(segs.scan_index, folds)}
    assert [per_scan[s] for s in scans] == [(k // 4) % 3 for k in range(60)]
    assert scan_blocks([], 3).shape == (0,)
    np.testing.assert_array_equal(scan_blocks([5, 5, 9], 4), [0, 0, 2])


def test_second_stage_beats_the_first_on_unseen_scenes():
    # the point of the method: on scenes of another draw, the second stage ranks
    # legs better than the first stage alone
    scans, segs, y = _people("hokuyo_utm30", n_scans=200, seed=11)
    model = AutoContextClassifier(
        estimator=GentleTreeBoost(n_estimators=60, class_weight="balanced", max_depth=3,
                                  learning_rate=0.3, random_state=0), cv=4)
    model.fit(segs, y, groups=scans.sequence[segs.scan_index])
    _, test, yt = _people("hokuyo_utm30", n_scans=200, seed=12)
    first = model.first_estimator_.predict_proba(model.features_.transform(test))[:, 1]
    second = model.predict_proba(test)[:, 1]
    assert average_precision_score(yt, second) > average_precision_score(yt, first) + 0.01


def test_predict_on_scans_in_any_order_and_empty(data):
    _, segs, y = data
    model = AutoContextClassifier(estimator=GentleTreeBoost(n_estimators=5,
                                                            random_state=0)).fit(segs, y)
    perm = np.random.RandomState(0).permutation(len(segs))
    np.testing.assert_array_equal(model.predict_proba(segs[perm]),
                                  model.predict_proba(segs)[perm])
    empty = segs[np.zeros(len(segs), dtype=bool)]
    assert model.predict_proba(empty).shape == (0, 2)
    assert model.decision_function(empty).shape == (0,)
    assert model.predict(empty).shape == (0,)


def test_string_labels_and_skops_round_trip(data, tmp_path):
    import skops.io as sio
    _, segs, y = data
    labels = np.array(["other", "leg"])[y]
    model = AutoContextClassifier(estimator=GentleTreeBoost(n_estimators=5,
                                                            random_state=0)).fit(segs, labels)
    assert list(model.classes_) == ["leg", "other"]
    p = model.predict_proba(segs)
    assert np.all(model.predict(segs)[p[:, 0] > 0.5] == "leg")
    sio.dump(model, tmp_path / "m.skops")
    again = load_model(tmp_path / "m.skops")
    np.testing.assert_array_equal(again.predict_proba(segs), p)


def test_errors_name_the_problem(data):
    scans, segs, y = data
    est = GentleTreeBoost(n_estimators=3)
    with pytest.raises(TypeError, match="takes a Segments"):
        AutoContextClassifier(estimator=est).fit(np.zeros((len(y), 3)), y)
    with pytest.raises(ValueError, match="Only binary"):
        AutoContextClassifier(estimator=est).fit(segs, np.arange(len(y)) % 3)
    with pytest.raises(ValueError, match="groups must have shape"):
        AutoContextClassifier(estimator=est).fit(segs, y, groups=np.zeros(3))
    with pytest.raises(ValueError, match="one group only"):
        AutoContextClassifier(estimator=est).fit(segs, y, groups=np.zeros(len(y)))
    with pytest.raises(ValueError, match="y must have shape"):
        AutoContextClassifier(estimator=est).fit(segs, y[:-1])
    with pytest.raises(ValueError, match="cv"):
        AutoContextClassifier(estimator=est, cv=1).fit(segs, y)
    # a fold whose training part holds one class
    groups = np.where(y == 1, 0, 1 + np.arange(len(y)) % 2)
    with pytest.raises(ValueError, match="one class only"):
        AutoContextClassifier(estimator=est, cv=3).fit(segs, y, groups=groups)
    from sklearn.exceptions import NotFittedError
    with pytest.raises(NotFittedError):
        AutoContextClassifier().predict_proba(segs)
    assert isinstance(segs, Segments)
