"""A model does not depend on the scale of sample_weight; learning rates stay sane."""

import warnings

import numpy as np
import pytest
from sklearn.datasets import load_breast_cancer, load_wine

from skboostrange import AdaBoostM2, GentleTreeBoost, StumpAdaBoost, ViolaJonesBoost

BINARY = [
    StumpAdaBoost(50),
    StumpAdaBoost(50, algorithm="real"),
    StumpAdaBoost(50, algorithm="gentle"),
    StumpAdaBoost(50, splitter="hist", class_weight="balanced"),
    ViolaJonesBoost(50),
    AdaBoostM2(30),
    GentleTreeBoost(30, learning_rate=0.5, class_weight="balanced"),
]
MULTI = [StumpAdaBoost(30), AdaBoostM2(30)]


def _ids(est):
    return repr(est).replace(" ", "")


@pytest.mark.parametrize("scale", [1e308, 1e-320, 5e-324])
@pytest.mark.parametrize("estimator", BINARY + MULTI, ids=_ids)
def test_huge_and_subnormal_weights_give_the_unit_weight_model(estimator, scale):
    # 569 weights of 1e308 sum to inf; 1 / (569 * 1e-320) is inf
    loader = load_breast_cancer if estimator in BINARY else load_wine
    X, y = loader(return_X_y=True)
    unit = estimator.fit(X, y)
    dec_unit, acc_unit = unit.decision_function(X), unit.score(X, y)
    attrs = {k: v.copy() for k, v in vars(unit).items()
             if k.endswith("_") and isinstance(v, np.ndarray)}
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)  # no overflow on the way
        scaled = estimator.fit(X, y, sample_weight=np.full(len(y), scale))
        np.testing.assert_array_equal(scaled.decision_function(X), dec_unit)
        assert scaled.score(X, y) == acc_unit
    for k, v in attrs.items():
        np.testing.assert_array_equal(getattr(scaled, k), v, err_msg=k)


def test_breast_cancer_training_accuracy_with_1e308_weights():
    X, y = load_breast_cancer(return_X_y=True)
    for est in (StumpAdaBoost(100), ViolaJonesBoost(100)):
        acc = est.fit(X, y).score(X, y)
        assert est.fit(X, y, sample_weight=np.full(len(y), 1e308)).score(X, y) == acc
        assert est.fit(X, y, sample_weight=np.full(len(y), 1e-320)).score(X, y) == acc


def test_mixed_scales_keep_their_ratios():
    X, y = load_breast_cancer(return_X_y=True)
    sw = np.random.default_rng(0).uniform(1, 3, len(y))
    for est in (StumpAdaBoost(30), ViolaJonesBoost(30), AdaBoostM2(20)):
        ref = est.fit(X, y, sample_weight=sw).decision_function(X)
        big = est.fit(X, y, sample_weight=sw * 1e307).decision_function(X)
        np.testing.assert_allclose(big, ref, rtol=1e-9, atol=1e-12)
    clf = StumpAdaBoost(20).fit(X, y)
    scores = list(clf.staged_score(X, y, sample_weight=np.full(len(y), 1e308)))
    np.testing.assert_allclose(scores, list(clf.staged_score(X, y)))


def test_learning_rate_is_bounded_and_probabilities_stay_finite():
    X, y = load_breast_cancer(return_X_y=True)
    with pytest.raises(ValueError, match="learning_rate"):
        StumpAdaBoost(learning_rate=1e308).fit(X, y)
    for algorithm in ("discrete", "real", "gentle"):
        clf = StumpAdaBoost(100, algorithm=algorithm, learning_rate=1e6).fit(X, y)
        for out in (clf.decision_function(X), clf.predict_proba(X),
                    clf.predict_log_proba(X)):
            assert np.isfinite(out).all()


@pytest.mark.parametrize("scale", [1e308, 1e-320])
def test_decision_list_with_huge_and_subnormal_weights_is_the_unit_weight_list(scale):
    # the list weighs its out-of-fold accuracies by sample_weight: 1e308 each summed to
    # inf and every order scored NaN
    from skboostrange import SequentialDecisionList

    X, y = load_wine(return_X_y=True)
    base = StumpAdaBoost(20, n_jobs=1)
    unit = SequentialDecisionList(base).fit(X, y)
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)  # no overflow on the way
        scaled = SequentialDecisionList(base).fit(X, y, sample_weight=np.full(len(y), scale))
    assert all(np.isfinite(v) for v in scaled.order_scores_.values())
    assert scaled.order_scores_ == unit.order_scores_
    np.testing.assert_array_equal(scaled.order_, unit.order_)
    assert scaled.binary_training_errors_ == unit.binary_training_errors_
    np.testing.assert_array_equal(scaled.decision_function(X), unit.decision_function(X))
    np.testing.assert_array_equal(scaled.predict(X), unit.predict(X))
