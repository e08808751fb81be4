"""Gentle AdaBoost with small regression trees as weak learners."""

from __future__ import annotations

from numbers import Integral, Real
from types import SimpleNamespace
from typing import Literal

import numpy as np
from scipy.special import expit, logsumexp
from sklearn.utils._param_validation import Interval

from skboostrange._stumps import _trees
from skboostrange._stumps._tree import grow_gentle_tree, kernel_trees, trees_leaves
from skboostrange.ensemble._base import (
    _THREADED_ROWS,
    BOOSTING_CONSTRAINTS,
    BaseStumpBoosting,
    effective_n_threads,
    normalised_weights,
    validate_predict_input,
)
from skboostrange.ensemble._importance import _stump_arrays, _stump_contributions

__all__ = ["GentleTreeBoost"]

#: The largest learning rate (as for StumpAdaBoost): margins stay finite.
MAX_LEARNING_RATE = 1e6

#: The deepest tree: 2**12 leaves per round is already far beyond a weak learner, and
#: a complete tree's arrays grow as 2**max_depth.
MAX_DEPTH = 12

#: A tree whose leaf values are all below this leaves the weights unchanged.
_NO_PROGRESS = 1e-12


class GentleTreeBoost(BaseStumpBoosting):
    """Gentle AdaBoost with regression trees of a fixed depth.

    Each round fits a regression tree of depth ``max_depth`` to ``y`` in {-1, +1} by
    weighted least squares on the current boosting weights: every split minimises the
    summed weighted squared error ``sum_sides 4 W+ W- / (W+ + W-)`` of its two sides,
    every leaf outputs its weighted mean ``c = (W+ - W-) / (W+ + W-)``, and the samples
    are re-weighted by ``exp(-y learning_rate c(x))`` (Friedman, Hastie & Tibshirani
    2000, Algorithm 4, with trees as the weak learners; the ``GENTLE`` boosting of
    OpenCV's ``ml::Boost`` with ``max_depth > 1``). With ``max_depth=1`` it is
    ``StumpAdaBoost(algorithm="gentle")`` up to ties and the minimum leaf size.

    With ``K > 2`` classes every round fits one tree per class, class against the rest,
    each on its own boosting weights (one-vs-rest Gentle AdaBoost, one of the K-class
    schemes Friedman et al. discuss): ``decision_function`` has one column per
    class and :meth:`predict` takes the largest.

    A tree looks at up to ``max_depth`` features together, so it learns interactions
    (a leg is narrow *and* round *and* near) that a sum of stumps cannot express. The
    trees are grown level by level in a compiled kernel over features sorted (or
    binned) once per fit: a level of any number of nodes costs one pass per feature,
    as a stump does.
    The fitted trees are stored complete, as a few flat arrays.

    Read more in the :ref:`User Guide <estimators>`.

    Parameters
    ----------
    n_estimators : int, default=100
        The maximum number of boosting rounds. Boosting stops earlier when a tree
        classifies the weighted training set perfectly (kept), when every leaf value is
        below ``1e-12`` (the weights would not change; discarded unless it is the
        first), or by early stopping.
    max_depth : int, default=3
        The depth of every tree, 1 (stumps) to 12; a tree has up to
        ``2**max_depth`` leaves.
    min_samples_leaf : int, default=20
        The fewest training samples on either side of a split (counted, not weighted:
        a sample of any weight counts once), which keeps the leaf values from chasing a
        few heavy samples; the default is that of
        :class:`~sklearn.ensemble.HistGradientBoostingClassifier`. A node with no such
        split stays a leaf.
    learning_rate : float in (0, 1e6], default=1.0
        Shrinks every tree's outputs (Friedman et al.'s plain Gentle AdaBoost is 1;
        smaller values with more rounds usually generalise better).
    splitter : {"exact", "hist"}, default="exact"
        ``"exact"``: a node's thresholds lie between every pair of consecutive
        distinct values of its samples (features sorted once per fit). ``"hist"``:
        every feature is binned once into at most ``max_bins`` quantile bins and a
        level is one pass in sample order filling per-node histograms, several times
        faster on large data; thresholds are bin edges (the same partitions as exact
        where a feature has at most ``max_bins`` distinct values).
    max_bins : int, default=255
        Number of bins per feature for ``splitter="hist"``, from 2 to 255.
    class_weight : dict, "balanced" or None, default=None
        Weights multiplying ``sample_weight`` per class, as in scikit-learn.
    warm_start : bool, default=False
        Reuse the fitted trees and add rounds up to ``n_estimators``; the boosting
        weights are recomputed from the fitted trees. ``max_depth`` must not change.
    early_stopping : bool, default=False
        Hold out ``validation_fraction`` of the training data (stratified) and stop when
        the validation score (negative log-loss of :meth:`predict_proba`) has not
        improved by more than ``tol`` in ``n_iter_no_change`` rounds. All fitted rounds
        are kept.
    validation_fraction : int or float, default=0.1
        Size of the validation split (a fraction, or a number of samples).
    n_iter_no_change : int, default=10
        Rounds without improvement before early stopping.
    tol : float, default=1e-7
        The improvement early stopping asks for.
    n_jobs : int, default=None
        OpenMP threads of the compiled kernels (the split search, threaded over
        features, and predictions on 4096 rows or more). ``None`` means 1 unless a
        ``joblib.parallel_config`` context sets ``n_jobs``; ``-1`` means every available
        core. The fitted model does not depend on it.
    random_state : int, RandomState instance or None, default=None
        Used only for the validation split of early stopping.
    verbose : int, default=0
        ``1``: a progress line every tenth of the rounds; ``2``: every round.

    Attributes
    ----------
    classes_ : ndarray of shape (n_classes,)
        The class labels; with two, ``y = +1`` means ``classes_[1]``.
    n_classes_ : int
        Number of classes.
    n_features_in_ : int
        Number of features seen during fit.
    feature_names_in_ : ndarray of shape (`n_features_in_`,)
        Feature names, when ``X`` had string column names.
    n_estimators_ : int
        Number of rounds actually fitted.
    tree_features_ : ndarray of shape (`n_estimators_`, 2**max_depth - 1), dtype intp
        The feature of every split node, in heap order (the children of node ``h`` are
        ``2h + 1`` and ``2h + 2``); ``-1`` where a node does not split and sends every
        sample left. With more than two classes this and the other ``tree_*`` arrays
        have a class axis after the first: shape (`n_estimators_`, `n_classes_`, ...).
    tree_thresholds_ : ndarray of shape (`n_estimators_`, 2**max_depth - 1)
        A sample goes right when ``x[feature] > threshold``.
    tree_missing_right_ : ndarray of shape (`n_estimators_`, 2**max_depth - 1), dtype bool
        Whether NaN goes right: learned where the node's training samples had missing
        values of that feature, otherwise the side that carried more weight.
    tree_values_ : ndarray of shape (`n_estimators_`, 2**max_depth)
        Every leaf's output ``learning_rate * c``, left to right; its contribution to
        :meth:`decision_function`.
    tree_gains_ : ndarray of shape (`n_estimators_`, 2**max_depth - 1)
        The decrease of the weighted squared error (on the round's weights, which sum
        to 1) at every split node, times the learning rate; 0 where a node does not
        split.
    estimator_errors_ : ndarray of shape (`n_estimators_`,) or (`n_estimators_`, `n_classes_`)
        The weighted training error of the sign of each tree's outputs (per class's
        tree with more than two classes).
    feature_importances_ : ndarray of shape (`n_features_in_`,)
        Each feature's share of the summed ``tree_gains_``: the contribution ratio of
        Stein et al. carried over from stumps to trees, with a split's error decrease
        in place of a stump's vote weight (sums to 1 unless no tree splits).
    train_score_, validation_score_ : ndarray of shape (`n_estimators_` + 1,)
        With early stopping: negative log-loss on the training and validation parts,
        before the first round and after each round.

    See Also
    --------
    StumpAdaBoost : Discrete, Real and Gentle AdaBoost with stumps.
    sklearn.ensemble.GradientBoostingClassifier : Gradient boosting of trees.

    Notes
    -----
    ``decision_function`` is ``f(x) = sum_t learning_rate c_t(x)``, an estimate of half
    the log-odds (Friedman et al., Sec. 4), so ``predict_proba`` is
    ``1 / (1 + exp(-2 f))``, as for the Gentle stumps of :class:`StumpAdaBoost`. With
    more classes each column ``f_k`` estimates half the log-odds of class ``k`` against
    the rest, and ``predict_proba`` normalises the ``1 / (1 + exp(-2 f_k))`` to sum to 1
    (as :class:`~sklearn.multiclass.OneVsRestClassifier` does); its argmax is that of
    ``decision_function``.

    Ties are broken deterministically, independently of the order of the samples and
    of the thread count: a split must lower its node's error by more than ``1e-10``
    times the total weight; among splits within that tolerance the lowest feature
    wins, then the lowest threshold. Exact thresholds are midpoints between
    consecutive distinct values of the node's own training samples, so they do not
    depend on the samples of other nodes. Rows with zero ``sample_weight`` take no
    part in the fit.

    References
    ----------
    .. [1] J. Friedman, T. Hastie and R. Tibshirani, "Additive logistic regression: a
       statistical view of boosting", Annals of Statistics 28, 2000.

    Examples
    --------
    >>> from sklearn.datasets import make_classification
    >>> from skboostrange import GentleTreeBoost
    >>> X, y = make_classification(n_samples=300, random_state=0)
    >>> clf = GentleTreeBoost(n_estimators=30, max_depth=2, learning_rate=0.5).fit(X, y)
    >>> clf.tree_values_.shape
    (30, 4)
    >>> bool(clf.score(X, y) > 0.9)
    True
    """

    _parameter_constraints = {
        **BOOSTING_CONSTRAINTS,
        "max_depth": [Interval(Integral, 1, MAX_DEPTH, closed="both")],
        "min_samples_leaf": [Interval(Integral, 1, None, closed="left")],
        "learning_rate": [Interval(Real, 0, MAX_LEARNING_RATE, closed="right")],
    }

    def __init__(self, n_estimators: int = 100, *, max_depth: int = 3,
                 min_samples_leaf: int = 20, learning_rate: float = 1.0,
                 splitter: Literal["exact", "hist"] = "exact", max_bins: int = 255,
                 class_weight: dict | Literal["balanced"] | None = None,
                 warm_start: bool = False,
                 early_stopping: bool = False, validation_fraction: float = 0.1,
                 n_iter_no_change: int = 10, tol: float = 1e-7,
                 n_jobs: int | None = None,
                 random_state: int | np.random.RandomState | None = None,
                 verbose: int = 0) -> None:
        self.n_estimators = n_estimators
        self.max_depth = max_depth
        self.min_samples_leaf = min_samples_leaf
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

    def _n_columns(self):
        # one score column for two classes, one per class (one-vs-rest) for more
        return 1 if self.n_classes_ == 2 else self.n_classes_

    def _depth(self):
        # the depth of the fitted trees (a warm start keeps it)
        return getattr(self, "_fitted_depth", self.max_depth)

    def _init_state(self):
        self._fitted_depth = self.max_depth
        super()._init_state()

    def _fields(self):
        inner = 2 ** self._depth() - 1
        per = () if self._n_columns() == 1 else (self._n_columns(),)
        return [
            ("tree_features_", "features", np.intp, per + (inner,)),
            ("tree_thresholds_", "thresholds", np.float64, per + (inner,)),
            ("tree_missing_right_", "missing_right", bool, per + (inner,)),
            ("tree_values_", "values", np.float64, per + (inner + 1,)),
            ("tree_gains_", "gains", np.float64, per + (inner,)),
            ("estimator_errors_", "eps", np.float64, per),
        ]

    def _begin_boosting(self, X, y_enc, sample_weight, search, start=0):
        if start and self._depth() != self.max_depth:
            raise ValueError(
                f"warm_start=True cannot change max_depth from {self._depth()} to "
                f"{self.max_depth}; fit a new estimator instead.")
        C = self._n_columns()
        # column c: y = +1 for classes_[1] (two classes) or for classes_[c] (more)
        Y = (y_enc[:, None] == 1) if C == 1 else (y_enc[:, None] == np.arange(C))
        yy = 2.0 * Y - 1.0
        log_w = -yy * self._raw_scores(X) if start else np.zeros(yy.shape)
        return SimpleNamespace(search=search, Y=Y.astype(np.intp), yy=yy,
                               sw=sample_weight, active=sample_weight > 0, log_w=log_w)

    def _boost_round(self, t, s):
        trees, eps = [], []
        for c in range(s.yy.shape[1]):
            w = normalised_weights(s.log_w[:, c], s.sw, s.active)
            tree = grow_gentle_tree(s.search, w, s.Y[:, c], self.max_depth,
                                    self.min_samples_leaf)
            tree.values = self.learning_rate * tree.values
            h = tree.values[tree.leaf_of_row]
            eps.append(float(w[(h > 0) != (s.Y[:, c] == 1)].sum()))
            s.log_w[:, c] -= s.yy[:, c] * h
            trees.append(tree)
        stalled = max(np.abs(tree.values).max() for tree in trees) <= (
            self.learning_rate * _NO_PROGRESS)
        if stalled and t > 0:
            return None
        one = len(trees) == 1

        def stack(attr):
            arrays = [getattr(tree, attr) for tree in trees]
            return arrays[0] if one else np.stack(arrays)

        return {"features": stack("features"), "thresholds": stack("thresholds"),
                "missing_right": stack("nan_right"), "values": stack("values"),
                "gains": self.learning_rate * stack("gains"),
                "eps": eps[0] if one else np.asarray(eps),
                "last": max(eps) <= 0.0 or stalled}

    def _round_summary(self, record):
        splits = int((np.asarray(record["features"]) >= 0).sum())
        return f"tree error {float(np.mean(record['eps'])):.4f}, {splits} splits"

    # ---------------------------------------------------------------- scores
    def _columns(self, arr):
        # (T, C, ...) view of a fitted array, whatever the number of classes
        arr = np.asarray(arr)
        return arr.reshape(arr.shape[0], self._n_columns(), -1)

    def _kernel_stumps(self, f):
        # per score column, the trees as the compiled predictor takes them
        cols = [self._columns(f[a]) for a in ("tree_features_", "tree_thresholds_",
                                              "tree_missing_right_", "tree_values_")]
        return [kernel_trees(*(a[:, c] for a in cols)) for c in range(cols[0].shape[1])]

    def _kernel_prepared(self, trees):
        return trees

    def _kernel_scores(self, X, trees):
        n_threads = effective_n_threads(self.n_jobs) if X.shape[0] >= _THREADED_ROWS else 1
        X = np.ascontiguousarray(X)
        return np.column_stack([_trees.trees_decision(X, *col, n_threads) for col in trees])

    def _staged_raw_scores(self, X):
        values = self._columns(self.tree_values_)
        leaves = self.apply(X)  # validates X
        leaves = leaves.reshape(leaves.shape[0], leaves.shape[1], -1)
        C = values.shape[1]
        F = np.zeros((X.shape[0], C))
        for t in range(self.n_estimators_):
            for c in range(C):
                F[:, c] += values[t, c, leaves[:, t, c]]
            yield F

    def __sklearn_is_fitted__(self):
        return hasattr(self, "tree_features_") and hasattr(self, "tree_values_")

    def _decision_from(self, F):
        return F[:, 0] if F.shape[1] == 1 else F

    def _index_from(self, F):
        if F.shape[1] == 1:
            return (F[:, 0] > 0).astype(np.intp)
        return np.argmax(F, axis=1)

    def _proba_from(self, F):
        if F.shape[1] == 1:
            p1 = expit(2.0 * F[:, 0])
            return np.column_stack([1.0 - p1, p1])
        # one-vs-rest: each column's probability of its class, normalised
        return np.exp(self._log_proba_from(F))

    def _log_proba_from(self, F):
        if F.shape[1] == 1:
            f = 2.0 * F[:, 0]
            return np.column_stack([-np.logaddexp(0.0, f), -np.logaddexp(0.0, -f)])
        log_p = -np.logaddexp(0.0, -2.0 * F)
        return log_p - logsumexp(log_p, axis=1, keepdims=True)

    def _feature_contributions(self):
        # each feature's share of the summed error decrease of the trees' splits: the
        # stumps' ratio with split nodes for rounds (contribution_ratio reads the same)
        return _stump_contributions(*_stump_arrays(self), self.n_features_in_)

    def apply(self, X):
        """The leaf of every sample in every tree.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Input samples; NaN marks a missing value.

        Returns
        -------
        leaves : ndarray of shape (n_samples, `n_estimators_`) or \
                (n_samples, `n_estimators_`, `n_classes_`)
            Leaf indices, 0 to ``2**max_depth - 1`` from left to right; with more than
            two classes one per class's tree.
        """
        X = validate_predict_input(self, X)
        T, C = self.n_estimators_, self._n_columns()
        inner = 2 ** self._depth() - 1
        leaves = trees_leaves(X, self.tree_features_.reshape(T * C, inner),
                              self.tree_thresholds_.reshape(T * C, inner),
                              self.tree_missing_right_.reshape(T * C, inner))
        leaves = leaves.astype(np.intp)
        return leaves if C == 1 else leaves.reshape(X.shape[0], T, C)
