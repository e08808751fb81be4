"""leave_one_domain_out: folds, scores and report rows checked against sklearn by hand."""

import numpy as np
import pandas as pd
import pytest
from sklearn.base import clone
from sklearn.linear_model import LogisticRegression
from sklearn.metrics import accuracy_score, average_precision_score

from skboostrange.model_selection import leave_one_domain_out


def _data(seed=0):
    rng = np.random.default_rng(seed)
    X = rng.normal(size=(150, 3))
    domains = np.repeat(["r1", "r2", "sim"], 50)
    # each domain shifts the features: a model must transfer across the shift
    X += np.repeat(np.arange(3.0), 50)[:, None] * 0.5
    y = (X[:, 0] + 0.3 * rng.normal(size=150) > X[:, 0].mean()).astype(int)
    return X, y, domains


def test_scores_equal_fitting_each_fold_by_hand():
    X, y, domains = _data()
    est = LogisticRegression()
    report = leave_one_domain_out(est, X, y, domains,
                                  scoring=["accuracy", "average_precision"])
    for d in ["r1", "r2", "sim"]:
        tr, te = domains != d, domains == d
        m = clone(est).fit(X[tr], y[tr])
        assert report.loc[d, "n_train"] == tr.sum()
        assert report.loc[d, "n_test"] == te.sum()
        assert report.loc[d, "accuracy"] == pytest.approx(
            accuracy_score(y[te], m.predict(X[te])))
        assert report.loc[d, "average_precision"] == pytest.approx(
            average_precision_score(y[te], m.decision_function(X[te])))
    per = report.loc[["r1", "r2", "sim"], "accuracy"]
    assert report.loc["mean", "accuracy"] == pytest.approx(per.mean())
    assert report.loc["worst", "accuracy"] == pytest.approx(per.min())


def test_test_domains_keeps_the_others_in_training():
    X, y, domains = _data(1)
    report, models = leave_one_domain_out(LogisticRegression(), X, y, domains,
                                          test_domains=["sim"], return_estimators=True)
    assert list(report.index) == ["sim", "mean", "worst"]
    assert report.loc["sim", "n_train"] == 100
    ref = LogisticRegression().fit(X[:100], y[:100])
    np.testing.assert_allclose(models["sim"].coef_, ref.coef_)
    assert isinstance(report, pd.DataFrame)


@pytest.mark.parametrize("kwargs, match", [
    ({"domains": np.zeros(3)}, "one entry per sample"),
    ({"test_domains": ["nowhere"]}, "do not occur"),
    ({"test_domains": []}, "empty"),
    ({"domains": np.zeros(150)}, "at least two domains"),
])
def test_errors_name_the_parameter(kwargs, match):
    X, y, domains = _data()
    args = {"domains": domains, **kwargs}
    d = args.pop("domains")
    with pytest.raises(ValueError, match=match):
        leave_one_domain_out(LogisticRegression(), X, y, d, **args)
