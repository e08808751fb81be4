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
so every threshold of a feature is scored from prefix sums of the class weights along
the feature's sorted order (exact splitter) or over its bins (hist splitter), taken
from the prepared :class:`~skboostrange._stumps.StumpSearch`. The search is vectorised
numpy over blocks of features: one gather and one cumulative sum per entry and round.
"""

import numpy as np

from skboostrange._stumps import best_index

__all__ = []

#: Entries (features x rows) scored at once by the exact search: a block's arrays
#: stay in the processor's cache between the element-wise passes.
_BLOCK_ENTRIES = 1 << 17

#: The smallest normal double.
_TINY_NORMAL = float(np.finfo(np.float64).tiny)


def side_loss(pos, neg, algorithm):
    """One side's share of the criterion: ``2 sqrt(W+ W-)`` (real) or
    ``4 W+ W- / (W+ + W-)`` (gentle, the weighted squared error of the side's mean).

    Prefix sums may round a zero weight to about -1e-17; such products are clipped
    to 0. Works in place on one temporary (the search calls it on cache-sized blocks).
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


def _split_losses(Lp, Ln, Vp, Vn, Np, Nn, algorithm):
    """Losses with NaN left and with NaN right; left prefix sums (b, P), totals (b,)."""
    Rp, Rn = Vp[:, None] - Lp, Vn[:, None] - Ln
    nan_left = (side_loss(Lp + Np[:, None], Ln + Nn[:, None], algorithm)
                + side_loss(Rp, Rn, algorithm))
    nan_right = (side_loss(Lp, Ln, algorithm)
                 + side_loss(Rp + Np[:, None], Rn + Nn[:, None], algorithm))
    return nan_left, nan_right


class _Candidates:
    """Per feature: the best loss, its position, and the sums needed to place NaN."""

    def __init__(self, d):
        self.loss = np.full(d, np.inf)
        self.pos = np.zeros(d, dtype=np.intp)
        self.left = np.zeros((d, 2))   # prefix sums (W+, W-) at the best position
        self.valid = np.zeros((d, 2))  # totals of the non-NaN rows
        self.nan = np.zeros((d, 2))    # totals of the NaN rows

    def score_block(self, J, Lp, Ln, ok, Vp, Vn, Np, Nn, algorithm, tol):
        """Score every position of the features ``J`` (a slice); ``ok`` marks the
        positions that are thresholds."""
        if (Np > 0).any() or (Nn > 0).any():
            loss = side_loss(Lp + Np[:, None], Ln + Nn[:, None], algorithm)
        else:
            loss = side_loss(Lp, Ln, algorithm)
        loss += side_loss(Vp[:, None] - Lp, Vn[:, None] - Ln, algorithm)
        has_nan = np.flatnonzero((Np > 0) | (Nn > 0))
        if has_nan.size:
            nan_left, nan_right = _split_losses(Lp[has_nan], Ln[has_nan], Vp[has_nan],
                                                Vn[has_nan], Np[has_nan], Nn[has_nan],
                                                algorithm)
            loss[has_nan] = np.minimum(nan_left, nan_right)
        loss[~ok] = np.inf
        best = loss.min(axis=1)
        # the lowest threshold within the tolerance of the feature's best
        pos = np.argmax(loss <= best[:, None] + tol, axis=1)
        rows = np.arange(loss.shape[0])
        self.loss[J] = best
        self.pos[J] = pos
        self.left[J] = np.column_stack([Lp[rows, pos], Ln[rows, pos]])
        self.valid[J] = np.column_stack([Vp, Vn])
        self.nan[J] = np.column_stack([Np, Nn])

    def nan_goes_right(self, j, algorithm):
        """At feature j's best position: does NaN go right (strictly lower loss)?
        None when the feature's NaN rows carry no weight."""
        if not self.nan[j].any():
            return None
        (lp, ln), (vp, vn), (np_, nn) = self.left[j], self.valid[j], self.nan[j]
        nan_left, nan_right = _split_losses(np.array([[lp]]), np.array([[ln]]),
                                            np.array([vp]), np.array([vn]),
                                            np.array([np_]), np.array([nn]), algorithm)
        return bool(nan_right[0, 0] < nan_left[0, 0])


def _midpoint(a, b):
    # the engine's threshold rule: a <= thr < b in floating point
    m = a + (b - a) * 0.5
    return a if m >= b else m


def _exact_search(search, wpos, wneg, algorithm, tol):
    order, boundary, n_valid = search._order, search._boundary, search._n_valid
    d, m = order.shape
    cand = _Candidates(d)
    if m < 2:
        return cand, None
    wz = wpos + 1j * wneg
    positions = np.arange(m - 1)
    step = max(1, _BLOCK_ENTRIES // m)
    for j0 in range(0, d, step):
        J = slice(j0, min(d, j0 + step))
        z = wz[order[J]]  # one gather of both class weights
        np.cumsum(z, axis=1, out=z)
        nv = n_valid[J]
        rows = np.arange(z.shape[0])
        V = np.where(nv > 0, z[rows, np.maximum(nv - 1, 0)], 0.0)
        N = np.where(nv < m, z[:, -1] - V, 0.0)
        L = z[:, :-1]
        ok = boundary[J, :-1].view(bool) & (positions[None, :] < (nv - 1)[:, None])
        cand.score_block(J, L.real, L.imag, ok, V.real, V.imag, N.real, N.imag,
                         algorithm, tol)

    def threshold(j):
        p = cand.pos[j]
        return _midpoint(float(search._xs[j, p]), float(search._xs[j, p + 1]))

    return cand, threshold


def hist_codes(search, y01):
    """Per feature, ``2 * bin + y`` of the weighted rows (uint16): one bincount per
    feature and round gives both classes' histograms."""
    binned = search._binned if search._all_active else search._binned[:, search._rows]
    y = y01 if search._all_active else y01[search._rows]
    return binned.astype(np.uint16) * 2 + y.astype(np.uint16)


def _hist_search(search, w, codes, algorithm, tol):
    d = search.n_features
    wa = w if search._all_active else w[search._rows]
    H = np.empty((d, 256, 2))
    for j in range(d):
        H[j] = np.bincount(codes[j], weights=wa, minlength=512).reshape(256, 2)
    C = np.cumsum(H[:, :255], axis=1)  # bins 0..254 hold values, 255 holds NaN
    L, V, N = C[:, :254], C[:, 254], H[:, 255]
    ok = (search._nonempty[:, :254].view(bool)
          & (np.arange(254)[None, :] < search._last_bin[:, None]))
    cand = _Candidates(d)
    # class column 1 is y = +1, column 0 is y = -1
    cand.score_block(slice(0, d), L[..., 1], L[..., 0], ok, V[:, 1], V[:, 0], N[:, 1],
                     N[:, 0], algorithm, tol)

    def threshold(j):
        return float(search.bin_edges[j, cand.pos[j]])

    return cand, threshold


def confidence_stump(search, w, y01, algorithm, codes=None):
    """The best confidence-rated split for weights ``w`` (summing to 1) and y in {0, 1}.

    Ties: the lower loss within ``search.rtol``, then the lowest feature, then the
    lowest threshold; NaN goes to the side that gives the strictly lower loss (left on
    a tie), or, when the feature's NaN rows carry no weight, to the side with more
    weight, as in discrete AdaBoost. ``codes``: :func:`hist_codes` for the hist
    splitter.

    Returns
    -------
    feature, threshold, nan_right, loss
        ``feature == -1`` (a constant stump) when no feature has a threshold; ``loss``
        is the criterion of the split (the constant stump's for feature -1).
    """
    wpos = np.where(y01 == 1, w, 0.0)
    wneg = w - wpos
    tol = search.rtol * float(w.sum())
    if search.splitter == "exact":
        cand, threshold = _exact_search(search, wpos, wneg, algorithm, tol)
    else:
        cand, threshold = _hist_search(search, w, codes, algorithm, tol)
    j = best_index(-cand.loss, tol)
    if j < 0:
        ra = search.active
        loss = float(side_loss(np.array([wpos[ra].sum()]), np.array([wneg[ra].sum()]),
                               algorithm)[0])
        return -1, np.nan, False, loss
    thr = threshold(j)
    nan_r = cand.nan_goes_right(j, algorithm)
    if nan_r is None:
        nan_r = bool(search.heavier_side([j], [thr], w)[0])
    return j, thr, nan_r, float(cand.loss[j])
