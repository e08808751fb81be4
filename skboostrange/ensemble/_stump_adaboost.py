"""Discrete AdaBoost (and SAMME for more than two classes) with decision stumps."""

import time
from numbers import Integral, Real

import numpy as np
from scipy.special import expit, logsumexp, softmax
from sklearn.base import BaseEstimator, ClassifierMixin, _fit_context
from sklearn.model_selection import train_test_split
from sklearn.utils import check_random_state, compute_sample_weight
from sklearn.utils._param_validation import Interval, StrOptions
from sklearn.utils.multiclass import check_classification_targets
from sklearn.utils.validation import _check_sample_weight, validate_data

from skboostrange._stumps import StumpSearch, stumps_decision, stumps_sides
from skboostrange.ensemble._base import (
    StumpEnsembleMixin,
    best_region_stump,
    check_two_classes,
    effective_n_threads,
    validate_predict_input,
)

__all__ = ["StumpAdaBoost"]

#: The error used in place of 0 for a perfect stump (its weight stays finite).
EPS_FLOOR = 1e-10


class StumpAdaBoost(StumpEnsembleMixin, ClassifierMixin, BaseEstimator):
    """Discrete AdaBoost with decision stumps, SAMME for more than two classes.

    Each round fits the decision stump (one feature, one threshold) that minimises the
    weighted training error ``eps``, gives it the weight
    ``alpha = learning_rate * 0.5 * ln((1 - eps) / eps)`` and re-weights the samples by
    ``exp(-alpha y h(x))``. With ``K > 2`` classes every leaf predicts one class and
    ``alpha = learning_rate * 0.5 * (ln((1 - eps) / eps) + ln(K - 1))`` (SAMME, scaled by
    1/2 so that ``K = 2`` gives the binary algorithm exactly).

    The stumps are found by an exact search over features sorted once per fit
    (``splitter="exact"``) or over features binned once (``splitter="hist"``), in a
    compiled kernel threaded over features. The fitted model is a few flat arrays.

    Read more in the :ref:`User Guide <estimators>`.

    Parameters
    ----------
    n_estimators : int, default=100
        The maximum number of boosting rounds. Boosting stops earlier on a perfect stump
        (``eps == 0``, kept with weight as if ``eps = 1e-10``), on a stump no better than
        chance (``eps >= 1 - 1/K``) or by early stopping.
    learning_rate : float, default=1.0
        Shrinks every stump's weight.
    splitter : {"exact", "hist"}, default="exact"
        ``"exact"``: thresholds between every pair of consecutive distinct values.
        ``"hist"``: thresholds at the edges of at most ``max_bins`` quantile bins per
        feature (faster on large data; identical to exact where a feature has at most
        ``max_bins`` distinct values).
    max_bins : int, default=255
        Number of bins per feature for ``splitter="hist"``, from 2 to 255.
    class_weight : dict, "balanced" or None, default=None
        Weights multiplying ``sample_weight`` per class, as in scikit-learn.
    warm_start : bool, default=False
        Reuse the fitted stumps and add rounds up to ``n_estimators``; the boosting
        weights are recomputed from the fitted stumps. A fit that stopped by itself
        (perfect or chance-level stump) is not extended.
    early_stopping : bool, default=False
        Hold out ``validation_fraction`` of the training data (stratified) and stop when
        the validation score (negative log-loss of :meth:`predict_proba`) has not
        improved by more than ``tol`` in ``n_iter_no_change`` rounds, as
        :class:`~sklearn.ensemble.HistGradientBoostingClassifier` does. All fitted
        rounds are kept.
    validation_fraction : int or float, default=0.1
        Size of the validation split (a fraction, or a number of samples).
    n_iter_no_change : int, default=10
        Rounds without improvement before early stopping.
    tol : float, default=1e-7
        The improvement early stopping asks for.
    n_jobs : int, default=None
        Threads of the stump kernel. ``None`` or ``-1``: all available cores. The fitted
        model does not depend on it.
    random_state : int, RandomState instance or None, default=None
        Used only for the validation split of early stopping.
    verbose : int, default=0
        ``1``: a progress line every tenth of the rounds; ``2``: every round. Each line
        gives the round, the stump's error, the training error of the ensemble and the
        elapsed time.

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
        Number of rounds actually fitted; every per-stump array has this length.
    stump_features_ : ndarray of shape (`n_estimators_`,), dtype intp
        The feature of each stump; ``-1`` for a constant stump.
    stump_thresholds_ : ndarray of shape (`n_estimators_`,)
        A sample goes right when ``x[feature] > threshold``.
    stump_missing_right_ : ndarray of shape (`n_estimators_`,), dtype bool
        Whether NaN goes right. Learned where the training data had missing values of
        that feature (the side that lowers the error); otherwise the side that carried
        more training weight.
    stump_values_ : ndarray of shape (`n_estimators_`, 2), dtype intp
        Index into ``classes_`` of the class predicted by the left and by the right leaf.
    estimator_weights_ : ndarray of shape (`n_estimators_`,)
        The stumps' weights ``alpha_t``.
    estimator_errors_ : ndarray of shape (`n_estimators_`,)
        The stumps' weighted training errors ``eps_t`` (before the ``1e-10`` floor).
    feature_importances_ : ndarray of shape (`n_features_in_`,)
        The contribution ratio of Stein et al.: the share of the total ``|alpha|`` held
        by the stumps on each feature (sums to 1 unless every stump is constant).
    train_score_ : ndarray of shape (`n_estimators_` + 1,)
        With early stopping: negative log-loss on the training part, before the first
        round and after each round.
    validation_score_ : ndarray of shape (`n_estimators_` + 1,)
        With early stopping: the same on the validation part.

    See Also
    --------
    ViolaJonesBoost : The asymmetric Viola-Jones variant for binary detection.
    AdaBoostM2 : Multi-class boosting with the pseudo-loss.
    SequentialDecisionList : Binary boosted classifiers chained in a decision list.
    sklearn.ensemble.AdaBoostClassifier : The general (and slower) implementation.

    Notes
    -----
    ``decision_function`` is ``sum_t alpha_t h_t(x)`` with ``h_t`` in {-1, +1} for two
    classes (positive means ``classes_[1]``) and the per-class sums
    ``sum_t alpha_t [h_t(x) = k]`` for more. AdaBoost estimates half the log-odds
    (Friedman, Hastie & Tibshirani, 2000), so the binary ``predict_proba`` is
    ``1 / (1 + exp(-2 f))``; with more classes it is the softmax of the per-class scores
    divided by ``K - 1``. Both agree with :meth:`predict` under ``argmax``.

    Ties between stumps are broken deterministically, independently of the order of
    the samples and of the thread count: by error (relative tolerance ``1e-10``), then
    the lowest feature index, then the lowest threshold. The constant stump (no feature)
    is chosen only when it is strictly better than every real stump, or when no feature
    has a threshold.

    References
    ----------
    .. [1] Y. Freund and R. E. Schapire, "A decision-theoretic generalization of
       on-line learning and an application to boosting", J. Computer and System
       Sciences 55, 1997.
    .. [2] J. Zhu, H. Zou, S. Rosset and T. Hastie, "Multi-class AdaBoost",
       Statistics and its Interface 2, 2009.
    .. [3] J. Friedman, T. Hastie and R. Tibshirani, "Additive logistic regression: a
       statistical view of boosting", Annals of Statistics 28, 2000.

    Examples
    --------
    >>> from sklearn.datasets import make_classification
    >>> from skboostrange import StumpAdaBoost
    >>> X, y = make_classification(n_samples=200, random_state=0)
    >>> clf = StumpAdaBoost(n_estimators=20).fit(X, y)
    >>> clf.n_estimators_
    20
    >>> clf.predict(X[:3]).shape
    (3,)
    >>> round(float(clf.feature_importances_.sum()), 6)
    1.0
    """

    _parameter_constraints = {
        "n_estimators": [Interval(Integral, 1, None, closed="left")],
        "learning_rate": [Interval(Real, 0, None, closed="neither")],
        "splitter": [StrOptions({"exact", "hist"})],
        "max_bins": [Interval(Integral, 2, 255, closed="both")],
        "class_weight": [dict, StrOptions({"balanced"}), None],
        "warm_start": ["boolean"],
        "early_stopping": ["boolean"],
        "validation_fraction": [
            Interval(Real, 0, 1, closed="neither"),
            Interval(Integral, 1, None, closed="left"),
        ],
        "n_iter_no_change": [Interval(Integral, 1, None, closed="left")],
        "tol": [Interval(Real, 0, None, closed="left")],
        "n_jobs": [Integral, None],
        "random_state": ["random_state"],
        "verbose": ["verbose"],
    }

    def __init__(
        self,
        n_estimators=100,
        *,
        learning_rate=1.0,
        splitter="exact",
        max_bins=255,
        class_weight=None,
        warm_start=False,
        early_stopping=False,
        validation_fraction=0.1,
        n_iter_no_change=10,
        tol=1e-7,
        n_jobs=None,
        random_state=None,
        verbose=0,
    ):
        self.n_estimators = n_estimators
        self.learning_rate = learning_rate
        self.splitter = splitter
        self.max_bins = max_bins
        self.class_weight = class_weight
        self.warm_start = warm_start
        self.early_stopping = early_stopping
        self.validation_fraction = validation_fraction
        self.n_iter_no_change = n_iter_no_change
        self.tol = tol
        self.n_jobs = n_jobs
        self.random_state = random_state
        self.verbose = verbose

    # ------------------------------------------------------------------ fitting
    @_fit_context(prefer_skip_nested_validation=True)
    def fit(self, X, y, sample_weight=None):
        """Fit the boosted stumps.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Training data; NaN marks a missing value, inf is rejected.
        y : array-like of shape (n_samples,)
            Class labels.
        sample_weight : array-like of shape (n_samples,), default=None
            Nonnegative weights; a zero weight is the same as removing the row.

        Returns
        -------
        self : StumpAdaBoost
            The fitted estimator.
        """
        return self._fit(X, y, sample_weight)

    def _fit_with_search(self, X, y, sample_weight, search):
        """Fit reusing ``search``, a StumpSearch already prepared on these rows.

        Several classifiers fitted on the same rows (the one-vs-rest classifiers of a
        decision list) then sort the features once between them. The search is used
        only when it fits this fit exactly (exact splitter, same weighted rows, no
        validation split, no warm start); otherwise the fit prepares its own.
        """
        self._validate_params()
        return self._fit(X, y, sample_weight, search)

    def _fit(self, X, y, sample_weight, search=None):
        warm = self.warm_start and hasattr(self, "stump_features_")
        X, y = validate_data(
            self, X, y, reset=not warm, dtype=np.float64, ensure_all_finite="allow-nan",
            order="C",
        )
        check_classification_targets(y)
        classes, y_enc = np.unique(y, return_inverse=True)
        check_two_classes(classes, type(self).__name__)
        if warm:
            if not np.array_equal(classes, self.classes_):
                raise ValueError(
                    f"warm_start=True needs the classes of the first fit {self.classes_!r};"
                    f" got {classes!r}."
                )
            if self.n_estimators < self.n_estimators_:
                raise ValueError(
                    f"n_estimators={self.n_estimators} must be at least the "
                    f"n_estimators_={self.n_estimators_} already fitted when "
                    "warm_start=True."
                )
        sample_weight = _check_sample_weight(
            sample_weight, X, dtype=np.float64, ensure_non_negative=True
        )
        if self.class_weight is not None:
            sample_weight = sample_weight * compute_sample_weight(self.class_weight, y)
        if not sample_weight.sum() > 0:
            raise ValueError("sample_weight sums to zero: there is nothing to learn from.")

        self.classes_ = classes
        self.n_classes_ = classes.shape[0]
        if not warm:
            self._init_state()
            self._split_seed = check_random_state(self.random_state).randint(2**31 - 1)
        elif self._finished or self.n_estimators == self.n_estimators_:
            return self

        train, val = self._train_validation_split(y_enc, sample_weight)
        if search is not None and (
            warm or val is not None or self.splitter != "exact"
            or search.n_samples != X.shape[0]
            or not np.array_equal(search.active, np.flatnonzero(sample_weight > 0))
        ):
            search = None
        self._boost(X, y_enc, sample_weight, train, val, search)
        return self

    def _init_state(self):
        self.stump_features_ = np.empty(0, dtype=np.intp)
        self.stump_thresholds_ = np.empty(0)
        self.stump_missing_right_ = np.empty(0, dtype=bool)
        self.stump_values_ = np.empty((0, 2), dtype=np.intp)
        self.estimator_weights_ = np.empty(0)
        self.estimator_errors_ = np.empty(0)
        self.n_estimators_ = 0
        self._finished = False

    def _train_validation_split(self, y_enc, sample_weight):
        n = y_enc.shape[0]
        if not self.early_stopping:
            return np.arange(n), None
        try:
            train, val = train_test_split(
                np.arange(n), test_size=self.validation_fraction, stratify=y_enc,
                random_state=self._split_seed,
            )
        except ValueError as exc:
            raise ValueError(
                f"early_stopping=True could not make a stratified validation split with "
                f"validation_fraction={self.validation_fraction!r}: {exc}"
            ) from exc
        return np.sort(train), np.sort(val)

    def _boost(self, X, y_enc, sample_weight, train, val, search=None):
        K = self.n_classes_
        Xtr, ytr, swtr = X[train], y_enc[train], sample_weight[train]
        if search is None:
            search = StumpSearch(Xtr, swtr, splitter=self.splitter,
                                 max_bins=self.max_bins,
                                 n_threads=effective_n_threads(self.n_jobs))
        # boosting weights, in log space relative to sample_weight
        log_w = self._log_boost_weights(Xtr, ytr)
        onehot = np.eye(K)[ytr]
        yy = 2.0 * ytr - 1.0
        F_tr = self._raw_scores(Xtr)
        scoring = val is not None
        if scoring:
            Xval, yval, swval = X[val], y_enc[val], sample_weight[val]
            F_val = self._raw_scores(Xval)
            train_scores = list(getattr(self, "train_score_", [])) or [
                self._neg_log_loss(F_tr, ytr, swtr)]
            val_scores = list(getattr(self, "validation_score_", [])) or [
                self._neg_log_loss(F_val, yval, swval)]

        new = {"feature": [], "threshold": [], "missing_right": [], "values": [],
               "alpha": [], "eps": []}
        start = time.perf_counter()
        every = 1 if self.verbose > 1 else max(1, self.n_estimators // 10)
        for t in range(self.n_estimators_, self.n_estimators):
            w = swtr * np.exp(log_w - log_w.max())
            w /= w.sum()
            if K == 2:
                # h = +1 (classes_[1]) on the region, -1 (classes_[0]) elsewhere
                stump = best_region_stump(search, w * yy, w)
            else:
                stump = self._best_samme_stump(search, w[:, None] * onehot)
            feature, thr, nan_r, lc, rc = stump
            # the search reads the sides from its sorted copy (rows without weight,
            # which it does not hold, come out "left": they weigh nothing)
            pred = (np.full(ytr.shape[0], lc, dtype=np.intp) if feature < 0 else
                    np.where(search.goes_right(feature, thr, nan_r), rc, lc))
            wrong = pred != ytr
            eps = float(w[wrong].sum())
            perfect = eps <= 0.0
            chance = eps >= 1.0 - 1.0 / K
            if chance:
                if t > 0:
                    self._finished = True
                    break
                # no stump beats chance in the first round: keep the constant stump
                lc = int(np.argmax(np.bincount(ytr, weights=w, minlength=K)))
                feature, thr, nan_r, rc = -1, np.nan, False, lc
                pred = np.full_like(ytr, lc)
                wrong = pred != ytr
                eps = float(w[wrong].sum())
            e = max(eps, EPS_FLOOR)
            alpha = self.learning_rate * 0.5 * (np.log((1.0 - e) / e) + np.log(K - 1.0))
            for key, value in zip(new, (feature, thr, nan_r, (lc, rc), alpha, eps)):
                new[key].append(value)
            log_w = log_w + 2.0 * alpha * wrong
            F_tr = self._add_stump_scores(F_tr, pred, alpha)
            if scoring:
                pred_val = self._stump_predict(Xval, feature, thr, nan_r, lc, rc)
                F_val = self._add_stump_scores(F_val, pred_val, alpha)
                train_scores.append(self._neg_log_loss(F_tr, ytr, swtr))
                val_scores.append(self._neg_log_loss(F_val, yval, swval))
            if self.verbose and ((t + 1) % every == 0 or perfect):
                train_err = np.average(self._scores_to_index(F_tr) != ytr, weights=swtr)
                print(
                    f"[{type(self).__name__}] round {t + 1}/{self.n_estimators}: "
                    f"stump error {eps:.4f}, alpha {alpha:.4f}, "
                    f"training error {train_err:.4f}, {time.perf_counter() - start:.2f} s"
                )
            if perfect or chance:
                self._finished = True
                break
            if scoring and _should_stop(val_scores, self.n_iter_no_change, self.tol):
                if self.verbose:
                    print(f"[{type(self).__name__}] early stopping after round {t + 1}")
                break

        self._append(new)
        if scoring:
            self.train_score_ = np.asarray(train_scores)
            self.validation_score_ = np.asarray(val_scores)

    def _best_samme_stump(self, search, v):
        """SAMME's stump: each leaf predicts its heaviest class."""
        stump = search.samme(v)
        class_w = v.sum(axis=0)
        c = int(np.argmax(class_w))
        if stump is None or class_w[c] > stump.correct + search.rtol:
            return -1, np.nan, False, c, c
        return stump.feature, stump.threshold, stump.nan_right, stump.left_class, \
            stump.right_class

    @staticmethod
    def _stump_predict(X, feature, thr, nan_r, lc, rc):
        if feature < 0:
            return np.full(X.shape[0], lc, dtype=np.intp)
        x = X[:, feature]
        go_right = np.where(np.isnan(x), nan_r, x > thr)
        return np.where(go_right, rc, lc)

    def _append(self, new):
        self.stump_features_ = np.concatenate(
            [self.stump_features_, np.asarray(new["feature"], dtype=np.intp)])
        self.stump_thresholds_ = np.concatenate(
            [self.stump_thresholds_, np.asarray(new["threshold"], dtype=np.float64)])
        self.stump_missing_right_ = np.concatenate(
            [self.stump_missing_right_, np.asarray(new["missing_right"], dtype=bool)])
        self.stump_values_ = np.concatenate(
            [self.stump_values_, np.asarray(new["values"], dtype=np.intp).reshape(-1, 2)])
        self.estimator_weights_ = np.concatenate(
            [self.estimator_weights_, np.asarray(new["alpha"], dtype=np.float64)])
        self.estimator_errors_ = np.concatenate(
            [self.estimator_errors_, np.asarray(new["eps"], dtype=np.float64)])
        self.n_estimators_ = self.stump_features_.shape[0]
        self._leaf_scores = self._make_leaf_scores()

    def _make_leaf_scores(self):
        """Per-stump contributions of the left and right leaf, weighted by alpha."""
        alpha = self.estimator_weights_[:, None]
        if self.n_classes_ == 2:
            signs = 2.0 * self.stump_values_ - 1.0
            return alpha * signs[:, :1], alpha * signs[:, 1:]
        eye = np.eye(self.n_classes_)
        return alpha * eye[self.stump_values_[:, 0]], alpha * eye[self.stump_values_[:, 1]]

    def _log_boost_weights(self, X, y_enc):
        """``log(w / sample_weight)`` after the fitted rounds: ``2 sum alpha [h != y]``."""
        if self.n_estimators_ == 0:
            return np.zeros(X.shape[0])
        sides = stumps_sides(X, self.stump_features_, self.stump_thresholds_,
                             self.stump_missing_right_)
        pred = np.where(sides, self.stump_values_[:, 1], self.stump_values_[:, 0])
        return 2.0 * (pred != y_enc[:, None]) @ self.estimator_weights_

    # ---------------------------------------------------------------- scores
    def _raw_scores(self, X):
        """(n, 1) binary margin or (n, K) per-class scores of the fitted stumps."""
        k = 1 if self.n_classes_ == 2 else self.n_classes_
        if self.n_estimators_ == 0:
            return np.zeros((X.shape[0], k))
        left, right = self._leaf_scores
        return stumps_decision(
            X, self.stump_features_, self.stump_thresholds_, self.stump_missing_right_,
            left, right, n_threads=effective_n_threads(self.n_jobs) if X.shape[0] >= 4096
            else 1,
        )

    def _add_stump_scores(self, F, pred, alpha):
        if self.n_classes_ == 2:
            F[:, 0] += alpha * (2.0 * pred - 1.0)
        else:
            F[np.arange(F.shape[0]), pred] += alpha
        return F

    def _scores_to_index(self, F):
        if self.n_classes_ == 2:
            return (F[:, 0] > 0).astype(np.intp)
        return np.argmax(F, axis=1)

    def _scores_to_proba(self, F):
        if self.n_classes_ == 2:
            p1 = expit(2.0 * F[:, 0])
            return np.column_stack([1.0 - p1, p1])
        return softmax(F / (self.n_classes_ - 1.0), axis=1)

    def _neg_log_loss(self, F, y_enc, sample_weight):
        if self.n_classes_ == 2:
            loss = np.logaddexp(0.0, -2.0 * (2.0 * y_enc - 1.0) * F[:, 0])
        else:
            Z = F / (self.n_classes_ - 1.0)
            loss = logsumexp(Z, axis=1) - Z[np.arange(Z.shape[0]), y_enc]
        return -float(np.average(loss, weights=sample_weight))

    # -------------------------------------------------------------- prediction
    def decision_function(self, X):
        """Weighted vote of the stumps.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Input samples.

        Returns
        -------
        score : ndarray of shape (n_samples,) or (n_samples, n_classes)
            Binary: ``sum_t alpha_t h_t(x)``, positive for ``classes_[1]``. Otherwise the
            per-class sums of the weights of the stumps voting for each class.
        """
        X = validate_predict_input(self, X)
        F = self._raw_scores(X)
        return F[:, 0] if self.n_classes_ == 2 else F

    def predict(self, X):
        """Predict class labels.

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
        return self.classes_[self._scores_to_index(self._raw_scores(X))]

    def predict_proba(self, X):
        """Class probabilities from the boosted margin.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Input samples.

        Returns
        -------
        proba : ndarray of shape (n_samples, n_classes)
            Binary: ``p(classes_[1]) = 1 / (1 + exp(-2 f))``; otherwise the softmax of the
            per-class scores divided by ``n_classes - 1``.
        """
        X = validate_predict_input(self, X)
        return self._scores_to_proba(self._raw_scores(X))

    def predict_log_proba(self, X):
        """Logarithm of :meth:`predict_proba`.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Input samples.

        Returns
        -------
        log_proba : ndarray of shape (n_samples, n_classes)
            Log class probabilities.
        """
        X = validate_predict_input(self, X)
        F = self._raw_scores(X)
        if self.n_classes_ == 2:
            f = 2.0 * F[:, 0]
            return np.column_stack([-np.logaddexp(0.0, f), -np.logaddexp(0.0, -f)])
        Z = F / (self.n_classes_ - 1.0)
        return Z - logsumexp(Z, axis=1, keepdims=True)

    def _staged_raw_scores(self, X):
        X = validate_predict_input(self, X)
        sides = stumps_sides(X, self.stump_features_, self.stump_thresholds_,
                             self.stump_missing_right_)
        left, right = self._leaf_scores
        F = np.zeros((X.shape[0], left.shape[1]))
        for t in range(self.n_estimators_):
            F += np.where(sides[:, t, None], right[t], left[t])
            yield F

    def staged_decision_function(self, X):
        """Decision function after each round, in one cumulative pass over the stumps.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Input samples.

        Yields
        ------
        score : ndarray of shape (n_samples,) or (n_samples, n_classes)
            The decision function of the first ``t`` stumps, ``t = 1 .. n_estimators_``.
        """
        for F in self._staged_raw_scores(X):
            yield F[:, 0].copy() if self.n_classes_ == 2 else F.copy()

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
        for F in self._staged_raw_scores(X):
            yield self.classes_[self._scores_to_index(F)]

    def staged_predict_proba(self, X):
        """Class probabilities after each round.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Input samples.

        Yields
        ------
        proba : ndarray of shape (n_samples, n_classes)
            Probabilities of the first ``t`` stumps.
        """
        for F in self._staged_raw_scores(X):
            yield self._scores_to_proba(F)

    def __sklearn_is_fitted__(self):
        return hasattr(self, "stump_features_") and hasattr(self, "_leaf_scores")


def _should_stop(scores, n_iter_no_change, tol):
    """HistGradientBoosting's rule: no score of the last rounds beats the reference."""
    reference_position = n_iter_no_change + 1
    if len(scores) < reference_position:
        return False
    reference = scores[-reference_position] + tol
    return not any(s > reference for s in scores[-n_iter_no_change:])
