"""AdaBoost with decision stumps: discrete (SAMME for more than two classes), Real and
Gentle AdaBoost."""

from __future__ import annotations

from numbers import Real
from types import SimpleNamespace
from typing import Literal

import numpy as np
from scipy.special import expit, logsumexp, softmax
from sklearn.utils._param_validation import Interval, StrOptions

from skboostrange._stumps import stumps_sides
from skboostrange.ensemble._base import (
    BOOSTING_CONSTRAINTS,
    EPS_FLOOR,
    STUMP_FIELDS,
    BaseStumpBoosting,
    best_region_stump,
    normalised_weights,
)
from skboostrange.ensemble._confidence import confidence_stump, hist_codes, leaf_outputs

__all__ = ["StumpAdaBoost"]

#: The largest learning rate: stump weights and margins stay far from overflow (a
#: margin is at most ``n_estimators * learning_rate * 12`` or so), so the decision
#: function and the probabilities stay finite.
MAX_LEARNING_RATE = 1e6

#: Real AdaBoost's smoothing ``e`` of the side weights (which sum to 1), Schapire and
#: Singer's ``e ~ 1/n`` for n = 10,000, but a constant: ``k`` copies of a row and one
#: row of weight ``k`` then give the same model. A pure side outputs at most
#: ``0.5 ln((1 + e) / e) = 4.6``.
REAL_SMOOTHING = 1e-4

#: A confidence-rated stump whose outputs are all below this is a balanced split: it
#: would leave the weights unchanged, and every later round would repeat it.
_NO_PROGRESS = 1e-12


class StumpAdaBoost(BaseStumpBoosting):
    """AdaBoost with decision stumps: discrete (SAMME for K > 2), Real or Gentle.

    ``algorithm="discrete"`` (the default): each round fits the decision stump (one
    feature, one threshold) that minimises the weighted training error ``eps``, gives
    it the weight
    ``alpha = learning_rate * 0.5 * ln((1 - eps) / eps)`` and re-weights the samples by
    ``exp(-alpha y h(x))``. With ``K > 2`` classes every leaf predicts one class and
    ``alpha = learning_rate * 0.5 * (ln((1 - eps) / eps) + ln(K - 1))`` (SAMME, scaled by
    1/2 so that ``K = 2`` gives the binary algorithm exactly).

    ``algorithm="real"`` and ``"gentle"`` (two classes, ``y = +1`` for ``classes_[1]``)
    boost confidence-rated stumps that output a real number ``c`` on each side
    (Friedman, Hastie & Tibshirani 2000, Algorithms 2 and 4, the ``REAL`` and ``GENTLE``
    boosting of OpenCV's ``ml::Boost``). With ``W+`` and ``W-`` the weights of the
    positive and negative samples on a side:

    - Real AdaBoost: ``c = 0.5 ln((W+ + e) / (W- + e))``, half the log-odds of the
      side's weighted class probabilities, on the split minimising
      ``Z = 2 sum_sides sqrt(W+ W-)``. The smoothing ``e = 1e-4`` is Schapire and
      Singer's ``e ~ 1/n`` for ``n = 10,000`` but does not depend on ``n``, so that
      ``k`` copies of a sample weigh as one sample of weight ``k``; a pure side
      outputs at most ``0.5 ln((1 + e) / e) = 4.6``.
    - Gentle AdaBoost: ``c = (W+ - W-) / (W+ + W-)``, the weighted mean of ``y``, on
      the split minimising the weighted squared error ``sum_sides 4 W+ W- / (W+ + W-)``
      (weighted least squares).

    Both then re-weight the samples by ``exp(-y learning_rate c(x))``. For more than
    two classes use the discrete algorithm, :class:`AdaBoostM2`, or a
    :class:`SequentialDecisionList` of Real or Gentle binary classifiers.

    The stumps are found by an exact search over features sorted once per fit
    (``splitter="exact"``) or over features binned once (``splitter="hist"``), in a
    compiled kernel threaded over features. The fitted model is a few flat arrays.

    Read more in the :ref:`User Guide <estimators>`.

    Parameters
    ----------
    n_estimators : int, default=100
        The maximum number of boosting rounds. Boosting stops earlier on a perfect stump
        (``eps == 0``, kept with weight as if ``eps = 1e-10``), on a stump no better than
        chance (``eps >= 1 - 1/K``) or by early stopping. Real and Gentle stop on a
        pure split (``eps == 0``, kept) or on a balanced one (every output below
        ``1e-12``: the weights would not change; discarded unless it is the first).
    algorithm : {"discrete", "real", "gentle"}, default="discrete"
        The boosting algorithm: discrete AdaBoost / SAMME with stumps that vote for a
        class, or Real or Gentle AdaBoost with confidence-rated stumps (two classes).
    learning_rate : float in (0, 1e6], default=1.0
        Shrinks every stump's weight (discrete) or its outputs (real, gentle). The
        upper bound keeps the margins finite; useful values are at most a few.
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
        OpenMP threads of the compiled stump kernels (the stump search of each round,
        threaded over features, and predictions on 4096 rows or more), not processes.
        ``None`` means 1 unless a ``joblib.parallel_config`` context sets ``n_jobs``
        (scikit-learn's convention); ``-1`` means every available core, ``-2`` all but
        one; ``0`` is rejected. The fitted model does not depend on it.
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
        Index into ``classes_`` of the class predicted by the left and by the right leaf
        (real, gentle: the class the leaf's output favours, 1 where it is positive).
    stump_outputs_ : ndarray of shape (`n_estimators_`, 2)
        Real and gentle only: each stump's output ``learning_rate * c`` on its left and
        right leaf, its contribution to :meth:`decision_function`.
    estimator_weights_ : ndarray of shape (`n_estimators_`,)
        The stumps' weights ``alpha_t``. Real and gentle: half the spread of the two
        outputs, ``|c_right - c_left| / 2`` (with the learning rate); a confidence-rated
        stump is a constant plus ``alpha_t`` times a +-1 stump, and ``alpha_t`` is the
        part that depends on the feature.
    estimator_errors_ : ndarray of shape (`n_estimators_`,)
        The stumps' weighted training errors ``eps_t`` (before the ``1e-10`` floor);
        real and gentle: the weighted error of the sign of the outputs.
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
    divided by ``K - 1``. Both agree with :meth:`predict` under ``argmax``. Real and
    Gentle AdaBoost fit the same half log-odds (Friedman et al., Sec. 4), so their
    ``decision_function`` ``sum_t c_t(x)`` gives probabilities in the same way.

    Real and Gentle stumps are searched by vectorised prefix sums over the search's
    sorted (or binned) features, several times slower per round than the compiled
    discrete kernel. Their NaN rows go to the side that gives the lower criterion
    (left on a tie); a feature without NaN at fit sends NaN to the heavier side.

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
    .. [4] R. E. Schapire and Y. Singer, "Improved boosting algorithms using
       confidence-rated predictions", Machine Learning 37, 1999.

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
    >>> gentle = StumpAdaBoost(n_estimators=20, algorithm="gentle").fit(X, y)
    >>> gentle.stump_outputs_.shape
    (20, 2)
    >>> bool(gentle.score(X, y) > 0.9)
    True
    """


    _parameter_constraints = {
        **BOOSTING_CONSTRAINTS,
        "algorithm": [StrOptions({"discrete", "real", "gentle"})],
        "learning_rate": [Interval(Real, 0, MAX_LEARNING_RATE, closed="right")],
    }

    def __init__(self, n_estimators: int = 100, *,
                 algorithm: Literal["discrete", "real", "gentle"] = "discrete",
                 learning_rate: float = 1.0,
                 splitter: Literal["exact", "hist"] = "exact", max_bins: int = 255,
                 class_weight: dict | Literal["balanced"] | None = None,
                 warm_start: bool = False, early_stopping: bool = False,
                 validation_fraction: float = 0.1, n_iter_no_change: int = 10,
                 tol: float = 1e-7, n_jobs: int | None = None,
                 random_state: int | np.random.RandomState | None = None,
                 verbose: int = 0) -> None:
        self.n_estimators = n_estimators
        self.algorithm = algorithm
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
    def _fit_with_search(self, X, y, sample_weight, search):
        """Fit reusing ``search``, a StumpSearch already prepared on these rows.

        Several classifiers fitted on the same rows (the one-vs-rest classifiers of a
        decision list) then sort the features once between them. The search is used
        only when it fits this fit exactly (exact splitter, same weighted rows, no
        validation split, no warm start); otherwise the fit prepares its own.
        """
        self._validate_params()
        return self._fit(X, y, sample_weight, search)

    def _binary_only_hint(self):
        if self.algorithm == "discrete":
            return None
        return (f"algorithm={self.algorithm!r} boosts two classes: use "
                "algorithm='discrete' (SAMME), AdaBoostM2 or a SequentialDecisionList of "
                "binary classifiers for more.")

    def _fields(self):
        fields = list(STUMP_FIELDS)
        if self._fit_algorithm() != "discrete":
            fields.append(("stump_outputs_", "outputs", np.float64, (2,)))
        return fields

    def _fit_algorithm(self):
        # the algorithm of the fitted stumps (a warm start keeps it)
        return getattr(self, "_algorithm", self.algorithm)

    def _init_state(self):
        self._algorithm = self.algorithm
        super()._init_state()

    def _begin_boosting(self, X, y_enc, sample_weight, search, start=0):
        if start and self._algorithm != self.algorithm:
            raise ValueError(
                f"warm_start=True cannot change algorithm from {self._algorithm!r} to "
                f"{self.algorithm!r}; fit a new estimator instead."
            )
        state = SimpleNamespace(
            search=search, y=y_enc, sw=sample_weight, active=sample_weight > 0,
            log_w=(self._log_boost_weights(X, y_enc) if start else np.zeros(X.shape[0])),
            yy=2.0 * y_enc - 1.0,
        )
        if self.algorithm == "discrete" and self.n_classes_ > 2:
            state.onehot = np.eye(self.n_classes_)[y_enc]
        if self.algorithm != "discrete":
            state.smoothing = REAL_SMOOTHING
            state.codes = hist_codes(search, y_enc) if self.splitter == "hist" else None
        return state

    def _boost_round(self, t, state):
        if self.algorithm == "discrete":
            return self._discrete_round(t, state)
        return self._confidence_round(t, state)

    def _discrete_round(self, t, s, w=None):
        # w: the round's normalised weights when the caller has formed them already
        K = self.n_classes_
        if w is None:
            w = normalised_weights(s.log_w, s.sw, s.active)
        if K == 2:
            # h = +1 (classes_[1]) on the region, -1 (classes_[0]) elsewhere
            stump = best_region_stump(s.search, w * s.yy, w)
        else:
            stump = self._best_samme_stump(s.search, w[:, None] * s.onehot)
        feature, thr, nan_r, lc, rc = stump
        # the search reads the sides from its sorted copy (rows without weight, which
        # it does not hold, come out "left": they weigh nothing)
        pred = (np.full(s.y.shape[0], lc, dtype=np.intp) if feature < 0 else
                np.where(s.search.goes_right(feature, thr, nan_r), rc, lc))
        wrong = pred != s.y
        eps = float(w[wrong].sum())
        perfect = eps <= 0.0
        chance = eps >= 1.0 - 1.0 / K
        if chance:
            if t > 0:
                return None
            # no stump beats chance in the first round: keep the constant stump
            lc = int(np.argmax(np.bincount(s.y, weights=w, minlength=K)))
            feature, thr, nan_r, rc = -1, np.nan, False, lc
            wrong = s.y != lc
            eps = float(w[wrong].sum())
        e = max(eps, EPS_FLOOR)
        alpha = self.learning_rate * 0.5 * (np.log((1.0 - e) / e) + np.log(K - 1.0))
        s.log_w = s.log_w + 2.0 * alpha * wrong
        return {"feature": feature, "threshold": thr, "missing_right": nan_r,
                "values": (lc, rc), "alpha": alpha, "eps": eps, "w": w,
                "last": perfect or chance}

    def _confidence_round(self, t, s):
        """One round of Real or Gentle AdaBoost: a confidence-rated stump."""
        w = normalised_weights(s.log_w, s.sw, s.active)
        feature, thr, nan_r, loss = confidence_stump(s.search, w, s.y, self.algorithm,
                                                     s.codes)
        go = (np.zeros(s.y.shape[0], dtype=bool) if feature < 0 else
              s.search.goes_right(feature, thr, nan_r))
        side = go.astype(np.intp)
        sums = np.bincount(2 * side + s.y, weights=w, minlength=4).reshape(2, 2)
        c = leaf_outputs(sums, self.algorithm, s.smoothing)
        if feature < 0:
            c[1] = c[0]
        if np.abs(c).max() <= _NO_PROGRESS and t > 0:
            return None  # balanced sides: the weights would not change
        values = (c > 0).astype(np.intp)
        eps = float(w[values[side] != s.y].sum())
        outputs = self.learning_rate * c
        # w <- w exp(-y f(x))
        s.log_w = s.log_w - s.yy * outputs[side]
        return {"feature": feature, "threshold": thr, "missing_right": nan_r,
                "values": values, "outputs": outputs,
                "alpha": 0.5 * abs(outputs[1] - outputs[0]), "eps": eps, "w": w,
                "loss": loss, "last": eps <= 0.0 or np.abs(c).max() <= _NO_PROGRESS}

    def _best_samme_stump(self, search, v):
        """SAMME's stump: each leaf predicts its heaviest class."""
        stump = search.samme(v)
        class_w = v.sum(axis=0)
        c = int(np.argmax(class_w))
        if stump is None or class_w[c] > stump.correct + search.rtol:
            return -1, np.nan, False, c, c
        return stump.feature, stump.threshold, stump.nan_right, stump.left_class, \
            stump.right_class

    def _log_boost_weights(self, X, y_enc):
        """``log(w / sample_weight)`` after the fitted rounds, up to a constant."""
        if self._algorithm != "discrete":
            return -(2.0 * y_enc - 1.0) * self._raw_scores(X)[:, 0]
        # discrete: 2 sum alpha [h != y]
        sides = stumps_sides(X, self.stump_features_, self.stump_thresholds_,
                             self.stump_missing_right_)
        pred = np.where(sides, self.stump_values_[:, 1], self.stump_values_[:, 0])
        return 2.0 * (pred != y_enc[:, None]) @ self.estimator_weights_

    # ---------------------------------------------------------------- scores
    def _kernel_stumps(self, f):
        """Per stump, the score of the left and of the right leaf."""
        if self._fit_algorithm() != "discrete":
            out = f["stump_outputs_"]
            left, right = out[:, :1], out[:, 1:]
        elif self.n_classes_ == 2:
            alpha = f["estimator_weights_"][:, None]
            signs = 2.0 * f["stump_values_"] - 1.0
            left, right = alpha * signs[:, :1], alpha * signs[:, 1:]
        else:
            alpha = f["estimator_weights_"][:, None]
            eye = np.eye(self.n_classes_)
            left = alpha * eye[f["stump_values_"][:, 0]]
            right = alpha * eye[f["stump_values_"][:, 1]]
        return (f["stump_features_"], f["stump_thresholds_"], f["stump_missing_right_"],
                left, right)

    def _decision_from(self, F):
        return F[:, 0] if self.n_classes_ == 2 else F

    def _index_from(self, F):
        if self.n_classes_ == 2:
            return (F[:, 0] > 0).astype(np.intp)
        return np.argmax(F, axis=1)

    def _proba_from(self, F):
        if self.n_classes_ == 2:
            p1 = expit(2.0 * F[:, 0])
            return np.column_stack([1.0 - p1, p1])
        return softmax(F / (self.n_classes_ - 1.0), axis=1)

    def _log_proba_from(self, F):
        if self.n_classes_ == 2:
            f = 2.0 * F[:, 0]
            return np.column_stack([-np.logaddexp(0.0, f), -np.logaddexp(0.0, -f)])
        Z = F / (self.n_classes_ - 1.0)
        return Z - logsumexp(Z, axis=1, keepdims=True)
