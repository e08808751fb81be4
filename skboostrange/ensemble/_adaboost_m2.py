"""AdaBoost.M2: multi-class boosting with the pseudo-loss and per-class stumps."""

from __future__ import annotations

from numbers import Integral
from types import SimpleNamespace
from typing import Literal

import numpy as np
from sklearn.utils._param_validation import Interval, StrOptions

from skboostrange._stumps import best_index
from skboostrange.ensemble._base import (
    EPS_FLOOR,
    N_JOBS_CONSTRAINT,
    BaseStumpBoosting,
    _fix_argmax,
    normalised_weights,
)

__all__ = ["AdaBoostM2"]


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


class AdaBoostM2(BaseStumpBoosting):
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
        How the class stumps are searched: at every threshold between two distinct
        values (``"exact"``) or only at the edges of at most ``max_bins`` quantile bins
        (``"hist"``).
    max_bins : int, default=255
        Quantile bins per feature when ``splitter="hist"`` (2 to 255).
    n_jobs : int, default=None
        OpenMP threads of the stump kernels, as for :class:`StumpAdaBoost`: ``None``
        is 1 unless a ``joblib.parallel_config`` context says otherwise, ``-1`` every
        core, ``0`` an error; the fitted model is the same for any value.
    verbose : int, default=0
        ``1``: a progress line every tenth of the rounds; ``2``: every round. Each line
        gives the round, the pseudo-loss, the hypothesis weight, the training error of
        the ensemble and the elapsed time (printed, as :class:`StumpAdaBoost` does).

    Attributes
    ----------
    classes_ : ndarray of shape (n_classes,)
        The labels, in the order of the columns of the scores and probabilities.
    n_classes_ : int
        ``K``, the number of labels (and of stumps per round).
    n_features_in_ : int
        Width of the training ``X``.
    feature_names_in_ : ndarray of shape (`n_features_in_`,)
        Column names of a training DataFrame with string column names.
    n_estimators_ : int
        Rounds kept (the first dimension of every per-round array).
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
        "n_jobs": N_JOBS_CONSTRAINT,
        "verbose": ["verbose"],
    }

    def __init__(self, n_estimators: int = 100, *,
                 splitter: Literal["exact", "hist"] = "exact", max_bins: int = 255,
                 n_jobs: int | None = None, verbose: int = 0) -> None:
        self.n_estimators = n_estimators
        self.splitter = splitter
        self.max_bins = max_bins
        self.n_jobs = n_jobs
        self.verbose = verbose

    @property
    def _kernel_per_round(self):
        return self.n_classes_

    def _fields(self):
        K = self.n_classes_
        return [
            ("stump_features_", "feature", np.intp, ()),
            ("stump_thresholds_", "thresholds", np.float64, (K,)),
            ("stump_missing_right_", "missing_right", bool, (K,)),
            ("stump_values_", "values", np.int8, (K, 2)),
            ("estimator_weights_", "alpha", np.float64, ()),
            ("estimator_errors_", "eps", np.float64, ()),
        ]

    def _begin_boosting(self, X, y_idx, sample_weight, search, start=0):
        n, K = X.shape[0], self.n_classes_
        rows = np.arange(n)
        active = sample_weight > 0
        # log D relative to sample_weight; -inf on the correct labels
        log_d = np.zeros((n, K))
        log_d[rows, y_idx] = -np.inf
        return SimpleNamespace(
            X=X, y=y_idx, rows=rows, search=search, sw=sample_weight, active=active,
            has_nan=np.isnan(X[active]).any(axis=0), log_d=log_d,
            D=normalised_weights(log_d, sample_weight, active),
        )

    def _boost_round(self, t, s):
        """One round of AdaBoost.M2. The record holds the mislabel distribution ``D``
        (n, K) the round started from, the hypothesis (``feature``, per-class
        ``thresholds``, ``missing_right``, ``values``) chosen from the kernel's gains,
        its outputs ``h`` (n, K), the pseudo-loss ``eps`` of ``h`` under ``D``,
        ``beta``, ``alpha`` and ``D_next``, the normalised distribution after the
        update."""
        D, rows, y_idx = s.D, s.rows, s.y
        q = D.sum(axis=1)
        v = -D
        v[rows, y_idx] = q
        hyp, _ = self._best_hypothesis(s.search, s.X, v, s.has_nan, q)
        h = _search_outputs(s.search, hyp)
        # evaluated directly on the chosen hypothesis (exactly 0 when perfect)
        eps = min(max(pseudo_loss(D, h, y_idx), 0.0), 1.0)
        if eps >= 0.5 and t > 0:
            return None
        e = max(eps, EPS_FLOOR)
        beta = e / (1.0 - e)
        alpha = max(float(-np.log(beta)), 0.0)
        # D <- D beta^(1/2 (1 + h(x_i, y_i) - h(x_i, y)))
        expo = h[rows, y_idx][:, None] + 1.0 - h
        expo *= 0.5 * np.log(beta)
        s.log_d = s.log_d + expo
        s.D = normalised_weights(s.log_d, s.sw, s.active)
        return dict(hyp, D=D, h=h, eps=eps, beta=beta, alpha=alpha, D_next=s.D,
                    last=eps <= 0.0 or eps >= 0.5)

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

    # ---------------------------------------------------------------- scores
    def _kernel_stumps(self, f):
        """One compiled stump per (round, class): value ``alpha_t`` on class k's column."""
        K = self.n_classes_
        T = f["stump_features_"].shape[0]
        feats = np.repeat(f["stump_features_"], K)
        const = np.isnan(f["stump_thresholds_"].ravel())
        feats = np.where(const, -1, feats).astype(np.intp)
        thr = np.where(const, 0.0, f["stump_thresholds_"].ravel())
        eye = np.tile(np.eye(K), (T, 1))  # row t*K + k is e_k
        a = np.repeat(f["estimator_weights_"], K)[:, None]
        left = a * eye * f["stump_values_"][:, :, 0].reshape(-1)[:, None]
        right = a * eye * f["stump_values_"][:, :, 1].reshape(-1)[:, None]
        return (feats, thr, f["stump_missing_right_"].ravel().copy(), left, right)

    def _proba_from(self, S):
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
            P = self._proba_from(S)
            return P[:, 1] - P[:, 0]
        return S

    def _index_from(self, S):
        return np.argmax(S, axis=1)
