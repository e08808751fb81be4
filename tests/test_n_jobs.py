"""n_jobs by scikit-learn's convention: None is 1 outside a joblib context, -1 is every
core, 0 is refused; the threads it asks for reach the stump kernels."""

import numpy as np
import pytest
from joblib import cpu_count, parallel_config
from sklearn.datasets import make_classification
from sklearn.utils._param_validation import InvalidParameterError

from skboostrange import (
    AdaBoostM2,
    GentleTreeBoost,
    SequentialDecisionList,
    StumpAdaBoost,
    ViolaJonesBoost,
)
from skboostrange._stumps import StumpSearch
from skboostrange.ensemble._base import effective_n_threads

BOOSTING = [StumpAdaBoost, ViolaJonesBoost, AdaBoostM2, GentleTreeBoost]
ALL = BOOSTING + [SequentialDecisionList]


def test_effective_n_threads_follows_joblib():
    n_cpu = cpu_count()
    assert effective_n_threads(None) == 1
    assert effective_n_threads(1) == 1
    assert effective_n_threads(3) == 3  # asked for: taken as it is
    assert effective_n_threads(-1) == n_cpu
    assert effective_n_threads(-2) == max(1, n_cpu - 1)
    assert effective_n_threads(-1000) == 1
    with parallel_config(n_jobs=2):
        assert effective_n_threads(None) == min(2, n_cpu)
        assert effective_n_threads(1) == 1  # an explicit value wins over the context
    with parallel_config(n_jobs=-1):
        assert effective_n_threads(None) == n_cpu
    with parallel_config(n_jobs=10 * n_cpu):  # capped at the local cores
        assert effective_n_threads(None) == n_cpu
    with pytest.raises(ValueError, match="n_jobs=0"):
        effective_n_threads(0)


@pytest.mark.parametrize("cls", ALL, ids=lambda c: c.__name__)
@pytest.mark.parametrize("bad", [0, 1.5, "all"])
def test_bad_n_jobs_is_refused_by_name(cls, bad):
    X, y = make_classification(n_samples=60, random_state=0)
    with pytest.raises(InvalidParameterError, match="'n_jobs' parameter") as info:
        cls(n_jobs=bad).fit(X, y)
    assert isinstance(info.value, ValueError)
    assert repr(bad) in str(info.value)


@pytest.fixture
def kernel_threads(monkeypatch):
    """The n_threads every StumpSearch of a fit is prepared with."""
    seen = []
    original = StumpSearch.__init__

    def recording(self, X, sample_weight, **kwargs):
        seen.append(kwargs.get("n_threads", 1))
        original(self, X, sample_weight, **kwargs)

    monkeypatch.setattr(StumpSearch, "__init__", recording)
    return seen


@pytest.mark.parametrize("cls", BOOSTING, ids=lambda c: c.__name__)
def test_n_jobs_sets_the_kernel_threads_and_not_the_model(cls, kernel_threads):
    X, y = make_classification(n_samples=300, n_features=8, random_state=1)
    fits = {}
    for n_jobs, expected in [(None, 1), (1, 1), (2, 2), (-1, cpu_count())]:
        kernel_threads.clear()
        fits[n_jobs] = cls(n_estimators=10, n_jobs=n_jobs).fit(X, y)
        assert kernel_threads == [expected], n_jobs
    kernel_threads.clear()
    with parallel_config(n_jobs=2):
        in_context = cls(n_estimators=10).fit(X, y)
    assert kernel_threads == [min(2, cpu_count())]
    reference = fits[1].decision_function(X)
    for clf in [*fits.values(), in_context]:
        fitted = "tree_features_" if cls is GentleTreeBoost else "stump_features_"
        np.testing.assert_array_equal(getattr(clf, fitted), getattr(fits[1], fitted))
        np.testing.assert_array_equal(clf.decision_function(X), reference)


def test_decision_list_n_jobs_minus_one_gives_the_same_list():
    X, y = make_classification(n_samples=240, n_classes=3, n_informative=4,
                               random_state=2)
    base = StumpAdaBoost(n_estimators=8)
    one = SequentialDecisionList(base, n_jobs=1).fit(X, y)
    every = SequentialDecisionList(base, n_jobs=-1).fit(X, y)
    assert every.order_scores_ == one.order_scores_
    np.testing.assert_array_equal(every.decision_function(X), one.decision_function(X))
