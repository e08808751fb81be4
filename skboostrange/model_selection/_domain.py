"""Leave-one-domain-out validation.

A model for range data is used on a robot, sensor and building it never saw. A split in
time or at random within one recording keeps the recording's background, sensor and
mounting on both sides of the split and so overstates what a user gets. Holding out a
whole domain (a recording, a simulated sensor model, a building) and testing only on
that domain's own samples measures transfer instead.
"""

from __future__ import annotations

import numbers
from collections.abc import Callable
from typing import Any, Literal

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike
from sklearn.base import BaseEstimator
from sklearn.model_selection import cross_validate

__all__ = ["leave_one_domain_out"]


def _add_mean_and_worst(table, scores):
    """Append the rows ``"mean"`` and ``"worst"`` (the minimum over the domains) of
    the columns ``scores`` of a per-domain table; its other columns get NaN there."""
    for name, value in (("mean", table[scores].mean()), ("worst", table[scores].min())):
        table.loc[name] = value.reindex(table.columns).astype(float)
    return table


def leave_one_domain_out(
    estimator: BaseEstimator,
    X: ArrayLike | Any,
    y: ArrayLike,
    domains: ArrayLike,
    *,
    scoring: str | Callable | list | dict = "accuracy",
    test_domains: ArrayLike | None = None,
    params: dict | None = None,
    n_jobs: int | None = None,
    verbose: int = 0,
    return_estimators: bool = False,
    error_score: Literal["raise"] | float = np.nan,
) -> pd.DataFrame:
    """Score a model on each domain after training it on all the others.

    For every held-out domain ``d`` the estimator is fitted on the samples of every
    other domain and scored on the samples of ``d`` only, so that positives and
    negatives of a test fold come from the same recording, sensor or building.

    Parameters
    ----------
    estimator : estimator object
        The model to validate (cloned for every fold).
    X : array-like, DataFrame, LaserScans or Segments
        Samples, indexable by integer arrays as scikit-learn's splitters do.
    y : array-like of shape (n_samples,)
        Targets.
    domains : array-like of shape (n_samples,)
        The domain of every sample (a recording name, a sensor preset, a building).
    scoring : str, callable, list or dict, default="accuracy"
        Scorers as for :func:`sklearn.model_selection.cross_validate`; e.g.
        ``"average_precision"`` for a detector.
    test_domains : array-like, default=None
        The domains to hold out, one fold each; ``None`` holds out every domain.
        Domains not listed are always in the training set (e.g. a recording that
        holds only one class, on which a ranking score is undefined).
    params : dict, default=None
        Fit parameters (and metadata) routed as by ``cross_validate``.
    n_jobs : int, default=None
        Folds fitted in parallel (joblib).
    verbose : int, default=0
        Verbosity of ``cross_validate``.
    return_estimators : bool, default=False
        Also return the fitted estimator of each fold.
    error_score : 'raise' or float, default=np.nan
        Score of a fold whose fit fails.

    Returns
    -------
    report : DataFrame
        One row per held-out domain (index ``domain``) with ``n_train``, ``n_test``
        and one column per scorer (``test_<name>`` renamed to ``<name>``; a single
        scorer is called ``score``), followed by two rows ``"mean"`` and ``"worst"``
        (the minimum) over the domains. With ``return_estimators=True`` a pair
        ``(report, estimators)``, the estimators keyed by domain.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn.linear_model import LogisticRegression
    >>> from skboostrange.model_selection import leave_one_domain_out
    >>> rng = np.random.default_rng(0)
    >>> X = rng.normal(size=(120, 2))
    >>> y = (X[:, 0] > 0).astype(int)
    >>> domains = np.repeat(["a", "b", "c"], 40)
    >>> report = leave_one_domain_out(LogisticRegression(), X, y, domains)
    >>> list(report.index)
    ['a', 'b', 'c', 'mean', 'worst']
    >>> bool(report.loc["worst", "score"] >= 0.9)
    True
    """
    domains = np.asarray(domains)
    n = len(y)
    if domains.ndim != 1 or domains.shape[0] != n:
        raise ValueError(
            f"domains must have one entry per sample ({n}); got shape {domains.shape}.")
    present = pd.unique(domains).tolist()
    if test_domains is None:
        held = list(present)
    else:
        held = pd.unique(np.asarray(test_domains, dtype=object).ravel()).tolist()
        missing = [d for d in held if d not in set(present)]
        if missing:
            raise ValueError(f"test_domains {missing!r} do not occur in domains.")
    if not held:
        raise ValueError("test_domains is empty: there is no domain to hold out.")
    if len(present) < 2:
        raise ValueError(
            f"leave_one_domain_out needs at least two domains; got {list(present)!r}.")
    if not (isinstance(verbose, numbers.Integral) and verbose >= 0):
        raise ValueError(f"verbose must be a non-negative integer; got {verbose!r}.")

    folds = []
    for d in held:
        test = np.flatnonzero(domains == d)
        train = np.flatnonzero(domains != d)
        folds.append((train, test))

    res = cross_validate(estimator, X, y, cv=folds, scoring=scoring, params=params,
                         n_jobs=n_jobs, verbose=verbose, error_score=error_score,
                         return_estimator=return_estimators)
    cols = {k[len("test_"):]: v for k, v in res.items() if k.startswith("test_")}
    report = pd.DataFrame(cols, index=pd.Index(held, name="domain"))
    report.insert(0, "n_test", [len(t) for _, t in folds])
    report.insert(0, "n_train", [len(t) for t, _ in folds])
    _add_mean_and_worst(report, list(cols))
    if return_estimators:
        return report, dict(zip(held, res["estimator"]))
    return report
