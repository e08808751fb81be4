"""A multi-class decision list of one-vs-rest binary boosted classifiers."""

from __future__ import annotations

import itertools
import time
from contextlib import contextmanager
from numbers import Integral
from typing import Literal

import numpy as np
from joblib import Parallel, delayed, effective_n_jobs
from numpy.typing import ArrayLike
from sklearn.base import BaseEstimator, ClassifierMixin, _fit_context, clone
from sklearn.model_selection import check_cv
from sklearn.utils import check_random_state, compute_sample_weight, get_tags
from sklearn.utils._param_validation import HasMethods, Interval, StrOptions
from sklearn.utils.multiclass import check_classification_targets
from sklearn.utils.validation import (
    _check_sample_weight,
    check_is_fitted,
    has_fit_parameter,
    validate_data,
)

from skboostrange._doc_link import DocLinkMixin
from skboostrange._stumps import StumpSearch
from skboostrange.ensemble._base import (
    N_JOBS_CONSTRAINT,
    _TINY,
    _doc_of_X,
    _fix_argmax,
    effective_n_threads,
    normalised_weights,
    rescale_sample_weight,
    validate_predict_input,
)

__all__ = ["SequentialDecisionList"]

#: Probabilities are clipped to [_P_CLIP, 1 - _P_CLIP] before taking log-odds, so a
#: margin obtained from ``predict_proba`` lies in about [-36.04, 36.04].
_P_CLIP = 1e-15


def _binary_margin(estimator, X):
    """Signed margin of a fitted binary classifier: > 0 means "is the class" (label 1).

    Uses ``decision_function`` when the classifier has one, else the log-odds of
    ``predict_proba`` (probabilities clipped to ``[1e-15, 1 - 1e-15]`` so the margin is
    finite). Infinite decision values are clipped to the largest finite double.
    """
    classes = np.asarray(estimator.classes_)
    positive = int(np.flatnonzero(classes == 1)[0])
    if hasattr(estimator, "decision_function"):
        f = np.asarray(estimator.decision_function(X), dtype=np.float64)
        if f.ndim == 2:
            f = f[:, positive] if f.shape[1] > 1 else f[:, 0]
        elif positive == 0:  # the classifier's classes_ are not sorted as [0, 1]
            f = -f
    else:
        p = np.asarray(estimator.predict_proba(X), dtype=np.float64)[:, positive]
        p = np.clip(p, _P_CLIP, 1.0 - _P_CLIP)
        f = np.log(p) - np.log1p(-p)
    return _finite(f)


def _finite(f):
    """Margins with NaN made 0 and infinities clipped to the largest finite double."""
    if not np.isfinite(f).all():
        big = np.finfo(np.float64).max
        f = np.clip(np.nan_to_num(f, nan=0.0), -big, big)
    return f


def _shared_searches(base, X, weights, splits, n_threads):
    """One StumpSearch per split, shared by the K one-vs-rest fits on it, or None.

    Only for classifiers of this library that can reuse a prepared search (exact
    splitter, no validation split): the features are then sorted once for the whole
    data and filtered, not re-sorted, for every cross-validation fold.
    """
    if not hasattr(base, "_fit_with_search"):
        return None
    params = base.get_params()
    if params.get("splitter") != "exact" or params.get("early_stopping"):
        return None
    full = StumpSearch(X, weights, n_threads=n_threads)
    return [full if train.size == X.shape[0] else full.subset(train, weights[train])
            for train, _ in splits]


@contextmanager
def _one_thread(estimator, on):
    """Run the block with the classifier at ``n_jobs=1`` when ``on``, then restore its
    own ``n_jobs``."""
    if not on:
        yield
        return
    own = estimator.get_params().get("n_jobs")
    estimator.set_params(n_jobs=1)
    try:
        yield
    finally:
        estimator.set_params(n_jobs=own)


def _fit_binary(estimator, X, y_bin, train, test, sample_weight, single_thread=False,
                search=None):
    """Fit one one-vs-rest classifier on ``train`` rows; return it and margins on ``test``.

    A training fold holding one class only (possible for a tiny class in a cross-
    validation fold) is not fitted: its margins are the constant +1 or -1 of that class.
    ``single_thread``: fit and predict the margins with ``n_jobs=1`` and restore the
    classifier's ``n_jobs`` afterwards, so parallel jobs do not each start a full set of
    kernel threads (nested threads made fits several times slower); the fitted model
    does not depend on ``n_jobs``.
    """
    n = X.shape[0]
    yt = y_bin[train]
    if np.unique(yt).size < 2:
        return None, np.full(test.size, 1.0 if yt[0] == 1 else -1.0)
    params = {}
    if sample_weight is not None:
        params["sample_weight"] = sample_weight[train]
    Xt = X if train.size == n else X[train]
    with _one_thread(estimator, single_thread):
        if search is not None:
            estimator._fit_with_search(Xt, yt, params.get("sample_weight"), search)
        else:
            estimator.fit(Xt, yt, **params)
        margin = _binary_margin(estimator, X if test.size == n else X[test])
    return estimator, margin


#: The parameters of StumpAdaBoost that the joint one-vs-rest boosting reproduces; a
#: classifier with any other parameter is fitted on its own.
_JOINT_PARAMS = frozenset({
    "n_estimators", "algorithm", "learning_rate", "splitter", "max_bins", "class_weight",
    "warm_start", "early_stopping", "validation_fraction", "n_iter_no_change", "tol",
    "n_jobs", "random_state", "verbose",
})


def _boosts_jointly(base):
    """Whether the one-vs-rest classifiers of a split can be boosted together.

    For the library's ``StumpAdaBoost`` itself (not a subclass, which may change the
    rounds) with the discrete algorithm and the exact splitter, without early stopping
    and without progress output: the joint rounds then give exactly the classifiers of
    separate fits.
    """
    from skboostrange.ensemble._stump_adaboost import StumpAdaBoost

    if type(base) is not StumpAdaBoost:
        return False
    params = base.get_params(deep=False)
    return (set(params) == _JOINT_PARAMS and params["algorithm"] == "discrete"
            and params["splitter"] == "exact" and not params["early_stopping"]
            and not params["verbose"])


class _Answered:
    """A StumpSearch whose next halfline query has been answered by a joint pass.

    A classifier's own ``_discrete_round`` runs on this proxy: its one ``halfline``
    query of the round gets the answer of the shared pass (then the answer is spent and
    a further query goes to the search). The pass has also located the winner of the
    round (``HalflineSplits.winner``), so the questions the round asks about it, its
    NaN side (``heavier_side`` on the round's weights ``w``) and the side of every row
    (``goes_right``), are answered from there when they are exactly those; anything
    else goes to the search itself. So a round of the joint boosting is the
    classifier's own round, with no arithmetic of its own.
    """

    def __init__(self, search):
        self._search = search
        self.answer = self.w = self._winner = None

    def halfline(self, v):
        answer, self.answer = self.answer, None
        if answer is None:
            return self._search.halfline(v)
        self._winner = answer.winner
        return answer

    def _won(self, feature, threshold):
        win = self._winner
        return win is not None and feature == win[0] and threshold == win[1]

    def heavier_side(self, features, thresholds, mass):
        if mass is self.w and len(features) == 1 and self._won(features[0], thresholds[0]):
            return np.array([self._winner[3]])
        return self._search.heavier_side(features, thresholds, mass)

    def goes_right(self, feature, threshold, nan_right):
        if self._won(feature, threshold) and nan_right == self._winner[4]:
            return self._winner[5]
        return self._search.goes_right(feature, threshold, nan_right)

    def spend(self):
        self.answer = self.w = self._winner = None

    def __getattr__(self, name):
        return getattr(self._search, name)


def _joint_start(estimator, X, y, sample_weight, search):
    """Prepare ``estimator`` (a fresh StumpAdaBoost) as ``fit(X, y, sample_weight)``
    would before its first round; return its boosting state on an ``_Answered`` proxy
    of ``search``, or None when that fit could not use ``search`` (the estimator is
    then left untouched)."""
    estimator._validate_params()
    sw = _check_sample_weight(sample_weight, X, dtype=np.float64, ensure_non_negative=True)
    sw = rescale_sample_weight(sw)
    if estimator.class_weight is not None:
        sw = rescale_sample_weight(sw * compute_sample_weight(estimator.class_weight, y))
    if not (sw.sum() > 0 and search.n_samples == y.shape[0]
            and np.array_equal(search.active, np.flatnonzero(sw > 0))):
        return None
    classes, y_enc = np.unique(y, return_inverse=True)
    estimator.n_features_in_ = X.shape[1]
    estimator.classes_ = classes
    estimator.n_classes_ = classes.shape[0]
    estimator._init_state()
    estimator._split_seed = check_random_state(estimator.random_state).randint(2**31 - 1)
    return estimator._begin_boosting(X, y_enc, sw, _Answered(search))


def _boost_jointly(estimators, states, search):
    """Boost binary StumpAdaBoost classifiers on the same rows round by round together.

    ``states`` are the classifiers' boosting states from ``_joint_start``. Every round,
    the weights of the classifiers still boosting (``normalised_weights``, formed once
    and handed to their rounds) go through the stump search in one fused pass
    (``StumpSearch.halfline_columns`` with ``locate=True``: the gains and each
    classifier's winner); then each classifier's own ``_discrete_round`` runs on that
    answer. Each classifier so comes out exactly as its own fit makes it: one whose
    stump is perfect or no better than chance stops while the others go on.
    """
    records = [[] for _ in estimators]
    alive = list(range(len(estimators)))
    t = 0
    while True:
        alive = [i for i in alive if t < estimators[i].n_estimators]
        if not alive:
            break
        V = np.empty((len(alive), search.n_samples))
        weights = []
        for r, i in enumerate(alive):
            s = states[i]
            weights.append(normalised_weights(s.log_w, s.sw, s.active))
            np.multiply(weights[-1], s.yy, out=V[r])
        answers = search.halfline_columns(V, locate=True)
        going_on = []
        for r, i in enumerate(alive):
            proxy = states[i].search
            proxy.answer, proxy.w = answers[r], weights[r]
            record = estimators[i]._discrete_round(t, states[i], weights[r])
            proxy.spend()
            if record is None:
                estimators[i]._finished = True
                continue
            records[i].append(record)
            if record["last"]:
                # finished, as the fit's own loop (BaseStumpBoosting._rounds) marks it
                estimators[i]._finished = True
                continue
            going_on.append(i)
        alive = going_on
        t += 1
    for est, fitted in zip(estimators, records):
        est._append(fitted)


def _fit_one_vs_rest(base, X, y_bins, train, test, sample_weight, single_thread=False,
                     search=None):
    """The K one-vs-rest classifiers of one split, boosted together on ``search``.

    Returns ``[(classifier, margins on test)] * K`` as ``_fit_binary`` gives them one
    by one; a classifier that cannot share the search (say, a class weight of zero
    leaves other rows without weight) is fitted on its own.
    """
    n = X.shape[0]
    Xt = X if train.size == n else X[train]
    out = [None] * len(y_bins)
    joint, states = [], []
    for k, y_bin in enumerate(y_bins):
        yt = y_bin[train]
        est = clone(base)
        state = None
        if np.unique(yt).size == 2:
            state = _joint_start(est, Xt, yt,
                                 None if sample_weight is None else sample_weight[train],
                                 search)
        if state is None:
            out[k] = _fit_binary(est, X, y_bin, train, test, sample_weight, single_thread,
                                 search)
            continue
        joint.append(k)
        out[k] = est
        states.append(state)
    if joint:
        _boost_jointly([out[k] for k in joint], states, search)
    Xtest = X if test.size == n else X[test]
    for k in joint:
        with _one_thread(out[k], single_thread):
            out[k] = (out[k], _binary_margin(out[k], Xtest))
    return out


def _effective(f):
    """Margins with exact zeros made (barely) negative, so positive means > 0."""
    return np.where(f == 0.0, -_TINY, f)


def _chain_margins(g):
    """Chain margins of a decision list from per-position margins ``g`` (n, K - 1).

    Position i gets ``min(g_i, -g_0, ..., -g_{i-1})``, the default (last) position
    ``min(-g_0, ..., -g_{K-2})``. Returns shape (n, K), in list order.
    """
    n, km1 = g.shape
    out = np.empty((n, km1 + 1))
    prefix = np.full(n, np.inf)  # min(-g_0, ..., -g_{i-1})
    for i in range(km1):
        out[:, i] = np.minimum(g[:, i], prefix)
        prefix = np.minimum(prefix, -g[:, i])
    out[:, km1] = prefix
    return out


def _walk_scores(decisions, y_idx, weights, orders):
    """Weighted accuracy of every order, walking the list on stored binary decisions.

    ``decisions`` (n, K) bool: classifier k says "positive"; ``orders`` (P, K) class
    indices. Rows sharing (decision pattern, label) are merged first, so the cost is
    O(P * K * U) with U <= min(n, K 2^K) distinct rows.
    """
    n, K = decisions.shape
    code = np.zeros(n, dtype=np.int64)
    for k in range(K):
        code = code * 2 + decisions[:, k]
    code = code * K + y_idx
    uniq, inverse = np.unique(code, return_inverse=True)
    w = np.bincount(inverse, weights=weights, minlength=uniq.size)
    labels = uniq % K
    patterns = uniq // K
    bits = ((patterns[:, None] >> (K - 1 - np.arange(K))[None, :]) & 1).astype(bool)
    # pred[p, u] = class the list of order p assigns to distinct row u
    P = orders.shape[0]
    pred = np.broadcast_to(orders[:, -1:], (P, uniq.size)).copy()
    undecided = np.ones((P, uniq.size), dtype=bool)
    for pos in range(K - 1):
        cls = orders[:, pos]  # (P,)
        fire = bits[:, cls].T & undecided  # (P, U)
        pred[fire] = np.broadcast_to(cls[:, None], (P, uniq.size))[fire]
        undecided &= ~fire
    return ((pred == labels[None, :]) * w[None, :]).sum(axis=1) / w.sum()


class SequentialDecisionList(DocLinkMixin, ClassifierMixin, BaseEstimator):
    """Multi-class classification by a decision list of one-vs-rest binary classifiers.

    One binary classifier is trained per class (that class against all others). The
    classes are arranged in a list: a sample is assigned to the first class whose
    classifier says "positive"; the last class of the list is the default, taken when
    every classifier before it says "negative" (Martinez Mozos et al. 2005, Sec. III-B,
    Fig. 3). With ``order="auto"`` every order of the classes is scored by the accuracy
    of the list on out-of-fold binary decisions and the best one is kept (Table IV).

    Parameters
    ----------
    estimator : classifier, default=None
        The binary classifier cloned for every class; it must have ``decision_function``
        or ``predict_proba``. None means ``StumpAdaBoost(n_estimators=100)``.
    order : "auto" or array-like of class labels, default="auto"
        ``"auto"`` searches the order (see Notes); a permutation of the class labels
        fixes it (then no cross-validation is run and ``order_scores_`` is empty).
    cv : int, cross-validation generator, iterable or None, default=3
        Folds for the out-of-fold decisions used to score the orders (an int means
        ``StratifiedKFold`` on the multi-class labels, so every fold is shared by all
        classes). None scores the orders on the training decisions of the classifiers
        fitted on all data (optimistic, but no extra fits).
    max_exhaustive_classes : int, default=7
        Up to this many classes all ``K!`` orders are scored; beyond it the classes are
        ordered greedily by ascending binary error (out-of-fold, or training error when
        ``cv=None``), the most reliable classifier first, and only that order is scored.
    n_jobs : int, default=None
        Parallel jobs (joblib) over the ``n_splits + 1`` training sets (every fold and
        all data); for the library's ``StumpAdaBoost`` (exact splitter, no early
        stopping, no progress output) the K one-vs-rest classifiers of a training set
        are boosted together in one job, otherwise every classifier is a job of its
        own. None means 1 unless in a ``joblib.parallel_config`` context, so a Dask or
        Ray backend spreads the fits over a cluster; -1 means all cores; 0 is
        rejected. With more than one job, a binary classifier whose own ``n_jobs`` is
        None is fitted with ``n_jobs=1`` (then reset to None), so the jobs do not each
        start the context's number of threads. With one job
        and jointly boosted classifiers whose kernel has several threads (their
        ``n_jobs``), those threads boost the training sets in parallel instead, one
        thread (or an equal share) each. None of this changes the fitted model.
    verbose : int, default=0
        ``1`` or more: progress lines on standard output (the fits of the one-vs-rest
        classifiers with their time and binary training errors, then the order
        search), as the library's boosting estimators print theirs. The binary
        classifiers keep their own ``verbose``.

    Attributes
    ----------
    classes_ : ndarray of shape (n_classes,)
        The class labels.
    estimators_ : dict
        Class label -> the binary classifier fitted on all training data (label 1 is
        "this class").
    order_ : ndarray of shape (n_classes,)
        The classes in list order; the last is the default class.
    order_scores_ : dict
        Tuple of class labels (an order) -> its accuracy, for every order tried.
    binary_training_errors_ : dict
        Class label -> training error of its one-vs-rest classifier (Table V).
    n_features_in_ : int
        Number of features seen during fit.
    feature_names_in_ : ndarray of shape (`n_features_in_`,)
        Names of the features, when X had string column names.
    feature_importances_ : ndarray of shape (`n_features_in_`,)
        The alpha-weighted contribution ratio over the classifiers the list uses (the
        ``"total"`` column of :func:`~skboostrange.contribution_ratio`); only for
        binary classifiers made of stumps (the library's boosting estimators).

    See Also
    --------
    skboostrange.StumpAdaBoost : The default binary classifier (SAMME for K > 2).
    skboostrange.AdaBoostM2 : Multi-class boosting with a pseudo-loss.
    skboostrange.contribution_ratio : Per-class feature contributions of the list.

    Notes
    -----
    Margins. Classifier ``j``'s margin ``f_j`` is its ``decision_function`` (> 0 means
    positive) or, when it has only ``predict_proba``, the log-odds ``log(p / (1 - p))``
    with ``p`` clipped to ``[1e-15, 1 - 1e-15]`` so it stays finite (at most 36.04 in
    absolute value).
    An exact zero margin counts as negative.

    Chain margins. For the class at list position ``i`` the decision function is
    ``m_i = min(f_i, -f_1, ..., -f_{i-1})`` and for the default class
    ``min(-f_1, ..., -f_{K-1})``: exactly one margin per sample is positive, the one of
    the class the list assigns, so ``argmax(decision_function) == predict``.
    ``predict_proba`` is the softmax of these margins (a ranking, not a calibrated
    probability).

    Joint boosting. With the library's ``StumpAdaBoost`` the K one-vs-rest classifiers
    of one training set are boosted round by round together: the features are sorted
    once for all data (and filtered for each fold), and each round asks the stump
    search once for all K classifiers' weights (one pass over the sorted features for
    four weight columns). The classifiers are exactly those of separate fits, stump
    by stump; one whose stump is perfect or no better than chance stops while the
    others go on.

    Order search. The ``K * n_splits`` out-of-fold classifiers are fitted once; their
    binary decisions on the held-out rows are stored and every order is scored by
    walking the list on them, without refitting. Ties between orders go to the first
    order in lexicographic order of class indices. The classifiers kept for prediction
    are refitted on all data.

    References
    ----------
    .. [1] O. Martinez Mozos, C. Stachniss, W. Burgard, "Supervised Learning of Places
       from Range Data using AdaBoost", ICRA 2005.
    .. [2] R. L. Rivest, "Learning Decision Lists", Machine Learning 2, 1987.

    Examples
    --------
    >>> from sklearn.datasets import make_blobs
    >>> from sklearn.linear_model import LogisticRegression
    >>> from skboostrange import SequentialDecisionList
    >>> X, y = make_blobs(n_samples=150, centers=3, random_state=0)
    >>> clf = SequentialDecisionList(LogisticRegression()).fit(X, y)
    >>> len(clf.order_scores_)
    6
    >>> clf.predict(X[:3]).shape
    (3,)
    >>> bool((clf.decision_function(X) > 0).sum(axis=1).max() == 1)
    True
    """

    _parameter_constraints = {
        "estimator": [HasMethods(["fit"]), None],
        "order": [StrOptions({"auto"}), "array-like"],
        "cv": ["cv_object"],
        "max_exhaustive_classes": [Interval(Integral, 1, None, closed="left")],
        "n_jobs": N_JOBS_CONSTRAINT,
        "verbose": ["verbose"],
    }

    def __init__(self, estimator: BaseEstimator | None = None, *,
                 order: Literal["auto"] | ArrayLike = "auto",
                 cv: int | object | None = 3, max_exhaustive_classes: int = 7,
                 n_jobs: int | None = None, verbose: int = 0) -> None:
        self.estimator = estimator
        self.order = order
        self.cv = cv
        self.max_exhaustive_classes = max_exhaustive_classes
        self.n_jobs = n_jobs
        self.verbose = verbose

    def _base_estimator(self):
        if self.estimator is not None:
            return self.estimator
        from skboostrange.ensemble._stump_adaboost import StumpAdaBoost

        return StumpAdaBoost(n_estimators=100)

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        try:
            inner = get_tags(self._base_estimator())
            tags.input_tags.allow_nan = inner.input_tags.allow_nan
        except (ImportError, TypeError, AttributeError):  # pragma: no cover
            tags.input_tags.allow_nan = False
        return tags

    def __getstate__(self):
        # safe model files (skops) store dicts with str, int, float, bool or None keys
        # only: the tuple-keyed order scores travel as [order, score] pairs
        state = super().__getstate__()
        if isinstance(state.get("order_scores_"), dict):
            state = dict(state)
            state["order_scores_"] = [[list(k), v] for k, v in state["order_scores_"].items()]
        return state

    def __setstate__(self, state):
        if isinstance(state.get("order_scores_"), list):
            state = dict(state)
            state["order_scores_"] = {tuple(k): v for k, v in state["order_scores_"]}
        super().__setstate__(state)

    @_fit_context(prefer_skip_nested_validation=False)
    def fit(self, X: ArrayLike, y: ArrayLike,
            sample_weight: ArrayLike | None = None) -> SequentialDecisionList:
        """Fit the K one-vs-rest classifiers and choose the order of the list.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Training data (NaN allowed when the binary classifier allows it).
        y : array-like of shape (n_samples,)
            Class labels; at least two classes.
        sample_weight : array-like of shape (n_samples,), default=None
            Passed to every binary fit (the classifier must accept it) and used to
            weight the accuracy of the orders and the binary training errors.

        Returns
        -------
        self : SequentialDecisionList
            The fitted decision list.
        """
        base = self._base_estimator()
        if not hasattr(base, "decision_function") and not hasattr(base, "predict_proba"):
            raise ValueError(
                "estimator must have decision_function or predict_proba; got "
                f"{type(base).__name__}."
            )
        allow_nan = get_tags(base).input_tags.allow_nan
        self._allow_nan = bool(allow_nan)
        X, y = validate_data(
            self, X, y, dtype=np.float64,
            ensure_all_finite="allow-nan" if allow_nan else True,
        )
        check_classification_targets(y)
        self.classes_, y_idx = np.unique(y, return_inverse=True)
        K = self.classes_.size
        if K < 2:
            raise ValueError(
                "SequentialDecisionList needs samples of at least 2 classes; y has 1 class "
                f"({self.classes_[0]!r})."
            )
        sw = None
        if sample_weight is not None:
            if not has_fit_parameter(base, "sample_weight"):
                raise ValueError(
                    f"sample_weight was given but estimator {type(base).__name__} does "
                    "not accept sample_weight in fit."
                )
            sw = _check_sample_weight(sample_weight, X, ensure_non_negative=True)
        # only the ratios matter: weights near overflow (1e308 each) or underflow must
        # not turn the weighted accuracies into NaN. The binary classifiers get the
        # weights as given (each scales its own, as a separate fit does)
        weights = np.ones(X.shape[0]) if sw is None else rescale_sample_weight(sw)
        if weights.sum() <= 0:
            raise ValueError("sample_weight sums to zero; at least one must be positive.")

        fixed = None
        if not (isinstance(self.order, str) and self.order == "auto"):
            fixed = self._check_order(self.order)

        n = X.shape[0]
        all_rows = np.arange(n)
        splits = [(all_rows, all_rows)]
        if fixed is None and self.cv is not None:
            cv = check_cv(self.cv, y, classifier=True)
            splits += [(np.asarray(tr), np.asarray(te)) for tr, te in cv.split(X, y)]
            covered = np.bincount(np.concatenate([te for _, te in splits[1:]]),
                                  minlength=n)
            if np.any(covered != 1):
                raise ValueError(
                    f"cv={self.cv!r} does not put every sample in exactly one test fold; "
                    "out-of-fold decisions need a partition (e.g. KFold, StratifiedKFold)."
                )
        y_bins = [(y_idx == k).astype(np.int64) for k in range(K)]
        jobs = [(k, s) for k in range(K) for s in range(len(splits))]
        started = time.perf_counter()
        # parallel jobs and a classifier left at n_jobs=None (the context's thread
        # count for its own kernel): let each job's classifier use one thread
        single = (effective_n_jobs(self.n_jobs) > 1
                  and base.get_params().get("n_jobs", "absent") is None)
        searches = _shared_searches(
            base, X, weights, splits,
            1 if single else effective_n_threads(base.get_params().get("n_jobs")),
        )
        if searches is not None and _boosts_jointly(base):
            # the K classifiers of a split boosted together: one search pass per round
            n_jobs, backend, one_thread = self.n_jobs, None, single
            threads = max(search.n_threads for search in searches)
            if effective_n_jobs(self.n_jobs) == 1 and threads > 1 and len(splits) > 1:
                # one job, a threaded kernel: its threads go to the splits instead,
                # each boosted in a thread of its own (on kernel threads of its own
                # when there are more threads than splits). The rounds of different
                # splits need not wait for each other, as the threads of one kernel
                # pass do at its end; the model does not depend on the threads.
                n_jobs, backend, one_thread = min(threads, len(splits)), "threading", True
                for search in searches:
                    search.n_threads = min(search.n_threads, max(1, threads // n_jobs))
            per_split = Parallel(n_jobs=n_jobs, backend=backend)(
                delayed(_fit_one_vs_rest)(base, X, y_bins, train, test, sw, one_thread,
                                          searches[s])
                for s, (train, test) in enumerate(splits)
            )
            results = [per_split[s][k] for k, s in jobs]
        else:
            results = Parallel(n_jobs=self.n_jobs)(
                delayed(_fit_binary)(clone(base), X, y_bins[k], splits[s][0], splits[s][1],
                                     sw, single, None if searches is None else searches[s])
                for k, s in jobs
            )
        train_margin = np.empty((n, K))
        oof_margin = np.empty((n, K)) if len(splits) > 1 else None
        self.estimators_ = {}
        for (k, s), (est, margin) in zip(jobs, results):
            if s == 0:
                self.estimators_[self.classes_[k]] = est
                train_margin[:, k] = margin
            else:
                oof_margin[splits[s][1], k] = margin
        train_dec = train_margin > 0
        errors = [
            float(np.average(train_dec[:, k] != (y_idx == k), weights=weights))
            for k in range(K)
        ]
        self.binary_training_errors_ = dict(zip(self.classes_.tolist(), errors))
        if self.verbose:
            print(f"[SequentialDecisionList] fitted {len(jobs)} one-vs-rest "
                  f"classifiers ({K} classes, {len(splits)} training sets) in "
                  f"{time.perf_counter() - started:.2f} s; binary training errors "
                  + ", ".join(f"{c!r}: {e:.4f}"
                              for c, e in zip(self.classes_.tolist(), errors)))

        self.order_scores_ = {}
        if fixed is not None:
            order_idx = fixed
        else:
            dec = train_dec if oof_margin is None else oof_margin > 0
            if K <= self.max_exhaustive_classes:
                orders = np.array(list(itertools.permutations(range(K))), dtype=np.intp)
            else:
                oof_err = np.array([
                    np.average(dec[:, k] != (y_idx == k), weights=weights) for k in range(K)
                ])
                orders = np.argsort(oof_err, kind="stable")[None, :]
            scores = _walk_scores(dec, y_idx, weights, orders)
            for o, s in zip(orders, scores):
                self.order_scores_[tuple(self.classes_[o].tolist())] = float(s)
            order_idx = orders[int(np.argmax(scores))]
            if self.verbose:
                print(f"[SequentialDecisionList] scored {len(orders)} orders; best "
                      f"{self.classes_[order_idx].tolist()!r}, accuracy "
                      f"{float(np.max(scores)):.4f}")
        self._order_idx = np.asarray(order_idx, dtype=np.intp)
        self.order_ = self.classes_[self._order_idx]
        return self

    def _check_order(self, order):
        order = np.asarray(order)
        if order.ndim != 1 or order.size != self.classes_.size:
            raise ValueError(
                f"order must list each of the {self.classes_.size} classes once; got "
                f"{order.tolist()!r}."
            )
        try:
            idx = np.searchsorted(self.classes_, order)
            idx = np.clip(idx, 0, self.classes_.size - 1)
            valid = bool(np.all(self.classes_[idx] == order))
        except (TypeError, ValueError):
            valid = False
        if not valid or np.unique(idx).size != self.classes_.size:
            raise ValueError(
                f"order must be a permutation of the classes {self.classes_.tolist()!r}; "
                f"got {order.tolist()!r}."
            )
        return idx

    def _validate_X(self, X):
        check_is_fitted(self)
        if self._allow_nan:  # fast path for a plain float64 array (inf still refused)
            return validate_predict_input(self, X)
        return validate_data(self, X, reset=False, dtype=np.float64)

    def _list_margins(self, X):
        """Effective margins of the classifiers at positions 1..K-1: (n, K - 1)."""
        est = [self.estimators_[c] for c in self.order_[:-1].tolist()]
        return np.column_stack([_effective(_binary_margin(e, X)) for e in est])

    def _chain(self, X):
        X = self._validate_X(X)
        chain = _chain_margins(self._list_margins(X))
        out = np.empty_like(chain)
        out[:, self._order_idx] = chain  # back to the order of classes_
        return out

    @_doc_of_X(
        "Chain margins: positive for exactly one class, the one the list assigns.",
        "Returns", """\
margins : ndarray of shape (n_samples, n_classes) or (n_samples,)
    Columns in the order of ``classes_``. With two classes, the margin of
    ``classes_[1]`` (positive means ``classes_[1]``), as scikit-learn expects.""")
    def decision_function(self, X: ArrayLike) -> np.ndarray:
        m = self._chain(X)
        return m[:, 1] if self.classes_.size == 2 else m

    @_doc_of_X(
        "Walk the decision list: the first class whose classifier says positive.",
        "Returns", """\
y : ndarray of shape (n_samples,)
    Predicted class labels (the last class of ``order_`` when no classifier
    before it fires).""")
    def predict(self, X: ArrayLike) -> np.ndarray:
        X = self._validate_X(X)
        g = self._list_margins(X) > 0
        K = self.classes_.size
        pos = np.where(g.any(axis=1), np.argmax(g, axis=1), K - 1)
        return self.order_[pos]

    @_doc_of_X(
        "Softmax of the chain margins (argmax-consistent with ``predict``).",
        "Returns", """\
proba : ndarray of shape (n_samples, n_classes)
    Rows sum to 1; columns in the order of ``classes_``.""")
    def predict_proba(self, X: ArrayLike) -> np.ndarray:
        m = self._chain(X)
        winner = np.argmax(m, axis=1)
        z = np.exp(m - m[np.arange(m.shape[0]), winner][:, None])
        proba = z / z.sum(axis=1, keepdims=True)
        return _fix_argmax(proba, winner)

    @_doc_of_X("Logarithm of :meth:`predict_proba`.", "Returns", """\
log_proba : ndarray of shape (n_samples, n_classes)
    Log-probabilities, columns in the order of ``classes_``.""")
    def predict_log_proba(self, X: ArrayLike) -> np.ndarray:
        return np.log(self.predict_proba(X))

    @property
    def feature_importances_(self):
        """Alpha-weighted contribution ratio of the classifiers used by the list."""
        check_is_fitted(self)
        from skboostrange.ensemble._importance import _decision_list_contributions

        try:
            _, total = _decision_list_contributions(self)
        except TypeError as exc:
            raise AttributeError(str(exc)) from exc
        return total
