"""ViolaJonesBoost: Table I of Martinez Mozos et al. 2005, by hand and by brute force."""

import pickle

import joblib
import numpy as np
import pytest
from sklearn.datasets import make_classification
from sklearn.metrics import recall_score
from sklearn.model_selection import GridSearchCV, train_test_split
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler

from skboostrange import ViolaJonesBoost
from skboostrange.ensemble._viola_jones import _initial_weights

# Six samples, two features; rows sorted by x0. Negatives (y=0) start at 1/(2*4) = 1/8,
# positives at 1/(2*2) = 1/4.
X_HAND = np.array([[1, 6], [2, 2], [3, 5], [4, 4], [5, 1], [6, 3]], dtype=float)
Y_HAND = np.array([0, 0, 0, 1, 1, 0])


def _brute_force_best(X, y, w):
    """Every stump h in {0,1} (feature, midpoint threshold, polarity) and both constants."""
    best = (np.inf, None)
    cands = [(-1, np.nan, np.ones(len(y), int)), (-1, np.nan, np.zeros(len(y), int))]
    for j in range(X.shape[1]):
        vals = np.unique(X[:, j])
        for t in (vals[:-1] + vals[1:]) / 2:
            cands.append((j, t, (X[:, j] > t).astype(int)))
            cands.append((j, t, (X[:, j] <= t).astype(int)))
    for j, t, h in cands:
        eps = float(np.sum(w * np.abs(h - y)))
        if eps < best[0] - 1e-12:
            best = (eps, (j, t, h))
    return best


def test_hand_computed_three_rounds():
    # Round 1 (w = [1/8, 1/8, 1/8, 1/4, 1/4, 1/8]): h1 = [x0 > 3.5] errs on row 6 only:
    #   eps1 = 1/8, beta1 = 1/7. The five correct rows are multiplied by 1/7:
    #   [1/56, 1/56, 1/56, 1/28, 1/28, 1/8], sum 1/4 -> [1/14, 1/14, 1/14, 1/7, 1/7, 1/2].
    # Round 2: h2 = [x1 <= 1.5] (row 5 only) errs on row 4: eps2 = 1/7, beta2 = 1/6.
    #   Correct rows / 6: [1/84, 1/84, 1/84, 1/7, 1/42, 1/12], sum 2/7
    #   -> [1/24, 1/24, 1/24, 1/2, 1/12, 7/24].
    # Round 3: h3 = [x0 <= 5.5] errs on rows 1-3: eps3 = 3/24 = 1/8, beta3 = 1/7.
    clf = ViolaJonesBoost(n_estimators=3).fit(X_HAND, Y_HAND)
    assert clf.n_estimators_ == 3
    np.testing.assert_array_equal(clf.stump_features_, [0, 1, 0])
    np.testing.assert_allclose(clf.stump_thresholds_, [3.5, 1.5, 5.5])
    np.testing.assert_array_equal(clf.stump_values_, [[0, 1], [1, 0], [1, 0]])
    np.testing.assert_allclose(clf.estimator_errors_, [1 / 8, 1 / 7, 1 / 8], rtol=1e-12)
    np.testing.assert_allclose(clf.estimator_weights_, np.log([7.0, 6.0, 7.0]), rtol=1e-12)

    rounds = list(clf._rounds(X_HAND, Y_HAND, np.ones(6)))
    expected_w = [
        [1 / 8, 1 / 8, 1 / 8, 1 / 4, 1 / 4, 1 / 8],
        [1 / 14, 1 / 14, 1 / 14, 1 / 7, 1 / 7, 1 / 2],
        [1 / 24, 1 / 24, 1 / 24, 1 / 2, 1 / 12, 7 / 24],
    ]
    for rec, w in zip(rounds, expected_w):
        np.testing.assert_allclose(rec["w"], w, rtol=1e-12)
    np.testing.assert_allclose([r["beta"] for r in rounds], [1 / 7, 1 / 6, 1 / 7])

    # Votes: rows 1-3 and 6 get ln 7, row 4 gets 2 ln 7, row 5 gets 2 ln 7 + ln 6; the
    # threshold is 0.5 * (2 ln 7 + ln 6).
    half = 0.5 * np.log(6.0)
    expected = [-half, -half, -half, np.log(7.0) - half, np.log(7.0) + half, -half]
    np.testing.assert_allclose(clf.decision_function(X_HAND), expected, rtol=1e-12)
    np.testing.assert_array_equal(clf.predict(X_HAND), Y_HAND)


def test_every_round_is_the_brute_force_minimum():
    X, y = make_classification(n_samples=60, n_features=4, n_informative=2,
                               n_redundant=0, weights=[0.7], random_state=3)
    X = np.round(X, 1)  # repeated values: thresholds only between distinct values
    clf = ViolaJonesBoost(n_estimators=8)
    clf.fit(X, y)
    for t, rec in enumerate(clf._rounds(X, y, np.ones(len(y)))):
        eps_ref, (j, thr, h) = _brute_force_best(X, y, rec["w"])
        assert clf.estimator_errors_[t] == pytest.approx(eps_ref, abs=1e-12)
        assert rec["eps"] == pytest.approx(float(np.sum(rec["w"] * np.abs(rec["h"] - y))))
        assert rec["eps"] < 0.5


@pytest.mark.parametrize("seed", [0, 1])
def test_initial_weights_sum_to_half_per_class(seed):
    rng = np.random.default_rng(seed)
    y = (rng.random(50) < 0.2).astype(int)
    sw = rng.random(50) * 3
    w = _initial_weights(y, sw)
    assert w[y == 0].sum() == pytest.approx(0.5)
    assert w[y == 1].sum() == pytest.approx(0.5)
    # proportional to sample_weight within a class
    np.testing.assert_allclose(w[y == 1] / sw[y == 1], 0.5 / sw[y == 1].sum())
    X = rng.normal(size=(50, 3))
    first = next(ViolaJonesBoost(n_estimators=1)._rounds(X, y, sw))
    assert first["w"][y == 0].sum() == pytest.approx(0.5)
    assert first["w"][y == 1].sum() == pytest.approx(0.5)


def test_sample_weight_zero_equals_removing_rows():
    X, y = make_classification(n_samples=120, n_features=5, random_state=0)
    sw = np.ones(len(y))
    sw[:30] = 0
    a = ViolaJonesBoost(n_estimators=15).fit(X, y, sample_weight=sw)
    b = ViolaJonesBoost(n_estimators=15).fit(X[30:], y[30:])
    np.testing.assert_allclose(a.estimator_weights_, b.estimator_weights_)
    np.testing.assert_allclose(a.decision_function(X), b.decision_function(X))


def test_decision_function_and_predict_agree():
    X, y = make_classification(n_samples=300, n_features=6, random_state=1)
    y = np.where(y == 1, "person", "other")
    for thr in (0.0, 0.3, 0.5, 0.8, 1.0):
        clf = ViolaJonesBoost(n_estimators=25, threshold=thr).fit(X, y)
        d = clf.decision_function(X)
        pred = clf.predict(X)
        np.testing.assert_array_equal(pred == clf.classes_[1], d > 0)
        proba = clf.predict_proba(X)
        np.testing.assert_array_equal(clf.classes_[proba.argmax(axis=1)], pred)
        np.testing.assert_allclose(proba.sum(axis=1), 1.0)
        # staged: the last stage is the model
        for dd, pp in zip(clf.staged_decision_function(X), clf.staged_predict(X)):
            np.testing.assert_array_equal(pp == clf.classes_[1], dd > 0)
        np.testing.assert_allclose(dd, d)


def test_exact_tie_is_positive():
    X, y = make_classification(n_samples=100, n_features=3, n_redundant=0, random_state=2)
    # threshold 1: positive only when every stump votes 1 -> votes == total, a tie
    clf = ViolaJonesBoost(n_estimators=1, threshold=1.0).fit(X, y)
    h = clf.stump_values_[0][(X[:, clf.stump_features_[0]] > clf.stump_thresholds_[0])
                             .astype(int)]
    d = clf.decision_function(X)
    assert np.all(d[h == 1] == np.nextafter(0.0, 1.0))
    assert np.all(d[h == 0] < 0)
    np.testing.assert_array_equal(clf.predict(X), h)
    # threshold 0: everything is positive, the h = 0 rows by a tie
    clf0 = ViolaJonesBoost(n_estimators=5, threshold=0.0).fit(X, y)
    assert np.all(clf0.decision_function(X) > 0)
    assert np.all(clf0.predict(X) == 1)


def test_raising_threshold_lowers_recall_monotonically():
    X, y = make_classification(n_samples=400, n_features=8, flip_y=0.1, random_state=4)
    Xtr, Xte, ytr, yte = train_test_split(X, y, random_state=0)
    thresholds = np.linspace(0, 1, 21)
    recalls, positives = [], []
    for thr in thresholds:
        clf = ViolaJonesBoost(n_estimators=30, threshold=thr).fit(Xtr, ytr)
        pred = clf.predict(Xte)
        recalls.append(recall_score(yte, pred))
        positives.append(set(np.flatnonzero(pred == 1)))
    assert np.all(np.diff(recalls) <= 0)
    assert recalls[0] == 1.0 and recalls[-1] < recalls[10]
    # the predicted positives are nested
    assert all(b <= a for a, b in zip(positives, positives[1:]))


def test_multiclass_raises_sklearn_message():
    X = np.random.default_rng(0).normal(size=(30, 2))
    y = np.arange(30) % 3
    with pytest.raises(ValueError, match="Only binary classification is supported."):
        ViolaJonesBoost().fit(X, y)


def test_one_class_and_zero_class_weight_errors():
    X = np.random.default_rng(0).normal(size=(10, 2))
    with pytest.raises(ValueError, match="class"):
        ViolaJonesBoost().fit(X, np.zeros(10))
    y = np.r_[np.zeros(5), np.ones(5)]
    sw = np.r_[np.ones(5), np.zeros(5)]
    with pytest.raises(ValueError, match="sample_weight is zero for every sample"):
        ViolaJonesBoost().fit(X, y, sample_weight=sw)


def test_perfect_stump_stops_with_finite_weight():
    X = np.arange(10, dtype=float)[:, None]
    y = (X[:, 0] > 4).astype(int)
    clf = ViolaJonesBoost(n_estimators=10).fit(X, y)
    assert clf.n_estimators_ == 1
    assert clf.estimator_errors_[0] == 0.0
    assert np.isfinite(clf.estimator_weights_[0])
    np.testing.assert_array_equal(clf.predict(X), y)


def test_uninformative_features_keep_one_constant_stump():
    X = np.ones((20, 2))
    y = np.arange(20) % 2
    clf = ViolaJonesBoost(n_estimators=10).fit(X, y)
    assert clf.n_estimators_ == 1
    assert clf.stump_features_[0] == -1
    assert np.all(np.isfinite(clf.decision_function(X)))


def test_missing_values():
    rng = np.random.default_rng(0)
    X = rng.normal(size=(200, 3))
    y = (X[:, 0] > 0).astype(int)
    X[rng.random(200) < 0.2, 0] = np.nan
    clf = ViolaJonesBoost(n_estimators=20).fit(X, y)
    assert np.all(np.isfinite(clf.decision_function(X)))
    assert clf.score(X, y) > 0.75
    with pytest.raises(ValueError, match="inf"):
        clf.predict(np.full((1, 3), np.inf))


def test_pipeline_gridsearch_and_persistence(tmp_path):
    X, y = make_classification(n_samples=200, n_features=5, random_state=0)
    pipe = make_pipeline(StandardScaler(), ViolaJonesBoost(n_estimators=10))
    grid = GridSearchCV(pipe, {"violajonesboost__threshold": [0.4, 0.5, 0.6]}, cv=3)
    grid.fit(X, y)
    assert grid.best_params_["violajonesboost__threshold"] in (0.4, 0.5, 0.6)
    path = tmp_path / "vj.joblib"
    joblib.dump(grid.best_estimator_, path)
    loaded = joblib.load(path)
    np.testing.assert_array_equal(loaded.predict(X), grid.predict(X))
    clf = ViolaJonesBoost(n_estimators=100).fit(X, y)
    assert len(pickle.dumps(clf)) < 10_000


def test_hist_splitter_agrees_on_few_distinct_values():
    rng = np.random.default_rng(0)
    X = rng.integers(0, 20, size=(300, 4)).astype(float)
    y = (X[:, 1] + rng.normal(0, 3, 300) > 10).astype(int)
    a = ViolaJonesBoost(n_estimators=15).fit(X, y)
    b = ViolaJonesBoost(n_estimators=15, splitter="hist").fit(X, y)
    np.testing.assert_allclose(a.decision_function(X), b.decision_function(X))


def test_tuned_threshold_classifier_cv():
    from sklearn.model_selection import TunedThresholdClassifierCV

    X, y = make_classification(n_samples=300, n_features=6, weights=[0.8], random_state=0)
    tuned = TunedThresholdClassifierCV(ViolaJonesBoost(n_estimators=15),
                                       response_method="decision_function",
                                       scoring="balanced_accuracy").fit(X, y)
    d = tuned.estimator_.decision_function(X)
    np.testing.assert_array_equal(tuned.predict(X), (d >= tuned.best_threshold_) * 1)


@pytest.mark.parametrize("verbose, n_lines", [(0, 0), (1, 10), (2, 20)])
def test_verbose_prints_progress_and_leaves_the_model_alone(capsys, verbose, n_lines):
    X, y = make_classification(n_samples=200, random_state=3)
    quiet = ViolaJonesBoost(n_estimators=20).fit(X, y)
    capsys.readouterr()
    loud = ViolaJonesBoost(n_estimators=20, verbose=verbose).fit(X, y)
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == n_lines
    if n_lines:
        assert all(line.startswith("[ViolaJonesBoost] round ") for line in lines)
        assert f"round {loud.n_estimators_}/20" in lines[-1]
        assert "training error" in lines[-1]
    np.testing.assert_array_equal(loud.predict(X), quiet.predict(X))
    np.testing.assert_array_equal(loud.decision_function(X), quiet.decision_function(X))
