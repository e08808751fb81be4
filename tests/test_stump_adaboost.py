import io
import pickle

import joblib
import numpy as np
import pandas as pd
import pytest
from sklearn.datasets import (
    load_breast_cancer,
    load_digits,
    load_iris,
    load_wine,
    make_classification,
)
from sklearn.ensemble import AdaBoostClassifier
from sklearn.model_selection import (
    GridSearchCV,
    RepeatedStratifiedKFold,
    cross_val_score,
)
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler
from sklearn.tree import DecisionTreeClassifier

from skboostrange import StumpAdaBoost


def reference_adaboost(X, y, T):
    """Discrete AdaBoost of the lecture, written plainly: y in {-1, +1}.

    The weak learners are all stumps ``s * sign(x_j - t)`` plus the two constants.
    """
    n, d = X.shape
    w = np.full(n, 1.0 / n)
    rounds = []
    for _ in range(T):
        best = None
        for j in range(d):
            u = np.unique(X[:, j])
            for t in (u[:-1] + u[1:]) / 2:
                for s in (1, -1):
                    h = np.where(X[:, j] > t, s, -s)
                    eps = w[h != y].sum()
                    if best is None or eps < best[0] - 1e-12:
                        best = (eps, j, t, s, h)
        for s in (1, -1):  # the constant stumps, chosen only when strictly better
            h = np.full(n, s)
            eps = w[h != y].sum()
            if eps < best[0] - 1e-12:
                best = (eps, -1, np.nan, s, h)
        eps, j, t, s, h = best
        alpha = 0.5 * np.log((1 - eps) / eps)
        w = w * np.exp(-alpha * y * h)
        z = w.sum()
        w /= z
        rounds.append((eps, alpha, j, t, z))
    return rounds


def test_matches_plain_reimplementation_round_by_round():
    rng = np.random.default_rng(0)
    X = rng.uniform(-1, 1, size=(40, 2))
    y01 = (X[:, 0] ** 2 + X[:, 1] ** 2 < 0.5).astype(int)  # a disc: needs many stumps
    ref = reference_adaboost(X, 2 * y01 - 1, 8)
    clf = StumpAdaBoost(n_estimators=8).fit(X, y01)
    assert clf.n_estimators_ == 8
    np.testing.assert_allclose(clf.estimator_errors_, [r[0] for r in ref], rtol=1e-10)
    np.testing.assert_allclose(clf.estimator_weights_, [r[1] for r in ref], rtol=1e-10)
    np.testing.assert_array_equal(clf.stump_features_, [r[2] for r in ref])
    np.testing.assert_allclose(clf.stump_thresholds_, [r[3] for r in ref])


@pytest.mark.parametrize("splitter", ["exact", "hist"])
def test_training_error_is_bounded_by_the_product_of_normalisers(splitter):
    X, y = make_classification(n_samples=400, n_features=8, flip_y=0.1, random_state=1)
    clf = StumpAdaBoost(n_estimators=40, splitter=splitter).fit(X, y)
    eps = clf.estimator_errors_
    np.testing.assert_allclose(clf.estimator_weights_, 0.5 * np.log((1 - eps) / eps))
    bound = np.cumprod(2 * np.sqrt(eps * (1 - eps)))  # Z_t at the optimal alpha
    errors = np.array([np.mean(p != y) for p in clf.staged_predict(X)])
    assert np.all(errors <= bound + 1e-12)
    assert bound[-1] < 0.5


@pytest.mark.parametrize(
    "loader, n_repeats",
    [(load_breast_cancer, 3), (load_digits, 1), (load_wine, 4), (load_iris, 4)],
    ids=["breast_cancer", "digits", "wine", "iris"],
)
def test_held_out_accuracy_at_least_sklearn_stumps(loader, n_repeats):
    # Mean held-out accuracy over repeated 5-fold cross-validation (the same folds for
    # both), at most 0.02 below sklearn's AdaBoostClassifier with stumps and the same
    # number of rounds. Small data sets get more repeats: on wine one test sample is
    # worth 0.03 of a fold's accuracy, so a single split is too noisy for 0.02.
    X, y = loader(return_X_y=True)
    cv = RepeatedStratifiedKFold(n_splits=5, n_repeats=n_repeats, random_state=0)
    ours = cross_val_score(StumpAdaBoost(n_estimators=100), X, y, cv=cv).mean()
    ref = cross_val_score(
        AdaBoostClassifier(DecisionTreeClassifier(max_depth=1), n_estimators=100),
        X, y, cv=cv,
    ).mean()
    assert ours >= ref - 0.02, (ours, ref)


def test_integer_weights_equal_repeated_rows_and_zero_weights_equal_dropped_rows():
    X, y = make_classification(n_samples=120, n_features=6, random_state=2)
    rng = np.random.default_rng(0)
    reps = rng.integers(0, 4, size=120)
    a = StumpAdaBoost(n_estimators=15).fit(X, y, sample_weight=reps)
    b = StumpAdaBoost(n_estimators=15).fit(np.repeat(X, reps, axis=0), np.repeat(y, reps))
    np.testing.assert_array_equal(a.stump_features_, b.stump_features_)
    np.testing.assert_allclose(a.stump_thresholds_, b.stump_thresholds_)
    np.testing.assert_allclose(a.estimator_weights_, b.estimator_weights_, rtol=1e-9)
    keep = reps > 0
    c = StumpAdaBoost(n_estimators=15).fit(X[keep], y[keep], sample_weight=reps[keep])
    np.testing.assert_allclose(a.decision_function(X), c.decision_function(X), rtol=1e-9)


def test_class_weight_is_a_sample_weight_per_class():
    X, y = make_classification(n_samples=200, weights=[0.8], random_state=3)
    a = StumpAdaBoost(n_estimators=10, class_weight="balanced").fit(X, y)
    counts = np.bincount(y)
    sw = (len(y) / (2 * counts))[y]
    b = StumpAdaBoost(n_estimators=10).fit(X, y, sample_weight=sw)
    np.testing.assert_allclose(a.decision_function(X), b.decision_function(X))


def test_perfectly_separable_problem_stops_after_one_stump():
    X = np.array([[0.0, 5.0], [1.0, 3.0], [2.0, 4.0], [3.0, 1.0]])
    y = np.array([0, 0, 1, 1])
    clf = StumpAdaBoost(n_estimators=50).fit(X, y)
    assert clf.n_estimators_ == 1
    assert clf.estimator_errors_[0] == 0.0
    assert clf.stump_features_[0] == 0 and clf.stump_thresholds_[0] == 1.5
    assert clf.estimator_weights_[0] == pytest.approx(0.5 * np.log((1 - 1e-10) / 1e-10))
    np.testing.assert_array_equal(clf.predict(X), y)
    assert len(clf.estimator_weights_) == len(clf.stump_values_) == 1


def test_one_informative_feature_is_the_one_used_first():
    rng = np.random.default_rng(4)
    X = rng.normal(size=(300, 6))
    y = (X[:, 4] > 0.2).astype(int)
    y[rng.random(300) < 0.05] ^= 1
    clf = StumpAdaBoost(n_estimators=10).fit(X, y)
    assert clf.stump_features_[0] == 4
    assert np.argmax(clf.feature_importances_) == 4


def test_all_features_constant_gives_the_majority_class():
    X = np.ones((10, 3))
    y = np.array([0] * 7 + [1] * 3)
    clf = StumpAdaBoost(n_estimators=5).fit(X, y)
    assert np.all(clf.stump_features_ == -1)
    np.testing.assert_array_equal(clf.predict(X), np.zeros(10))
    np.testing.assert_array_equal(clf.feature_importances_, np.zeros(3))


def test_balanced_chance_level_keeps_one_constant_stump():
    X = np.ones((4, 2))
    y = np.array([0, 1, 0, 1])
    clf = StumpAdaBoost(n_estimators=5).fit(X, y)
    assert clf.n_estimators_ == 1 and clf.stump_features_[0] == -1
    np.testing.assert_allclose(clf.predict_proba(X), 0.5)


def test_two_samples():
    clf = StumpAdaBoost().fit([[0.0], [1.0]], ["a", "b"])
    assert list(clf.predict([[0.2], [0.9]])) == ["a", "b"]


@pytest.mark.parametrize("labels", [np.array(["neg", "pos"]), np.array([-3, 7])])
def test_string_and_integer_labels(labels):
    X, y = make_classification(n_samples=100, random_state=5)
    clf = StumpAdaBoost(n_estimators=10).fit(X, labels[y])
    assert set(clf.predict(X)) <= set(labels)
    np.testing.assert_array_equal(clf.classes_, np.sort(labels))
    assert np.mean(clf.predict(X) == labels[y]) > 0.8


def test_pandas_input_keeps_feature_names():
    X, y = make_classification(n_samples=100, n_features=4, random_state=6)
    df = pd.DataFrame(X, columns=["range", "width", "jump", "speed"])
    clf = StumpAdaBoost(n_estimators=10).fit(df, y)
    np.testing.assert_array_equal(clf.feature_names_in_, df.columns)
    plain = StumpAdaBoost(n_estimators=10).fit(X, y)
    assert not hasattr(plain, "feature_names_in_")
    np.testing.assert_allclose(clf.decision_function(df), plain.decision_function(X))
    with pytest.warns(UserWarning, match="feature names"):
        clf.predict(X)


def test_missing_values_go_to_the_learned_side():
    rng = np.random.default_rng(8)
    X = rng.normal(size=(400, 1))
    y = (X[:, 0] > 0).astype(int)
    missing = rng.random(400) < 0.2
    X[missing & (y == 1), 0] = np.nan  # NaN means class 1 here
    clf = StumpAdaBoost(n_estimators=1).fit(X, y)
    assert clf.stump_missing_right_[0]  # class 1 is right of the threshold
    assert clf.predict([[np.nan]])[0] == 1


def test_nan_at_predict_for_a_feature_without_nan_at_fit_goes_to_the_heavier_side():
    X = np.array([[0.0], [1.0], [2.0], [3.0], [4.0]])
    y = np.array([0, 1, 1, 1, 1])
    clf = StumpAdaBoost(n_estimators=1).fit(X, y)
    assert clf.stump_missing_right_[0]  # four rows right of 0.5, one left
    assert clf.predict([[np.nan]])[0] == 1


def test_errors_name_the_problem():
    X, y = make_classification(n_samples=50, n_features=4, random_state=0)
    Xinf = X.copy()
    Xinf[0, 0] = np.inf
    with pytest.raises(ValueError, match="infinity"):
        StumpAdaBoost().fit(Xinf, y)
    clf = StumpAdaBoost(n_estimators=3).fit(X, y)
    with pytest.raises(ValueError, match="4 features"):
        clf.predict(X[:, :3])
    with pytest.raises(ValueError, match="infinity"):
        clf.predict(Xinf)
    with pytest.raises(ValueError, match="only one class"):
        StumpAdaBoost().fit(X, np.zeros(50))
    with pytest.raises(ValueError, match="n_estimators"):
        StumpAdaBoost(n_estimators=0).fit(X, y)
    with pytest.raises(ValueError, match="splitter"):
        StumpAdaBoost(splitter="fast").fit(X, y)
    with pytest.raises(ValueError, match="[Nn]egative"):
        StumpAdaBoost().fit(X, y, sample_weight=-np.ones(50))


def test_probabilities_decision_and_predict_agree():
    for n_classes in (2, 4):
        X, y = make_classification(n_samples=300, n_informative=6, n_classes=n_classes,
                                   random_state=9)
        clf = StumpAdaBoost(n_estimators=30).fit(X, y)
        proba = clf.predict_proba(X)
        np.testing.assert_allclose(proba.sum(axis=1), 1.0)
        pred = clf.predict(X)
        np.testing.assert_array_equal(clf.classes_[np.argmax(proba, axis=1)], pred)
        dec = clf.decision_function(X)
        np.testing.assert_allclose(np.exp(clf.predict_log_proba(X)), proba, rtol=1e-10)
        if n_classes == 2:
            np.testing.assert_allclose(proba[:, 1], 1 / (1 + np.exp(-2 * dec)))
            order = np.argsort(dec)
            assert np.all(np.diff(proba[order, 1]) >= 0)
            np.testing.assert_array_equal(pred, clf.classes_[(dec > 0).astype(int)])
        else:
            np.testing.assert_array_equal(clf.classes_[np.argmax(dec, axis=1)], pred)
            z = dec / (n_classes - 1)
            p = np.exp(z - z.max(axis=1, keepdims=True))
            np.testing.assert_allclose(proba, p / p.sum(axis=1, keepdims=True))


def test_samme_alpha_and_staged_methods():
    X, y = load_iris(return_X_y=True)
    clf = StumpAdaBoost(n_estimators=20, learning_rate=0.5).fit(X, y)
    eps = clf.estimator_errors_
    np.testing.assert_allclose(
        clf.estimator_weights_, 0.5 * 0.5 * (np.log((1 - eps) / eps) + np.log(2))
    )
    stages = list(clf.staged_decision_function(X))
    assert len(stages) == clf.n_estimators_
    np.testing.assert_allclose(stages[-1], clf.decision_function(X))
    # stage t equals a model truncated to its first t stumps
    t = 7
    sub = StumpAdaBoost(n_estimators=t, learning_rate=0.5).fit(X, y)
    np.testing.assert_allclose(stages[t - 1], sub.decision_function(X))
    np.testing.assert_allclose(list(clf.staged_predict_proba(X))[-1], clf.predict_proba(X))
    scores = list(clf.staged_score(X, y))
    assert scores[-1] == pytest.approx(clf.score(X, y))


def test_warm_start_continues_the_same_rounds():
    X, y = make_classification(n_samples=300, random_state=10)
    full = StumpAdaBoost(n_estimators=30).fit(X, y)
    warm = StumpAdaBoost(n_estimators=12, warm_start=True).fit(X, y)
    warm.set_params(n_estimators=30).fit(X, y)
    np.testing.assert_array_equal(warm.stump_features_, full.stump_features_)
    np.testing.assert_allclose(warm.estimator_weights_, full.estimator_weights_, rtol=1e-9)
    with pytest.raises(ValueError, match="n_estimators"):
        warm.set_params(n_estimators=5).fit(X, y)


@pytest.mark.parametrize("algorithm", ["discrete", "real", "gentle"])
def test_warm_start_after_a_perfect_stump_adds_nothing(algorithm):
    # the first stump separates the classes, so boosting ends there; a warm start with
    # more rounds must give the same model as a cold fit with them
    X = np.arange(20.0)[:, None]
    y = (X[:, 0] > 9).astype(int)
    cold = StumpAdaBoost(n_estimators=5, algorithm=algorithm).fit(X, y)
    warm = StumpAdaBoost(n_estimators=1, warm_start=True, algorithm=algorithm).fit(X, y)
    warm.set_params(n_estimators=5).fit(X, y)
    assert cold.n_estimators_ == warm.n_estimators_ == 1
    np.testing.assert_array_equal(warm.stump_features_, cold.stump_features_)
    np.testing.assert_array_equal(warm.predict(X), y)


def test_early_stopping_stops_and_records_scores():
    X, y = make_classification(n_samples=600, n_features=10, flip_y=0.3, random_state=11)
    clf = StumpAdaBoost(n_estimators=500, early_stopping=True, n_iter_no_change=5,
                        random_state=0).fit(X, y)
    assert clf.n_estimators_ < 500
    assert clf.validation_score_.shape == (clf.n_estimators_ + 1,)
    assert clf.train_score_.shape == (clf.n_estimators_ + 1,)
    best = np.max(clf.validation_score_[:-5])
    assert np.all(clf.validation_score_[-5:] <= best + clf.tol)


def test_thread_count_does_not_change_the_model():
    X, y = make_classification(n_samples=500, n_features=30, random_state=12)
    for splitter in ("exact", "hist"):
        a = StumpAdaBoost(n_estimators=20, splitter=splitter, n_jobs=1).fit(X, y)
        b = StumpAdaBoost(n_estimators=20, splitter=splitter, n_jobs=2).fit(X, y)
        np.testing.assert_array_equal(a.stump_features_, b.stump_features_)
        np.testing.assert_array_equal(a.stump_thresholds_, b.stump_thresholds_)
        np.testing.assert_array_equal(a.estimator_weights_, b.estimator_weights_)


def test_hist_equals_exact_on_discrete_features():
    rng = np.random.default_rng(13)
    X = rng.integers(0, 30, size=(400, 5)).astype(float)
    y = (X[:, 0] + X[:, 1] > 30).astype(int)
    a = StumpAdaBoost(n_estimators=15).fit(X, y)
    b = StumpAdaBoost(n_estimators=15, splitter="hist").fit(X, y)
    np.testing.assert_array_equal(a.stump_thresholds_, b.stump_thresholds_)


def test_verbose_prints_progress(capsys):
    X, y = make_classification(n_samples=100, random_state=0)
    StumpAdaBoost(n_estimators=20, verbose=1).fit(X, y)
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == 10
    assert "round 20/20" in lines[-1] and "training error" in lines[-1]


def test_persistence_round_trip_and_size():
    X, y = make_classification(n_samples=2000, n_features=50, random_state=14)
    clf = StumpAdaBoost(n_estimators=100).fit(X, y)
    buf = io.BytesIO()
    joblib.dump(clf, buf)
    buf.seek(0)
    loaded = joblib.load(buf)
    np.testing.assert_array_equal(loaded.predict(X), clf.predict(X))
    np.testing.assert_array_equal(loaded.decision_function(X), clf.decision_function(X))
    size = len(pickle.dumps(clf))
    print(f"pickled 100-stump StumpAdaBoost: {size} bytes")
    assert size <= 10_000


def test_pipeline_and_grid_search():
    X, y = make_classification(n_samples=200, random_state=15)
    pipe = make_pipeline(StandardScaler(), StumpAdaBoost())
    grid = GridSearchCV(pipe, {"stumpadaboost__n_estimators": [5, 20]}, cv=3).fit(X, y)
    assert grid.best_params_["stumpadaboost__n_estimators"] in (5, 20)
    assert grid.score(X, y) > 0.8


def test_fast_predict_path_equals_validated_path():
    X, y = make_classification(n_samples=200, random_state=16)
    clf = StumpAdaBoost(n_estimators=20).fit(X, y)
    fast = clf.decision_function(X)
    slow = clf.decision_function(X.astype(np.float32))  # not float64: full validation
    np.testing.assert_allclose(fast, slow, rtol=1e-6)
    np.testing.assert_allclose(clf.decision_function(X.tolist()), fast)
