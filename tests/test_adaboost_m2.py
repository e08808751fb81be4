"""AdaBoostM2: the pseudo-loss, its reduction to one kernel pass, and accuracy."""

import joblib
import numpy as np
import pytest
from sklearn.datasets import load_digits, load_wine, make_classification
from sklearn.model_selection import GridSearchCV, train_test_split
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler

from skboostrange import AdaBoostM2, SequentialDecisionList, StumpAdaBoost


def _pseudo_loss_loops(D, h, y):
    """The pseudo-loss written as the sum over (sample, wrong label) pairs."""
    total = 0.0
    n, K = D.shape
    for i in range(n):
        for lab in range(K):
            if lab != y[i]:
                total += D[i, lab] * (1.0 - h[i, y[i]] + h[i, lab])
    return 0.5 * total


def _outputs_from_attributes(clf, X, t):
    """h_t(x, k) evaluated from the fitted arrays with plain numpy."""
    n, K = X.shape[0], clf.n_classes_
    h = np.empty((n, K))
    j = clf.stump_features_[t]
    for k in range(K):
        left, right = clf.stump_values_[t, k]
        thr = clf.stump_thresholds_[t, k]
        if j < 0 or np.isnan(thr):
            h[:, k] = left
        else:
            h[:, k] = np.where(X[:, j] > thr, right, left)
    return h


def _brute_force_min_pseudo_loss(X, y, D):
    """Minimum pseudo-loss over every feature and every per-class 0/1 stump on it."""
    n, K = D.shape
    best = np.inf
    for j in range(X.shape[1]):
        vals = np.unique(X[:, j])
        cands = [np.ones(n), np.zeros(n)]
        for t in (vals[:-1] + vals[1:]) / 2:
            cands += [(X[:, j] > t) * 1.0, (X[:, j] <= t) * 1.0]
        # the pseudo-loss is separable over classes: pick each class's best stump
        h = np.empty((n, K))
        for k in range(K):
            losses = []
            for c in cands:
                hk = np.zeros((n, K))
                hk[:, k] = c
                # contribution of class k's column: pairs (i, y=k) and (i, y_i=k)
                contrib = np.sum(D[:, k] * c) - np.sum((y == k) * D.sum(axis=1) * c)
                losses.append(contrib)
            h[:, k] = cands[int(np.argmin(losses))]
        best = min(best, _pseudo_loss_loops(D, h, y))
    return best


def _fit_and_rounds(X, y, **params):
    clf = AdaBoostM2(**params).fit(X, y)
    y_idx = np.searchsorted(clf.classes_, y)
    return clf, list(clf._rounds(X, y_idx, np.ones(len(y)))), y_idx


def test_pseudo_loss_equals_numpy_formula_every_round():
    X, y = make_classification(n_samples=80, n_features=4, n_informative=3,
                               n_redundant=0, n_classes=3, n_clusters_per_class=1,
                               random_state=0)
    X = np.round(X, 1)
    clf, rounds, y_idx = _fit_and_rounds(X, y, n_estimators=12)
    assert clf.n_estimators_ == len(rounds) == 12
    D = np.zeros_like(rounds[0]["D"])
    D[:] = 1.0 / (len(y) * 2)
    D[np.arange(len(y)), y_idx] = 0.0
    for t, rec in enumerate(rounds):
        # the distribution the round starts from is the numpy-updated one
        np.testing.assert_allclose(rec["D"], D, rtol=1e-10, atol=1e-15)
        h = _outputs_from_attributes(clf, X, t)
        np.testing.assert_array_equal(h, rec["h"])
        eps = _pseudo_loss_loops(D, h, y_idx)
        assert clf.estimator_errors_[t] == pytest.approx(eps, rel=1e-9, abs=1e-12)
        assert eps < 0.5
        # the kernel found the minimum over all hypotheses
        assert eps == pytest.approx(_brute_force_min_pseudo_loss(X, y_idx, D), abs=1e-12)
        beta = eps / (1 - eps)
        assert clf.estimator_weights_[t] == pytest.approx(np.log(1 / beta))
        h_true = h[np.arange(len(y)), y_idx][:, None]
        D = D * beta ** (0.5 * (1 + h_true - h))
        D[np.arange(len(y)), y_idx] = 0.0
        D /= D.sum()


def test_mislabel_distribution_stays_normalised():
    X, y = load_wine(return_X_y=True)
    _, rounds, y_idx = _fit_and_rounds(X, y, n_estimators=40)
    rows = np.arange(len(y))
    for rec in rounds:
        for D in (rec["D"], rec["D_next"]):
            assert D.sum() == pytest.approx(1.0, abs=1e-12)
            assert np.all(D[rows, y_idx] == 0)
            assert np.all(D >= 0)
        assert rec["eps"] < 0.5


def test_initial_distribution_uses_sample_weight():
    X, y = load_wine(return_X_y=True)
    sw = np.random.default_rng(0).random(len(y)) + 0.1
    clf = AdaBoostM2(n_estimators=1).fit(X, y)
    D0 = next(clf._rounds(X, np.searchsorted(clf.classes_, y), sw))["D"]
    K = 3
    expected = np.repeat((sw / (sw.sum() * (K - 1)))[:, None], K, axis=1)
    expected[np.arange(len(y)), y] = 0
    np.testing.assert_allclose(D0, expected)


def test_prediction_is_argmax_of_weighted_votes():
    X, y = load_wine(return_X_y=True)
    clf = AdaBoostM2(n_estimators=25).fit(X, y)
    S = sum(clf.estimator_weights_[t] * _outputs_from_attributes(clf, X, t)
            for t in range(clf.n_estimators_))
    np.testing.assert_allclose(clf.decision_function(X), S, rtol=1e-12)
    np.testing.assert_array_equal(clf.predict(X), clf.classes_[S.argmax(axis=1)])
    P = clf.predict_proba(X)
    np.testing.assert_allclose(P.sum(axis=1), 1.0)
    np.testing.assert_array_equal(P.argmax(axis=1), S.argmax(axis=1))
    staged = list(clf.staged_decision_function(X))
    assert len(staged) == clf.n_estimators_
    np.testing.assert_allclose(staged[-1], S)
    assert list(clf.staged_score(X, y))[-1] == pytest.approx(clf.score(X, y))


def test_two_classes_follow_the_binary_convention():
    X, y = make_classification(n_samples=200, random_state=0)
    clf = AdaBoostM2(n_estimators=20).fit(X, y)
    d = clf.decision_function(X)
    assert d.shape == (200,)
    np.testing.assert_array_equal(clf.predict(X) == 1, d > 0)
    np.testing.assert_allclose(d, clf.predict_proba(X)[:, 1] - clf.predict_proba(X)[:, 0])


def test_sample_weight_zero_equals_removing_rows():
    X, y = load_wine(return_X_y=True)
    sw = np.ones(len(y))
    sw[::3] = 0
    a = AdaBoostM2(n_estimators=15).fit(X, y, sample_weight=sw)
    b = AdaBoostM2(n_estimators=15).fit(X[sw > 0], y[sw > 0])
    np.testing.assert_allclose(a.estimator_errors_, b.estimator_errors_)
    np.testing.assert_allclose(a.decision_function(X), b.decision_function(X))


def test_uninformative_and_perfect_cases():
    X = np.ones((30, 2))
    y = np.arange(30) % 3
    clf = AdaBoostM2(n_estimators=10).fit(X, y)
    assert clf.n_estimators_ == 1 and clf.estimator_errors_[0] == pytest.approx(0.5)
    assert np.all(np.isfinite(clf.predict_proba(X)))
    X = np.arange(30, dtype=float)[:, None]
    clf = AdaBoostM2(n_estimators=10).fit(X, y // 1 * 0 + (X[:, 0] > 14))
    assert clf.estimator_errors_[-1] == 0.0
    assert np.isfinite(clf.estimator_weights_).all()


def test_missing_values_and_inf():
    rng = np.random.default_rng(0)
    X = rng.normal(size=(300, 3))
    y = np.digitize(X[:, 0], [-0.5, 0.5])
    X[rng.random(300) < 0.2, 0] = np.nan
    clf = AdaBoostM2(n_estimators=30).fit(X, y)
    assert np.isfinite(clf.decision_function(X)).all()
    assert clf.score(X, y) > 0.7
    with pytest.raises(ValueError, match="inf"):
        clf.fit(np.full((3, 3), np.inf), [0, 1, 2])


@pytest.mark.parametrize("loader", [load_digits, load_wine], ids=["digits", "wine"])
def test_accuracy_against_samme_and_decision_list(loader, capsys):
    X, y = loader(return_X_y=True)
    Xtr, Xte, ytr, yte = train_test_split(X, y, stratify=y, random_state=0)
    rounds = 50
    scores = {}
    for name, est in [
        ("AdaBoostM2", AdaBoostM2(n_estimators=rounds)),
        ("StumpAdaBoost (SAMME)", StumpAdaBoost(n_estimators=rounds, n_jobs=1)),
        ("SequentialDecisionList",
         SequentialDecisionList(StumpAdaBoost(n_estimators=rounds, n_jobs=1), cv=None)),
    ]:
        scores[name] = est.fit(Xtr, ytr).score(Xte, yte)
    with capsys.disabled():
        print(f"\n{loader.__name__}, {rounds} rounds, held-out accuracy: "
              + ", ".join(f"{k} {v:.3f}" for k, v in scores.items()))
    assert scores["AdaBoostM2"] > 0.85
    # pseudo-loss boosting uses K stumps per round: it should not trail SAMME by much
    assert scores["AdaBoostM2"] >= scores["StumpAdaBoost (SAMME)"] - 0.05


def test_pipeline_gridsearch_persistence(tmp_path):
    X, y = load_wine(return_X_y=True)
    grid = GridSearchCV(make_pipeline(StandardScaler(), AdaBoostM2()),
                        {"adaboostm2__n_estimators": [5, 20]}, cv=3).fit(X, y)
    assert grid.best_params_["adaboostm2__n_estimators"] == 20
    path = tmp_path / "m2.joblib"
    joblib.dump(grid.best_estimator_, path)
    np.testing.assert_array_equal(joblib.load(path).predict(X), grid.predict(X))


def test_hist_splitter_matches_exact_on_few_values():
    rng = np.random.default_rng(1)
    X = rng.integers(0, 30, size=(400, 5)).astype(float)
    y = np.digitize(X[:, 2] + rng.normal(0, 3, 400), [10, 20])
    a = AdaBoostM2(n_estimators=20).fit(X, y)
    b = AdaBoostM2(n_estimators=20, splitter="hist").fit(X, y)
    np.testing.assert_allclose(a.decision_function(X), b.decision_function(X))


def test_nan_goes_to_the_heavier_side_for_a_feature_without_nan_at_fit():
    rng = np.random.default_rng(3)
    X = rng.normal(size=(200, 2))
    y = np.digitize(X[:, 0], [-1.0, 0.2])
    clf = AdaBoostM2(n_estimators=1).fit(X, y)  # first round: mass uniform over rows
    j = clf.stump_features_[0]
    for k in range(3):
        thr = clf.stump_thresholds_[0, k]
        if np.isnan(thr):
            continue
        more_right = np.sum(X[:, j] > thr) > np.sum(X[:, j] <= thr)
        assert clf.stump_missing_right_[0, k] == more_right
    Xn = X[:3].copy()
    Xn[:, j] = np.nan
    assert np.isfinite(clf.decision_function(Xn)).all()


@pytest.mark.parametrize("verbose, n_lines", [(0, 0), (1, 10), (2, 20)])
def test_verbose_prints_progress_and_leaves_the_model_alone(capsys, verbose, n_lines):
    X, y = make_classification(n_samples=300, n_classes=3, n_informative=4,
                               random_state=4)
    quiet = AdaBoostM2(n_estimators=20).fit(X, y)
    capsys.readouterr()
    loud = AdaBoostM2(n_estimators=20, verbose=verbose).fit(X, y)
    assert loud.n_estimators_ == 20
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == n_lines
    if n_lines:
        assert all(line.startswith("[AdaBoostM2] round ") for line in lines)
        assert "round 20/20" in lines[-1] and "training error" in lines[-1]
    np.testing.assert_array_equal(loud.predict(X), quiet.predict(X))
    np.testing.assert_array_equal(loud.predict_proba(X), quiet.predict_proba(X))
