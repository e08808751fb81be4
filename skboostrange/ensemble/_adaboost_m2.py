"""AdaBoost.M2: multi-class boosting with the pseudo-loss and per-class stumps."""

from numbers import Integral

import numpy as np
from sklearn.base import BaseEstimator, ClassifierMixin, _fit_context
from sklearn.utils._param_validation import Interval, StrOptions
from sklearn.utils.multiclass import check_classification_targets
from sklearn.utils.validation import _check_sample_weight, validate_data

from skboostrange._stumps import (
    StumpSearch,
    best_index,
    stumps_decision,
    stumps_sides,
)
from skboostrange.ensemble._base import (
    StumpEnsembleMixin,
    check_two_classes,
    effective_n_threads,
    validate_predict_input,
)
from skboostrange.ensemble._decision_list import _fix_argmax

__all__ = ["AdaBoostM2"]

#: The pseudo-loss used in place of 0 for a perfect hypothesis (finite weight).
EPS_FLOOR = 1e-10


def _search_outputs(search, hyp):
    """``h(x_i, k)`` of one round's hypothesis on the training rows, read from the
    search's prepared data (rows without weight come out as the left leaf: they weigh
    nothing in the pseudo-loss or the update)."""
    values = hyp["values"]
    n, K = search.n_samples, values.shape[0]
    h = np.broadcast_to(values[:, 0], (n, K)).copy()
    if hyp["feature"] >= 0:
        for k in np.flatnonzero(~np.isnan(hyp["thresholds"])):
            go = search.goes_right(hyp["feature"], hyp["thresholds"][k],
                                   hyp["missing_right"][k])
            h[go, k] = values[k, 1]
    return h


def pseudo_loss(D, h, y_idx):
    """``eps = 1/2 sum_{i, y != y_i} D(i, y) (1 - h(x_i, y_i) + h(x_i, y))``.

    ``D`` (n, K) with ``D[i, y_i] = 0``, ``h`` (n, K), ``y_idx`` (n,) class indices.
    """
    n = D.shape[0]
    h_true = h[np.arange(n), y_idx][:, None]
    return 0.5 * float((D * (1.0 - h_true + h)).sum())


class AdaBoostM2(StumpEnsembleMixin, ClassifierMixin, BaseEstimator):
    """Freund & Schapire's AdaBoost.M2 (pseudo-loss) with per-class decision stumps.

    Boosting keeps a *mislabel distribution* ``D(i, y)`` over the pairs of a sample
    and a wrong label, initially ``sample_weight_i / (sum sample_weight * (K - 1))``.
    A weak hypothesis looks at one feature ``j`` and holds one 0/1 stump per class on
    it, ``h(x, k) = h_{j,k}(x)`` (own threshold and polarity, or a constant). Each round
    picks the hypothesis with the lowest pseudo-loss
    ``eps = 1/2 sum_{i, y != y_i} D(i, y) (1 - h(x_i, y_i) + h(x_i, y))``, sets
    ``beta = eps / (1 - eps)`` and
    ``D(i, y) <- D(i, y) beta^(1/2 (1 + h(x_i, y_i) - h(x_i, y)))`` (normalised). The
    final classifier is ``H(x) = argmax_y sum_t ln(1 / beta_t) h_t(x, y)``
    (Martinez Mozos et al. 2005, Sec. III-A).

    For a fixed feature the pseudo-loss separates over the classes: class ``k``'s stump
    maximises ``sum_{i in R} v_ik`` over its region ``R`` (where it outputs 1), with
    ``v_ik = sum_{y != y_i} D(i, y)`` if ``y_i = k`` and ``-D(i, k)`` otherwise, and
    ``eps = 1/2 (1 - sum_k max_R sum_{i in R} v_ik)``. So one search of the stump
    kernel with ``(n, K)`` weights answers every round.

    Read more in the :ref:`User Guide <estimators>`.

    Parameters
    ----------
    n_estimators : int, default=100
        The maximum number of rounds. Boosting stops earlier on a perfect hypothesis
        (``eps == 0``: kept with the weight of ``eps = 1e-10``) or when no hypothesis
        beats ``eps = 1/2`` (the all-zero hypothesis always reaches 1/2 exactly; such a
        round is discarded, except a first round, kept with weight 0).
    splitter : {"exact", "hist"}, default="exact"
        Stump search over every threshold between distinct values, or over the edges
        of at most ``max_bins`` quantile bins.
    max_bins : int, default=255
        Bins per feature for ``splitter="hist"``.
    n_jobs : int, default=None
        Threads of the stump kernel (None or -1: all cores); results do not depend on it.

    Attributes
    ----------
    classes_ : ndarray of shape (n_classes,)
        The class labels.
    n_classes_ : int
        Number of classes.
    n_features_in_ : int
        Number of features seen during fit.
    feature_names_in_ : ndarray of shape (`n_features_in_`,)
        Feature names, when ``X`` had string column names.
    n_estimators_ : int
        Rounds actually fitted.
    stump_features_ : ndarray of shape (`n_estimators_`,), dtype intp
        The feature shared by the round's class stumps; -1 when all are constant.
    stump_thresholds_ : ndarray of shape (`n_estimators_`, n_classes)
        Class ``k``'s stump outputs its right value when ``x[feature] > threshold``;
        NaN for a constant class stump.
    stump_missing_right_ : ndarray of shape (`n_estimators_`, n_classes), dtype bool
        Whether NaN goes right, per class stump.
    stump_values_ : ndarray of shape (`n_estimators_`, n_classes, 2), dtype int8
        ``h(x, k)`` (0 or 1) on the left and right side of class ``k``'s stump.
    estimator_weights_ : ndarray of shape (`n_estimators_`,)
        ``ln(1 / beta_t)``.
    estimator_errors_ : ndarray of shape (`n_estimators_`,)
        The pseudo-loss ``eps_t`` of each round (before the ``1e-10`` floor).
    feature_importances_ : ndarray of shape (`n_features_in_`,)
        The contribution ratio (Stein et al.) with ``alpha_t = ln(1 / beta_t)``.

    See Also
    --------
    skboostrange.StumpAdaBoost : SAMME, the better choice for two classes.
    skboostrange.SequentialDecisionList : Binary classifiers in a decision list.

    Notes
    -----
    ``decision_function`` returns the per-class scores ``sum_t ln(1/beta_t) h_t(x, y)``
    (n, K); ``predict_proba`` their normalisation (rows sum to 1; a row of zeros gives
    the uniform distribution); both agree with :meth:`predict` under ``argmax``, ties
    going to the first class. For two classes (which works, though StumpAdaBoost is
    the natural binary choice) ``decision_function`` follows scikit-learn's binary
    convention and returns ``p(classes_[1]) - p(classes_[0])`` of shape (n,), positive
    exactly when ``classes_[1]`` is predicted.

    Ties between hypotheses go to the lower pseudo-loss within a relative tolerance of
    ``1e-10``, then to the lowest feature index; per class, a real stump wins ties with
    the constant one, as in :class:`StumpAdaBoost`.

    References
    ----------
    .. [1] Y. Freund and R. E. Schapire, "A decision-theoretic generalization of
       on-line learning and an application to boosting", J. Computer and System
       Sciences 55, 1997.
    .. [2] O. Martinez Mozos, C. Stachniss, W. Burgard, "Supervised Learning of Places
       from Range Data using AdaBoost", ICRA 2005, Sec. III-A.

    Examples
    --------
    >>> from sklearn.datasets import load_wine
    >>> from skboostrange import AdaBoostM2
    >>> X, y = load_wine(return_X_y=True)
    >>> clf = AdaBoostM2(n_estimators=30).fit(X, y)
    >>> bool(clf.score(X, y) > 0.9)
    True
    >>> bool((clf.estimator_errors_ < 0.5).all())
    True
    """

    _parameter_constraints = {
        "n_estimators": [Interval(Integral, 1, None, closed="left")],
        "splitter": [StrOptions({"exact", "hist"})],
        "max_bins": [Interval(Integral, 2, 255, closed="both")],
        "n_jobs": [Integral, None],
    }

    def __init__(self, n_estimators=100, *, splitter="exact", max_bins=255, n_jobs=None):
        self.n_estimators = n_estimators
        self.splitter = splitter
        self.max_bins = max_bins
        self.n_jobs = n_jobs

    @_fit_context(prefer_skip_nested_validation=True)
    def fit(self, X, y, sample_weight=None):
        """Fit the boosted per-class stumps.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Training data; NaN marks a missing value, inf is rejected.
        y : array-like of shape (n_samples,)
            Class labels, at least two classes.
        sample_weight : array-like of shape (n_samples,), default=None
            Nonnegative weights of the initial distribution; zero removes the row.

        Returns
        -------
        self : AdaBoostM2
            The fitted estimator.
        """
        X, y = validate_data(self, X, y, dtype=np.float64, ensure_all_finite="allow-nan",
                             order="C")
        check_classification_targets(y)
        classes, y_idx = np.unique(y, return_inverse=True)
        check_two_classes(classes, type(self).__name__)
        sample_weight = _check_sample_weight(sample_weight, X, dtype=np.float64,
                                             ensure_non_negative=True)
        if not sample_weight.sum() > 0:
            raise ValueError("sample_weight sums to zero: there is nothing to learn from.")
        self.classes_ = classes
        self.n_classes_ = K = classes.shape[0]
        keep = ("feature", "thresholds", "missing_right", "values", "alpha", "eps")
        rounds = [{k: r[k] for k in keep} for r in self._rounds(X, y_idx, sample_weight)]
        T = len(rounds)
        self.stump_features_ = np.array([r["feature"] for r in rounds], dtype=np.intp)
        self.stump_thresholds_ = np.array([r["thresholds"] for r in rounds]).reshape(T, K)
        self.stump_missing_right_ = np.array(
            [r["missing_right"] for r in rounds], dtype=bool).reshape(T, K)
        self.stump_values_ = np.array([r["values"] for r in rounds],
                                      dtype=np.int8).reshape(T, K, 2)
        self.estimator_weights_ = np.array([r["alpha"] for r in rounds], dtype=np.float64)
        self.estimator_errors_ = np.array([r["eps"] for r in rounds], dtype=np.float64)
        self.n_estimators_ = T
        self._flat_cache = self._flatten()
        return self

    def _rounds(self, X, y_idx, sample_weight):
        """Run AdaBoost.M2; yield one record per kept round.

        Each record holds the mislabel distribution ``D`` (n, K) the round started from,
        the hypothesis (``feature``, per-class ``thresholds``, ``missing_right``,
        ``values``) chosen from the kernel's gains, its outputs ``h`` (n, K), the
        pseudo-loss ``eps`` of ``h`` under ``D``, ``beta``, ``alpha`` and ``D_next``, the
        normalised distribution after the update.
        """
        n, K = X.shape[0], self.n_classes_
        search = StumpSearch(X, sample_weight, splitter=self.splitter,
                             max_bins=self.max_bins,
                             n_threads=effective_n_threads(self.n_jobs))
        rows = np.arange(n)
        has_nan = np.isnan(X[sample_weight > 0]).any(axis=0)
        active = sample_weight > 0
        # log D relative to sample_weight; -inf on the correct labels
        log_d = np.zeros((n, K))
        log_d[rows, y_idx] = -np.inf
        D = self._distribution(log_d, sample_weight, active)
        for t in range(self.n_estimators):
            q = D.sum(axis=1)
            v = -D
            v[rows, y_idx] = q
            hyp, _ = self._best_hypothesis(search, X, v, has_nan, q)
            h = _search_outputs(search, hyp)
            # evaluated directly on the chosen hypothesis (exactly 0 when perfect)
            eps = min(max(pseudo_loss(D, h, y_idx), 0.0), 1.0)
            if eps >= 0.5 and t > 0:
                return
            e = max(eps, EPS_FLOOR)
            beta = e / (1.0 - e)
            alpha = max(float(-np.log(beta)), 0.0)
            # D <- D beta^(1/2 (1 + h(x_i, y_i) - h(x_i, y)))
            expo = h[rows, y_idx][:, None] + 1.0 - h
            expo *= 0.5 * np.log(beta)
            log_d = log_d + expo
            D_next = self._distribution(log_d, sample_weight, active)
            yield dict(hyp, D=D, h=h, eps=eps, beta=beta, alpha=alpha, D_next=D_next)
            if eps <= 0.0 or eps >= 0.5:
                return
            D = D_next

    @staticmethod
    def _distribution(log_d, sample_weight, active):
        D = log_d - log_d[active].max()
        np.exp(D, out=D)
        D *= sample_weight[:, None]
        D /= D.sum()
        return D

    @staticmethod
    def _best_hypothesis(search, X, v, has_nan, mass):
        """The per-class stumps on one shared feature maximising ``sum_k S_k``."""
        res = search.halfline(v)  # one (n, K) query per round
        d, K = res.gain.shape
        absv = np.abs(v).sum(axis=0)
        tol_k = search.rtol * absv
        const = np.maximum(res.total, 0.0)  # region "everything" or empty, per class
        const_one = res.total > 0
        # a real stump wins ties with the constant one (kept only when strictly better)
        real = np.isfinite(res.gain) & ~(const[None, :] > res.gain + tol_k[None, :])
        G = np.where(real, res.gain, const[None, :])
        score = G.sum(axis=1)
        tol = search.rtol * float(absv.sum())
        j = best_index(score, tol)
        const_score = float(const.sum())
        if j < 0 or const_score > score[j] + tol or not real[j].any():
            vals = np.repeat(const_one.astype(np.intp)[:, None], 2, axis=1)
            return ({"feature": -1, "thresholds": np.full(K, np.nan),
                     "missing_right": np.zeros(K, dtype=bool), "values": vals},
                    const_score)
        located = [res.locate(j, k) if real[j, k] else (np.nan, False) for k in range(K)]
        thr = np.array([t for t, _ in located])
        right = np.array([r for _, r in located], dtype=bool)
        if has_nan[j]:
            nan_r = res.nan_in_region[j] == right
        else:
            # no NaN at fit: NaN goes to the side with more mass this round
            nan_r = search.heavier_side(np.full(K, j), np.where(real[j], thr, 0.0), mass)
        nan_r = nan_r & real[j]
        vals = np.empty((K, 2), dtype=np.intp)
        vals[:, 0] = np.where(real[j], ~right, const_one)
        vals[:, 1] = np.where(real[j], right, const_one)
        return ({"feature": int(j), "thresholds": thr, "missing_right": nan_r,
                 "values": vals}, float(score[j]))

    @property
    def _flat(self):
        """The stumps as kernel arrays, built on first use (not pickled)."""
        if getattr(self, "_flat_cache", None) is None:
            self._flat_cache = self._flatten()
        return self._flat_cache

    def __getstate__(self):
        state = super().__getstate__()
        state.pop("_flat_cache", None)
        return state

    def _flatten(self):
        """One kernel stump per (round, class): value ``alpha_t`` on class k's column."""
        T, K = self.n_estimators_, self.n_classes_
        feats = np.repeat(self.stump_features_, K)
        const = np.isnan(self.stump_thresholds_.ravel())
        feats = np.where(const, -1, feats).astype(np.intp)
        thr = np.where(const, 0.0, self.stump_thresholds_.ravel())
        eye = np.tile(np.eye(K), (T, 1))  # row t*K + k is e_k
        a = np.repeat(self.estimator_weights_, K)[:, None]
        left = a * eye * self.stump_values_[:, :, 0].reshape(-1)[:, None]
        right = a * eye * self.stump_values_[:, :, 1].reshape(-1)[:, None]
        return (feats, thr, self.stump_missing_right_.ravel().copy(), left, right)

    # -------------------------------------------------------------- prediction
    def _scores(self, X):
        feats, thr, nan_r, left, right = self._flat
        n_threads = effective_n_threads(self.n_jobs) if X.shape[0] >= 4096 else 1
        return stumps_decision(X, feats, thr, nan_r, left, right, n_threads=n_threads)

    def _to_proba(self, S):
        total = S.sum(axis=1, keepdims=True)
        K = S.shape[1]
        with np.errstate(invalid="ignore", divide="ignore"):
            P = np.where(total > 0, S / np.where(total > 0, total, 1.0), 1.0 / K)
        if K == 2:
            P[:, 0] = 1.0 - P[:, 1]
        P = _fix_argmax(P, np.argmax(S, axis=1))
        if K == 2:
            P[:, 0] = 1.0 - P[:, 1]
        return P

    def _decision_from(self, S):
        if self.n_classes_ == 2:
            P = self._to_proba(S)
            return P[:, 1] - P[:, 0]
        return S

    def decision_function(self, X):
        """Per-class scores ``sum_t ln(1/beta_t) h_t(x, y)``.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Input samples.

        Returns
        -------
        score : ndarray of shape (n_samples, n_classes) or (n_samples,)
            The scores, columns in the order of ``classes_``; for two classes
            ``p(classes_[1]) - p(classes_[0])`` (see Notes).
        """
        X = validate_predict_input(self, X)
        return self._decision_from(self._scores(X))

    def predict(self, X):
        """``argmax_y`` of the per-class scores (ties: the first class).

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Input samples.

        Returns
        -------
        y : ndarray of shape (n_samples,)
            The predicted classes.
        """
        X = validate_predict_input(self, X)
        return self.classes_[np.argmax(self._scores(X), axis=1)]

    def predict_proba(self, X):
        """The per-class scores normalised to sum to 1.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Input samples.

        Returns
        -------
        proba : ndarray of shape (n_samples, n_classes)
            Normalised scores (uniform where every score is 0); the argmax agrees with
            :meth:`predict`.
        """
        X = validate_predict_input(self, X)
        return self._to_proba(self._scores(X))

    def predict_log_proba(self, X):
        """Logarithm of :meth:`predict_proba` (``-inf`` where a score is 0).

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Input samples.

        Returns
        -------
        log_proba : ndarray of shape (n_samples, n_classes)
            Log of the normalised scores.
        """
        with np.errstate(divide="ignore"):
            return np.log(self.predict_proba(X))

    def _staged_scores(self, X):
        X = validate_predict_input(self, X)
        feats, thr, nan_r, left, right = self._flat
        sides = stumps_sides(X, feats, thr, nan_r)
        K = self.n_classes_
        S = np.zeros((X.shape[0], K))
        for t in range(self.n_estimators_):
            block = slice(t * K, (t + 1) * K)
            S += np.where(sides[:, block], right[block].sum(axis=1),
                          left[block].sum(axis=1))
            yield S

    def staged_decision_function(self, X):
        """Decision function of the first ``t`` rounds, in one pass over the stumps.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Input samples.

        Yields
        ------
        score : ndarray of shape (n_samples, n_classes) or (n_samples,)
            As :meth:`decision_function`, after rounds ``1 .. n_estimators_``.
        """
        for S in self._staged_scores(X):
            yield self._decision_from(S.copy())

    def staged_predict(self, X):
        """Predicted classes after each round.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Input samples.

        Yields
        ------
        y : ndarray of shape (n_samples,)
            Predictions of the first ``t`` rounds.
        """
        for S in self._staged_scores(X):
            yield self.classes_[np.argmax(S, axis=1)]

    def staged_predict_proba(self, X):
        """Class probabilities after each round.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Input samples.

        Yields
        ------
        proba : ndarray of shape (n_samples, n_classes)
            Normalised scores of the first ``t`` rounds.
        """
        for S in self._staged_scores(X):
            yield self._to_proba(S)

    def __sklearn_is_fitted__(self):
        return hasattr(self, "stump_features_") and hasattr(self, "estimator_weights_")
