"""Pieces shared by the boosting estimators: threads, input checks, the fast predict path."""

import os

import numpy as np
from sklearn.utils.validation import check_is_fitted, validate_data

__all__ = []


def effective_n_threads(n_jobs):
    """Threads for the compiled kernels.

    ``None`` means every core available to the process, as scikit-learn's OpenMP
    estimators do (the kernels' results do not depend on the thread count);
    ``-1`` too; ``-k`` leaves ``k - 1`` cores free.
    """
    try:
        n_cpu = len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        n_cpu = os.cpu_count() or 1
    if n_jobs is None:
        return n_cpu
    if n_jobs < 0:
        return max(1, n_cpu + 1 + n_jobs)
    return int(n_jobs)


def validate_predict_input(estimator, X):
    """Validate X for prediction, with a fast path for the plain, already valid array.

    A robot classifies every scan: for a C-ordered float64 ndarray of the right width
    without inf (and an estimator fitted without feature names) the full
    ``validate_data`` machinery is skipped. Everything else goes through it and gets
    scikit-learn's checks and messages.
    """
    if (
        type(X) is np.ndarray
        and X.dtype == np.float64
        and X.ndim == 2
        and X.shape[0] > 0
        and X.shape[1] == getattr(estimator, "n_features_in_", -1)
        and not hasattr(estimator, "feature_names_in_")
        and not np.isinf(X).any()
    ):
        return X
    check_is_fitted(estimator)
    return validate_data(
        estimator, X, reset=False, dtype=np.float64, ensure_all_finite="allow-nan"
    )


def check_two_classes(classes, name):
    """Raise a ValueError naming the lone class when y holds a single class."""
    if classes.shape[0] < 2:
        raise ValueError(
            f"{name} needs samples of at least two classes in y; got only one class: "
            f"{classes[0]!r}."
        )
