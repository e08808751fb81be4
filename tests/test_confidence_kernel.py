"""The compiled confidence-rated split search (StumpSearch.confidence) against numpy.

Two references: the vectorised numpy formulation of the same search (prefix sums by
cumulative sums, the criterion element-wise, the lowest position within the tolerance
of the minimum), which the kernel must reproduce bit for bit, and a brute force that
scores every threshold and NaN side of a feature from plain masked sums of X.
"""

import numpy as np
import pytest

from skboostrange._stumps import StumpSearch
from skboostrange._stumps._search import SMALL_PROBLEM

CRITERIA = ["real", "gentle"]
TINY = float(np.finfo(np.float64).tiny)


def side_loss(pos, neg, criterion):
    out = np.maximum(pos * neg, 0.0)
    if criterion == "real":
        return 2.0 * np.sqrt(out)
    return out * 4.0 / np.maximum(pos + neg, TINY)


def _score(Lp, Ln, ok, Vp, Vn, Np, Nn, criterion, tol):
    """Vectorised scores of every position; per feature the best, its position (the
    lowest within tol) and whether NaN goes right there."""
    Rp, Rn = Vp[:, None] - Lp, Vn[:, None] - Ln
    plain = side_loss(Lp, Ln, criterion) + side_loss(Rp, Rn, criterion)
    nan_left = (side_loss(Lp + Np[:, None], Ln + Nn[:, None], criterion)
                + side_loss(Rp, Rn, criterion))
    nan_right = (side_loss(Lp, Ln, criterion)
                 + side_loss(Rp + Np[:, None], Rn + Nn[:, None], criterion))
    has_nan = (Np > 0) | (Nn > 0)
    loss = np.where(has_nan[:, None], np.minimum(nan_left, nan_right), plain)
    loss[~ok] = np.inf
    best = loss.min(axis=1)
    pos = np.argmax(loss <= best[:, None] + tol, axis=1)
    rows = np.arange(loss.shape[0])
    right = has_nan & (nan_right[rows, pos] < nan_left[rows, pos])
    left = np.column_stack([Lp[rows, pos], Ln[rows, pos]])
    return best, pos, right, left


def vectorised_reference(search, wpos, wneg, criterion):
    """(loss, threshold, nan_right, sums) of the vectorised numpy formulation."""
    tol = search.rtol * float((wpos + wneg).sum())
    d = search.n_features
    if search.splitter == "exact":
        order, m = search._order, search._order.shape[1]
        if m < 2:
            return np.full(d, np.inf), np.full(d, np.nan), np.zeros(d, bool), None
        nv = search._n_valid
        rows = np.arange(d)
        zp, zn = np.cumsum(wpos[order], axis=1), np.cumsum(wneg[order], axis=1)
        Vp = np.where(nv > 0, zp[rows, np.maximum(nv - 1, 0)], 0.0)
        Vn = np.where(nv > 0, zn[rows, np.maximum(nv - 1, 0)], 0.0)
        Np = np.where(nv < m, zp[:, -1] - Vp, 0.0)
        Nn = np.where(nv < m, zn[:, -1] - Vn, 0.0)
        ok = (search._boundary[:, :-1].view(bool)
              & (np.arange(m - 1)[None, :] < (nv - 1)[:, None]))
        best, pos, right, left = _score(zp[:, :-1], zn[:, :-1], ok, Vp, Vn, Np, Nn,
                                        criterion, tol)
        a, b = search._xs[rows, pos], search._xs[rows, np.minimum(pos + 1, m - 1)]
        mid = a + (b - a) * 0.5
        thr = np.where(mid >= b, a, mid)
    else:
        binned = search._binned if search._all_active else search._binned[:, search._rows]
        ra = np.arange(search.n_samples) if search._all_active else search._rows
        H = np.empty((d, 256, 2))
        for j in range(d):
            H[j, :, 0] = np.bincount(binned[j], weights=wpos[ra], minlength=256)
            H[j, :, 1] = np.bincount(binned[j], weights=wneg[ra], minlength=256)
        C = np.cumsum(H[:, :255], axis=1)
        ok = (search._nonempty[:, :254].view(bool)
              & (np.arange(254)[None, :] < search._last_bin[:, None]))
        best, pos, right, left = _score(C[:, :254, 0], C[:, :254, 1], ok, C[:, 254, 0],
                                        C[:, 254, 1], H[:, 255, 0], H[:, 255, 1],
                                        criterion, tol)
        thr = search.bin_edges[np.arange(d), pos]
        Vp, Vn, Np, Nn = C[:, 254, 0], C[:, 254, 1], H[:, 255, 0], H[:, 255, 1]
    found = np.isfinite(best)
    thr = np.where(found, thr, np.nan)
    sums = np.column_stack([np.where(found[:, None], left, 0.0), Vp, Vn, Np, Nn])
    return best, thr, right & found, sums


def brute_force(X, sw, wpos, wneg, criterion, thresholds):
    """Per feature, the criterion of every candidate threshold (rows with sample weight
    only), NaN on its better side: list of (thresholds, losses)."""
    out = []
    keep = sw > 0
    for j in range(X.shape[1]):
        x = X[keep, j]
        p, n = wpos[keep], wneg[keep]
        nan = np.isnan(x)
        ts = thresholds(j, x[~nan])
        losses = []
        for t in ts:
            best = np.inf
            for nan_right in (False, True):
                right = np.where(nan, nan_right, x > t)
                loss = sum(side_loss(p[right == s].sum(), n[right == s].sum(), criterion)
                           for s in (False, True))
                best = min(best, loss)
            losses.append(best)
        out.append((np.array(ts), np.array(losses)))
    return out


def random_problem(seed, n=60, d=7, nan=True):
    """Ties (rounded values), NaN, zero sample weights, zero boosting weights, a
    constant and an all-NaN feature, features differing only by NaN count."""
    rng = np.random.default_rng(seed)
    X = np.round(rng.normal(size=(n, d)), int(rng.integers(0, 3)))
    X[:, 2] = 1.5  # constant
    if nan:
        X[rng.random((n, d)) < 0.2] = np.nan
        X[:, 3] = np.nan
        X[rng.random(n) < 0.05, 4] = np.nan
    sw = rng.uniform(0.5, 2.0, n)
    sw[rng.random(n) < 0.1] = 0.0
    y = rng.random(n) < 0.4
    w = rng.exponential(size=n) * (sw > 0)
    w[rng.random(n) < 0.1] = 0.0  # zero boosting weight on a weighted row
    w /= w.sum()
    wpos = np.where(y, w, 0.0)
    return X, sw, wpos, w - wpos


def _assert_same(splits, ref):
    loss, thr, right, sums = ref
    np.testing.assert_array_equal(splits.loss, loss)
    np.testing.assert_array_equal(splits.threshold, thr)
    np.testing.assert_array_equal(splits.nan_right, right)
    if sums is not None:
        np.testing.assert_array_equal(splits.sums, sums)


@pytest.mark.parametrize("criterion", CRITERIA)
@pytest.mark.parametrize("splitter", ["exact", "hist"])
@pytest.mark.parametrize("seed", range(12))
def test_bit_for_bit_the_vectorised_search(criterion, splitter, seed):
    nan = seed % 3 != 0
    X, sw, wpos, wneg = random_problem(seed, nan=nan)
    max_bins = 8 if seed % 2 else 255  # few bins: quantile edges
    search = StumpSearch(X, sw, splitter=splitter, max_bins=max_bins)
    splits = search.confidence(wpos, wneg, criterion)
    _assert_same(splits, vectorised_reference(search, wpos, wneg, criterion))
    assert splits.tol == search.rtol * (wpos + wneg).sum()
    none = [2, 3] if nan else [2]  # the constant and the all-NaN feature
    assert np.isinf(splits.loss[none]).all() and np.isnan(splits.threshold[none]).all()
    assert np.isfinite(splits.loss[[0, 1]]).all()


def _midpoints(j, vals):
    u = np.unique(vals)
    mid = u[:-1] + (u[1:] - u[:-1]) * 0.5
    return np.where(mid >= u[1:], u[:-1], mid)


@pytest.mark.parametrize("criterion", CRITERIA)
@pytest.mark.parametrize("seed", range(6))
def test_against_brute_force(criterion, seed):
    X, sw, wpos, wneg = random_problem(seed + 100, n=45, d=5)
    for splitter in ("exact", "hist"):
        search = StumpSearch(X, sw, splitter=splitter, max_bins=6)
        splits = search.confidence(wpos, wneg, criterion)

        def thresholds(j, vals):
            if splitter == "exact":
                return _midpoints(j, vals)
            # the hist splitter's thresholds: edges with weighted values on both sides
            e = search.bin_edges[j, :search.n_bin_edges[j]]
            return [t for t in e if (vals <= t).any() and (vals > t).any()]

        for j, (ts, losses) in enumerate(brute_force(X, sw, wpos, wneg, criterion,
                                                     thresholds)):
            if ts.size == 0:
                assert splits.loss[j] == np.inf
                continue
            np.testing.assert_allclose(splits.loss[j], losses.min(), rtol=1e-12,
                                       atol=1e-15)
            k = int(np.flatnonzero(ts == splits.threshold[j])[0])
            # the lowest threshold within the tolerance of the best
            assert losses[k] <= losses.min() + splits.tol + 1e-14
            assert np.all(losses[:k] > losses.min() + splits.tol - 1e-14)


@pytest.mark.parametrize("criterion", CRITERIA)
def test_sums_and_nan_side_at_the_threshold(criterion):
    X, sw, wpos, wneg = random_problem(7, n=80, d=6)
    search = StumpSearch(X, sw)
    splits = search.confidence(wpos, wneg, criterion)
    act = sw > 0
    for j in np.flatnonzero(np.isfinite(splits.loss)):
        x, t = X[act, j], splits.threshold[j]
        p, n = wpos[act], wneg[act]
        nan = np.isnan(x)
        left = ~nan & (x <= t)
        expect = [p[left].sum(), n[left].sum(), p[~nan].sum(), n[~nan].sum(),
                  p[nan].sum(), n[nan].sum()]
        np.testing.assert_allclose(splits.sums[j], expect, rtol=1e-12, atol=1e-16)
        assert splits.nan_weighted[j] == (p[nan].sum() + n[nan].sum() > 0)
        if splits.nan_weighted[j]:
            lp, ln, vp, vn, np_, nn = splits.sums[j]
            at_left = side_loss(lp + np_, ln + nn, criterion) + side_loss(vp - lp, vn - ln,
                                                                         criterion)
            at_right = side_loss(lp, ln, criterion) + side_loss(vp - lp + np_,
                                                                vn - ln + nn, criterion)
            assert splits.nan_right[j] == (at_right < at_left)
            assert splits.loss[j] == min(at_left, at_right)
        else:
            assert not splits.nan_right[j]


@pytest.mark.parametrize("criterion", CRITERIA)
@pytest.mark.parametrize("splitter", ["exact", "hist"])
def test_mirrored_ties_pick_the_lowest_threshold(criterion, splitter):
    # a palindromic label sequence: thresholds p and n - 2 - p have the same criterion
    # mathematically, up to rounding; the lowest must win, as in the reference
    y = np.array([1, 1, 0, 1, 0, 0, 0, 0, 1, 0, 1, 1] * 1, dtype=bool)
    n = y.size
    X = np.column_stack([np.arange(n, dtype=float), np.arange(n, dtype=float)[::-1]])
    w = np.full(n, 1.0 / n)
    wpos = np.where(y, w, 0.0)
    search = StumpSearch(X, np.ones(n), splitter=splitter)
    splits = search.confidence(wpos, w - wpos, criterion)
    _assert_same(splits, vectorised_reference(search, wpos, w - wpos, criterion))
    losses = brute_force(X, np.ones(n), wpos, w - wpos, criterion, _midpoints)[0][1]
    tied = np.flatnonzero(losses <= losses.min() + splits.tol)
    assert tied.size >= 2
    assert splits.threshold[0] == _midpoints(0, X[:, 0])[tied[0]]


@pytest.mark.parametrize("criterion", CRITERIA)
@pytest.mark.parametrize("splitter", ["exact", "hist"])
def test_results_do_not_depend_on_the_thread_count(criterion, splitter):
    rng = np.random.default_rng(5)
    n, d = 2_100, 130  # above the size under which a search runs on one thread
    assert n * d >= SMALL_PROBLEM
    X = np.round(rng.normal(size=(n, d)), 2)
    X[rng.random((n, d)) < 0.05] = np.nan
    X[:, 7] = 0.0
    sw = rng.uniform(0.0, 1.0, n) * (rng.random(n) > 0.05)
    w = rng.exponential(size=n) * (sw > 0)
    w /= w.sum()
    y = rng.random(n) < 0.5
    wpos = np.where(y, w, 0.0)
    ref = StumpSearch(X, sw, splitter=splitter, n_threads=1).confidence(
        wpos, w - wpos, criterion)
    for n_threads in (2, 3):
        s = StumpSearch(X, sw, splitter=splitter, n_threads=n_threads)
        assert s.n_threads == n_threads
        got = s.confidence(wpos, w - wpos, criterion)
        _assert_same(got, (ref.loss, ref.threshold, ref.nan_right, ref.sums))
    _assert_same(ref, vectorised_reference(s, wpos, w - wpos, criterion))


@pytest.mark.parametrize("criterion", CRITERIA)
def test_subset_search_equals_a_fresh_one(criterion):
    X, sw, wpos, wneg = random_problem(3, n=90, d=6)
    rows = np.flatnonzero(np.random.default_rng(0).random(90) < 0.6)
    parent = StumpSearch(X, sw)
    child = parent.subset(rows, sw[rows])
    fresh = StumpSearch(X[rows], sw[rows])
    a = child.confidence(wpos[rows], wneg[rows], criterion)
    b = fresh.confidence(wpos[rows], wneg[rows], criterion)
    # the order among equal values (and NaN) may differ: sums agree to rounding
    np.testing.assert_array_equal(a.threshold, b.threshold)
    np.testing.assert_array_equal(a.nan_right, b.nan_right)
    np.testing.assert_allclose(a.loss, b.loss, rtol=1e-12)
    np.testing.assert_allclose(a.sums, b.sums, rtol=1e-12, atol=1e-16)
    _assert_same(a, vectorised_reference(child, wpos[rows], wneg[rows], criterion))


def test_degenerate_inputs_and_bad_criterion():
    w = np.array([0.5])
    for splitter in ("exact", "hist"):
        s = StumpSearch(np.array([[1.0, np.nan]]), np.ones(1), splitter=splitter)
        splits = s.confidence(w, 1.0 - w, "real")
        assert np.isinf(splits.loss).all() and np.isnan(splits.threshold).all()
        with pytest.raises(ValueError, match="criterion must be 'real' or 'gentle'"):
            s.confidence(w, 1.0 - w, "discrete")
