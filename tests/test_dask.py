"""Scaling out: grid searches and the order search of a decision list on a Dask cluster
(joblib's "dask" backend) give what they give on one machine."""

import logging

import numpy as np
import pytest
from joblib import parallel_config
from sklearn.datasets import make_classification
from sklearn.model_selection import GridSearchCV
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler

from skboostrange import SequentialDecisionList, StumpAdaBoost

distributed = pytest.importorskip(
    "distributed",
    reason="dask.distributed is not installed (it is in the 'tests' extra: "
           "pip install -e '.[tests]')")

pytestmark = pytest.mark.timeout(120)


@pytest.fixture(scope="module")
def client():
    # two single-threaded workers in this process (a cluster of worker processes
    # takes several seconds more to start), no dashboard
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None,
                                  silence_logs=logging.ERROR) as cluster, \
            distributed.Client(cluster) as c:
        yield c


def _on_cluster(client, fit):
    """Run ``fit()`` under joblib's dask backend; return its result and the workers
    that ran its tasks."""
    with distributed.get_task_stream(client) as stream, parallel_config("dask"):
        out = fit()
    return out, {task["worker"] for task in stream.data}


def test_grid_search_of_a_pipeline_on_the_cluster(client):
    X, y = make_classification(n_samples=300, n_features=8, random_state=0)
    pipe = make_pipeline(StandardScaler(), StumpAdaBoost(n_jobs=1))
    grid = {"stumpadaboost__n_estimators": [5, 15],
            "stumpadaboost__learning_rate": [0.5, 1.0]}

    def fit():
        return GridSearchCV(pipe, grid, cv=3, n_jobs=-1).fit(X, y)

    local = fit()
    remote, workers = _on_cluster(client, fit)
    assert len(workers) == 2  # the (candidate, fold) fits ran on both workers
    assert remote.best_params_ == local.best_params_
    for key in ("mean_test_score", "std_test_score", "rank_test_score"):
        np.testing.assert_array_equal(remote.cv_results_[key], local.cv_results_[key])
    np.testing.assert_array_equal(remote.predict_proba(X), local.predict_proba(X))


def test_decision_list_order_search_on_the_cluster(client):
    X, y = make_classification(n_samples=400, n_features=10, n_informative=5,
                               n_classes=4, random_state=1)
    est = SequentialDecisionList(StumpAdaBoost(n_estimators=10), n_jobs=-1)
    local = est.fit(X, y)
    local_scores, local_margins = dict(local.order_scores_), local.decision_function(X)
    remote, workers = _on_cluster(client, lambda: SequentialDecisionList(
        StumpAdaBoost(n_estimators=10), n_jobs=-1).fit(X, y))
    assert workers  # the training sets (3 folds and all data) went to the cluster
    assert len(remote.order_scores_) == 24
    assert remote.order_scores_ == local_scores
    np.testing.assert_array_equal(remote.order_, local.order_)
    np.testing.assert_array_equal(remote.decision_function(X), local_margins)
