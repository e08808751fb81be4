"""AutoContextClassifier and score_context: checked against by-hand refits and loops."""

import numpy as np
import pytest
from sklearn.metrics import average_precision_score
from sklearn.model_selection import GroupKFold

from skboostrange.datasets import make_people_scans
from skboostrange.ensemble import (AutoContextClassifier, GentleTreeBoost, scan_blocks,
                                   score_context, temporal_score_context)
from skboostrange.features import SegmentFeatures
from skboostrange.pretrained import load_model
from skboostrange.scans import LaserScans, Segments, label_segments, segment_scans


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


def _reference_temporal(segs, s, lags, radius):
    """temporal_score_context by loops: walk back scan by scan, then compare pairs."""
    c = segs.centroids
    present = set(segs.scan_index.tolist())
    seq = None if segs.scans is None else segs.scans.sequence

    def follows(scan):
        mine = np.flatnonzero(segs.scan_index == scan)
        if scan - 1 not in present or not np.isfinite(segs.dt[mine[0]]):
            return False
        return seq is None or seq[scan] == seq[scan - 1]

    out = np.empty((len(segs), len(lags)))
    for i in range(len(segs)):
        for k, lag in enumerate(lags):
            scan, ok = segs.scan_index[i], True
            for _ in range(lag):
                if not follows(scan):
                    ok = False
                    break
                scan -= 1
            if not ok:
                out[i, k] = -1.0
                continue
            near = [s[j] for j in np.flatnonzero(segs.scan_index == scan)
                    if np.hypot(*(c[j] - c[i])) <= radius]
            out[i, k] = max(near, default=0.0)
    return out


@pytest.mark.parametrize("sensor", ["sick_270_05deg", "lidar360_1deg"])
@pytest.mark.parametrize("lags,radius", [((1,), 0.5), ((1, 3), 0.5), ((2, 5), 1.5)])
def test_temporal_context_matches_loops(sensor, lags, radius):
    scans, segs, _ = _people(sensor, n_scans=24, seed=5)  # 6 sequences of 4 scans
    s = np.random.RandomState(2).rand(len(segs))
    got = temporal_score_context(segs, s, lags, radius)
    np.testing.assert_array_equal(got, _reference_temporal(segs, s, lags, radius))
    # each sequence starts afresh: its first scan has no earlier scan at any lag
    starts = np.r_[True, scans.sequence[1:] != scans.sequence[:-1]]
    assert np.all(got[starts[segs.scan_index]] == -1.0)
    assert (got[:, 0] >= 0).any()
    # a subset of the segments: scans without segments break the chain
    keep = segs.scan_index % 4 != 1
    sub = segs[keep]
    np.testing.assert_array_equal(temporal_score_context(sub, s[keep], lags, radius),
                                  _reference_temporal(sub, s[keep], lags, radius))
    # the order the segments come in does not matter
    perm = np.random.RandomState(3).permutation(len(segs))
    np.testing.assert_array_equal(temporal_score_context(segs[perm], s[perm], lags, radius),
                                  got[perm])


def test_temporal_context_closed_form():
    # one post at (2, 0) in three scans of one sequence, then a fourth scan that
    # starts another sequence; a second post 1 m further in the second scan only
    angles = -0.1 + 0.01 * np.arange(21)
    r = np.full((4, 21), np.nan)
    r[:, 8:13] = 2.0
    r[1, 16:20] = 3.0 / np.cos(angles[16:20] - 0.08)  # away from the first post
    scans = LaserScans(r, angle_min=-0.1, angle_increment=0.01, range_max=10.0,
                       timestamps=[0.0, 0.1, 0.2, 0.3], sequence=[0, 0, 0, 1])
    segs = segment_scans(scans)
    np.testing.assert_array_equal(segs.scan_index, [0, 1, 1, 2, 3])
    s = np.array([0.2, 0.9, 0.7, 0.4, 0.6])
    got = temporal_score_context(segs, s, lags=(1, 2), radius=0.5)
    np.testing.assert_array_equal(got, [[-1, -1],      # first scan
                                        [0.2, -1],     # the post, one back
                                        [0.0, -1],     # the far post: none near
                                        [0.9, 0.2],    # the post, one and two back
                                        [-1, -1]])     # another sequence
    # a batch segmented after its predecessor: the predecessor is not in it
    later = segment_scans(scans[2:3], previous=scans[1:2])
    assert np.isfinite(later.dt).all()
    np.testing.assert_array_equal(temporal_score_context(later, [0.5]), [[-1.0]])
    # joined Segments are separate sequences, even where a part's first scan had a
    # predecessor when it was segmented
    joined = Segments.concatenate([segment_scans(scans[:2]), later])
    assert np.isfinite(joined.dt[-1])
    np.testing.assert_array_equal(
        temporal_score_context(joined, [0.2, 0.9, 0.7, 0.5])[:, 0], [-1, 0.2, 0.0, -1])
    assert temporal_score_context(segs[np.zeros(5, bool)], np.empty(0), (1, 3)).shape == (0, 2)


def test_temporal_context_errors(data):
    _, segs, _ = data
    s = np.zeros(len(segs))
    for lags in ([0], [3, 1], [1, 1], [], "ab", 2, [1.5], [True]):
        with pytest.raises(ValueError, match="lags must be"):
            temporal_score_context(segs, s, lags)
    for radius in (0.0, -1.0, "x"):
        with pytest.raises(ValueError, match="radius must be a positive number"):
            temporal_score_context(segs, s, (1,), radius)
    with pytest.raises(ValueError, match="scores must have shape"):
        temporal_score_context(segs, s[:-1])
    with pytest.raises(TypeError, match="takes a Segments"):
        temporal_score_context(np.zeros((3, 2)), np.zeros(3))
    with pytest.raises(ValueError, match="temporal_lags must be"):
        AutoContextClassifier(estimator=GentleTreeBoost(n_estimators=2),
                              temporal_lags=[2, 1]).fit(segs, data[2])


def test_temporal_fit_is_the_documented_fit(data):
    scans, segs, y = data
    est = GentleTreeBoost(n_estimators=10, class_weight="balanced", random_state=0)
    groups = scans.sequence[segs.scan_index]
    w = np.ones(len(y))
    model = AutoContextClassifier(estimator=est, cv=3, temporal_lags=(1, 3),
                                  temporal_radius=0.4).fit(segs, y, groups=groups)
    # the by-hand fit with the temporal columns of the cross-fitted scores
    from sklearn.base import clone
    feats = SegmentFeatures(context=True).fit(segs)
    Z = feats.transform(segs)
    sc = np.empty(len(y))
    for tr, te in GroupKFold(3).split(Z, y, groups):
        sc[te] = clone(est).fit(Z[tr], y[tr], sample_weight=w[tr]).predict_proba(Z[te])[:, 1]
    A = np.hstack([Z, score_context(segs, sc), temporal_score_context(segs, sc, (1, 3), 0.4)])
    second = clone(est).fit(A, y, sample_weight=w)
    first = model.first_estimator_.predict_proba(Z)[:, 1]
    B = np.hstack([Z, score_context(segs, first), temporal_score_context(segs, first, (1, 3), 0.4)])
    np.testing.assert_array_equal(model.predict_proba(segs), second.predict_proba(B))
    assert model.feature_names_[-6:] == ["score", "max_score_near", "max_score_neighbour",
                                         "min_score_neighbour", "max_score_1_back",
                                         "max_score_3_back"]
    assert model.estimator_.n_features_in_ == Z.shape[1] + 6


def test_models_saved_before_the_temporal_context_load(data):
    _, segs, y = data
    model = AutoContextClassifier(estimator=GentleTreeBoost(n_estimators=5,
                                                            random_state=0)).fit(segs, y)
    state = dict(model.__getstate__())  # a copy: the state may be the model's own dict
    del state["temporal_lags"], state["temporal_radius"]
    old = AutoContextClassifier.__new__(AutoContextClassifier)
    old.__setstate__(state)
    assert old.temporal_lags is None and old.temporal_radius == 0.5
    np.testing.assert_array_equal(old.predict_proba(segs), model.predict_proba(segs))


def test_three_stage_fit_is_the_documented_fit(data):
    # stage 3 is fitted on the features and the context of the cross-fitted scores
    # of stages 1 and 2, stage 2's scores cross-fitted on stage 2's own input
    from sklearn.base import clone

    scans, segs, y = data
    est = GentleTreeBoost(n_estimators=8, class_weight="balanced", random_state=0)
    groups = scans.sequence[segs.scan_index]
    model = AutoContextClassifier(estimator=est, cv=3, temporal_lags=(1, 2),
                                  n_stages=3).fit(segs, y, groups=groups)
    Z = SegmentFeatures(context=True).fit(segs).transform(segs)
    folds = list(GroupKFold(3).split(Z, y, groups))

    def context(s):
        return np.hstack([score_context(segs, s), temporal_score_context(segs, s, (1, 2))])

    def cross_fitted(A):
        s = np.empty(len(y))
        for tr, te in folds:
            s[te] = clone(est).fit(A[tr], y[tr]).predict_proba(A[te])[:, 1]
        return s

    A2 = np.hstack([Z, context(cross_fitted(Z))])
    A3 = np.hstack([A2, context(cross_fitted(A2))])
    stages = [clone(est).fit(A, y) for A in (Z, A2, A3)]
    assert len(model.estimators_) == 3
    assert model.first_estimator_ is model.estimators_[0]
    assert model.estimator_ is model.estimators_[-1]
    for got, want, A in zip(model.estimators_, stages, (Z, A2, A3)):
        assert got.n_features_in_ == A.shape[1]
    # prediction: each stage's scores of the segments feed the next one
    B = Z
    for stage in stages[:-1]:
        B = np.hstack([B, context(stage.predict_proba(B)[:, 1])])
    np.testing.assert_array_equal(model.predict_proba(segs), stages[-1].predict_proba(B))
    np.testing.assert_array_equal(model.decision_function(segs),
                                  stages[-1].decision_function(B))
    names = ["score", "max_score_near", "max_score_neighbour", "min_score_neighbour",
             "max_score_1_back", "max_score_2_back"]
    assert model.feature_names_[-12:] == names + [f"{n}_stage2" for n in names]
    assert model.n_scans_back_ == 4
    assert model.predict_proba(segs[np.zeros(len(segs), dtype=bool)]).shape == (0, 2)


def test_two_stages_are_the_model_before_n_stages(data):
    # the default keeps the two-stage model exactly, and a model saved before
    # n_stages (no estimators_, no n_scans_back_) loads as one of two stages
    _, segs, y = data
    est = GentleTreeBoost(n_estimators=5, random_state=0)
    model = AutoContextClassifier(estimator=est, temporal_lags=(1, 3)).fit(segs, y)
    assert model.n_stages == 2 and len(model.estimators_) == 2
    assert model.n_scans_back_ == 3
    state = dict(model.__getstate__())
    for key in ("n_stages", "estimators_", "n_scans_back_"):
        del state[key]
    first, last = model.estimators_
    state.update(first_estimator_=first, estimator_=last)
    old = AutoContextClassifier.__new__(AutoContextClassifier)
    old.__setstate__(state)
    assert old.n_stages == 2 and old.n_scans_back_ == 3
    assert old.estimators_ == [old.first_estimator_, old.estimator_]
    np.testing.assert_array_equal(old.predict_proba(segs), model.predict_proba(segs))
    with pytest.raises(ValueError, match="n_stages"):
        AutoContextClassifier(estimator=est, n_stages=1).fit(segs, y)
