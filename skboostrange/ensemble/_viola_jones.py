"""The asymmetric boosting of Viola & Jones (Table I of Martinez Mozos et al. 2005)."""

from numbers import Integral, Real

import numpy as np
from scipy.special import expit
from sklearn.base import BaseEstimator, ClassifierMixin, _fit_context
from sklearn.utils._param_validation import Interval, StrOptions
from sklearn.utils.multiclass import check_classification_targets, type_of_target
from sklearn.utils.validation import _check_sample_weight, validate_data

from skboostrange._stumps import StumpSearch, stumps_decision, stumps_sides
from skboostrange.ensemble._base import (
    StumpEnsembleMixin,
    best_region_stump,
    check_two_classes,
    effective_n_threads,
    validate_predict_input,
)
from skboostrange.ensemble._decision_list import _TINY, _fix_argmax

__all__ = ["ViolaJonesBoost"]

#: The error used in place of 0 for a perfect stump (its weight stays finite).
EPS_FLOOR = 1e-10


def _initial_weights(y01, sample_weight):
    """``1/(2m)`` for every negative and ``1/(2l)`` for every positive, times the weights.

    ``m`` and ``l`` are the weighted class totals, so each class sums to exactly 1/2.
    """
    m = sample_weight[y01 == 0].sum()
    l_ = sample_weight[y01 == 1].sum()
    return sample_weight * np.where(y01 == 1, 0.5 / l_, 0.5 / m)


def _stump_output(X, feature, threshold, nan_right, left, right):
    """The 0/1 output of one stump on every row of X."""
    if feature < 0:
        return np.full(X.shape[0], left, dtype=np.intp)
    x = X[:, feature]
    go_right = np.where(np.isnan(x), nan_right, x > threshold)
    return np.where(go_right, right, left)


class ViolaJonesBoost(StumpEnsembleMixin, ClassifierMixin, BaseEstimator):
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
        Threads of the stump kernel (None or -1: all cores); results do not depend on it.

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
        "n_jobs": [Integral, None],
    }

    def __init__(self, n_estimators=100, *, threshold=0.5, splitter="exact", max_bins=255,
                 n_jobs=None):
        self.n_estimators = n_estimators
        self.threshold = threshold
        self.splitter = splitter
        self.max_bins = max_bins
        self.n_jobs = n_jobs

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()  # allow_nan from StumpEnsembleMixin
        tags.classifier_tags.multi_class = False
        return tags

    @_fit_context(prefer_skip_nested_validation=True)
    def fit(self, X, y, sample_weight=None):
        """Fit the boosted 0/1 stumps.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Training data; NaN marks a missing value, inf is rejected.
        y : array-like of shape (n_samples,)
            Binary labels; ``classes_[1]`` (the larger label) is the positive class.
        sample_weight : array-like of shape (n_samples,), default=None
            Nonnegative weights multiplying the initial weights; zero removes the row.

        Returns
        -------
        self : ViolaJonesBoost
            The fitted estimator.
        """
        X, y = validate_data(self, X, y, dtype=np.float64, ensure_all_finite="allow-nan",
                             order="C")
        check_classification_targets(y)
        y_type = type_of_target(y, input_name="y")
        if y_type != "binary":
            raise ValueError(
                "Only binary classification is supported. The type of the target is "
                f"{y_type}; use SequentialDecisionList or AdaBoostM2 for more classes."
            )
        classes, y01 = np.unique(y, return_inverse=True)
        check_two_classes(classes, type(self).__name__)
        sample_weight = _check_sample_weight(sample_weight, X, dtype=np.float64,
                                             ensure_non_negative=True)
        for c in (0, 1):
            if not sample_weight[y01 == c].sum() > 0:
                raise ValueError(
                    f"sample_weight is zero for every sample of class {classes[c]!r}; "
                    "ViolaJonesBoost needs weight in both classes."
                )
        self.classes_ = classes
        self.n_classes_ = 2
        keep = ("feature", "threshold", "missing_right", "values", "alpha", "eps")
        rounds = [{k: r[k] for k in keep} for r in self._rounds(X, y01, sample_weight)]
        self.stump_features_ = np.array([r["feature"] for r in rounds], dtype=np.intp)
        self.stump_thresholds_ = np.array([r["threshold"] for r in rounds],
                                          dtype=np.float64)
        self.stump_missing_right_ = np.array([r["missing_right"] for r in rounds],
                                             dtype=bool)
        self.stump_values_ = np.array([r["values"] for r in rounds], dtype=np.intp).reshape(
            -1, 2)
        self.estimator_weights_ = np.array([r["alpha"] for r in rounds], dtype=np.float64)
        self.estimator_errors_ = np.array([r["eps"] for r in rounds], dtype=np.float64)
        self.n_estimators_ = len(rounds)
        alpha = self.estimator_weights_[:, None]
        self._leaf_scores = (alpha * self.stump_values_[:, :1],
                             alpha * self.stump_values_[:, 1:])
        return self

    def _rounds(self, X, y01, sample_weight):
        """Run Table I; yield one record per kept round.

        Each record holds the normalised weights ``w`` the round started from, the stump
        (``feature``, ``threshold``, ``missing_right``, ``values``), its 0/1 outputs
        ``h`` on the training rows, ``eps``, ``beta`` and ``alpha``.
        """
        search = StumpSearch(X, sample_weight, splitter=self.splitter,
                             max_bins=self.max_bins,
                             n_threads=effective_n_threads(self.n_jobs))
        w0 = _initial_weights(y01, sample_weight)
        active = w0 > 0
        log_w = np.full(X.shape[0], -np.inf)
        log_w[active] = np.log(w0[active])
        for t in range(self.n_estimators):
            w = np.exp(log_w - log_w[active].max())
            w /= w.sum()
            # eps = sum w y - sum_{i in R} w (2y - 1): h = 1 on the best region R
            feature, thr, nan_r, left, right = best_region_stump(search, w * (2.0 * y01 - 1.0), w)
            h = _stump_output(X, feature, thr, nan_r, left, right)
            wrong = h != y01
            eps = float(w[wrong].sum())
            if eps >= 0.5 and t > 0:
                return
            beta = max(eps, EPS_FLOOR) / (1.0 - max(eps, EPS_FLOOR))
            alpha = max(float(-np.log(beta)), 0.0)
            yield {"w": w, "feature": feature, "threshold": thr, "missing_right": nan_r,
                   "values": (left, right), "h": h, "eps": eps, "beta": beta,
                   "alpha": alpha}
            if eps <= 0.0 or eps >= 0.5:
                return
            # w <- w beta^(1 - e): the correctly classified rows are down-weighted
            log_w = log_w + np.where(wrong, 0.0, np.log(beta))

    # -------------------------------------------------------------- prediction
    def _votes(self, X):
        """``sum_t alpha_t h_t(x)`` for every row: shape (n,)."""
        left, right = self._leaf_scores
        n_threads = effective_n_threads(self.n_jobs) if X.shape[0] >= 4096 else 1
        return stumps_decision(X, self.stump_features_, self.stump_thresholds_,
                               self.stump_missing_right_, left, right,
                               n_threads=n_threads)[:, 0]

    def _margin(self, votes, total_alpha):
        d = votes - self.threshold * total_alpha
        return np.where(d == 0.0, _TINY, d)

    def decision_function(self, X):
        """Votes minus ``threshold`` times the total vote; > 0 means ``classes_[1]``.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Input samples.

        Returns
        -------
        score : ndarray of shape (n_samples,)
            ``sum_t alpha_t h_t(x) - threshold * sum_t alpha_t``; an exact tie is
            returned as the smallest positive double (the paper's ``>=``).
        """
        X = validate_predict_input(self, X)
        return self._margin(self._votes(X), self.estimator_weights_.sum())

    def predict(self, X):
        """Predict class labels: ``classes_[1]`` where the decision function is > 0.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Input samples.

        Returns
        -------
        y : ndarray of shape (n_samples,)
            The predicted classes.
        """
        positive = self.decision_function(X) > 0
        return self.classes_[positive.astype(np.intp)]

    @staticmethod
    def _to_proba(d):
        p1 = expit(2.0 * d)
        proba = np.column_stack([1.0 - p1, p1])
        return _fix_argmax(proba, (d > 0).astype(np.intp))

    def predict_proba(self, X):
        """``p(classes_[1]) = 1 / (1 + exp(-2 decision_function))``.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Input samples.

        Returns
        -------
        proba : ndarray of shape (n_samples, 2)
            Probabilities under balanced class priors (see Notes); the argmax agrees
            with :meth:`predict`.
        """
        return self._to_proba(self.decision_function(X))

    def predict_log_proba(self, X):
        """Logarithm of :meth:`predict_proba`.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Input samples.

        Returns
        -------
        log_proba : ndarray of shape (n_samples, 2)
            Log class probabilities.
        """
        return np.log(self.predict_proba(X))

    def staged_decision_function(self, X):
        """Decision function of the first ``t`` stumps, in one pass over the stumps.

        The threshold applies to the partial total vote ``sum_{s <= t} alpha_s``.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Input samples.

        Yields
        ------
        score : ndarray of shape (n_samples,)
            Decision function after rounds ``1 .. n_estimators_``.
        """
        X = validate_predict_input(self, X)
        sides = stumps_sides(X, self.stump_features_, self.stump_thresholds_,
                             self.stump_missing_right_)
        left, right = self._leaf_scores
        votes = np.zeros(X.shape[0])
        total = 0.0
        for t in range(self.n_estimators_):
            votes += np.where(sides[:, t], right[t, 0], left[t, 0])
            total += self.estimator_weights_[t]
            yield self._margin(votes, total)

    def staged_predict(self, X):
        """Predicted classes after each round.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Input samples.

        Yields
        ------
        y : ndarray of shape (n_samples,)
            Predictions of the first ``t`` stumps.
        """
        for d in self.staged_decision_function(X):
            yield self.classes_[(d > 0).astype(np.intp)]

    def staged_predict_proba(self, X):
        """Class probabilities after each round.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Input samples.

        Yields
        ------
        proba : ndarray of shape (n_samples, 2)
            Probabilities of the first ``t`` stumps.
        """
        for d in self.staged_decision_function(X):
            yield self._to_proba(d)

    def __sklearn_is_fitted__(self):
        return hasattr(self, "stump_features_") and hasattr(self, "_leaf_scores")
