"""Weighted least-squares regression trees of a fixed depth, grown on a StumpSearch.

The weak learner of Gentle AdaBoost with trees: a tree of depth ``D`` fitted to
y in {-1, +1} by weighted least squares, stored complete in heap order (split nodes
``0 .. 2**D - 2``, the children of node ``h`` are ``2h + 1`` and ``2h + 2``; leaves
``0 .. 2**D - 1`` below them). A node that does not split has feature -1 and sends
every row left, so its right subtree is never reached and its left subtree repeats
it. With the exact splitter each level is searched in one compiled pass per feature
(:func:`skboostrange._stumps._trees.tree_level_exact`); the histogram splitter grows
the whole tree in one compiled call (:func:`skboostrange._stumps._trees.grow_hist_tree`)
unless its histograms would exceed ``HIST_MEMORY``.
"""

from dataclasses import dataclass

import numpy as np

from skboostrange._stumps import _trees
from skboostrange._stumps._search import best_index

__all__ = ["RegressionTree", "grow_gentle_tree", "kernel_trees", "trees_decision",
           "trees_leaves"]

#: Bytes of histograms the histogram splitter may hold at once. A level of m nodes
#: takes ``n_features * m * 6 KiB``; the sibling subtraction keeps two levels, so deep
#: trees on many features (2**11 nodes x 300 features would be 3.7 GiB) build each
#: level directly instead, a block of features at a time within this budget.
HIST_MEMORY = 256 * 2**20

#: Bytes of one node's histogram of one feature: 256 bins of (W+, W-, rows).
_HIST_BYTES = 256 * 3 * 8


@dataclass
class RegressionTree:
    """One fitted tree.

    Attributes
    ----------
    features, thresholds, nan_right : ndarray of shape (2**depth - 1,)
        The split nodes in heap order (feature -1: no split, every row goes left).
    values : ndarray of shape (2**depth,)
        The weighted mean of y in {-1, +1} of every leaf's training rows (0 for a leaf
        no row reaches).
    gains : ndarray of shape (2**depth - 1,)
        The decrease of the weighted squared error at every split node (0 for none).
    leaf_of_row : ndarray of shape (n_samples,)
        The leaf of every training row (0 for rows without sample weight).
    """

    features: np.ndarray
    thresholds: np.ndarray
    nan_right: np.ndarray
    values: np.ndarray
    gains: np.ndarray
    leaf_of_row: np.ndarray


def _node_loss(pos, neg):
    tot = pos + neg
    return np.divide(4.0 * np.maximum(pos * neg, 0.0), tot, out=np.zeros_like(tot),
                     where=tot > 0)


def grow_gentle_tree(search, w, y01, max_depth, min_samples_leaf):
    """The weighted least-squares tree of depth ``max_depth`` for weights ``w``.

    Parameters
    ----------
    search : StumpSearch
        Rows without sample weight in it are outside the tree. With the exact
        splitter thresholds are midpoints between consecutive distinct values of the
        node's rows; with the histogram splitter they are the upper edges of the
        node's non-empty bins.
    w : ndarray of shape (n_samples,)
        Nonnegative boosting weights (their scale does not matter).
    y01 : ndarray of shape (n_samples,)
        Classes in {0, 1} (y = -1 and y = +1).
    max_depth : int
        At least 1 (a depth-1 tree is a stump).
    min_samples_leaf : int
        The fewest training rows on either side of a split.

    Returns
    -------
    RegressionTree

    Notes
    -----
    A node splits where the best split lowers its weighted squared error by more than
    the search's tolerance ``rtol * sum(w)``; among splits within that tolerance of
    each other, the lowest feature wins, and within a feature the lowest threshold.
    """
    n = search.n_samples
    active = search.active
    w = np.asarray(w, dtype=np.float64)
    w2 = np.empty((n, 2))
    np.multiply(w, y01 == 1, out=w2[:, 0])
    np.subtract(w, w2[:, 0], out=w2[:, 1])
    # the same sums over all rows as over the active ones when every row is active,
    # without copying them out
    wa, w2a = (w, w2) if search._all_active else (w[active], w2[active])
    tol = search.rtol * float(wa.sum())
    tot = np.array([[w2a[:, 0].sum(), w2a[:, 1].sum(), float(active.size)]])
    n_inner = 2**max_depth - 1
    features = np.full(n_inner, -1, dtype=np.intp)
    thresholds = np.full(n_inner, np.nan)
    nan_right = np.zeros(n_inner, dtype=bool)
    gains = np.zeros(n_inner)
    if search._all_active:
        node = np.zeros(n, dtype=np.int32)
    else:
        node = np.full(n, -1, dtype=np.int32)
        node[active] = 0
    d = search.n_features
    hist = search.splitter == "hist"
    # the sibling subtraction holds the histograms of two levels, the deepest searched
    # one of 2**(max_depth - 1) nodes
    subtract = hist and 1.5 * d * 2**(max_depth - 1) * _HIST_BYTES <= HIST_MEMORY
    if subtract:
        # the whole tree in one compiled call: the root's histograms, then at every
        # level the smaller child's of each split and its sibling's as the parent's
        # minus it (the subtraction of LightGBM and scikit-learn's histogram
        # boosting), so a level below the root reads at most half of the rows
        nan_right = np.zeros(n_inner, dtype=np.uint8)
        values = np.empty(2**max_depth)
        _trees.grow_hist_tree(search._binned, search.bin_edges, search.n_bin_edges,
                              active, w2, tot[0], max_depth, float(min_samples_leaf),
                              tol, search.n_threads, features, thresholds, nan_right,
                              gains, values, node)
        return RegressionTree(features, thresholds, nan_right.view(bool), values, gains,
                              np.maximum(node, 0).astype(np.intp))
    for level in range(max_depth):
        m = 2**level
        loss = np.empty((d, m))
        thr = np.empty((d, m))
        nr = np.empty((d, m), dtype=np.uint8)
        if hist:
            _direct_hist_level(search, node, w2, tot, float(min_samples_leaf), tol, loss,
                               thr, nr)
        elif search._order.shape[1] >= 2:
            _trees.tree_level_exact(search._xs, search._order, search._n_valid, node, w2,
                                    tot, float(min_samples_leaf), tol, search.n_threads,
                                    loss, thr, nr)
        else:
            loss.fill(np.inf)
        own = _node_loss(tot[:, 0], tot[:, 1])
        lf = np.full(m, -1, dtype=np.intp)
        lt = np.full(m, np.nan)
        lr = np.zeros(m, dtype=np.uint8)
        for k in range(m):
            j = best_index(-loss[:, k], tol)
            if j < 0 or not loss[j, k] < own[k] - tol:
                continue
            h = m - 1 + k
            lf[k], lt[k], lr[k] = j, thr[j, k], nr[j, k]
            features[h], thresholds[h], nan_right[h] = j, lt[k], bool(lr[k])
            gains[h] = own[k] - loss[j, k]
        # every row moves to its child, 2k or 2k + 1, and the children's sums are taken
        tot = np.zeros((2 * m, 3))
        if hist:
            # the split's bin: its threshold is that bin's upper edge
            sb = np.array([np.searchsorted(search.bin_edges[j, :search.n_bin_edges[j]], t)
                           if j >= 0 else 0 for j, t in zip(lf, lt)], dtype=np.intp)
            _trees.route_rows_binned(search._binned, active, node, lf, sb, lr, w2, tot)
        else:
            _trees.route_rows(np.ascontiguousarray(search.X, dtype=np.float64), active,
                              node, lf, lt, lr, w2, tot)
    pos, neg = tot[:, 0], tot[:, 1]
    values = np.divide(pos - neg, pos + neg, out=np.zeros(2**max_depth),
                       where=(pos + neg) > 0)
    leaf = np.maximum(node, 0).astype(np.intp)
    return RegressionTree(features, thresholds, nan_right, values, gains, leaf)


def kernel_trees(features, thresholds, nan_right, values):
    """The fitted arrays as the compiled predictor takes them.

    A node that does not split (feature -1) becomes "feature 0 > +inf, NaN left":
    every row still goes left, and the predictor needs no branch for it.
    """
    features = np.asarray(features)
    none = features < 0
    return (np.ascontiguousarray(np.where(none, 0, features), dtype=np.intp),
            np.ascontiguousarray(np.where(none, np.inf, thresholds), dtype=np.float64),
            np.ascontiguousarray(np.where(none, False, nan_right), dtype=np.uint8),
            np.ascontiguousarray(values, dtype=np.float64))


def _direct_hist_level(search, node, w2, tot, min_leaf, tol, loss, thr, nr):
    """A level's splits from histograms built over all its rows, a block of features at
    a time so that the block's histograms fit in ``HIST_MEMORY``."""
    d, m = search.n_features, tot.shape[0]
    block = max(1, int(HIST_MEMORY // (m * _HIST_BYTES)))
    slot = np.arange(m, dtype=np.int32)
    for j0 in range(0, d, block):
        j1 = min(d, j0 + block)
        H = np.empty((j1 - j0, m, 256, 3))
        _trees.hist_build(search._binned[j0:j1], search.active, node, slot, w2, H,
                          search.n_threads)
        _trees.hist_splits(H, search.bin_edges[j0:j1], search.n_bin_edges[j0:j1], tot,
                           min_leaf, tol, search.n_threads, loss[j0:j1], thr[j0:j1],
                           nr[j0:j1])


def trees_decision(X, features, thresholds, nan_right, values, n_threads=1):
    """Summed leaf values of trees stored as (T, 2**depth - 1) and (T, 2**depth)."""
    return _trees.trees_decision(np.ascontiguousarray(X, dtype=np.float64),
                                 *kernel_trees(features, thresholds, nan_right, values),
                                 n_threads)


def trees_leaves(X, features, thresholds, nan_right, n_threads=1):
    """(n, T) leaf index of every row in every tree."""
    f, th, nr, _ = kernel_trees(features, thresholds, nan_right, np.zeros((0, 0)))
    depth = int(np.log2(f.shape[1] + 1))
    return _trees.trees_leaves(X, f, th, nr, depth, n_threads)
