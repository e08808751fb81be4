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


class _Separate(StumpAdaBoost):
    """StumpAdaBoost under another name: its classifiers are fitted one at a time."""


def test_parallel_jobs_fit_inner_kernels_on_one_thread(four_classes, monkeypatch):
    from skboostrange._stumps import StumpSearch
    from skboostrange.ensemble._base import effective_n_threads

    X, y = four_classes
    fitted, predicting, threads = [], [], []
    original_fit = StumpAdaBoost._fit  # behind fit and the shared-search fit
    monkeypatch.setattr(StumpAdaBoost, "_fit", lambda self, *a, **k: fitted.append(
        self.n_jobs) or original_fit(self, *a, **k))
    original_decision = StumpAdaBoost.decision_function
    monkeypatch.setattr(StumpAdaBoost, "decision_function",
                        lambda self, X: predicting.append(self.n_jobs)
                        or original_decision(self, X))
    original_init = StumpSearch.__init__

    def recording_init(self, X, sample_weight, **kwargs):
        threads.append(kwargs.get("n_threads", 1))
        original_init(self, X, sample_weight, **kwargs)

    monkeypatch.setattr(StumpSearch, "__init__", recording_init)
    for cls in (StumpAdaBoost, _Separate):  # boosted jointly / fitted one at a time
        for log in (fitted, predicting, threads):
            log.clear()
        base = cls(n_estimators=5)  # n_jobs=None: the context's 2 threads on its own
        with parallel_backend("threading", n_jobs=2):
            par = SequentialDecisionList(base).fit(X, y)
        assert threads == [1]  # the search shared by the fits is prepared for one thread
        assert predicting and set(predicting) == {1}
        if cls is _Separate:
            assert fitted and set(fitted) == {1}
        else:
            assert fitted == []
        assert all(e.n_jobs is None for e in par.estimators_.values())
        for log in (fitted, predicting, threads):
            log.clear()
        seq = SequentialDecisionList(base, n_jobs=1).fit(X, y)
        assert threads == [effective_n_threads(None)]
        assert set(predicting) == {None}
        assert set(fitted) == ({None} if cls is _Separate else set())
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


# --------------------------------------------------------------------------------------
# the K one-vs-rest classifiers of a split boosted together

def _fitted_state(est):
    """Every attribute a fit sets (the parameters included), by name."""
    return {k: v for k, v in vars(est).items()}


def _assert_same_value(va, vb, where):
    if isinstance(va, (tuple, list)):
        assert type(va) is type(vb) and len(va) == len(vb), where
        for x, z in zip(va, vb):
            _assert_same_value(x, z, where)
    elif isinstance(va, np.ndarray):
        assert isinstance(vb, np.ndarray) and va.dtype == vb.dtype, where
        np.testing.assert_array_equal(va, vb, err_msg=where)
    else:
        assert va == vb or (va != va and vb != vb), f"{where}: {va} {vb}"


def _assert_same_fit(joint, alone, where):
    a, b = _fitted_state(joint), _fitted_state(alone)
    assert sorted(a) == sorted(b), where
    for key in a:
        _assert_same_value(a[key], b[key], f"{where}: {key}")


def _xor_cells():
    """Class 0 is a XOR b: no stump beats chance (a constant stump, then a stop)."""
    X = np.array([[0, 0], [0, 1], [1, 0], [1, 1]] * 16, dtype=float)
    a, b = X[:, 0], X[:, 1]
    return X, np.where(a != b, 0, np.where(a == 1, 1, 2))


def _separable_class():
    """Class 2 is x0 > 0 (a perfect first stump, then a stop); the others overlap."""
    X, y = make_blobs(n_samples=300, centers=[[0, 0], [1.5, 0], [0, 1.5]],
                      cluster_std=1.0, random_state=3)
    X = np.column_stack([(y == 2).astype(float), X])
    return X, y


def _noisy(nan=False, n=300, d=6, seed=0):
    X, y = make_classification(n_samples=n, n_features=d, n_informative=4, n_classes=4,
                               n_clusters_per_class=1, flip_y=0.1, random_state=seed)
    X = np.round(X, 1)  # ties between values
    if nan:
        rng = np.random.default_rng(seed)
        X[rng.random(X.shape) < 0.15] = np.nan
        X[:, 0] = np.where(y == 1, np.nan, X[:, 0])  # NaN that tells a class
    return X, y


def _sample_weight(y, seed=0):
    rng = np.random.default_rng(seed)
    return np.where(rng.random(y.size) < 0.1, 0.0, rng.exponential(size=y.size))


JOINT_CASES = {
    "plain": lambda: (*_noisy(), None, {}),
    "nan": lambda: (*_noisy(nan=True), None, {}),
    "sample_weight": lambda: (*_noisy(nan=True), _sample_weight(_noisy()[1]), {}),
    "class_weight_balanced": lambda: (*_noisy(), None, {"class_weight": "balanced"}),
    "class_weight_dict_and_sample_weight": lambda: (
        *_noisy(seed=1), _sample_weight(_noisy(seed=1)[1], 1),
        {"class_weight": {0: 1.0, 1: 3.5}}),
    "perfect_stump_stops": lambda: (*_separable_class(), None, {}),
    "chance_stump_stops": lambda: (*_xor_cells(), None, {}),
    "learning_rate": lambda: (*_noisy(seed=2), None, {"learning_rate": 0.3}),
}


def _record_splits(monkeypatch):
    """Record, per split, the rows, the classifiers the joint boosting returns and the
    stump search it used."""
    import skboostrange.ensemble._decision_list as dl

    calls = []
    original = dl._fit_one_vs_rest

    def recording(base, X, y_bins, train, test, sample_weight, single_thread, search):
        out = original(base, X, y_bins, train, test, sample_weight, single_thread, search)
        calls.append((train, test, out, search))
        return out

    monkeypatch.setattr(dl, "_fit_one_vs_rest", recording)
    return calls


@pytest.mark.parametrize("case", list(JOINT_CASES))
def test_joint_boosting_equals_fitting_each_classifier_alone(case, monkeypatch):
    X, y, sw, params = JOINT_CASES[case]()
    base = StumpAdaBoost(n_estimators=25, random_state=0, n_jobs=1, **params)
    calls = _record_splits(monkeypatch)
    clf = SequentialDecisionList(base).fit(X, y, sample_weight=sw)
    assert len(calls) == 3 + 1
    classes = np.unique(y)
    stopped = []
    for train, test, out, search in calls:
        for k, (est, margin) in enumerate(out):
            # the classifier fitted alone on the same prepared search (the features of
            # the folds are not sorted again: a fresh sort may order tied values
            # differently, which can flip the NaN side of a stump whose two sides
            # weigh exactly the same)
            yk = (y[train] == classes[k]).astype(np.int64)
            alone = clone(base)._fit_with_search(
                X[train], yk, None if sw is None else sw[train], search)
            _assert_same_fit(est, alone, f"{case}, class {k}, {train.size} rows")
            np.testing.assert_array_equal(margin, alone.decision_function(X[test]))
            stopped.append(alone.n_estimators_ < base.n_estimators)
    if case.endswith("_stops"):
        # a classifier stopped early while others of its split went on
        assert any(stopped) and not all(stopped)
    for c in clf.classes_:  # on all rows: the same as a plain fit
        yc = (y == c).astype(np.int64)
        _assert_same_fit(clf.estimators_[c], clone(base).fit(X, yc, sample_weight=sw),
                         f"{case}, final classifier of {c}")
    # and the list as a whole equals the one made of separate fits
    monkeypatch.setattr("skboostrange.ensemble._decision_list._boosts_jointly",
                        lambda base: False)
    separate = SequentialDecisionList(base).fit(X, y, sample_weight=sw)
    assert clf.order_scores_ == separate.order_scores_
    np.testing.assert_array_equal(clf.order_, separate.order_)
    assert clf.binary_training_errors_ == separate.binary_training_errors_
    np.testing.assert_array_equal(clf.decision_function(X), separate.decision_function(X))
    np.testing.assert_array_equal(clf.predict(X), separate.predict(X))


@pytest.mark.parametrize("cv", [3, None], ids=["splits_in_threads", "kernel_threads"])
def test_joint_boosting_does_not_depend_on_threads(cv, monkeypatch):
    # large enough that the search runs threaded (>= 250,000 entries per fold). With
    # folds, two kernel threads go to two splits boosted in parallel threads; with one
    # split (cv=None), the kernel passes run on two threads
    import threading

    X, y = make_classification(n_samples=4000, n_features=100, n_informative=10,
                               n_classes=4, random_state=0)
    X[::7, 3] = np.nan
    calls = _record_splits(monkeypatch)
    import skboostrange.ensemble._decision_list as dl

    where = []
    recording = dl._fit_one_vs_rest
    monkeypatch.setattr(dl, "_fit_one_vs_rest", lambda *a: where.append(
        threading.get_ident()) or recording(*a))
    one = SequentialDecisionList(StumpAdaBoost(8, n_jobs=1, random_state=0),
                                 cv=cv).fit(X, y)
    two = SequentialDecisionList(StumpAdaBoost(8, n_jobs=2, random_state=0),
                                 cv=cv).fit(X, y)
    n_splits = 4 if cv else 1
    assert len(calls) == 2 * n_splits
    calls1, calls2 = calls[:n_splits], calls[n_splits:]
    # the threads record the splits in the order they finish
    calls2 = [next(c for c in calls2 if np.array_equal(c[0], c1[0])) for c1 in calls1]
    assert all(c[3].n_threads == 1 for c in calls1)
    assert all(c[3].n_threads == (1 if cv else 2) for c in calls2)
    assert set(where[:n_splits]) == {threading.get_ident()}
    if cv:
        assert threading.get_ident() not in where[n_splits:]
    assert one.order_scores_ == two.order_scores_
    for (_, _, out1, _), (_, _, out2, _) in zip(calls1, calls2):
        for (e1, m1), (e2, m2) in zip(out1, out2):
            assert e2.n_jobs == 2
            _assert_same_fit(e1, e2.set_params(n_jobs=1), "threads")
            np.testing.assert_array_equal(m1, m2)
    np.testing.assert_array_equal(one.decision_function(X), two.decision_function(X))


def test_one_joint_fit_per_split_and_one_search_pass_per_round(monkeypatch):
    # the joint counterpart of test_order_search_does_not_refit_per_order: K * (3 + 1)
    # classifiers come from 3 + 1 joint fits, no classifier is fitted on its own, and
    # every round of a split asks the stump search once for all K classifiers
    import skboostrange.ensemble._decision_list as dl
    from skboostrange._stumps import StumpSearch

    X, y = _noisy(n=400)
    joint, alone, passes, single = [], [], [], []
    original_boost = dl._boost_jointly
    monkeypatch.setattr(dl, "_boost_jointly",
                        lambda ests, *a, **k: joint.append(len(ests))
                        or original_boost(ests, *a, **k))
    original_fit = StumpAdaBoost._fit
    monkeypatch.setattr(StumpAdaBoost, "_fit",
                        lambda self, *a, **k: alone.append(1)
                        or original_fit(self, *a, **k))
    original_columns = StumpSearch.halfline_columns
    monkeypatch.setattr(StumpSearch, "halfline_columns",
                        lambda self, V, **kw: passes.append(V.shape[0])
                        or original_columns(self, V, **kw))
    original_halfline = StumpSearch.halfline
    monkeypatch.setattr(StumpSearch, "halfline",
                        lambda self, v: single.append(1) or original_halfline(self, v))
    clf = SequentialDecisionList(StumpAdaBoost(n_estimators=7, n_jobs=1), cv=3).fit(X, y)
    assert joint == [4] * (3 + 1)
    assert alone == [] and single == []
    assert passes == [4] * (7 * (3 + 1))
    assert all(e.n_estimators_ == 7 for e in clf.estimators_.values())


def test_classifiers_that_cannot_share_the_search_are_fitted_alone(four_classes,
                                                                    monkeypatch):
    # a class weight of zero takes rows out of one classifier's search: that classifier
    # is fitted on its own, the others of its split together
    X, y = four_classes
    base = StumpAdaBoost(n_estimators=10, n_jobs=1, class_weight={0: 0.0, 1: 1.0})
    calls = _record_splits(monkeypatch)
    clf = SequentialDecisionList(base).fit(X, y)
    for train, test, out, search in calls:
        for k, (est, margin) in enumerate(out):
            yk = (y[train] == clf.classes_[k]).astype(np.int64)
            alone = clone(base)._fit_with_search(X[train], yk, None, search)
            np.testing.assert_array_equal(est.stump_thresholds_, alone.stump_thresholds_)
            np.testing.assert_array_equal(margin, alone.decision_function(X[test]))


def test_halfline_columns_equal_single_halfline_queries():
    from skboostrange._stumps import StumpSearch

    rng = np.random.default_rng(0)
    for trial in range(12):
        n, d = int(rng.integers(3, 400)), int(rng.integers(1, 9))
        X = rng.normal(size=(n, d)).round(int(rng.integers(0, 3)))
        X[rng.random((n, d)) < 0.1] = np.nan
        sw = rng.random(n) * (rng.random(n) > 0.2)
        search = StumpSearch(X, sw)
        if trial % 2:
            rows = np.sort(rng.choice(n, n // 2 + 1, replace=False))
            search, n = search.subset(rows, sw[rows]), rows.size
        V = rng.normal(size=(int(rng.integers(1, 10)), n))
        for v, got in zip(V, search.halfline_columns(V)):
            want = search.halfline(v)
            for name in ("gain", "nan_mass", "nan_in_region", "total", "threshold",
                         "right"):
                np.testing.assert_array_equal(getattr(got, name), getattr(want, name))


@pytest.mark.parametrize("verbose", [0, 1])
def test_verbose_prints_the_fits_and_the_order_search(capsys, four_classes, verbose):
    X, y = four_classes
    est = StumpAdaBoost(n_estimators=10)
    quiet = SequentialDecisionList(est).fit(X, y)
    capsys.readouterr()
    loud = SequentialDecisionList(est, verbose=verbose).fit(X, y)
    out = capsys.readouterr().out
    if verbose:
        fits, search = out.strip().splitlines()
        # 4 classes on all data and on 3 folds
        assert fits.startswith("[SequentialDecisionList] fitted 16 one-vs-rest")
        for c, e in loud.binary_training_errors_.items():
            assert f"{c!r}: {e:.4f}" in fits
        assert "scored 24 orders" in search
        assert repr(loud.order_.tolist()) in search
        assert f"{max(loud.order_scores_.values()):.4f}" in search
    else:
        assert out == ""
    np.testing.assert_array_equal(loud.order_, quiet.order_)
    np.testing.assert_array_equal(loud.predict(X), quiet.predict(X))
    np.testing.assert_array_equal(loud.decision_function(X), quiet.decision_function(X))
