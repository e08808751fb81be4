"""The base of the boosted-stump classifiers: one fit skeleton, one predict surface.

:class:`BaseStumpBoosting` plays the part of scikit-learn's ``BaseWeightBoosting``. It
owns everything the estimators share: input validation, class encoding, the scaling of
``sample_weight``, warm start, early stopping, progress lines, the loop over the rounds
and the whole public prediction API (``decision_function``, ``predict``,
``predict_proba``, ``predict_log_proba``, the ``staged_*`` methods, ``staged_score``
and ``feature_importances_``). A subclass supplies a few hooks:

- ``_fields``: the fitted per-round arrays (attribute, record key, dtype, shape);
- ``_begin_boosting`` and ``_boost_round``: the state of the boosting weights and one
  round's stump search and weight update;
- ``_kernel_stumps``: the fitted rounds as stumps of the compiled predictor (features,
  thresholds, NaN sides and per-leaf score vectors), ``_kernel_per_round`` of them per
  round;
- ``_decision_from``, ``_index_from``, ``_proba_from`` (and optionally
  ``_log_proba_from``): the summed leaf scores turned into the public outputs;
- optionally ``_binary_only_hint`` (a binary-only estimator) and ``_check_weights``.
"""

from __future__ import annotations

import time
from abc import ABCMeta, abstractmethod
from numbers import Integral, Real

import numpy as np
from joblib import cpu_count, effective_n_jobs
from numpy.typing import ArrayLike
from sklearn.base import BaseEstimator, ClassifierMixin, _fit_context
from sklearn.model_selection import train_test_split
from sklearn.utils import check_random_state, compute_sample_weight
from sklearn.utils._param_validation import Interval, StrOptions
from sklearn.utils.multiclass import check_classification_targets, type_of_target
from sklearn.utils.validation import _check_sample_weight, check_is_fitted, validate_data

from skboostrange._doc_link import DocLinkMixin
from skboostrange._stumps import (StumpSearch, best_index, leaf_table, stumps_decision,
                                  stumps_sides)
from skboostrange.ensemble._importance import _stump_contributions

__all__ = []

#: The error used in place of 0 for a perfect stump (its weight stays finite).
EPS_FLOOR = 1e-10

#: The smallest positive double: an exact zero margin is replaced by plus or minus this
#: value where "positive" must mean "margin > 0".
_TINY = float(np.nextafter(0.0, 1.0))

#: Predictions on at least this many rows use the kernel's threads.
_THREADED_ROWS = 4096


def effective_n_threads(n_jobs):
    """OpenMP threads of the compiled kernels for an estimator's ``n_jobs``.

    scikit-learn's convention for ``n_jobs`` (the glossary's): ``None`` means 1 unless
    a :func:`joblib.parallel_config` (or ``parallel_backend``) context sets
    ``n_jobs``, ``-1`` means every core available to the process
    (:func:`joblib.cpu_count`, which honours the CPU affinity mask and cgroup quotas),
    ``-k`` leaves ``k - 1`` cores free, and a positive value is taken as it is. A
    ``None`` resolved by the context is capped at the local cores (a cluster backend
    counts the workers of the whole cluster, which the threads of this process
    cannot use). ``0`` is rejected. The kernels' results do not depend on the count.
    """
    if n_jobs == 0:
        raise ValueError("n_jobs=0 has no meaning; use None, -1 or a positive number.")
    if n_jobs is None:
        return max(1, min(int(effective_n_jobs(None)), cpu_count()))
    if n_jobs < 0:
        return max(1, cpu_count() + 1 + int(n_jobs))
    return int(n_jobs)


#: The ``_parameter_constraints`` entry of ``n_jobs``: None or a nonzero integer.
N_JOBS_CONSTRAINT = [
    Interval(Integral, None, -1, closed="right"),
    Interval(Integral, 1, None, closed="left"),
    None,
]


#: The parameter constraints of the binary/multi-class AdaBoost estimators that share
#: the fit skeleton's options (StumpAdaBoost, GentleTreeBoost).
BOOSTING_CONSTRAINTS = {
    "n_estimators": [Interval(Integral, 1, None, closed="left")],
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
    "n_jobs": N_JOBS_CONSTRAINT,
    "random_state": ["random_state"],
    "verbose": ["verbose"],
}


def validate_predict_input(estimator, X):
    """Validate X for prediction, with a fast path for the plain, already valid array.

    A robot classifies every scan: for a C-ordered float64 ndarray of the right width
    without inf (and an estimator fitted without feature names) the full
    ``validate_data`` machinery is skipped. Everything else goes through it and gets
    scikit-learn's checks and messages.
    """
    if (
        type(X) is np.ndarray
        and X.dtype == np.float64
        and X.ndim == 2
        and X.shape[0] > 0
        and X.shape[1] == getattr(estimator, "n_features_in_", -1)
        and not hasattr(estimator, "feature_names_in_")
        and not np.isinf(X).any()
    ):
        return X
    check_is_fitted(estimator)
    return validate_data(
        estimator, X, reset=False, dtype=np.float64, ensure_all_finite="allow-nan"
    )


def check_two_classes(classes, name):
    """Raise a ValueError naming the lone class when y holds a single class."""
    if classes.shape[0] < 2:
        raise ValueError(
            f"{name} needs samples of at least two classes in y; got only one class: "
            f"{classes[0]!r}."
        )


def check_binary_target(y, hint):
    """scikit-learn's error for a binary-only classifier given more classes."""
    y_type = type_of_target(y, input_name="y")
    if y_type != "binary":
        raise ValueError(
            "Only binary classification is supported. The type of the target is "
            f"{y_type}; {hint}"
        )


def rescale_sample_weight(sample_weight):
    """``sample_weight / max(sample_weight)``: only the ratios of the weights matter.

    Boosting normalises its weights, so a model must not depend on their scale; but a
    sum of weights near the largest double overflows (1e308 each) and the reciprocal
    of a sum of subnormal weights (1e-320 each) does. Divided by their maximum the
    weights lie in [0, 1] with the largest exactly 1, so every later sum lies in
    ``[1, n]``. A weight below ``max * 5e-324`` becomes 0 (the row is dropped): its
    share of the total is below anything a double can add to 1.
    """
    top = float(sample_weight.max()) if sample_weight.size else 0.0
    if top > 0.0 and top != 1.0:
        sample_weight = sample_weight / top
    return sample_weight


def normalised_weights(log_w, sample_weight, active):
    """``sample_weight * exp(log_w)`` scaled to sum to 1.

    ``log_w`` (n,) or (n, K) holds the weights in log space (relative to
    ``sample_weight``, or absolute when it is None); it is shifted by its maximum over
    the ``active`` (weighted) rows before ``exp``, so the largest factor is 1 and
    nothing overflows.
    """
    w = np.exp(log_w - log_w[active].max())
    if sample_weight is not None:
        w *= sample_weight if w.ndim == 1 else sample_weight[:, None]
    w /= w.sum()
    return w


def _fix_argmax(proba, winner):
    """Make ``argmax(proba, axis=1) == winner`` where rounding made probabilities tie.

    The winning probability is raised by one unit in the last place where needed;
    rows then still sum to 1 within rounding.
    """
    rows = np.flatnonzero(np.argmax(proba, axis=1) != winner)
    if rows.size:
        top = proba[rows].max(axis=1)
        proba[rows, winner[rows]] = np.nextafter(top, np.inf)
    return proba



def stump_output(X, feature, threshold, nan_right, left, right):
    """The output of one stump on every row of X: ``right`` where the row goes right
    (``x > threshold``, NaN by ``nan_right``), else ``left``; a constant stump
    (``feature < 0``) outputs ``left`` everywhere."""
    if feature < 0:
        return np.full(X.shape[0], left, dtype=np.asarray(left).dtype)
    x = X[:, feature]
    go_right = np.where(np.isnan(x), nan_right, x > threshold)
    return np.where(go_right, right, left)


def best_region_stump(search, v, w):
    """The stump that is +1 on a half-line region and -1 (or 0) elsewhere.

    Maximises ``S = sum_{i in R} v_i`` over the regions ``R`` of ``search.halfline``
    and the two constant stumps (``R`` everything: ``S = sum v``; ``R`` empty:
    ``S = 0``). With ``v = w y``, ``y`` in {-1, +1}, this is discrete AdaBoost's
    minimum-error stump; with ``v = w (2 y - 1)``, ``y`` in {0, 1}, the Viola-Jones
    stump. A real stump wins ties with the constant one, which is kept only when
    strictly better. NaN joins the region when its summed ``v`` is positive; a feature
    without NaN mass sends NaN to the side holding more of the weights ``w``.

    Returns
    -------
    feature, threshold, nan_right, left, right
        ``left`` and ``right`` are 1 where the leaf is the region, else 0; a constant
        stump has feature -1 and ``left == right``.
    """
    res = search.halfline(v)
    gain, total = res.gain[:, 0], float(res.total[0])
    tol = search.rtol * float(np.abs(v).sum())
    j = best_index(gain, tol)
    if j < 0 or max(total, 0.0) > gain[j] + tol:
        c = int(total > 0)
        return -1, np.nan, False, c, c
    thr, right = res.locate(j, 0)
    if res.nan_mass[j, 0] != 0.0:
        nan_r = bool(res.nan_in_region[j, 0]) == right
    else:
        nan_r = bool(search.heavier_side([j], [thr], w)[0])
    lc, rc = (0, 1) if right else (1, 0)
    return j, thr, nan_r, lc, rc


def should_stop(scores, n_iter_no_change, tol):
    """HistGradientBoosting's rule: no score of the last rounds beats the reference."""
    reference_position = n_iter_no_change + 1
    if len(scores) < reference_position:
        return False
    reference = scores[-reference_position] + tol
    return not any(s > reference for s in scores[-n_iter_no_change:])


#: The fitted arrays of a model of two-leaf stumps with one weight each:
#: (attribute, record key, dtype, per-round shape).
STUMP_FIELDS = (
    ("stump_features_", "feature", np.intp, ()),
    ("stump_thresholds_", "threshold", np.float64, ()),
    ("stump_missing_right_", "missing_right", bool, ()),
    ("stump_values_", "values", np.intp, (2,)),
    ("estimator_weights_", "alpha", np.float64, ()),
    ("estimator_errors_", "eps", np.float64, ()),
)


def _doc_of_X(summary, section, output, x_note=""):
    """Decorator: the numpydoc docstring of a method whose one parameter is ``X``.

    ``summary``, then ``X`` (input samples, ``x_note`` appended to its description),
    then the ``section`` ("Returns" or "Yields") holding ``output`` (a name and type
    line and its indented description), as the prediction methods share them.
    """
    def decorate(method):
        method.__doc__ = (f"{summary}\n\nParameters\n----------\n"
                          f"X : array-like of shape (n_samples, n_features)\n"
                          f"    Input samples{x_note}.\n\n"
                          f"{section}\n{'-' * len(section)}\n{output}\n")
        return method
    return decorate


class BaseStumpBoosting(DocLinkMixin, ClassifierMixin, BaseEstimator,
                        metaclass=ABCMeta):
    """Base class of the boosted decision-stump classifiers.

    Warning: not for direct use; use the derived classes. Subclasses set the
    parameters ``n_estimators``, ``splitter``, ``max_bins`` and ``n_jobs``; the fit
    skeleton also honours ``class_weight``, ``warm_start``, ``early_stopping`` (with
    ``validation_fraction``, ``n_iter_no_change``, ``tol``, ``random_state``) and
    ``verbose`` when the subclass has them.
    """

    #: Compiled stumps per boosting round (AdaBoost.M2 has one per class).
    _kernel_per_round = 1

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.input_tags.allow_nan = True  # the stumps learn where missing values go
        tags.classifier_tags.multi_class = self._binary_only_hint() is None
        return tags

    # ------------------------------------------------------------------ hooks
    @abstractmethod
    def _fields(self):
        """``[(attribute, record key, dtype, per-round shape), ...]`` of the fit."""

    @abstractmethod
    def _begin_boosting(self, X, y_enc, sample_weight, search, start=0):
        """The boosting state before round ``start`` (an object ``_boost_round``
        updates in place); ``start > 0`` continues the fitted rounds (warm start)."""

    @abstractmethod
    def _boost_round(self, t, state):
        """Round ``t``: a record (dict with the ``_fields`` keys and ``"last"``, True
        when boosting cannot go on after it), or None to discard the round and stop."""

    @abstractmethod
    def _kernel_stumps(self, fields):
        """``(features, thresholds, nan_right, left, right)`` for the compiled
        predictor from the fitted arrays ``fields`` (attribute name -> array)."""

    @abstractmethod
    def _decision_from(self, F):
        """``decision_function`` from the summed leaf scores F."""

    @abstractmethod
    def _index_from(self, F):
        """Indices into ``classes_`` of the predictions from F."""

    @abstractmethod
    def _proba_from(self, F):
        """``predict_proba`` from F."""

    def _log_proba_from(self, F):
        with np.errstate(divide="ignore"):
            return np.log(self._proba_from(F))

    def _binary_only_hint(self):
        """None when more than two classes are supported, else the advice the error
        for a multi-class target gives."""
        return None

    def _check_target(self, y):
        hint = self._binary_only_hint()
        if hint is not None:
            check_binary_target(y, hint)

    def _check_weights(self, sample_weight, y_enc, classes):
        if not sample_weight.sum() > 0:
            raise ValueError("sample_weight sums to zero: there is nothing to learn from.")

    # ---------------------------------------------------------------- fitting
    @_fit_context(prefer_skip_nested_validation=True)
    def fit(self, X: ArrayLike, y: ArrayLike,
            sample_weight: ArrayLike | None = None) -> BaseStumpBoosting:
        """Fit the boosted stumps.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Training data; NaN marks a missing value, inf is rejected.
        y : array-like of shape (n_samples,)
            Class labels: at least two classes, exactly two for a binary-only
            estimator (which says so in its description).
        sample_weight : array-like of shape (n_samples,), default=None
            Nonnegative weights, to which the initial boosting weights are
            proportional; a zero weight is the same as removing the row. Only their
            ratios matter: multiplying them all by any positive number, however large
            or small, gives the same model.

        Returns
        -------
        self : object
            The fitted estimator.
        """
        return self._fit(X, y, sample_weight)

    def _fit(self, X, y, sample_weight, search=None):
        """The fit skeleton; ``search``: a StumpSearch prepared on these rows, reused
        when it fits this fit exactly (exact splitter, same weighted rows, no
        validation split, no warm start)."""
        warm = bool(getattr(self, "warm_start", False)) and hasattr(self, "n_estimators_")
        X, y = validate_data(
            self, X, y, reset=not warm, dtype=np.float64, ensure_all_finite="allow-nan",
            order="C",
        )
        check_classification_targets(y)
        self._check_target(y)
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
        sample_weight = rescale_sample_weight(sample_weight)
        class_weight = getattr(self, "class_weight", None)
        if class_weight is not None:
            sample_weight = rescale_sample_weight(
                sample_weight * compute_sample_weight(class_weight, y))
        self._check_weights(sample_weight, y_enc, classes)

        self.classes_ = classes
        self.n_classes_ = classes.shape[0]
        if not warm:
            self._init_state()
            if hasattr(self, "random_state"):
                self._split_seed = check_random_state(self.random_state).randint(2**31 - 1)
        elif self._finished or self.n_estimators == self.n_estimators_:
            return self

        train, val = self._train_validation_split(y_enc)
        if search is not None and (
            warm or val is not None or self.splitter != "exact"
            or search.n_samples != X.shape[0]
            or not np.array_equal(search.active, np.flatnonzero(sample_weight > 0))
        ):
            search = None
        self._boost(X, y_enc, sample_weight, train, val, search)
        return self

    def _init_state(self):
        for attr, _, dtype, shape in self._fields():
            setattr(self, attr, np.empty((0,) + shape, dtype=dtype))
        self.n_estimators_ = 0
        self._finished = False
        self._kernel_cache = None
        for attr in ("train_score_", "validation_score_"):
            self.__dict__.pop(attr, None)

    def _train_validation_split(self, y_enc):
        n = y_enc.shape[0]
        if not getattr(self, "early_stopping", False):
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

    def _make_search(self, X, sample_weight):
        return StumpSearch(X, sample_weight, splitter=self.splitter, max_bins=self.max_bins,
                           n_threads=effective_n_threads(self.n_jobs))

    def _rounds(self, X, y_enc, sample_weight, search=None, start=0):
        """Boost on (X, y_enc, sample_weight); yield the record of every kept round.

        The loop of every estimator: ``_begin_boosting`` once, then ``_boost_round``
        for rounds ``start .. n_estimators - 1`` until a round is discarded (None) or
        says it is the last. Sets ``_finished`` when boosting stopped by itself.
        """
        if search is None:
            search = self._make_search(X, sample_weight)
        state = self._begin_boosting(X, y_enc, sample_weight, search, start)
        for t in range(start, self.n_estimators):
            record = self._boost_round(t, state)
            if record is None:
                self._finished = True
                return
            # set before the yield: a caller that stops at the last record never
            # resumes the generator
            self._finished = bool(record["last"])
            yield record
            if record["last"]:
                return

    def _boost(self, X, y_enc, sample_weight, train, val, search=None):
        if train.shape[0] == X.shape[0]:
            Xtr, ytr, swtr = X, y_enc, sample_weight
        else:
            Xtr, ytr, swtr = X[train], y_enc[train], sample_weight[train]
        verbose = getattr(self, "verbose", 0)
        scoring = val is not None
        if scoring or verbose:
            F_tr = self._raw_scores(Xtr)
        if scoring:
            Xval, yval, swval = X[val], y_enc[val], sample_weight[val]
            F_val = self._raw_scores(Xval)
            train_scores = list(getattr(self, "train_score_", [])) or [
                self._neg_log_loss(F_tr, ytr, swtr)]
            val_scores = list(getattr(self, "validation_score_", [])) or [
                self._neg_log_loss(F_val, yval, swval)]

        records = []
        start = time.perf_counter()
        every = 1 if verbose > 1 else max(1, self.n_estimators // 10)
        name = type(self).__name__
        for record in self._rounds(Xtr, ytr, swtr, search, start=self.n_estimators_):
            records.append(record)
            t = self.n_estimators_ + len(records)
            if scoring or verbose:
                stumps = self._kernel_prepared(
                    self._kernel_stumps(self._stack(records[-1:])))
                F_tr += self._kernel_scores(Xtr, stumps)
            if scoring:
                F_val += self._kernel_scores(Xval, stumps)
                train_scores.append(self._neg_log_loss(F_tr, ytr, swtr))
                val_scores.append(self._neg_log_loss(F_val, yval, swval))
            if verbose and (t % every == 0 or record["last"]):
                train_err = np.average(self._index_from(F_tr) != ytr, weights=swtr)
                print(
                    f"[{name}] round {t}/{self.n_estimators}: {self._round_summary(record)}, "
                    f"training error {train_err:.4f}, {time.perf_counter() - start:.2f} s"
                )
            if record["last"]:
                break
            if scoring and should_stop(val_scores, self.n_iter_no_change, self.tol):
                if verbose:
                    print(f"[{name}] early stopping after round {t}")
                break

        self._append(records)
        if scoring:
            self.train_score_ = np.asarray(train_scores)
            self.validation_score_ = np.asarray(val_scores)

    def _round_summary(self, record):
        """The part of a progress line that describes one round's weak learner."""
        return f"stump error {record['eps']:.4f}, alpha {record['alpha']:.4f}"

    def _stack(self, records):
        """The records as per-round arrays, attribute name -> array."""
        return {
            attr: np.asarray([r[key] for r in records], dtype=dtype).reshape(
                (len(records),) + shape)
            for attr, key, dtype, shape in self._fields()
        }

    def _append(self, records):
        for attr, new in self._stack(records).items():
            setattr(self, attr, np.concatenate([getattr(self, attr), new]))
        self.n_estimators_ = getattr(self, self._fields()[0][0]).shape[0]
        self._kernel_cache = None
        self._kernel_cache = self._kernel  # built in fit: predict leaves __dict__ alone

    def _neg_log_loss(self, F, y_enc, sample_weight):
        log_proba = self._log_proba_from(F)
        loss = -log_proba[np.arange(F.shape[0]), y_enc]
        return -float(np.average(loss, weights=sample_weight))

    # ---------------------------------------------------------------- scores
    @property
    def _kernel(self):
        """The fitted rounds as compiled-predictor stumps, built on first use (not
        pickled)."""
        if getattr(self, "_kernel_cache", None) is None:
            self._kernel_cache = self._kernel_prepared(self._kernel_stumps(
                {attr: getattr(self, attr) for attr, *_ in self._fields()}))
        return self._kernel_cache

    def _kernel_prepared(self, stumps):
        # the stumps and both leaves side by side, as the predictor reads them (kept,
        # not rebuilt on every call)
        return (*stumps, leaf_table(stumps[3], stumps[4]))

    def _kernel_scores(self, X, stumps):
        features, thresholds, nan_right, left, right, table = stumps
        if features.shape[0] == 0:
            return np.zeros((X.shape[0], left.shape[1]))
        n_threads = effective_n_threads(self.n_jobs) if X.shape[0] >= _THREADED_ROWS else 1
        return stumps_decision(X, features, thresholds, nan_right, left, right,
                               n_threads=n_threads, table=table)

    def _raw_scores(self, X):
        """The summed leaf scores of the fitted stumps, (n_samples, n_columns)."""
        return self._kernel_scores(X, self._kernel)

    def _staged_raw_scores(self, X):
        X = validate_predict_input(self, X)
        features, thresholds, nan_right, left, right, _ = self._kernel
        sides = stumps_sides(X, features, thresholds, nan_right)
        m = self._kernel_per_round
        F = np.zeros((X.shape[0], left.shape[1]))
        for t in range(self.n_estimators_):
            if m == 1:
                F += np.where(sides[:, t, None], right[t], left[t])
            else:
                block = slice(t * m, (t + 1) * m)
                F += np.where(sides[:, block, None], right[block], left[block]).sum(axis=1)
            yield F

    def __getstate__(self):
        state = dict(super().__getstate__())
        state.pop("_kernel_cache", None)
        return state

    def __sklearn_is_fitted__(self):
        return hasattr(self, "stump_features_") and hasattr(self, "estimator_weights_")

    # -------------------------------------------------------------- prediction
    def _validated_scores(self, X):
        return self._raw_scores(validate_predict_input(self, X))

    @_doc_of_X("The boosted score of every sample.", "Returns", """\
score : ndarray of shape (n_samples,) or (n_samples, n_classes)
    Binary: positive means ``classes_[1]``; otherwise one column per class in
    the order of ``classes_``, the largest for the predicted class. What the
    score is for each estimator is given in its Notes.""", "; NaN marks a missing value")
    def decision_function(self, X: ArrayLike) -> np.ndarray:
        return self._decision_from(self._validated_scores(X))

    @_doc_of_X("Predict class labels.", "Returns", """\
y : ndarray of shape (n_samples,)
    The predicted classes.""")
    def predict(self, X: ArrayLike) -> np.ndarray:
        index = self._index_from(self._validated_scores(X))  # validates before classes_
        return self.classes_[index]

    @_doc_of_X("Class probabilities from the boosted score.", "Returns", """\
proba : ndarray of shape (n_samples, n_classes)
    Rows sum to 1, columns in the order of ``classes_``; the argmax agrees with
    :meth:`predict`. The mapping from scores is given in the estimator's Notes.""")
    def predict_proba(self, X: ArrayLike) -> np.ndarray:
        return self._proba_from(self._validated_scores(X))

    @_doc_of_X("Logarithm of :meth:`predict_proba`.", "Returns", """\
log_proba : ndarray of shape (n_samples, n_classes)
    Log class probabilities (``-inf`` where a probability is 0).""")
    def predict_log_proba(self, X: ArrayLike) -> np.ndarray:
        return self._log_proba_from(self._validated_scores(X))

    @_doc_of_X("Decision function after each round, in one cumulative pass over the "
               "stumps.", "Yields", """\
score : ndarray of shape (n_samples,) or (n_samples, n_classes)
    :meth:`decision_function` of the first ``t`` rounds,
    ``t = 1 .. n_estimators_``.""")
    def staged_decision_function(self, X):
        for F in self._staged_raw_scores(X):
            yield self._decision_from(F.copy())

    @_doc_of_X("Predicted classes after each round.", "Yields", """\
y : ndarray of shape (n_samples,)
    Predictions of the first ``t`` rounds.""")
    def staged_predict(self, X):
        for F in self._staged_raw_scores(X):
            yield self.classes_[self._index_from(F)]

    @_doc_of_X("Class probabilities after each round.", "Yields", """\
proba : ndarray of shape (n_samples, n_classes)
    Probabilities of the first ``t`` rounds.""")
    def staged_predict_proba(self, X):
        for F in self._staged_raw_scores(X):
            yield self._proba_from(F)

    def staged_score(self, X, y, sample_weight=None):
        """Accuracy after each round.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Input samples.
        y : array-like of shape (n_samples,)
            True labels.
        sample_weight : array-like of shape (n_samples,), default=None
            Sample weights (only their ratios matter).

        Yields
        ------
        score : float
            Accuracy of the first ``t`` rounds.
        """
        y = np.asarray(y)
        if sample_weight is not None:
            sample_weight = rescale_sample_weight(np.asarray(sample_weight, dtype=float))
        for pred in self.staged_predict(X):
            yield float(np.average(pred == y, weights=sample_weight))

    @property
    def feature_importances_(self):
        """The contribution ratio of Stein et al.: each feature's share of ``sum |alpha_t|``.

        Sums to 1 unless every stump is constant (then all zeros).
        """
        check_is_fitted(self)
        return self._feature_contributions()

    def _feature_contributions(self):
        """The contribution ratio of the fitted weak learners (stumps here)."""
        return _stump_contributions(self.stump_features_, self.estimator_weights_,
                                    self.n_features_in_)
