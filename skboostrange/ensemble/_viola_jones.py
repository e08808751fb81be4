"""The asymmetric boosting of Viola & Jones (Table I of Martinez Mozos et al. 2005)."""

from __future__ import annotations

from numbers import Integral, Real
from types import SimpleNamespace
from typing import Literal

import numpy as np
from scipy.special import expit
from sklearn.utils._param_validation import Interval, StrOptions

from skboostrange.ensemble._base import (
    _TINY,
    EPS_FLOOR,
    N_JOBS_CONSTRAINT,
    STUMP_FIELDS,
    BaseStumpBoosting,
    _fix_argmax,
    best_region_stump,
    normalised_weights,
    stump_output,
)

__all__ = ["ViolaJonesBoost"]


def _initial_weights(y01, sample_weight):
    """``1/(2m)`` for every negative and ``1/(2l)`` for every positive, times the weights.

    ``m`` and ``l`` are the weighted class totals, so each class sums to exactly 1/2.
    """
    m = sample_weight[y01 == 0].sum()
    l_ = sample_weight[y01 == 1].sum()
    return sample_weight * np.where(y01 == 1, 0.5 / l_, 0.5 / m)


class ViolaJonesBoost(BaseStumpBoosting):
    """Binary AdaBoost with the asymmetric weights and 0/1 stumps of Viola & Jones.

    Exactly Table I of Martinez Mozos et al. (2005): with ``y = 1`` for
    ``classes_[1]``, the weights start at ``1/(2m)`` for the ``m`` negatives and
    ``1/(2l)`` for the ``l`` positives (each class sums to 1/2; with ``sample_weight``,
    ``m`` and ``l`` are the weighted class totals and every weight is multiplied by the
    sample's). Each round normalises the weights, picks the stump ``h_t(x) in {0, 1}``
    (feature, threshold, polarity) minimising ``eps_t = sum_i w_i |h_t(x_i) - y_i|``,
    sets ``beta_t = eps_t / (1 - eps_t)``, multiplies the weights of the correctly
    classified samples by ``beta_t`` (``w <- w beta^(1 - e)``) and gives the stump the
    vote ``alpha_t = ln(1 / beta_t)``. The strong classifier says positive when
    ``sum_t alpha_t h_t(x) >= threshold * sum_t alpha_t``.

    Read more in the :ref:`User Guide <estimators>`.

    Parameters
    ----------
    n_estimators : int, default=100
        The maximum number of rounds. Boosting stops earlier on a perfect stump
        (``eps == 0``: kept with the weight of ``eps = 1e-10``) or on a stump no better
        than chance (``eps >= 1/2``: discarded, except in the first round where the
        constant stump is kept so the model can predict).
    threshold : float in [0, 1], default=0.5
        Fraction of the total vote needed for a positive. Lower values raise the
        detection rate and the false positives (a cascade stage); it can also be tuned
        by :class:`~sklearn.model_selection.TunedThresholdClassifierCV` through
        :meth:`decision_function`.
    splitter : {"exact", "hist"}, default="exact"
        Stump search over every threshold between distinct values, or over the edges
        of at most ``max_bins`` quantile bins.
    max_bins : int, default=255
        Bins per feature for ``splitter="hist"``.
    n_jobs : int, default=None
        OpenMP threads of the stump kernels, as for :class:`StumpAdaBoost`: ``None``
        is 1 unless a ``joblib.parallel_config`` context says otherwise, ``-1`` every
        core, ``0`` an error; the fitted model is the same for any value.
    verbose : int, default=0
        ``1``: a progress line every tenth of the rounds; ``2``: every round. Each line
        gives the round, the stump's error, its vote, the training error of the ensemble
        and the elapsed time (printed, as :class:`StumpAdaBoost` does).

    Attributes
    ----------
    classes_ : ndarray of shape (2,)
        The class labels; ``classes_[1]`` is the positive class (``y = 1``).
    n_classes_ : int
        Always 2.
    n_features_in_ : int
        Number of features seen during fit.
    feature_names_in_ : ndarray of shape (`n_features_in_`,)
        Feature names, when ``X`` had string column names.
    n_estimators_ : int
        Rounds actually fitted (the length of every per-stump array).
    stump_features_ : ndarray of shape (`n_estimators_`,), dtype intp
        Feature of each stump; -1 for a constant stump.
    stump_thresholds_ : ndarray of shape (`n_estimators_`,)
        A sample goes right when ``x[feature] > threshold``.
    stump_missing_right_ : ndarray of shape (`n_estimators_`,), dtype bool
        Whether NaN goes right (learned where the feature had missing values at fit,
        otherwise the side with more training weight in that round).
    stump_values_ : ndarray of shape (`n_estimators_`, 2), dtype intp
        ``h_t`` (0 or 1, also the index into ``classes_``) on the left and right leaf;
        ``(0, 1)`` or ``(1, 0)`` is the polarity.
    estimator_weights_ : ndarray of shape (`n_estimators_`,)
        ``alpha_t = ln(1 / beta_t)``.
    estimator_errors_ : ndarray of shape (`n_estimators_`,)
        ``eps_t`` (before the ``1e-10`` floor).
    feature_importances_ : ndarray of shape (`n_features_in_`,)
        The contribution ratio (Stein et al.), see
        :func:`~skboostrange.contribution_ratio`.

    See Also
    --------
    skboostrange.StumpAdaBoost : Discrete AdaBoost (symmetric weights, +-1 stumps).
    skboostrange.SequentialDecisionList : Several binary classifiers for K classes.

    Notes
    -----
    ``decision_function(x) = sum_t alpha_t h_t(x) - threshold * sum_t alpha_t``. The
    paper's ``>=`` makes an exact tie positive while scikit-learn's contract is
    ``predict == (decision_function > 0)``: an exact zero is returned as the smallest
    positive double (``5e-324``) so both hold.
    The staged methods apply the threshold to the partial total vote
    ``sum_{s <= t} alpha_s`` of the first ``t`` rounds.

    With ``alpha_t = 2 a_t`` (``a_t`` the discrete AdaBoost weight) and
    ``h = (1 + h_pm) / 2``, the decision at ``threshold = 0.5`` is the AdaBoost margin
    ``sum_t a_t h_pm,t(x)`` of a run started from balanced class weights, an estimate
    of half the log-odds under balanced priors; ``predict_proba`` is therefore
    ``1 / (1 + exp(-2 decision))`` (not calibrated to the true class frequencies).

    References
    ----------
    .. [1] P. Viola and M. Jones, "Rapid object detection using a boosted cascade of
       simple features", CVPR 2001; "Robust real-time face detection", IJCV 57, 2004.
    .. [2] O. Martinez Mozos, C. Stachniss, W. Burgard, "Supervised Learning of Places
       from Range Data using AdaBoost", ICRA 2005, Table I.

    Examples
    --------
    >>> from sklearn.datasets import make_classification
    >>> from skboostrange import ViolaJonesBoost
    >>> X, y = make_classification(n_samples=200, weights=[0.8], random_state=0)
    >>> clf = ViolaJonesBoost(n_estimators=20).fit(X, y)
    >>> clf.n_estimators_
    20
    >>> bool(((clf.decision_function(X) > 0) == (clf.predict(X) == 1)).all())
    True
    """

    _parameter_constraints = {
        "n_estimators": [Interval(Integral, 1, None, closed="left")],
        "threshold": [Interval(Real, 0, 1, closed="both")],
        "splitter": [StrOptions({"exact", "hist"})],
        "max_bins": [Interval(Integral, 2, 255, closed="both")],
        "n_jobs": N_JOBS_CONSTRAINT,
        "verbose": ["verbose"],
    }

    def __init__(self, n_estimators: int = 100, *, threshold: float = 0.5,
                 splitter: Literal["exact", "hist"] = "exact", max_bins: int = 255,
                 n_jobs: int | None = None, verbose: int = 0) -> None:
        self.n_estimators = n_estimators
        self.threshold = threshold
        self.splitter = splitter
        self.max_bins = max_bins
        self.n_jobs = n_jobs
        self.verbose = verbose

    def _binary_only_hint(self):
        return "use SequentialDecisionList or AdaBoostM2 for more classes."

    def _check_weights(self, sample_weight, y_enc, classes):
        for c in (0, 1):
            if not sample_weight[y_enc == c].sum() > 0:
                raise ValueError(
                    f"sample_weight is zero for every sample of class {classes[c]!r}; "
                    "ViolaJonesBoost needs weight in both classes."
                )

    def _fields(self):
        return list(STUMP_FIELDS)

    def _begin_boosting(self, X, y01, sample_weight, search, start=0):
        w0 = _initial_weights(y01, sample_weight)
        active = w0 > 0
        log_w = np.full(X.shape[0], -np.inf)
        log_w[active] = np.log(w0[active])
        return SimpleNamespace(X=X, y=y01, search=search, active=active, log_w=log_w)

    def _boost_round(self, t, s):
        """One round of Table I. The record holds the normalised weights ``w`` the
        round started from, the stump (``feature``, ``threshold``, ``missing_right``,
        ``values``), its 0/1 outputs ``h`` on the training rows, ``eps``, ``beta`` and
        ``alpha``."""
        w = normalised_weights(s.log_w, None, s.active)
        # eps = sum w y - sum_{i in R} w (2y - 1): h = 1 on the best region R
        feature, thr, nan_r, left, right = best_region_stump(
            s.search, w * (2.0 * s.y - 1.0), w)
        h = stump_output(s.X, feature, thr, nan_r, left, right)
        wrong = h != s.y
        eps = float(w[wrong].sum())
        if eps >= 0.5 and t > 0:
            return None
        beta = max(eps, EPS_FLOOR) / (1.0 - max(eps, EPS_FLOOR))
        alpha = max(float(-np.log(beta)), 0.0)
        # w <- w beta^(1 - e): the correctly classified rows are down-weighted
        s.log_w = s.log_w + np.where(wrong, 0.0, np.log(beta))
        return {"w": w, "feature": feature, "threshold": thr, "missing_right": nan_r,
                "values": (left, right), "h": h, "eps": eps, "beta": beta,
                "alpha": alpha, "last": eps <= 0.0 or eps >= 0.5}

    # ---------------------------------------------------------------- scores
    def _kernel_stumps(self, f):
        """Two score columns: the votes ``alpha_t h_t(x)`` and the vote ``alpha_t``."""
        alpha = f["estimator_weights_"][:, None]
        values = f["stump_values_"]
        left = np.column_stack([alpha * values[:, :1], alpha])
        right = np.column_stack([alpha * values[:, 1:], alpha])
        return (f["stump_features_"], f["stump_thresholds_"], f["stump_missing_right_"],
                left, right)

    def _decision_from(self, F):
        d = F[:, 0] - self.threshold * F[:, 1]
        return np.where(d == 0.0, _TINY, d)

    def _index_from(self, F):
        return (self._decision_from(F) > 0).astype(np.intp)

    def _proba_from(self, F):
        d = self._decision_from(F)
        p1 = expit(2.0 * d)
        proba = np.column_stack([1.0 - p1, p1])
        return _fix_argmax(proba, (d > 0).astype(np.intp))
