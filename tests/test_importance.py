"""The contribution ratio (Stein et al.): formula, naming, feature selection, plot."""

import numpy as np
import pandas as pd
import pytest
from sklearn.datasets import make_classification
from sklearn.feature_selection import RFE, SelectFromModel
from sklearn.linear_model import LogisticRegression
from sklearn.pipeline import Pipeline, make_pipeline
from sklearn.preprocessing import StandardScaler

from skboostrange import (
    AdaBoostM2,
    SequentialDecisionList,
    StumpAdaBoost,
    ViolaJonesBoost,
    contribution_ratio,
)


def _ratio_by_loop(features, alphas, d):
    """C(f) = sum_t |alpha_t| [f_t = f] / sum_t |alpha_t|, constant stumps left out."""
    num = np.zeros(d)
    den = 0.0
    for f, a in zip(features, alphas):
        if f >= 0:
            num[f] += abs(a)
            den += abs(a)
    return num / den


@pytest.fixture(scope="module")
def data():
    X, y = make_classification(n_samples=300, n_features=6, n_informative=3,
                               n_redundant=0, n_classes=3, n_clusters_per_class=1,
                               random_state=0)
    return X, y


def _binary(y):
    return (y == 1).astype(int)


@pytest.mark.parametrize("make, binary", [
    (lambda: StumpAdaBoost(n_estimators=30, n_jobs=1), True),
    (lambda: StumpAdaBoost(n_estimators=30, n_jobs=1), False),
    (lambda: ViolaJonesBoost(n_estimators=30), True),
    (lambda: AdaBoostM2(n_estimators=30), True),
    (lambda: AdaBoostM2(n_estimators=30), False),
], ids=["stump_adaboost-binary", "stump_adaboost-samme", "viola_jones",
        "adaboost_m2-binary", "adaboost_m2-multiclass"])
def test_series_equals_formula_and_feature_importances(make, binary, data):
    X, y = data
    est = make().fit(X, _binary(y) if binary else y)
    ratio = contribution_ratio(est)
    assert isinstance(ratio, pd.Series)
    assert ratio.index.tolist() == [f"x{j}" for j in range(6)]
    assert ratio.sum() == pytest.approx(1.0)
    expected = _ratio_by_loop(est.stump_features_, est.estimator_weights_, 6)
    np.testing.assert_allclose(ratio.to_numpy(), expected)
    np.testing.assert_allclose(est.feature_importances_, expected)


def test_feature_names_from_dataframe(data):
    X, y = data
    cols = ["range_mean", "range_std", "width", "circularity", "jump", "area"]
    df = pd.DataFrame(X, columns=cols)
    for est in (AdaBoostM2(n_estimators=10), ViolaJonesBoost(n_estimators=10)):
        est.fit(df, y if isinstance(est, AdaBoostM2) else _binary(y))
        assert contribution_ratio(est).index.tolist() == cols
    pipe = make_pipeline(StandardScaler().set_output(transform="pandas"),
                         AdaBoostM2(n_estimators=10)).fit(df, y)
    assert contribution_ratio(pipe).index.tolist() == cols


def test_decision_list_per_class_and_total(data):
    X, y = data
    clf = SequentialDecisionList(StumpAdaBoost(n_estimators=20, n_jobs=1)).fit(X, y)
    table = contribution_ratio(clf)
    assert isinstance(table, pd.DataFrame)
    assert table.columns.tolist() == [0, 1, 2, "total"]
    np.testing.assert_allclose(table.sum(axis=0), 1.0)
    for c in (0, 1, 2):
        est = clf.estimators_[c]
        np.testing.assert_allclose(
            table[c], _ratio_by_loop(est.stump_features_, est.estimator_weights_, 6))
    used = clf.order_[:-1]
    feats = np.concatenate([clf.estimators_[c].stump_features_ for c in used])
    alphas = np.concatenate([clf.estimators_[c].estimator_weights_ for c in used])
    np.testing.assert_allclose(table["total"], _ratio_by_loop(feats, alphas, 6))
    np.testing.assert_allclose(clf.feature_importances_, table["total"])


def test_non_stump_models_are_refused(data):
    X, y = data
    with pytest.raises(TypeError, match="stump"):
        contribution_ratio(LogisticRegression().fit(X, y))
    clf = SequentialDecisionList(LogisticRegression()).fit(X, y)
    with pytest.raises(TypeError, match="stump"):
        contribution_ratio(clf)
    assert not hasattr(clf, "feature_importances_")


def test_constant_stumps_only_give_zeros():
    X = np.ones((20, 3))
    y = np.arange(20) % 2
    est = ViolaJonesBoost(n_estimators=5).fit(X, y)
    np.testing.assert_array_equal(contribution_ratio(est).to_numpy(), 0.0)


def test_select_from_model_keeps_the_informative_features():
    rng = np.random.default_rng(0)
    X = rng.normal(size=(400, 10))
    y = np.digitize(X[:, 3] + 0.8 * X[:, 7], [-0.5, 0.5])
    for est in (AdaBoostM2(n_estimators=40), SequentialDecisionList(
            StumpAdaBoost(n_estimators=40, n_jobs=1), cv=None)):
        sel = SelectFromModel(est, threshold=0.1).fit(X, y)
        assert set(np.flatnonzero(sel.get_support())) == {3, 7}


def test_rfe_24_16_12_8_keeps_the_informative_features():
    # Stein et al. eliminate features 24 -> 16 -> 12 -> 8 by contribution ratio. Here
    # the label depends on features 0, 5, 11 and 17 only; the other 20 are noise.
    rng = np.random.default_rng(0)
    X = rng.normal(size=(600, 24))
    informative = [0, 5, 11, 17]
    logit = X[:, informative] @ np.array([2.0, -1.5, 1.2, 1.0])
    y = (logit + rng.logistic(size=600) * 0.5 > 0).astype(int)
    stump = StumpAdaBoost(n_estimators=60, n_jobs=1)
    pipe = Pipeline([
        ("to16", RFE(stump, n_features_to_select=16, step=8)),
        ("to12", RFE(stump, n_features_to_select=12, step=4)),
        ("to8", RFE(stump, n_features_to_select=8, step=4)),
        ("clf", stump),
    ]).fit(X, y)
    kept = np.arange(24)
    for name, n in (("to16", 16), ("to12", 12), ("to8", 8)):
        support = pipe.named_steps[name].support_
        assert support.sum() == n
        kept = kept[support]
    assert set(informative) <= set(kept.tolist())
    # the same with a single RFE and a step that removes 4 at a time
    rfe = RFE(stump, n_features_to_select=8, step=4).fit(X, y)
    assert set(informative) <= set(np.flatnonzero(rfe.support_).tolist())


def test_plot_contributions(tmp_path, data):
    matplotlib = pytest.importorskip("matplotlib")
    matplotlib.use("Agg")
    from skboostrange.plotting import plot_contributions

    X, y = data
    est = AdaBoostM2(n_estimators=30).fit(X, y)
    ax = plot_contributions(est)
    ratio = contribution_ratio(est)
    heights = [p.get_height() for p in ax.patches]
    np.testing.assert_allclose(heights, np.sort(ratio.to_numpy())[::-1])
    labels = [t.get_text() for t in ax.get_xticklabels()]
    assert labels == ratio.sort_values(ascending=False, kind="stable").index.tolist()
    ax.figure.savefig(tmp_path / "contributions.png")
    base = StumpAdaBoost(n_estimators=10, n_jobs=1)
    clf = SequentialDecisionList(base, cv=None).fit(X, y)
    ax2 = plot_contributions(clf, column=2, top=3)
    assert len(ax2.patches) == 3
    with pytest.raises(ValueError, match="column must be one of"):
        plot_contributions(clf, column="nope")
