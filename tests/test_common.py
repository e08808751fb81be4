"""scikit-learn's estimator checks over every public estimator, found automatically."""

import inspect

import pytest
from sklearn.base import BaseEstimator, clone
from sklearn.utils import get_tags
from sklearn.utils.estimator_checks import parametrize_with_checks

import skboostrange

# Why a check is expected to fail, per estimator class name. A reviewer should find
# every reason acceptable; nothing is listed without one.
EXPECTED_FAILED_CHECKS = {
    "StumpAdaBoost": {
        "check_class_weight_classifiers": (
            "With class_weight={0: 1000, 1: 1e-4} the minimum-weighted-error first stump "
            "still isolates a tail of one feature that holds only class-1 training points "
            "(weighted error 9e-8, below the constant stump's 1e-7) and predicts class 1 "
            "there, so 82 % (two classes) and 84 % (three) rather than the check's 87 % of "
            "the test points are class 0. "
            "That stump is the exact weighted-error minimiser AdaBoost asks for; "
            "class_weight itself is tested against the equivalent sample_weight."
        ),
    },
}

# Fewer rounds keep the checks fast; the algorithms are the same.
FAST_PARAMS = {"n_estimators": 10}


def _public_estimators():
    found = []
    for name in sorted(skboostrange.__all__):
        obj = getattr(skboostrange, name)
        if inspect.isclass(obj) and issubclass(obj, BaseEstimator):
            found.append(obj)
    return found


def _instance(cls):
    est = cls()
    params = {k: v for k, v in FAST_PARAMS.items() if k in est.get_params()}
    return est.set_params(**params)


ESTIMATORS = [_instance(cls) for cls in _public_estimators()]
# Real and Gentle AdaBoost are StumpAdaBoost with another algorithm: checked as well
ESTIMATORS += [
    _instance(skboostrange.StumpAdaBoost).set_params(algorithm=algorithm)
    for algorithm in ("real", "gentle")
]
# the histogram splitter of the trees takes another compiled path
ESTIMATORS.append(_instance(skboostrange.GentleTreeBoost).set_params(splitter="hist"))
ARRAY_ESTIMATORS = [e for e in ESTIMATORS if get_tags(e).input_tags.two_d_array]


def test_public_estimators_found():
    names = {type(e).__name__ for e in ESTIMATORS}
    assert "StumpAdaBoost" in names


def _expected_failures(est):
    # the class_weight failure is discrete AdaBoost's; Real and Gentle pass that check
    if getattr(est, "algorithm", "discrete") != "discrete":
        return {}
    return EXPECTED_FAILED_CHECKS.get(type(est).__name__, {})


@parametrize_with_checks(ARRAY_ESTIMATORS, expected_failed_checks=_expected_failures)
def test_sklearn_compatible_estimator(estimator, check):
    check(estimator)


@pytest.mark.parametrize(
    "estimator", [e for e in ESTIMATORS if not get_tags(e).input_tags.two_d_array],
    ids=lambda e: type(e).__name__,
)
def test_non_array_estimators_keep_the_basic_contract(estimator):
    # sklearn's generic checks build 2-D arrays, which these estimators do not take
    # (Segments collections, tables with named columns); their own test modules check
    # fitting and transforming. Here: the parts of the contract that need no input.
    params = estimator.get_params()
    clone_ = clone(estimator)
    assert clone_.get_params() == params
    assert "__init__" in type(estimator).__dict__
    sig = inspect.signature(type(estimator).__init__)
    assert set(sig.parameters) - {"self"} == set(params)
    assert repr(estimator).startswith(type(estimator).__name__)
