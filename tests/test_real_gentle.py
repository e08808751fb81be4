"""Real and Gentle AdaBoost (StumpAdaBoost(algorithm=...)) against the paper's algorithm."""

import numpy as np
import pytest
from scipy.special import expit
from sklearn.datasets import load_breast_cancer, make_classification
from sklearn.model_selection import train_test_split

from skboostrange import SequentialDecisionList, StumpAdaBoost
from skboostrange.ensemble._stump_adaboost import REAL_SMOOTHING

ALGORITHMS = ["real", "gentle"]


def _criterion(w, y, right, algorithm):
    total = 0.0
    for side in (False, True):
        on = right == side
        wp, wn = w[on & (y > 0)].sum(), w[on & (y < 0)].sum()
        if algorithm == "real":
            total += 2.0 * np.sqrt(wp * wn)
        elif wp + wn > 0:
            total += 4.0 * wp * wn / (wp + wn)
    return total


def reference_boost(X, y01, T, algorithm, sample_weight=None, learning_rate=1.0):
    """Friedman, Hastie & Tibshirani's Algorithms 2 (Real) and 4 (Gentle), written
    plainly with stumps found by brute force over every threshold and NaN side."""
    n, d = X.shape
    y = 2.0 * y01 - 1.0
    sw = np.ones(n) if sample_weight is None else np.asarray(sample_weight, float)
    w = sw / sw.sum()
    rounds = []
    for _ in range(T):
        best = None
        for j in range(d):
            x = X[:, j]
            nan = np.isnan(x)
            vals = np.unique(x[~nan & (sw > 0)])
            for a, b in zip(vals[:-1], vals[1:]):
                t = a + (b - a) * 0.5
                t = a if t >= b else t
                if (nan & (w > 0)).any():
                    choices = [False, True]
                else:  # no NaN weight: NaN goes to the heavier side
                    choices = [bool(w[x > t].sum() > w[x <= t].sum())]
                for nan_right in choices:
                    right = np.where(nan, nan_right, x > t)
                    loss = _criterion(w, y, right, algorithm)
                    if best is None or loss < best[0] - 1e-12:
                        best = (loss, j, t, nan_right, right)
        loss, j, t, nan_right, right = best
        c = np.empty(2)
        for side in (0, 1):
            on = right == side
            wp, wn = w[on & (y > 0)].sum(), w[on & (y < 0)].sum()
            if algorithm == "real":
                c[side] = 0.5 * np.log((wp + REAL_SMOOTHING) / (wn + REAL_SMOOTHING))
            else:
                c[side] = (wp - wn) / (wp + wn)
        rounds.append({"feature": j, "threshold": t, "missing_right": nan_right,
                       "outputs": learning_rate * c, "w": w.copy(), "loss": loss})
        w = w * np.exp(-y * learning_rate * c[right.astype(int)])
        w /= w.sum()
    return rounds


def _noisy_data(seed=0, n=70, nan=True):
    rng = np.random.default_rng(seed)
    X = rng.normal(size=(n, 3))
    y = (X[:, 0] + 0.7 * X[:, 1] + rng.normal(0, 0.8, n) > 0).astype(int)
    if nan:
        X[rng.random(n) < 0.15, 1] = np.nan
    return X, y


@pytest.mark.parametrize("algorithm", ALGORITHMS)
@pytest.mark.parametrize("splitter", ["exact", "hist"])
def test_matches_the_paper_round_by_round(algorithm, splitter):
    X, y = _noisy_data()
    if splitter == "hist":
        X = np.round(X, 1)  # few distinct values: hist thresholds are the exact ones
    sw = np.random.default_rng(1).uniform(0.2, 2.0, len(y))
    sw[:5] = 0.0
    T = 8
    ref = reference_boost(X, y, T, algorithm, sw, learning_rate=0.7)
    clf = StumpAdaBoost(T, algorithm=algorithm, splitter=splitter, learning_rate=0.7)
    clf.fit(X, y, sample_weight=sw)
    assert clf.n_estimators_ == T
    np.testing.assert_array_equal(clf.stump_features_, [r["feature"] for r in ref])
    np.testing.assert_allclose(clf.stump_thresholds_, [r["threshold"] for r in ref])
    np.testing.assert_array_equal(clf.stump_missing_right_,
                                  [r["missing_right"] for r in ref])
    np.testing.assert_allclose(clf.stump_outputs_, [r["outputs"] for r in ref],
                               rtol=1e-9)
    records = list(clf._rounds(X, y, sw))
    for rec, r in zip(records, ref):
        np.testing.assert_allclose(rec["w"], r["w"], rtol=1e-9, atol=1e-15)
        assert rec["loss"] == pytest.approx(r["loss"], rel=1e-9)
    # the fitted attributes describe the outputs
    out = clf.stump_outputs_
    np.testing.assert_array_equal(clf.stump_values_, (out > 0).astype(int))
    np.testing.assert_allclose(clf.estimator_weights_, np.abs(out[:, 1] - out[:, 0]) / 2)


def _plain_decision(clf, X):
    F = np.zeros(X.shape[0])
    for j, t, nr, (left, right) in zip(clf.stump_features_, clf.stump_thresholds_,
                                       clf.stump_missing_right_, clf.stump_outputs_):
        go = np.where(np.isnan(X[:, j]), nr, X[:, j] > t)
        F += np.where(go, right, left)
    return F


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_exponential_loss_is_the_product_of_the_normalisers(algorithm):
    # sum_i w0_i exp(-y_i F(x_i)) = prod_t Z_t with Z_t = sum_i w_t,i exp(-y_i f_t(x_i))
    X, y = make_classification(n_samples=300, n_features=6, flip_y=0.1, random_state=0)
    clf = StumpAdaBoost(25, algorithm=algorithm).fit(X, y)
    F = _plain_decision(clf, X)
    np.testing.assert_allclose(clf.decision_function(X), F, rtol=1e-12, atol=1e-12)
    yy = 2 * y - 1
    Z = []
    stages = [np.zeros(len(y))] + list(clf.staged_decision_function(X))
    for rec, before, after in zip(clf._rounds(X, y, np.ones(len(y))), stages, stages[1:]):
        Z.append(np.sum(rec["w"] * np.exp(-yy * (after - before))))
    assert np.mean(np.exp(-yy * F)) == pytest.approx(np.prod(Z), rel=1e-9)
    if algorithm == "real":
        # each stump's unsmoothed criterion is at most the normaliser it achieves
        assert np.all([rec["loss"] <= z + 1e-9 for rec, z in
                       zip(clf._rounds(X, y, np.ones(len(y))), Z)])
    else:
        assert np.all(np.abs(clf.stump_outputs_) <= 1.0)


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_probabilities_staged_methods_and_truncation(algorithm):
    X, y = make_classification(n_samples=300, n_features=8, random_state=2)
    clf = StumpAdaBoost(20, algorithm=algorithm).fit(X, y)
    d = clf.decision_function(X)
    proba = clf.predict_proba(X)
    np.testing.assert_allclose(proba[:, 1], expit(2 * d))
    np.testing.assert_allclose(np.exp(clf.predict_log_proba(X)), proba, rtol=1e-10)
    np.testing.assert_array_equal(clf.predict(X), clf.classes_[(d > 0).astype(int)])
    stages = list(clf.staged_decision_function(X))
    assert len(stages) == clf.n_estimators_
    np.testing.assert_allclose(stages[-1], d)
    sub = StumpAdaBoost(7, algorithm=algorithm).fit(X, y)
    np.testing.assert_allclose(stages[6], sub.decision_function(X))
    np.testing.assert_allclose(list(clf.staged_predict_proba(X))[-1], proba)
    assert list(clf.staged_score(X, y))[-1] == pytest.approx(clf.score(X, y))


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_sample_weight_zero_drops_rows_and_integers_repeat_them(algorithm):
    X, y = make_classification(n_samples=150, n_features=5, random_state=3)
    reps = np.random.default_rng(0).integers(0, 4, size=150)
    a = StumpAdaBoost(12, algorithm=algorithm).fit(X, y, sample_weight=reps)
    b = StumpAdaBoost(12, algorithm=algorithm).fit(np.repeat(X, reps, axis=0),
                                                   np.repeat(y, reps))
    np.testing.assert_array_equal(a.stump_features_, b.stump_features_)
    np.testing.assert_allclose(a.stump_outputs_, b.stump_outputs_, rtol=1e-9)
    keep = reps > 0
    c = StumpAdaBoost(12, algorithm=algorithm).fit(X[keep], y[keep],
                                                   sample_weight=reps[keep])
    np.testing.assert_allclose(a.decision_function(X), c.decision_function(X), rtol=1e-9)


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_missing_values(algorithm):
    rng = np.random.default_rng(8)
    X = rng.normal(size=(400, 2))
    y = (X[:, 0] > 0).astype(int)
    X[rng.random(400) < 0.2, 1] = np.nan
    X[(rng.random(400) < 0.3) & (y == 1), 0] = np.nan  # NaN means class 1 here
    clf = StumpAdaBoost(1, algorithm=algorithm).fit(X, y)
    assert clf.stump_features_[0] == 0 and clf.stump_missing_right_[0]
    assert clf.predict([[np.nan, 0.0]])[0] == 1
    # a feature without NaN at fit sends NaN to the heavier side
    X = np.arange(10.0)[:, None]
    y = (X[:, 0] > 1.5).astype(int)
    clf = StumpAdaBoost(1, algorithm=algorithm).fit(X, y)
    assert clf.stump_missing_right_[0]  # eight rows right of 1.5, two left
    assert clf.predict([[np.nan]])[0] == 1


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_warm_start_continues_and_keeps_the_algorithm(algorithm):
    X, y = make_classification(n_samples=200, random_state=4)
    full = StumpAdaBoost(20, algorithm=algorithm).fit(X, y)
    warm = StumpAdaBoost(8, algorithm=algorithm, warm_start=True).fit(X, y)
    warm.set_params(n_estimators=20).fit(X, y)
    np.testing.assert_array_equal(warm.stump_features_, full.stump_features_)
    np.testing.assert_allclose(warm.stump_outputs_, full.stump_outputs_, rtol=1e-9)
    with pytest.raises(ValueError, match="cannot change algorithm"):
        warm.set_params(n_estimators=25, algorithm="discrete").fit(X, y)


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_two_classes_only_and_pure_or_constant_data(algorithm):
    X, y = make_classification(n_samples=90, n_classes=3, n_informative=4, random_state=0)
    with pytest.raises(ValueError, match="Only binary classification is supported"):
        StumpAdaBoost(algorithm=algorithm).fit(X, y)
    # a pure split stops boosting after one round, with finite outputs
    X = np.arange(10.0)[:, None]
    clf = StumpAdaBoost(10, algorithm=algorithm).fit(X, (X[:, 0] > 4).astype(int))
    assert clf.n_estimators_ == 1 and clf.estimator_errors_[0] == 0.0
    assert np.isfinite(clf.stump_outputs_).all()
    # constant features: constant stumps, whose sum converges to the minimiser of the
    # exponential loss, half the log-odds of the prior; boosting stops once a round
    # changes nothing
    y = np.array([0] * 7 + [1] * 3)
    clf = StumpAdaBoost(50, algorithm=algorithm).fit(np.ones((10, 2)), y)
    assert 1 < clf.n_estimators_ < 50
    assert np.all(clf.stump_features_ == -1)
    np.testing.assert_array_equal(clf.stump_outputs_[:, 0], clf.stump_outputs_[:, 1])
    np.testing.assert_allclose(clf.decision_function(np.ones((2, 2))),
                               0.5 * np.log(3 / 7), rtol=1e-3)
    np.testing.assert_array_equal(clf.predict(np.ones((2, 2))), [0, 0])


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_learning_rate_shrinks_the_outputs(algorithm):
    X, y = make_classification(n_samples=200, random_state=5)
    a = StumpAdaBoost(1, algorithm=algorithm).fit(X, y)
    b = StumpAdaBoost(1, algorithm=algorithm, learning_rate=0.25).fit(X, y)
    np.testing.assert_allclose(b.stump_outputs_, 0.25 * a.stump_outputs_)


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_hist_equals_exact_on_discrete_features_and_early_stopping(algorithm):
    rng = np.random.default_rng(13)
    X = rng.integers(0, 30, size=(400, 5)).astype(float)
    y = (X[:, 0] + X[:, 1] + rng.normal(0, 5, 400) > 30).astype(int)
    a = StumpAdaBoost(15, algorithm=algorithm).fit(X, y)
    b = StumpAdaBoost(15, algorithm=algorithm, splitter="hist").fit(X, y)
    np.testing.assert_array_equal(a.stump_thresholds_, b.stump_thresholds_)
    np.testing.assert_allclose(a.stump_outputs_, b.stump_outputs_, rtol=1e-9)
    es = StumpAdaBoost(300, algorithm=algorithm, early_stopping=True, n_iter_no_change=5,
                       random_state=0).fit(X, y)
    assert es.n_estimators_ < 300
    assert es.validation_score_.shape == (es.n_estimators_ + 1,)


def test_accuracy_importances_and_decision_list():
    X, y = load_breast_cancer(return_X_y=True)
    Xtr, Xte, ytr, yte = train_test_split(X, y, stratify=y, random_state=0)
    for algorithm in ALGORITHMS:
        clf = StumpAdaBoost(100, algorithm=algorithm).fit(Xtr, ytr)
        assert clf.score(Xte, yte) > 0.93
        imp = np.bincount(clf.stump_features_, weights=clf.estimator_weights_,
                          minlength=X.shape[1])
        np.testing.assert_allclose(clf.feature_importances_, imp / imp.sum())
    rng = np.random.default_rng(0)
    X = rng.normal(size=(300, 4))
    y = np.digitize(X[:, 0] + 0.5 * X[:, 1], [-0.5, 0.5])
    dl = SequentialDecisionList(StumpAdaBoost(30, algorithm="real"), cv=None).fit(X, y)
    assert dl.score(X, y) > 0.85


@pytest.mark.parametrize("algorithm", ALGORITHMS)
@pytest.mark.parametrize("splitter", ["exact", "hist"])
def test_fits_do_not_depend_on_n_jobs(algorithm, splitter):
    # large enough for the compiled search to run in several threads
    X, y = make_classification(n_samples=2_500, n_features=110, random_state=6)
    X[np.random.default_rng(0).random(X.shape) < 0.03] = np.nan
    a = StumpAdaBoost(6, algorithm=algorithm, splitter=splitter, n_jobs=1).fit(X, y)
    b = StumpAdaBoost(6, algorithm=algorithm, splitter=splitter, n_jobs=2).fit(X, y)
    np.testing.assert_array_equal(a.stump_features_, b.stump_features_)
    np.testing.assert_array_equal(a.stump_thresholds_, b.stump_thresholds_)
    np.testing.assert_array_equal(a.stump_missing_right_, b.stump_missing_right_)
    np.testing.assert_array_equal(a.stump_outputs_, b.stump_outputs_)
