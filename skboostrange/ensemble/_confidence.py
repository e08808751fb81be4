"""Confidence-rated stumps: the weak learners of Real and Gentle AdaBoost.

A confidence-rated stump splits the samples in two sides (one feature, one threshold,
a side for NaN) and outputs a real number on each. With ``W+`` and ``W-`` the weights of
the positive (``y = +1``) and negative samples on a side (normalised weights, summing
to 1 over both sides):

- Real AdaBoost (Friedman, Hastie & Tibshirani 2000, Algorithm 2; the domain-
  partitioning hypotheses of Schapire & Singer 1999) outputs half the log-odds
  ``0.5 ln((W+ + e) / (W- + e))`` and picks the split minimising the normaliser
  ``Z = 2 sum_sides sqrt(W+ W-)``;
- Gentle AdaBoost (Algorithm 4) outputs the weighted mean of y,
  ``(W+ - W-) / (W+ + W-)``, and picks the split minimising the weighted squared
  error ``sum_sides 4 W+ W- / (W+ + W-)``.

Both criteria are sums over the sides of a function of the side's two class weights,
so every threshold of a feature is scored from running sums of the class weights along
the feature's sorted order (exact splitter) or over its bins (hist splitter): the
compiled :meth:`~skboostrange._stumps.StumpSearch.confidence` does it in one pass per
feature, and this module picks the winning feature and the stump's outputs.
"""

import numpy as np

from skboostrange._stumps import best_index

__all__ = []

#: The smallest normal double.
_TINY_NORMAL = float(np.finfo(np.float64).tiny)


def side_loss(pos, neg, algorithm):
    """One side's share of the criterion: ``2 sqrt(W+ W-)`` (real) or
    ``4 W+ W- / (W+ + W-)`` (gentle, the weighted squared error of the side's mean).

    Prefix sums may round a zero weight to about -1e-17; such products are clipped
    to 0.
    """
    out = np.multiply(pos, neg)
    np.maximum(out, 0.0, out=out)
    if algorithm == "real":
        np.sqrt(out, out=out)
        out *= 2.0
        return out
    tot = np.add(pos, neg)
    np.maximum(tot, _TINY_NORMAL, out=tot)  # an empty side: 0 / tiny = 0
    out *= 4.0
    out /= tot
    return out


def leaf_outputs(sums, algorithm, smoothing):
    """Outputs of the two sides from ``sums[side, class]`` (class 0: y = -1)."""
    neg, pos = sums[:, 0], sums[:, 1]
    if algorithm == "real":
        return 0.5 * np.log((pos + smoothing) / (neg + smoothing))
    tot = pos + neg
    return np.divide(pos - neg, tot, out=np.zeros(2), where=tot > 0)


def hist_codes(search, y01):
    """Kept for the callers that prepare per-fit data for the hist splitter: the
    compiled search needs nothing beyond the class weights, so this returns None."""
    return None


def confidence_stump(search, w, y01, algorithm, codes=None):
    """The best confidence-rated split for weights ``w`` (summing to 1) and y in {0, 1}.

    Ties: the lower loss within ``search.rtol``, then the lowest feature, then the
    lowest threshold; NaN goes to the side that gives the strictly lower loss (left on
    a tie), or, when the feature's NaN rows carry no weight, to the side with more
    weight, as in discrete AdaBoost. ``codes`` is unused (see :func:`hist_codes`).

    Returns
    -------
    feature, threshold, nan_right, loss
        ``feature == -1`` (a constant stump) when no feature has a threshold; ``loss``
        is the criterion of the split (the constant stump's for feature -1).
    """
    wpos = np.where(y01 == 1, w, 0.0)
    wneg = w - wpos
    splits = search.confidence(wpos, wneg, algorithm)
    j = best_index(-splits.loss, splits.tol)
    if j < 0:
        ra = search.active
        loss = float(side_loss(np.array([wpos[ra].sum()]), np.array([wneg[ra].sum()]),
                               algorithm)[0])
        return -1, np.nan, False, loss
    thr = float(splits.threshold[j])
    if splits.nan_weighted[j]:
        nan_r = bool(splits.nan_right[j])
    else:
        nan_r = bool(search.heavier_side([j], [thr], w)[0])
    return j, thr, nan_r, float(splits.loss[j])
