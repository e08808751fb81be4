"""GentleTreeBoost against scikit-learn's regression trees, stumps and invariances."""

import numpy as np
import pytest
from sklearn.datasets import load_breast_cancer, make_classification
from sklearn.tree import DecisionTreeRegressor

from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import FunctionTransformer

from skboostrange import (
    GentleTreeBoost,
    SequentialDecisionList,
    StumpAdaBoost,
    contribution_ratio,
)
from skboostrange._stumps import StumpSearch
from skboostrange._stumps._tree import grow_gentle_tree, trees_decision


def _data(n=1500, d=6, seed=0, nan=0.0):
    rng = np.random.default_rng(seed)
    X = rng.normal(size=(n, d))
    y = (X[:, 0] + X[:, 1] * X[:, 2] + 0.5 * rng.normal(size=n) > 0).astype(int)
    if nan:
        X[rng.random(X.shape) < nan] = np.nan
    return X, y, rng


@pytest.mark.parametrize("depth", [1, 2, 3, 4])
@pytest.mark.parametrize("leaf", [1, 25])
def test_one_tree_is_sklearns_weighted_least_squares_tree(depth, leaf):
    # continuous features: no tie between splits, so both greedy searches agree
    X, y, rng = _data(seed=depth)
    w = rng.uniform(0.1, 2.0, size=len(y))
    tree = grow_gentle_tree(StumpSearch(X, np.ones(len(y))), w, y, depth, leaf)
    ref = DecisionTreeRegressor(max_depth=depth, min_samples_leaf=leaf,
                                random_state=0).fit(X, 2.0 * y - 1, sample_weight=w)
    np.testing.assert_allclose(tree.values[tree.leaf_of_row], ref.predict(X), atol=1e-12)
    X_new = rng.normal(size=(800, X.shape[1])) * 1.5
    mine = trees_decision(X_new, tree.features[None], tree.thresholds[None],
                          tree.nan_right[None], tree.values[None])
    np.testing.assert_allclose(mine, ref.predict(X_new), atol=1e-12)
    # the error decrease of the splits adds up to the tree's total decrease
    yy = 2.0 * y - 1
    sse = lambda pred: float(np.sum(w * (yy - pred) ** 2))  # noqa: E731
    total = sse(np.average(yy, weights=w))
    assert tree.gains.sum() == pytest.approx(total - sse(ref.predict(X)), rel=1e-9)
    counts = np.bincount(tree.leaf_of_row, minlength=2**depth)
    assert counts[counts > 0].min() >= leaf


def test_missing_values_follow_sklearn():
    # sklearn's trees send NaN to the side of the lower error, as ours do
    X, y, rng = _data(n=2000, seed=5, nan=0.15)
    w = rng.uniform(0.5, 1.5, size=len(y))
    tree = grow_gentle_tree(StumpSearch(X, np.ones(len(y))), w, y, 3, 10)
    ref = DecisionTreeRegressor(max_depth=3, min_samples_leaf=10,
                                random_state=0).fit(X, 2.0 * y - 1, sample_weight=w)
    np.testing.assert_allclose(tree.values[tree.leaf_of_row], ref.predict(X), atol=1e-12)
    assert np.isnan(X[:, tree.features[0]]).any()


@pytest.mark.parametrize("depth", [1, 3])
def test_histogram_trees_make_the_exact_partitions_on_few_distinct_values(depth):
    # at most max_bins distinct values: binning loses nothing, so the same rows end in
    # the same leaves (thresholds differ: bin edges against the node's midpoints)
    rng = np.random.default_rng(depth)
    X = rng.integers(0, 40, size=(3000, 6)).astype(float)
    X[rng.random(X.shape) < 0.05] = np.nan
    y = (np.nan_to_num(X[:, 0]) + 0.5 * np.nan_to_num(X[:, 1])
         + 5 * rng.normal(size=3000) > 30).astype(int)
    w = rng.uniform(0.1, 2.0, size=3000)
    exact = grow_gentle_tree(StumpSearch(X, np.ones(3000)), w, y, depth, 10)
    hist = grow_gentle_tree(StumpSearch(X, np.ones(3000), splitter="hist"), w, y, depth,
                            10)
    np.testing.assert_array_equal(hist.features, exact.features)
    np.testing.assert_array_equal(hist.leaf_of_row, exact.leaf_of_row)
    np.testing.assert_allclose(hist.values, exact.values, atol=1e-12)
    clf = GentleTreeBoost(10, max_depth=depth, splitter="hist", min_samples_leaf=10)
    ref = GentleTreeBoost(10, max_depth=depth, min_samples_leaf=10)
    np.testing.assert_allclose(clf.fit(X, y).decision_function(X),
                               ref.fit(X, y).decision_function(X), atol=1e-10)


def test_histogram_trees_on_many_values_are_close_to_exact():
    X, y, rng = _data(n=6000, d=8, seed=9, nan=0.02)
    X_new = rng.normal(size=(3000, 8))
    y_new = (X_new[:, 0] + X_new[:, 1] * X_new[:, 2] > 0).astype(int)
    hist = GentleTreeBoost(60, learning_rate=0.3, splitter="hist", max_bins=64).fit(X, y)
    exact = GentleTreeBoost(60, learning_rate=0.3).fit(X, y)
    assert abs(hist.score(X_new, y_new) - exact.score(X_new, y_new)) < 0.02
    assert hist.score(X_new, y_new) > 0.85
    # every threshold is an edge of the feature's bins
    search = StumpSearch(X, np.ones(len(y)), splitter="hist", max_bins=64)
    for f, t in zip(hist.tree_features_.ravel(), hist.tree_thresholds_.ravel()):
        if f >= 0:
            assert t in search.bin_edges[f, :search.n_bin_edges[f]]


def test_deep_histogram_trees_within_the_memory_budget(monkeypatch):
    # beyond the budget every level is built directly, a block of features at a time:
    # the same trees as with the sibling subtraction (up to its rounding)
    import skboostrange._stumps._tree as tree_module

    X, y, _ = _data(n=3000, d=7, seed=11, nan=0.03)
    ref = GentleTreeBoost(6, max_depth=5, splitter="hist", min_samples_leaf=5).fit(X, y)
    monkeypatch.setattr(tree_module, "HIST_MEMORY", 3 * 16 * 256 * 3 * 8)
    small = GentleTreeBoost(6, max_depth=5, splitter="hist", min_samples_leaf=5).fit(X, y)
    np.testing.assert_array_equal(small.tree_features_, ref.tree_features_)
    np.testing.assert_allclose(small.decision_function(X), ref.decision_function(X),
                               atol=1e-9)


@pytest.mark.parametrize("n_threads", [1, 2])
def test_one_call_histogram_tree_is_the_level_by_level_tree(monkeypatch, n_threads):
    # the compiled tree (row partition, sibling subtraction) against the splits of
    # histograms built level by level over all of a node's rows: rows without weight,
    # NaN, nodes too small to split, 7 features (a block of four and three more)
    import skboostrange._stumps._tree as tree_module

    X, y, rng = _data(n=2500, d=7, seed=5, nan=0.05)
    X[:, 6] = np.round(X[:, 6])  # few distinct values: many rows per bin
    sw = rng.uniform(0.5, 2.0, size=len(y))
    sw[rng.random(len(y)) < 0.1] = 0.0
    w = sw * rng.exponential(size=len(y))
    search = StumpSearch(X, sw, splitter="hist", max_bins=32, n_threads=n_threads)
    for depth, leaf in ((1, 1), (3, 20), (6, 60)):
        one = grow_gentle_tree(search, w, y, depth, leaf)
        monkeypatch.setattr(tree_module, "HIST_MEMORY", 0)
        ref = grow_gentle_tree(search, w, y, depth, leaf)
        monkeypatch.undo()
        np.testing.assert_array_equal(one.features, ref.features)
        np.testing.assert_array_equal(one.thresholds, ref.thresholds)
        np.testing.assert_array_equal(one.nan_right, ref.nan_right)
        np.testing.assert_array_equal(one.leaf_of_row, ref.leaf_of_row)
        np.testing.assert_allclose(one.values, ref.values, rtol=0, atol=1e-12)
        np.testing.assert_allclose(one.gains, ref.gains, rtol=1e-9, atol=1e-15)
        if depth == 6:
            assert (one.features < 0).any() and (one.features >= 0).sum() > 10
        # each leaf's value is the weighted mean of y in {-1, +1} of its rows
        on = sw > 0
        for leaf_id in np.unique(one.leaf_of_row[on]):
            rows = on & (one.leaf_of_row == leaf_id)
            np.testing.assert_allclose(one.values[leaf_id],
                                       np.average(2.0 * y[rows] - 1, weights=w[rows]))


@pytest.mark.parametrize("seed", range(12))
def test_one_call_histogram_tree_on_random_small_problems(monkeypatch, seed):
    # shapes the other tests do not reach: one to nine features (the four-feature
    # blocks and their remainder), a handful of rows, constant and all-NaN columns,
    # one class only in some nodes, deep trees whose nodes run out of rows
    import skboostrange._stumps._tree as tree_module

    rng = np.random.default_rng(100 + seed)
    n, d = int(rng.integers(5, 400)), int(rng.integers(1, 10))
    X = rng.normal(size=(n, d))
    X[:, rng.integers(d)] = np.round(X[:, rng.integers(d)])
    X[rng.random((n, d)) < rng.uniform(0, 0.3)] = np.nan
    if d > 2:
        X[:, 1] = 3.0
        X[:, 2] = np.nan
    y = (rng.random(n) < rng.uniform(0.1, 0.9)).astype(int)
    sw = np.where(rng.random(n) < 0.2, 0.0, rng.uniform(0.1, 3.0, size=n))
    sw[:2] = 1.0
    w = sw * rng.exponential(size=n)
    depth, leaf = int(rng.integers(1, 7)), int(rng.integers(1, 6))
    search = StumpSearch(X, sw, splitter="hist", max_bins=int(rng.integers(2, 256)),
                         n_threads=int(rng.integers(1, 3)))
    one = grow_gentle_tree(search, w, y, depth, leaf)
    monkeypatch.setattr(tree_module, "HIST_MEMORY", 0)
    ref = grow_gentle_tree(search, w, y, depth, leaf)
    np.testing.assert_array_equal(one.features, ref.features)
    np.testing.assert_array_equal(one.thresholds, ref.thresholds)
    np.testing.assert_array_equal(one.leaf_of_row[sw > 0], ref.leaf_of_row[sw > 0])
    np.testing.assert_allclose(one.values, ref.values, rtol=0, atol=1e-12)


def _reference_boost(X, y, w, n, depth, lr, leaf):
    # Friedman et al.'s Algorithm 4 with sklearn's trees
    yy = 2.0 * y - 1
    w = w / w.sum()
    trees = []
    for _ in range(n):
        h = DecisionTreeRegressor(max_depth=depth, min_samples_leaf=leaf, random_state=0)
        h.fit(X, yy, sample_weight=w / w.sum())
        w = w * np.exp(-yy * lr * h.predict(X))
        trees.append(h)
    return lambda Z: sum(lr * h.predict(Z) for h in trees)


def test_boosting_is_gentle_adaboost_with_sklearn_trees():
    X, y, rng = _data(n=1200, seed=3)
    w = rng.uniform(0.2, 1.0, size=len(y))
    clf = GentleTreeBoost(12, max_depth=3, learning_rate=0.4, min_samples_leaf=15)
    clf.fit(X, y, sample_weight=w)
    ref = _reference_boost(X, y, w, 12, 3, 0.4, 15)
    X_new = rng.normal(size=(500, X.shape[1]))
    np.testing.assert_allclose(clf.decision_function(X_new), ref(X_new), atol=1e-9)
    p = clf.predict_proba(X_new)[:, 1]
    np.testing.assert_allclose(p, 1 / (1 + np.exp(-2 * ref(X_new))), atol=1e-9)


def test_depth_one_is_gentle_stump_adaboost():
    X, y = load_breast_cancer(return_X_y=True)
    trees = GentleTreeBoost(25, max_depth=1, min_samples_leaf=1, learning_rate=0.7)
    stumps = StumpAdaBoost(25, algorithm="gentle", learning_rate=0.7)
    trees.fit(X, y)
    stumps.fit(X, y)
    np.testing.assert_array_equal(trees.tree_features_[:, 0], stumps.stump_features_)
    np.testing.assert_allclose(trees.decision_function(X), stumps.decision_function(X),
                               atol=1e-10)


def test_staged_apply_and_importances_agree_with_the_model():
    X, y, _ = _data(n=800, d=5, seed=1, nan=0.05)
    clf = GentleTreeBoost(15, max_depth=2, learning_rate=0.5).fit(X, y)
    staged = list(clf.staged_decision_function(X))
    assert len(staged) == clf.n_estimators_
    np.testing.assert_allclose(staged[-1], clf.decision_function(X), atol=1e-12)
    leaves = clf.apply(X)
    by_hand = clf.tree_values_[np.arange(clf.n_estimators_), leaves].sum(axis=1)
    np.testing.assert_allclose(by_hand, clf.decision_function(X), atol=1e-12)
    imp = clf.feature_importances_
    assert imp.sum() == pytest.approx(1.0)
    gains = np.bincount(clf.tree_features_[clf.tree_features_ >= 0],
                        weights=clf.tree_gains_[clf.tree_features_ >= 0], minlength=5)
    np.testing.assert_allclose(imp, gains / gains.sum())
    # x3, x4 are noise, x0 .. x2 make y
    assert imp[:3].sum() > 0.8


def test_invariances_rows_order_zero_weights_and_threads():
    X, y, rng = _data(n=12000, d=25, seed=2)  # over the threading threshold
    clf = GentleTreeBoost(8, max_depth=3, learning_rate=0.5, n_jobs=1).fit(X, y)
    ref = clf.decision_function(X)
    two = GentleTreeBoost(8, max_depth=3, learning_rate=0.5, n_jobs=2).fit(X, y)
    np.testing.assert_array_equal(two.decision_function(X), ref)
    perm = rng.permutation(len(y))
    shuffled = GentleTreeBoost(8, max_depth=3, learning_rate=0.5).fit(X[perm], y[perm])
    np.testing.assert_allclose(shuffled.decision_function(X), ref, atol=1e-10)
    # a zero weight is the same as leaving the row out
    w = np.ones(len(y))
    w[::3] = 0
    zero = GentleTreeBoost(8, max_depth=3, learning_rate=0.5).fit(X, y, sample_weight=w)
    kept = GentleTreeBoost(8, max_depth=3, learning_rate=0.5).fit(X[w > 0], y[w > 0])
    np.testing.assert_allclose(zero.decision_function(X), kept.decision_function(X),
                               atol=1e-10)


def test_warm_start_continues_the_same_fit():
    X, y, _ = _data(n=600, seed=4)
    full = GentleTreeBoost(20, learning_rate=0.5).fit(X, y)
    warm = GentleTreeBoost(8, learning_rate=0.5, warm_start=True).fit(X, y)
    warm.set_params(n_estimators=20).fit(X, y)
    assert warm.n_estimators_ == 20
    np.testing.assert_allclose(warm.decision_function(X), full.decision_function(X),
                               atol=1e-10)
    with pytest.raises(ValueError, match="max_depth"):
        warm.set_params(n_estimators=25, max_depth=2).fit(X, y)
    # a fresh fit with another depth starts over
    refit = GentleTreeBoost(5, max_depth=2).fit(X, y)
    refit.set_params(max_depth=4).fit(X, y)
    assert refit.tree_values_.shape == (5, 16)


def test_a_separable_problem_stops_on_the_perfect_tree():
    X = np.arange(40.0)[:, None]
    y = (X[:, 0] >= 20).astype(int)
    clf = GentleTreeBoost(50, min_samples_leaf=1).fit(X, y)
    assert clf.n_estimators_ == 1
    assert clf.score(X, y) == 1.0


def test_errors_name_the_parameter():
    X, y, _ = _data(n=100)
    with pytest.raises(ValueError, match="max_depth"):
        GentleTreeBoost(max_depth=13).fit(X, y)
    with pytest.raises(ValueError, match="min_samples_leaf"):
        GentleTreeBoost(min_samples_leaf=0).fit(X, y)


def test_more_classes_are_one_vs_rest_gentle_adaboost():
    X, y = make_classification(n_samples=900, n_classes=3, n_informative=5,
                               random_state=3)
    w = np.random.default_rng(0).uniform(0.5, 1.5, size=len(y))
    clf = GentleTreeBoost(15, max_depth=2, learning_rate=0.5).fit(X, y, sample_weight=w)
    F = clf.decision_function(X)
    assert F.shape == (900, 3) and clf.tree_values_.shape == (15, 3, 4)
    for k in range(3):
        one = GentleTreeBoost(15, max_depth=2, learning_rate=0.5)
        one.fit(X, (y == k).astype(int), sample_weight=w)
        np.testing.assert_allclose(F[:, k], one.decision_function(X), atol=1e-12)
        np.testing.assert_array_equal(clf.tree_features_[:, k], one.tree_features_)
    p = clf.predict_proba(X)
    np.testing.assert_allclose(p.sum(axis=1), 1.0)
    q = 1 / (1 + np.exp(-2 * F))
    np.testing.assert_allclose(p, q / q.sum(axis=1, keepdims=True), rtol=1e-12)
    np.testing.assert_array_equal(clf.predict(X), clf.classes_[np.argmax(F, axis=1)])
    assert clf.score(X, y) > 0.8
    staged = list(clf.staged_decision_function(X))
    np.testing.assert_allclose(staged[-1], F, atol=1e-12)
    leaves = clf.apply(X)
    assert leaves.shape == (900, 15, 3)
    by_hand = np.take_along_axis(clf.tree_values_[None], leaves[..., None], 3)[..., 0]
    np.testing.assert_allclose(by_hand.sum(axis=1), F, atol=1e-12)
    assert clf.feature_importances_.sum() == pytest.approx(1.0)
    # warm start continues every class's boosting
    warm = GentleTreeBoost(5, max_depth=2, learning_rate=0.5, warm_start=True)
    warm.fit(X, y, sample_weight=w).set_params(n_estimators=15).fit(X, y, sample_weight=w)
    np.testing.assert_allclose(warm.decision_function(X), F, atol=1e-10)


def test_in_a_decision_list():
    X, y = make_classification(n_samples=600, n_classes=3, n_informative=4,
                               random_state=0)
    lst = SequentialDecisionList(GentleTreeBoost(10, max_depth=2, learning_rate=0.5),
                                 cv=2).fit(X, y)
    assert lst.score(X, y) > 0.8


def test_contribution_ratio_of_trees_is_their_share_of_the_error_decrease():
    X, y, _ = _data(n=900, d=5, seed=6)
    clf = GentleTreeBoost(20, max_depth=3, learning_rate=0.5)
    pipe = make_pipeline(FunctionTransformer(feature_names_out="one-to-one"), clf)
    ratio = contribution_ratio(pipe.fit(X, y))
    np.testing.assert_allclose(ratio.to_numpy(), clf.feature_importances_)
    assert list(ratio.index) == [f"x{j}" for j in range(5)]
    # in a decision list, each one-vs-rest classifier's column
    X3, y3 = make_classification(n_samples=600, n_classes=3, n_informative=4,
                                 random_state=1)
    lst = SequentialDecisionList(GentleTreeBoost(5, max_depth=2), cv=2).fit(X3, y3)
    table = contribution_ratio(lst)
    for c, est in lst.estimators_.items():
        np.testing.assert_allclose(table[c].to_numpy(), est.feature_importances_)


def _walk(X, features, thresholds, nan_right, values):
    # the trees' sums by an explicit walk in numpy, tree after tree from 0
    n, (T, inner) = len(X), features.shape
    depth = int(np.log2(inner + 1))
    out = np.zeros(n)
    rows = np.arange(n)
    for t in range(T):
        h = np.zeros(n, dtype=np.intp)
        for _ in range(depth):
            f = features[t, h]
            x = X[rows, np.maximum(f, 0)]
            right = (f >= 0) & ((x > thresholds[t, h]) | (np.isnan(x) & nan_right[t, h]))
            h = 2 * h + 1 + right
        out += values[t, h - inner]
    return out


@pytest.mark.parametrize("n", [1, 7, 64, 65, 300, 1031])
@pytest.mark.parametrize("depth", [2, 3, 4])
def test_compiled_sums_equal_a_walk_bit_for_bit(n, depth):
    # depth 3 has its own vectorised path (blocks of 64 rows, eight at a time): every
    # block length, NaN on either side, unsplit nodes and threads give the walk's sums
    rng = np.random.default_rng(n + 10 * depth)
    T, d, inner = 40, 9, 2**depth - 1
    X = rng.normal(size=(n, d))
    X[rng.random(X.shape) < 0.1] = np.nan
    features = rng.integers(0, d, size=(T, inner))
    features[rng.random(features.shape) < 0.15] = -1  # nodes that do not split
    thresholds = rng.normal(size=(T, inner))
    nan_right = rng.random((T, inner)) < 0.5
    values = rng.normal(size=(T, 2**depth))
    ref = _walk(X, features, thresholds, nan_right, values)
    for threads in (1, 2):
        got = trees_decision(X, features, thresholds, nan_right, values, n_threads=threads)
        np.testing.assert_array_equal(got, ref)
