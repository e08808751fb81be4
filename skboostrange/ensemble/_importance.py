"""The contribution ratio of Stein et al. (feature importances of boosted stumps)."""

from __future__ import annotations

import numpy as np
import pandas as pd
from sklearn.base import BaseEstimator

__all__ = ["contribution_ratio"]


def _stump_contributions(features, weights, n_features):
    """Contribution ratio ``C(f) = sum_t |w_t| [f_t = f] / sum_t |w_t|``.

    Stumps whose feature is negative (constant stumps) use no feature and are left out
    of both sums; a model made only of constant stumps gets all zeros.
    """
    features = np.asarray(features, dtype=np.intp)
    weights = np.abs(np.asarray(weights, dtype=np.float64))
    used = features >= 0
    out = np.bincount(features[used], weights=weights[used], minlength=n_features)
    total = out.sum()
    return out / total if total > 0 else out


def _feature_names(estimator, n_features):
    names = getattr(estimator, "feature_names_in_", None)
    if names is not None:
        return [str(c) for c in names]
    return [f"x{j}" for j in range(n_features)]


def _stump_arrays(estimator):
    """(features, |weights|) of a fitted stump model, one entry per boosting round;
    for boosted trees one entry per split node, weighted by its error decrease."""
    if getattr(estimator, "tree_features_", None) is not None:
        return (np.asarray(estimator.tree_features_, dtype=np.intp).ravel(),
                np.abs(np.asarray(estimator.tree_gains_, dtype=np.float64)).ravel())
    feats = getattr(estimator, "stump_features_", None)
    weights = getattr(estimator, "estimator_weights_", None)
    if feats is None or weights is None:
        raise TypeError(
            "contribution_ratio needs a fitted boosting estimator made of stumps "
            "(attributes stump_features_ and estimator_weights_); got "
            f"{type(estimator).__name__}."
        )
    feats = np.asarray(feats, dtype=np.intp)
    weights = np.abs(np.asarray(weights, dtype=np.float64))
    if feats.ndim != 1 or feats.shape != weights.shape:
        raise TypeError(
            f"{type(estimator).__name__} has stump_features_ of shape {feats.shape} and "
            f"estimator_weights_ of shape {weights.shape}; expected one feature and one "
            "weight per round."
        )
    return feats, weights


def _decision_list_contributions(estimator):
    """Per-class contribution ratios (d, K) and the alpha-weighted total (d,).

    The total pools the rounds of the classifiers at positions 1..K-1 of the list (the
    ones the list evaluates; the default class's classifier is never used to predict),
    each round weighted by its |alpha|.
    """
    d = estimator.n_features_in_
    classes = list(estimator.estimators_)
    per_class = np.zeros((d, len(classes)))
    pooled_f, pooled_w = [], []
    used = set(np.asarray(estimator.order_)[:-1].tolist())
    for k, c in enumerate(classes):
        f, w = _stump_arrays(estimator.estimators_[c])
        per_class[:, k] = _stump_contributions(f, w, d)
        if c in used:
            pooled_f.append(f)
            pooled_w.append(w)
    total = _stump_contributions(np.concatenate(pooled_f), np.concatenate(pooled_w), d)
    return per_class, total


def contribution_ratio(estimator: BaseEstimator) -> pd.Series | pd.DataFrame:
    """Contribution ratio of every feature to a boosted stump classifier (Stein et al.).

    ``C(f) = sum_t |alpha_t| [feature(h_t) = f] / sum_t |alpha_t|``: the share of the
    total vote weight carried by the weak classifiers that look at feature ``f``. Rounds
    with a constant stump use no feature and are left out of both sums. It equals the
    estimator's ``feature_importances_``.

    Parameters
    ----------
    estimator : fitted estimator
        :class:`~skboostrange.StumpAdaBoost`, :class:`~skboostrange.ViolaJonesBoost`,
        :class:`~skboostrange.AdaBoostM2` (``alpha_t = ln(1 / beta_t)``; one feature per
        round, shared by the K per-class stumps) or
        :class:`~skboostrange.SequentialDecisionList` whose binary classifiers are
        stump models, or :class:`~skboostrange.GentleTreeBoost`, whose split nodes
        count in place of rounds, each weighted by its decrease of the weighted
        squared error (``tree_gains_``) in place of ``|alpha_t|``. A
        :class:`~sklearn.pipeline.Pipeline` ending in one of them is
        accepted too; its features are then named by the preceding steps'
        ``get_feature_names_out`` when they provide it.

    Returns
    -------
    ratio : pandas.Series or pandas.DataFrame
        A Series indexed by feature name, summing to 1 (all zeros for a model made of
        constant stumps only). For a decision list, a DataFrame with one column per
        class (each that class's one-vs-rest classifier) and a ``"total"`` column, the
        alpha-weighted pool of the classifiers the list evaluates (positions 1..K-1);
        every column sums to 1. Features are named by ``feature_names_in_`` when the
        estimator was fitted on a DataFrame, else ``x0 .. x{d-1}``.

    See Also
    --------
    skboostrange.plotting.plot_contributions : Bar chart of the ratios.
    sklearn.feature_selection.SelectFromModel : Selects features by importance.

    References
    ----------
    .. [1] P. Stein, A. Spalanzani, V. Santos, C. Laugier, "On Leader Following and
       Classification", IROS 2014, Sec. III-B.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn.linear_model import LogisticRegression
    >>> from skboostrange import AdaBoostM2, contribution_ratio
    >>> rng = np.random.default_rng(0)
    >>> X = rng.normal(size=(200, 4))
    >>> y = (X[:, 2] > 0).astype(int) + (X[:, 0] > 1)
    >>> ratio = contribution_ratio(AdaBoostM2(n_estimators=20).fit(X, y))
    >>> round(float(ratio.sum()), 6)
    1.0
    >>> ratio.index.tolist()
    ['x0', 'x1', 'x2', 'x3']
    """
    import pandas as pd
    from sklearn.pipeline import Pipeline
    from sklearn.utils.validation import check_is_fitted

    names_from = None
    if isinstance(estimator, Pipeline):
        check_is_fitted(estimator)
        head = estimator[:-1]
        estimator = estimator[-1]
        if hasattr(head, "get_feature_names_out") and len(head) > 0:
            try:
                names_from = [str(c) for c in head.get_feature_names_out()]
            except (AttributeError, ValueError, TypeError):
                names_from = None
    check_is_fitted(estimator)
    d = estimator.n_features_in_
    names = names_from if names_from is not None and len(names_from) == d else (
        _feature_names(estimator, d))
    index = pd.Index(names, name="feature")
    if isinstance(getattr(estimator, "estimators_", None), dict) and hasattr(
            estimator, "order_"):
        per_class, total = _decision_list_contributions(estimator)
        columns = list(estimator.estimators_) + ["total"]
        data = np.column_stack([per_class, total])
        return pd.DataFrame(data, index=index, columns=pd.Index(columns, dtype=object))
    feats, weights = _stump_arrays(estimator)
    return pd.Series(_stump_contributions(feats, weights, d), index=index,
                     name="contribution_ratio")
