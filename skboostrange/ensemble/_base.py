"""Pieces shared by the boosting estimators: threads, input checks, the fast predict path."""

import os

import numpy as np
from sklearn.utils.validation import check_is_fitted, validate_data

from skboostrange._stumps import best_index
from skboostrange.ensemble._importance import _stump_contributions

__all__ = []


def effective_n_threads(n_jobs):
    """Threads for the compiled kernels.

    ``None`` means every core available to the process, as scikit-learn's OpenMP
    estimators do (the kernels' results do not depend on the thread count);
    ``-1`` too; ``-k`` leaves ``k - 1`` cores free.
    """
    try:
        n_cpu = len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        n_cpu = os.cpu_count() or 1
    if n_jobs is None:
        return n_cpu
    if n_jobs < 0:
        return max(1, n_cpu + 1 + n_jobs)
    return int(n_jobs)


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


class StumpEnsembleMixin:
    """What every boosted-stump classifier shares, given ``staged_predict`` and the
    fitted ``stump_features_`` and ``estimator_weights_``."""

    def __sklearn_tags__(self):
        # the stumps learn where missing values go
        tags = super().__sklearn_tags__()
        tags.input_tags.allow_nan = True
        return tags

    def staged_score(self, X, y, sample_weight=None):
        """Accuracy after each round.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Input samples.
        y : array-like of shape (n_samples,)
            True labels.
        sample_weight : array-like of shape (n_samples,), default=None
            Sample weights.

        Yields
        ------
        score : float
            Accuracy of the first ``t`` rounds.
        """
        y = np.asarray(y)
        for pred in self.staged_predict(X):
            yield float(np.average(pred == y, weights=sample_weight))

    @property
    def feature_importances_(self):
        """The contribution ratio of Stein et al.: each feature's share of ``sum |alpha_t|``.

        Sums to 1 unless every stump is constant (then all zeros).
        """
        check_is_fitted(self)
        return _stump_contributions(self.stump_features_, self.estimator_weights_,
                                    self.n_features_in_)
