"""SequentialDecisionList: the list walk, the order search and the chain margins."""

import itertools

import joblib
import numpy as np
import pytest
from joblib import parallel_backend
from sklearn.base import clone
from sklearn.datasets import make_blobs, make_classification
from sklearn.linear_model import LogisticRegression
from sklearn.model_selection import GridSearchCV, StratifiedKFold
from sklearn.naive_bayes import GaussianNB
from sklearn.neighbors import KNeighborsClassifier
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler

from skboostrange import SequentialDecisionList, StumpAdaBoost, ViolaJonesBoost


@pytest.fixture(scope="module")
def four_classes():
    X, y = make_blobs(n_samples=240, centers=4, cluster_std=2.5, random_state=0)
    labels = np.array(["corridor", "doorway", "room", "hall"])
    return X, labels[y]


def _walk_by_hand(clf, X):
    """Go down order_ sample by sample; the first positive classifier wins."""
    out = []
    for x in X:
        label = clf.order_[-1]
        for c in clf.order_[:-1]:
            if clf.estimators_[c].predict(x[None, :])[0] == 1:
                label = c
                break
        out.append(label)
    return np.array(out)


def test_fixed_order_predictions_equal_walking_the_list(four_classes):
    X, y = four_classes
    order = ["room", "hall", "corridor", "doorway"]
    base = StumpAdaBoost(n_estimators=15, n_jobs=1)
    clf = SequentialDecisionList(base, order=order).fit(X, y)
    np.testing.assert_array_equal(clf.order_, order)
    assert clf.order_scores_ == {}
    np.testing.assert_array_equal(clf.predict(X), _walk_by_hand(clf, X))
    # another order gives other predictions from the same classifiers
    clf2 = SequentialDecisionList(StumpAdaBoost(n_estimators=15, n_jobs=1),
                                  order=order[::-1]).fit(X, y)
    np.testing.assert_array_equal(clf2.predict(X), _walk_by_hand(clf2, X))
    assert (clf2.predict(X) != clf.predict(X)).any()


def test_auto_order_scores_every_order_out_of_fold(four_classes):
    X, y = four_classes
    base = LogisticRegression()
    clf = SequentialDecisionList(base, cv=3).fit(X, y)
    K = 4
    assert len(clf.order_scores_) == 24
    best = max(clf.order_scores_.values())
    assert clf.order_scores_[tuple(clf.order_)] == best
    # independent recomputation: the same stratified folds, one fit per class and fold
    folds = list(StratifiedKFold(3).split(X, y))
    dec = np.zeros((len(y), K), dtype=bool)
    for k, c in enumerate(clf.classes_):
        for tr, te in folds:
            m = clone(base).fit(X[tr], (y[tr] == c).astype(int))
            dec[te, k] = m.decision_function(X[te]) > 0
    for perm in itertools.permutations(range(K)):
        pred = []
        for i in range(len(y)):
            lab = perm[-1]
            for k in perm[:-1]:
                if dec[i, k]:
                    lab = k
                    break
            pred.append(lab)
        acc = np.mean(clf.classes_[pred] == y)
        key = tuple(clf.classes_[list(perm)].tolist())
        assert clf.order_scores_[key] == pytest.approx(acc)


def test_order_search_does_not_refit_per_order(four_classes, monkeypatch):
    X, y = four_classes
    calls = []

    class Counting(LogisticRegression):
        def fit(self, X, y, sample_weight=None):
            calls.append(1)
            return super().fit(X, y, sample_weight=sample_weight)

    SequentialDecisionList(Counting(), cv=3).fit(X, y)
    assert len(calls) == 4 * (3 + 1)  # K classes x (3 folds + the final fit)


def test_cv_none_scores_on_training_decisions(four_classes):
    X, y = four_classes
    clf = SequentialDecisionList(LogisticRegression(), cv=None).fit(X, y)
    for order, score in list(clf.order_scores_.items())[:5]:
        fixed = SequentialDecisionList(LogisticRegression(), order=list(order)).fit(X, y)
        assert fixed.score(X, y) == pytest.approx(score)


def test_greedy_beyond_max_exhaustive_classes(four_classes):
    X, y = four_classes
    clf = SequentialDecisionList(LogisticRegression(), max_exhaustive_classes=3).fit(X, y)
    assert len(clf.order_scores_) == 1
    # greedy: ascending out-of-fold binary error
    folds = list(StratifiedKFold(3).split(X, y))
    errs = []
    for c in clf.classes_:
        wrong = 0
        for tr, te in folds:
            m = LogisticRegression().fit(X[tr], (y[tr] == c).astype(int))
            wrong += np.sum((m.decision_function(X[te]) > 0) != (y[te] == c))
        errs.append(wrong / len(y))
    np.testing.assert_array_equal(clf.order_, clf.classes_[np.argsort(errs, kind="stable")])


def test_chain_margin_positive_for_exactly_one_class(four_classes):
    X, y = four_classes
    clf = SequentialDecisionList(StumpAdaBoost(n_estimators=20, n_jobs=1)).fit(X, y)
    rng = np.random.default_rng(0)
    Xt = np.vstack([X, rng.uniform(X.min(0) - 5, X.max(0) + 5, size=(200, 2))])
    m = clf.decision_function(Xt)
    assert m.shape == (len(Xt), 4)
    np.testing.assert_array_equal((m > 0).sum(axis=1), 1)
    pred = clf.predict(Xt)
    np.testing.assert_array_equal(clf.classes_[m.argmax(axis=1)], pred)
    P = clf.predict_proba(Xt)
    np.testing.assert_allclose(P.sum(axis=1), 1)
    np.testing.assert_array_equal(clf.classes_[P.argmax(axis=1)], pred)
    # the margin formula itself, from the binary decision functions
    f = np.column_stack([clf.estimators_[c].decision_function(Xt) for c in clf.order_[:-1]])
    expect = np.empty((len(Xt), 4))
    for i in range(3):
        expect[:, i] = np.min(np.column_stack([f[:, i]] + [-f[:, j] for j in range(i)]),
                              axis=1)
    expect[:, 3] = np.min(-f, axis=1)
    idx = np.searchsorted(clf.classes_, clf.order_)
    np.testing.assert_allclose(m[:, idx], expect)


def test_exact_zero_margin_counts_as_negative():
    # a classifier whose decision is exactly 0 everywhere: nobody fires, default wins
    class Zero(LogisticRegression):
        def decision_function(self, X):
            return np.zeros(len(X))

    X, y = make_blobs(n_samples=60, centers=3, random_state=0)
    clf = SequentialDecisionList(Zero(), order=[2, 0, 1]).fit(X, y)
    np.testing.assert_array_equal(clf.predict(X), 1)
    m = clf.decision_function(X)
    np.testing.assert_array_equal((m > 0).sum(axis=1), 1)
    np.testing.assert_array_equal(m.argmax(axis=1), 1)
    np.testing.assert_array_equal(clf.predict_proba(X).argmax(axis=1), 1)


@pytest.mark.parametrize("base", [LogisticRegression(), GaussianNB(),
                                  KNeighborsClassifier(5), ViolaJonesBoost(10)],
                         ids=["logistic", "gaussian_nb", "knn", "viola_jones"])
def test_any_binary_classifier(base, four_classes):
    X, y = four_classes
    clf = SequentialDecisionList(base).fit(X, y)
    m = clf.decision_function(X)
    assert np.isfinite(m).all()
    np.testing.assert_array_equal((m > 0).sum(axis=1), 1)
    np.testing.assert_array_equal(clf.classes_[m.argmax(axis=1)], clf.predict(X))
    # one-vs-rest with a linear model cannot isolate a middle blob: a loose floor
    assert clf.score(X, y) > 0.5


def test_margin_from_predict_proba_is_clipped_log_odds():
    from skboostrange.ensemble._decision_list import _binary_margin

    X, y = make_blobs(n_samples=100, centers=2, cluster_std=0.3, random_state=0)
    nb = GaussianNB().fit(X, y)
    f = _binary_margin(nb, X)
    p = np.clip(nb.predict_proba(X)[:, 1], 1e-15, 1 - 1e-15)
    np.testing.assert_allclose(f, np.log(p / (1 - p)))
    assert np.isfinite(f).all() and np.abs(f).max() <= 36.05


def test_binary_training_errors(four_classes):
    X, y = four_classes
    base = StumpAdaBoost(n_estimators=10, n_jobs=1)
    clf = SequentialDecisionList(base, cv=None).fit(X, y)
    for c, err in clf.binary_training_errors_.items():
        pred = clf.estimators_[c].predict(X)
        assert err == pytest.approx(np.mean(pred != (y == c)))
    assert set(clf.binary_training_errors_) == set(clf.classes_.tolist())


def test_parallel_results_do_not_depend_on_jobs_or_backend(four_classes):
    X, y = four_classes
    base = StumpAdaBoost(n_estimators=10, n_jobs=1)
    a = SequentialDecisionList(base, n_jobs=1).fit(X, y)
    b = SequentialDecisionList(base, n_jobs=2).fit(X, y)
    with parallel_backend("threading", n_jobs=2):
        c = SequentialDecisionList(base).fit(X, y)
    for other in (b, c):
        assert other.order_scores_ == a.order_scores_
        np.testing.assert_array_equal(other.decision_function(X), a.decision_function(X))


def test_sample_weight_is_passed_and_used(four_classes):
    X, y = four_classes
    sw = np.where(y == "room", 5.0, 1.0)
    base = StumpAdaBoost(n_estimators=10, n_jobs=1)
    a = SequentialDecisionList(base, cv=None).fit(X, y, sw)
    for c, err in a.binary_training_errors_.items():
        pred = a.estimators_[c].predict(X)
        assert err == pytest.approx(np.average(pred != (y == c), weights=sw))
    with pytest.raises(ValueError, match="does not accept sample_weight"):
        SequentialDecisionList(KNeighborsClassifier()).fit(X, y, sample_weight=sw)


def test_bad_parameters(four_classes):
    X, y = four_classes
    with pytest.raises(ValueError, match="permutation of the classes"):
        SequentialDecisionList(LogisticRegression(),
                               order=["room", "room", "hall", "corridor"]).fit(X, y)
    with pytest.raises(ValueError, match="each of the 4 classes"):
        SequentialDecisionList(LogisticRegression(), order=["room"]).fit(X, y)

    class NoScores:
        def fit(self, X, y):
            return self

        def get_params(self, deep=False):
            return {}

    with pytest.raises(ValueError, match="decision_function or predict_proba"):
        SequentialDecisionList(NoScores()).fit(X, y)
    with pytest.raises(ValueError, match="at least 2 classes"):
        SequentialDecisionList(LogisticRegression()).fit(X, np.zeros(len(X)))


def test_two_classes_binary_decision_shape():
    X, y = make_classification(n_samples=150, random_state=0)
    clf = SequentialDecisionList(LogisticRegression()).fit(X, y)
    d = clf.decision_function(X)
    assert d.shape == (150,)
    np.testing.assert_array_equal(d > 0, clf.predict(X) == 1)


def test_default_estimator_pipeline_gridsearch_persistence(tmp_path, four_classes):
    X, y = four_classes
    default = SequentialDecisionList()._base_estimator()
    assert isinstance(default, StumpAdaBoost) and default.n_estimators == 100
    clf = SequentialDecisionList(cv=None).fit(X[:60], y[:60])
    assert all(isinstance(e, StumpAdaBoost) for e in clf.estimators_.values())
    pipe = make_pipeline(StandardScaler(),
                         SequentialDecisionList(StumpAdaBoost(n_estimators=5, n_jobs=1)))
    grid = GridSearchCV(pipe, {"sequentialdecisionlist__estimator__n_estimators": [3, 10]},
                        cv=3).fit(X, y)
    path = tmp_path / "sdl.joblib"
    joblib.dump(grid.best_estimator_, path)
    np.testing.assert_array_equal(joblib.load(path).predict(X), grid.predict(X))


def test_cv_must_partition_the_samples(four_classes):
    from sklearn.model_selection import ShuffleSplit

    X, y = four_classes
    with pytest.raises(ValueError, match="exactly one test fold"):
        SequentialDecisionList(LogisticRegression(),
                               cv=ShuffleSplit(3, random_state=0)).fit(X, y)
    with pytest.raises(ValueError, match="permutation of the classes"):
        SequentialDecisionList(LogisticRegression(), order=[0, 1, 2, 3]).fit(X, y)


def test_parallel_jobs_fit_inner_kernels_on_one_thread(four_classes, monkeypatch):
    X, y = four_classes
    seen = []
    original = StumpAdaBoost._fit  # behind fit and the shared-search fit

    def recording_fit(self, *args, **kwargs):
        seen.append(self.n_jobs)
        return original(self, *args, **kwargs)

    monkeypatch.setattr(StumpAdaBoost, "_fit", recording_fit)
    base = StumpAdaBoost(n_estimators=5)  # n_jobs=None: all cores for its own kernel
    with parallel_backend("threading", n_jobs=2):
        par = SequentialDecisionList(base).fit(X, y)
    assert seen and set(seen) == {1}
    assert all(e.n_jobs is None for e in par.estimators_.values())
    seen.clear()
    seq = SequentialDecisionList(base, n_jobs=1).fit(X, y)
    assert set(seen) == {None}
    np.testing.assert_array_equal(par.decision_function(X), seq.decision_function(X))


def test_shared_presorted_search_gives_the_same_list_as_separate_fits(
    four_classes, monkeypatch
):
    # the decision list sorts the features once and filters them for every fold; a
    # classifier without that path (a subclass hiding it) sorts in every fit
    from skboostrange._stumps import StumpSearch

    X, y = four_classes
    subsets = []
    original = StumpSearch.subset
    monkeypatch.setattr(StumpSearch, "subset",
                        lambda self, *a: subsets.append(1) or original(self, *a))

    class Plain(StumpAdaBoost):
        _fit_with_search = property()  # hasattr(...) is False

    shared = SequentialDecisionList(StumpAdaBoost(n_estimators=15)).fit(X, y)
    assert len(subsets) == 3  # one filtered search per cross-validation fold
    plain = SequentialDecisionList(Plain(n_estimators=15)).fit(X, y)
    assert len(subsets) == 3
    assert shared.order_scores_ == plain.order_scores_
    np.testing.assert_array_equal(shared.decision_function(X), plain.decision_function(X))
