"""The stump kernel against a brute-force search written plainly in numpy."""

import numpy as np
import pytest

from skboostrange._stumps import (StumpSearch, _binning, _split_search, best_index,
                                  stumps_decision, stumps_sides)


def _thresholds(col, active, splitter, edges=None):
    """Candidate thresholds of one feature, as the brute force sees them."""
    x = col[active & ~np.isnan(col)]
    u = np.unique(x)
    if splitter == "exact":
        mids = u[:-1] + (u[1:] - u[:-1]) / 2
        return np.where(mids >= u[1:], u[:-1], mids)
    # hist: every edge that has weighted values on both sides
    return np.array([e for e in edges if (x <= e).any() and (x > e).any()])


def brute_halfline(X, w, v, splitter="exact", search=None):
    """Best region per feature and column by enumerating every threshold."""
    n, d = X.shape
    K = v.shape[1]
    active = w > 0
    gain = np.full((d, K), -np.inf)
    thr = np.full((d, K), np.nan)
    right = np.zeros((d, K), dtype=bool)
    for j in range(d):
        col = X[:, j]
        edges = None
        if splitter == "hist":
            edges = search.bin_edges[j, : search.n_bin_edges[j]]
        cands = _thresholds(col, active, splitter, edges)
        nan = np.isnan(col) & active
        for k in range(K):
            nan_mass = v[nan, k].sum()
            extra = max(nan_mass, 0.0)
            best = -np.inf
            for t in np.sort(cands):
                for is_right in (True, False):
                    region = (col > t) if is_right else (col <= t)
                    s = v[region & active, k].sum() + extra
                    if s > best + 1e-9:
                        best, thr[j, k], right[j, k] = s, t, is_right
            gain[j, k] = best
    return gain, thr, right


def brute_samme(X, w, v):
    """Best two-leaf stump (leaves predict their heaviest class) over all features."""
    n, d = X.shape
    active = w > 0
    best = (-np.inf, None, None)
    for j in range(d):
        col = X[:, j]
        nan = np.isnan(col) & active
        for t in np.sort(_thresholds(col, active, "exact")):
            for nan_right in (False, True):
                go_right = (col > t) | (nan & nan_right)
                L = v[active & ~go_right].sum(axis=0)
                R = v[active & go_right].sum(axis=0)
                g = L.max() + R.max()
                if g > best[0] + 1e-9:
                    best = (g, j, t)
    return best


def _random_problem(rng, n, d, K, ties=False, nans=False, zeros=False, constant=False):
    if ties:
        X = rng.integers(0, 4, size=(n, d)).astype(float)
    else:
        X = rng.normal(size=(n, d))
    if nans:
        X[rng.random((n, d)) < 0.15] = np.nan
    if constant:
        X[:, 0] = 1.5
    w = np.ones(n)
    if zeros:
        w[rng.random(n) < 0.3] = 0.0
    if ties:  # small integers in eighths: every sum is exact, so ties are exact too
        v = rng.integers(-3, 4, size=(n, K)) / 8.0
    else:
        v = rng.normal(size=(n, K))
    v[w == 0] = 0.0
    return X, w, v


CASES = [
    dict(),
    dict(ties=True),
    dict(nans=True),
    dict(zeros=True),
    dict(constant=True),
    dict(ties=True, nans=True, zeros=True, constant=True),
]


@pytest.mark.parametrize("case", CASES, ids=lambda c: "-".join(c) or "plain")
@pytest.mark.parametrize("K", [1, 3])
@pytest.mark.parametrize("seed", range(8))
def test_halfline_exact_matches_brute_force(case, K, seed):
    rng = np.random.default_rng(seed)
    X, w, v = _random_problem(rng, n=int(rng.integers(2, 40)), d=5, K=K, **case)
    res = StumpSearch(X, w).halfline(v)
    gain, thr, right = brute_halfline(X, w, v)
    np.testing.assert_allclose(res.gain, gain, rtol=1e-12, atol=1e-12)
    found = np.isfinite(gain)
    np.testing.assert_array_equal(res.threshold[found], thr[found])
    np.testing.assert_array_equal(res.right[found], right[found])
    assert np.all(np.isnan(res.threshold[~found]))


@pytest.mark.parametrize("case", CASES, ids=lambda c: "-".join(c) or "plain")
@pytest.mark.parametrize("seed", range(6))
def test_halfline_hist_matches_brute_force(case, seed):
    rng = np.random.default_rng(100 + seed)
    X, w, v = _random_problem(rng, n=60, d=4, K=2, **case)
    search = StumpSearch(X, w, splitter="hist", max_bins=6)
    res = search.halfline(v)
    gain, thr, right = brute_halfline(X, w, v, "hist", search)
    np.testing.assert_allclose(res.gain, gain, rtol=1e-12, atol=1e-12)
    found = np.isfinite(gain)
    np.testing.assert_array_equal(res.threshold[found], thr[found])
    np.testing.assert_array_equal(res.right[found], right[found])


@pytest.mark.parametrize("case", CASES, ids=lambda c: "-".join(c) or "plain")
@pytest.mark.parametrize("seed", range(8))
def test_samme_matches_brute_force(case, seed):
    rng = np.random.default_rng(200 + seed)
    X, w, v = _random_problem(rng, n=int(rng.integers(3, 40)), d=4, K=3, **case)
    v = np.abs(v)  # class weights
    stump = StumpSearch(X, w).samme(v)
    g, j, t = brute_samme(X, w, v)
    if j is None:
        assert stump is None
        return
    assert stump.feature == j
    assert stump.threshold == t
    assert stump.correct == pytest.approx(g, rel=1e-12, abs=1e-12)


def test_hist_equals_exact_with_few_distinct_values():
    rng = np.random.default_rng(3)
    X = rng.integers(0, 20, size=(300, 6)).astype(float)
    X[rng.random(X.shape) < 0.1] = np.nan
    w = np.ones(300)
    v = rng.normal(size=(300, 2))
    a = StumpSearch(X, w).halfline(v)
    b = StumpSearch(X, w, splitter="hist").halfline(v)
    np.testing.assert_allclose(a.gain, b.gain, rtol=1e-12)
    np.testing.assert_array_equal(a.threshold, b.threshold)
    np.testing.assert_array_equal(a.right, b.right)


@pytest.mark.parametrize("splitter", ["exact", "hist"])
def test_results_do_not_depend_on_threads_or_row_order(splitter):
    # big enough (22,000 weighted rows x 13 = 286,000 entries) that the search really runs on several threads
    rng = np.random.default_rng(7)
    X = rng.normal(size=(24000, 13)).round(1)  # rounding makes many equal values
    X[rng.random(X.shape) < 0.05] = np.nan
    w = rng.random(24000)
    w[:2000] = 0.0
    v1 = rng.normal(size=24000)
    vk = rng.normal(size=(24000, 3))
    ref1 = StumpSearch(X, w, splitter=splitter, n_threads=1).halfline(v1)
    refk = StumpSearch(X, w, splitter=splitter, n_threads=1).samme(np.abs(vk))
    for n_threads in (2, 3):
        s = StumpSearch(X, w, splitter=splitter, n_threads=n_threads)
        assert s.n_threads == n_threads
        r1 = s.halfline(v1)
        np.testing.assert_array_equal(r1.gain, ref1.gain)
        np.testing.assert_array_equal(r1.threshold, ref1.threshold)
        assert s.samme(np.abs(vk)) == refk
    perm = rng.permutation(24000)
    s = StumpSearch(X[perm], w[perm], splitter=splitter)
    r = s.halfline(v1[perm])
    np.testing.assert_allclose(r.gain, ref1.gain, rtol=1e-12)
    np.testing.assert_array_equal(r.threshold, ref1.threshold)
    np.testing.assert_array_equal(r.right, ref1.right)


def test_zero_weight_rows_are_the_same_as_removed_rows():
    rng = np.random.default_rng(11)
    X = rng.normal(size=(80, 5))
    w = np.ones(80)
    w[::3] = 0.0
    v = rng.normal(size=80)
    keep = w > 0
    full = StumpSearch(X, w).halfline(np.where(keep, v, 0.0))
    removed = StumpSearch(X[keep], w[keep]).halfline(v[keep])
    np.testing.assert_allclose(full.gain, removed.gain, rtol=1e-12)
    np.testing.assert_array_equal(full.threshold, removed.threshold)


@pytest.mark.parametrize("max_bins", [2, 7, 64, 255])
def test_bin_codes_are_the_number_of_edges_below_the_value(max_bins):
    # the branch-free search against numpy's: every value, the edges themselves, the
    # values just beside them, NaN (bin 255), ties and a constant column
    rng = np.random.default_rng(max_bins)
    X = rng.normal(size=(3000, 5))
    X[:, 1] = np.round(X[:, 1] * 3)  # few distinct values
    X[:, 2] = 1.5  # constant: no edge
    X[:, 3] = rng.exponential(size=3000) ** 4  # heavy tail
    X[rng.random(X.shape) < 0.05] = np.nan
    search = StumpSearch(X, np.ones(3000), splitter="hist", max_bins=max_bins,
                         n_threads=2)
    assert search.n_bin_edges[2] == 0 and search.n_bin_edges.max() <= max_bins - 1
    # a column-major X is binned from its columns, a row-major one from its rows
    fortran = StumpSearch(np.asfortranarray(X), np.ones(3000), splitter="hist",
                          max_bins=max_bins)
    np.testing.assert_array_equal(fortran._binned, search._binned)
    for j in range(X.shape[1]):
        e = search.bin_edges[j, :search.n_bin_edges[j]]
        assert np.all(np.diff(e) > 0) and np.all(search.bin_edges[j, e.size:] == np.inf)
        col = X[:, j]
        ref = np.where(np.isnan(col), 255, np.searchsorted(e, col, side="left"))
        np.testing.assert_array_equal(search._binned[j], ref)
        # an edge is in the bin below it (x > edge goes right): also just beside them
        probe = np.concatenate([e, np.nextafter(e, np.inf), np.nextafter(e, -np.inf),
                                [-1e300, 1e300, np.inf, -np.inf]])
        codes = _binning.bin_columns(np.ascontiguousarray(probe[None, :]),
                                     search.bin_edges[j:j + 1],
                                     search.n_bin_edges[j:j + 1], 1)
        np.testing.assert_array_equal(codes[0], np.searchsorted(e, probe, side="left"))


def test_best_index_prefers_the_lowest_feature_within_tolerance():
    assert best_index(np.array([1.0, 2.0, 2.0 + 1e-13, 1.5]), 1e-10) == 1
    assert best_index(np.array([1.0, 2.0, 2.1]), 1e-10) == 2
    assert best_index(np.array([-np.inf, -np.inf]), 1e-10) == -1


def test_heavier_side():
    X = np.array([[0.0], [1.0], [2.0], [np.nan]])
    s = StumpSearch(X, np.ones(4))
    mass = np.array([5.0, 1.0, 1.0, 100.0])
    assert list(s.heavier_side([0, 0], [0.5, -1.0], mass)) == [False, True]


def test_stumps_decision_and_sides_against_numpy():
    rng = np.random.default_rng(5)
    X = rng.normal(size=(300, 4))
    X[rng.random(X.shape) < 0.1] = np.nan
    T, K = 7, 3
    feats = rng.integers(-1, 4, size=T)
    thr = rng.normal(size=T)
    nan_right = rng.random(T) < 0.5
    left, right = rng.normal(size=(T, K)), rng.normal(size=(T, K))
    expected_sides = np.zeros((300, T), dtype=bool)
    for t in range(T):
        if feats[t] >= 0:
            x = X[:, feats[t]]
            expected_sides[:, t] = np.where(np.isnan(x), nan_right[t], x > thr[t])
    sides = stumps_sides(X, feats, thr, nan_right)
    np.testing.assert_array_equal(sides, expected_sides)
    expected = np.where(expected_sides[:, :, None], right, left).sum(axis=1)
    for n_threads in (1, 2):
        F = stumps_decision(X, feats, thr, nan_right, left, right, n_threads=n_threads)
        np.testing.assert_allclose(F, expected, rtol=1e-12)
    # non-contiguous input gives the same
    Xf = np.asfortranarray(X)
    np.testing.assert_allclose(
        stumps_decision(Xf, feats, thr, nan_right, left, right), expected, rtol=1e-12
    )


@pytest.mark.parametrize("n", [0, 1, 3, 4, 7, 257, 1030])
def test_stumps_decision_one_score_is_the_stump_order_sum_to_the_bit(n):
    # one score per row (binary models) is summed four rows at a time; every row must
    # still get exactly the sum 0 + v_1 + v_2 + ... in stump order, whatever n % 4,
    # with NaN (both sides), constant stumps and threads
    rng = np.random.default_rng(11)
    X = rng.normal(size=(n, 5))
    X[rng.random(X.shape) < 0.15] = np.nan
    T = 40
    feats = rng.integers(-1, 5, size=T)
    thr = rng.normal(size=T)
    nan_right = rng.random(T) < 0.5
    # values of very different magnitudes: a different order of the adds would show
    left = rng.normal(size=(T, 1)) * 10.0 ** rng.integers(-8, 8, size=(T, 1))
    right = rng.normal(size=(T, 1)) * 10.0 ** rng.integers(-8, 8, size=(T, 1))
    expected = np.zeros(n)
    for t in range(T):
        if feats[t] < 0:
            expected += left[t, 0]
        else:
            x = X[:, feats[t]]
            go_right = np.where(np.isnan(x), nan_right[t], x > thr[t])
            expected += np.where(go_right, right[t, 0], left[t, 0])
    for n_threads in (1, 2):
        F = stumps_decision(X, feats, thr, nan_right, left, right, n_threads=n_threads)
        assert F.shape == (n, 1)
        np.testing.assert_array_equal(F[:, 0], expected)
    np.testing.assert_array_equal(
        stumps_decision(np.asfortranarray(X), feats, thr, nan_right, left, right)[:, 0],
        expected)


@pytest.mark.parametrize("seed", range(10))
def test_two_class_samme_search_equals_the_signed_halfline_search(seed):
    # SAMME with K = 2 is discrete AdaBoost: the correctly classified weight of the best
    # two-leaf stump is (sum w + best correlation) / 2, the correlation being 2 S - T.
    rng = np.random.default_rng(300 + seed)
    X, w, _ = _random_problem(rng, n=50, d=4, K=1, nans=seed % 2 == 0)
    y = rng.integers(0, 2, size=50)
    weights = rng.random(50)
    s = StumpSearch(X, w)
    res = s.halfline(weights * (2 * y - 1))
    j = best_index(res.gain[:, 0], 1e-12)
    corr = 2 * res.gain[j, 0] - res.total[0]
    stump = s.samme(weights[:, None] * np.eye(2)[y])
    assert stump.correct == pytest.approx((weights.sum() + corr) / 2, rel=1e-12)
    assert stump.feature == j


def test_subset_search_equals_a_fresh_search_on_the_rows():
    rng = np.random.default_rng(21)
    X = rng.normal(size=(400, 6)).round(1)
    X[rng.random(X.shape) < 0.1] = np.nan
    w = np.ones(400)
    w[:20] = 0.0
    parent = StumpSearch(X, w)
    rows = 20 + rng.permutation(380)[:250]  # rows weighted in the parent
    sw = rng.random(250)
    sw[:10] = 0.0
    v = rng.normal(size=250)
    child = parent.subset(rows, sw).halfline(v)
    fresh = StumpSearch(X[rows], sw).halfline(v)
    np.testing.assert_allclose(child.gain, fresh.gain, rtol=1e-12)
    np.testing.assert_array_equal(child.threshold, fresh.threshold)
    np.testing.assert_array_equal(child.right, fresh.right)
    vk = np.abs(rng.normal(size=(250, 3)))
    assert parent.subset(rows, sw).samme(vk) == StumpSearch(X[rows], sw).samme(vk)
    with pytest.raises(ValueError, match="without weight"):
        parent.subset(np.arange(30), np.ones(30))


@pytest.mark.parametrize("splitter", ["exact", "hist"])
def test_goes_right_reads_the_prepared_data_like_the_column(splitter):
    rng = np.random.default_rng(22)
    X = rng.integers(0, 9, size=(300, 4)).astype(float)
    X[rng.random(X.shape) < 0.1] = np.nan
    w = np.ones(300)
    w[:30] = 0.0
    s = StumpSearch(X, w, splitter=splitter)
    weighted = w > 0
    for j in range(4):
        for thr in (2.5, 5.5):
            for nan_right in (False, True):
                x = X[:, j]
                expected = np.where(np.isnan(x), nan_right, x > thr)
                got = s.goes_right(j, thr, nan_right)
                np.testing.assert_array_equal(got[weighted], expected[weighted])


@pytest.mark.parametrize("splitter", ["exact", "hist"])
def test_heavier_side_against_numpy(splitter):
    rng = np.random.default_rng(23)
    X = rng.integers(0, 9, size=(200, 3)).astype(float)
    X[rng.random(X.shape) < 0.1] = np.nan
    w = np.ones(200)
    w[:20] = 0.0
    mass = rng.random(200)
    s = StumpSearch(X, w, splitter=splitter)
    feats = np.array([0, 1, 2, 2])
    thrs = np.array([2.5, 4.5, 0.5, 7.5])
    expected = []
    for j, t in zip(feats, thrs):
        x, keep = X[:, j], w > 0
        expected.append(mass[keep & (x > t)].sum() > mass[keep & (x <= t)].sum())
    np.testing.assert_array_equal(s.heavier_side(feats, thrs, mass), expected)


@pytest.mark.parametrize("avx2", [True, False], ids=["avx2", "scalar"])
@pytest.mark.parametrize("nans", [False, True], ids=["equal_valid_counts", "nan"])
def test_four_column_pass_equals_single_column_passes_bit_for_bit(nans, avx2):
    # the (n, 4) kernel scans four features together where their valid counts agree
    # and one by one elsewhere, in AVX2 or in scalar code; either way every column's
    # gains must be those of its own single-column pass, exactly, whatever the thread
    # count. d = 101 leaves a lone last feature, and with NaN only some neighbouring
    # features have equal valid counts
    from skboostrange._stumps import _split_search

    previous = _split_search._use_avx2(avx2)
    try:
        _four_column_pass_check(nans)
    finally:
        _split_search._use_avx2(previous)


def _four_column_pass_check(nans):
    from skboostrange._stumps import _split_search

    rng = np.random.default_rng(3)
    n, d = 3000, 101
    X = rng.normal(size=(n, d)).round(1)
    if nans:
        X[:, ::3][rng.random((n, (d + 2) // 3)) < 0.1] = np.nan
    w = rng.random(n)
    w[:300] = 0.0
    v = rng.normal(size=(n, 4))
    v[w == 0] = 0.0
    ref = None
    for n_threads in (1, 2, 3):
        s = StumpSearch(X, w, n_threads=n_threads)
        if nans:
            nv = s._n_valid
            assert (nv[0::2][: d // 2] == nv[1::2]).any()
            assert (nv[0::2][: d // 2] != nv[1::2]).any()
        low, high, nm = np.empty((d, 4)), np.empty((d, 4)), np.empty((d, 4))
        _split_search.halfline_gains_4(s._order, s._boundary, s._n_valid, v,
                                       n_threads, low, high, nm)
        if ref is None:
            ref = (low, high, nm)
        for a, b in zip(ref, (low, high, nm)):
            np.testing.assert_array_equal(a, b)
        for k in range(4):
            total = float(v[:, k].sum())
            g_r, g_l, m = np.empty(d), np.empty(d), np.empty(d)
            _split_search.halfline_gains_1(s._order, s._boundary, s._n_valid,
                                           np.ascontiguousarray(v[:, k]), total, 1,
                                           g_r, g_l, m)
            np.testing.assert_array_equal(nm[:, k], m)
            np.testing.assert_array_equal(high[:, k], g_l)
            has = np.isfinite(g_l)
            np.testing.assert_array_equal(total - nm[has, k] - low[has, k], g_r[has])
            assert np.all(low[~has, k] == np.inf)


@pytest.mark.skipif(not __import__("skboostrange._stumps._split_search",
                                    fromlist=["HAVE_AVX2"]).HAVE_AVX2,
                    reason="the grouped single-column pass needs AVX2")
@pytest.mark.parametrize("case", ["continuous", "ties", "nan", "one_row", "constant"])
def test_grouped_single_column_pass_equals_the_scalar_pass_bit_for_bit(case):
    # the AVX2 pass on four features side by side (grouped by valid count and ties, a
    # short group repeating a feature) must give every feature the gains, NaN mass
    # and "no threshold" of the feature-by-feature scalar pass, exactly, whatever the
    # thread count; the tie rows take the masked branch, the others the unmasked one
    from skboostrange._stumps import _split_search

    rng = np.random.default_rng(11)
    n, d = (1, 7) if case == "one_row" else (2500, 23)
    X = rng.normal(size=(n, d))
    if case == "ties":  # from no ties to nearly all ties, and a mix in one feature
        for j in range(d):
            X[:, j] = X[:, j].round(j % 4) if j % 5 else X[:, j]
        X[: n // 2, 3] = X[: n // 2, 3].round(0)
    if case == "nan":
        X[rng.random((n, d)) < np.linspace(0.0, 0.3, d)] = np.nan
        X[:, 5] = np.nan
    if case == "constant":
        X[:, ::2] = 1.0
    w = rng.random(n)
    w[: n // 10] = 0.0
    v = np.where(rng.random(n) < 0.5, w, -w)
    for n_threads in (1, 2, 3):
        s = StumpSearch(X, w, n_threads=n_threads)
        if case == "nan":
            assert np.unique(s._n_valid).size > 4
        total = float(v[s.active].sum())
        ref = [np.empty(d) for _ in range(3)]
        _split_search.halfline_gains_1(s._order, s._boundary, s._n_valid, v, total,
                                       n_threads, *ref)
        got = [np.full(d, 7.0) for _ in range(3)]
        layout = s._grouped_layout()
        assert sorted(set(layout[2].ravel())) == list(range(d))
        _split_search.halfline_gains_1_grouped(*layout, s._order, v, total, n_threads,
                                               *got)
        for a, b in zip(ref, got):
            np.testing.assert_array_equal(a, b)
        previous = _split_search._use_avx2(False)
        try:  # and halfline itself gives the same without AVX2
            without = s.halfline(v).gain
        finally:
            _split_search._use_avx2(previous)
        np.testing.assert_array_equal(s.halfline(v).gain, without)


def test_halfline_columns_winners_equal_the_queries_of_a_boosting_round():
    # locate=True names, per column, what a discrete boosting round on v = w y would
    # ask the search one query at a time: best_index within rtol * sum|v|, the
    # region, the heavier side on |v| = w, the NaN side best_region_stump chooses and
    # the side of every row
    from skboostrange._stumps import best_index

    rng = np.random.default_rng(5)
    for trial in range(16):
        n, d = int(rng.integers(2, 300)), int(rng.integers(1, 11))
        X = rng.normal(size=(n, d)).round(int(rng.integers(0, 3)))
        X[rng.random((n, d)) < 0.15 * (trial % 2)] = np.nan
        if trial == 3:
            X[:] = 1.0  # no threshold anywhere
        sw = rng.random(n) * (rng.random(n) > 0.2)
        search = StumpSearch(X, sw)
        if trial % 4 == 2:
            rows = np.sort(rng.choice(n, n // 2 + 1, replace=False))
            search, sw = search.subset(rows, sw[rows]), sw[rows]
        m = int(rng.integers(1, 10))
        W = rng.random((m, sw.size)) * sw
        W /= np.maximum(W.sum(axis=1, keepdims=True), 1e-300)
        V = W * np.where(rng.random((m, sw.size)) < 0.5, -1.0, 1.0)
        for v, w, got in zip(V, W, search.halfline_columns(V, locate=True)):
            want = search.halfline(v)
            np.testing.assert_array_equal(got.gain, want.gain)
            j, thr, right, heavier, nan_r, sides = got.winner
            assert j == best_index(want.gain[:, 0], search.rtol * np.abs(v).sum())
            if j < 0:
                continue
            assert (thr, right) == want.locate(j, 0)
            assert heavier == search.heavier_side([j], [thr], w)[0]
            expect_nan = (bool(want.nan_in_region[j, 0]) == right
                          if want.nan_mass[j, 0] != 0 else heavier)
            assert nan_r == expect_nan
            np.testing.assert_array_equal(sides, search.goes_right(j, thr, nan_r))


@pytest.mark.parametrize("splitter", ["exact", "hist"])
@pytest.mark.parametrize("order", ["C", "F"])
def test_the_search_never_writes_into_x(splitter, order):
    # presorting and binning work on copies of a few features at a time; for a
    # column-major X the features are contiguous already, so a copy must be asked for
    rng = np.random.default_rng(4)
    X = np.asarray(rng.normal(size=(500, 40)), order=order)
    X[rng.random(X.shape) < 0.05] = np.nan
    before = X.copy()
    StumpSearch(X, np.ones(500), splitter=splitter, n_threads=2)
    np.testing.assert_array_equal(X, before)


# -- the radix sort of the preparation ---------------------------------------------------

def _awkward_rows(rng, m, n):
    # values over the whole double range, ties, signed zeros, infinities, NaN and
    # subnormals, in random positions
    X = rng.normal(size=(m, n)) * 10.0 ** rng.integers(-300, 300, size=(m, n))
    pick = rng.random((m, n))
    X[pick < 0.2] = X[pick < 0.2].round(0)
    X[(pick > 0.2) & (pick < 0.25)] = -0.0
    X[(pick > 0.25) & (pick < 0.28)] = np.inf
    X[(pick > 0.28) & (pick < 0.31)] = -np.inf
    X[(pick > 0.31) & (pick < 0.36)] = np.nan
    X[(pick > 0.36) & (pick < 0.38)] = 5e-324 * rng.integers(-3, 4, size=(m, n))[
        (pick > 0.36) & (pick < 0.38)]
    return X


@pytest.mark.parametrize("n", [0, 1, 2, 3, 17, 2049, 30000])
def test_radix_sort_rows_equals_numpys_sort(n):
    from skboostrange._stumps import _presort

    rng = np.random.default_rng(n)
    X = _awkward_rows(rng, 3, n)
    got = X.copy()
    _presort.sort_rows(got)
    want = np.sort(X, axis=1)
    np.testing.assert_array_equal(got, want)  # NaN last, equal NaN
    # -0.0 and 0.0 compare equal, so numpy may order them either way; the radix sort
    # puts -0.0 first, and every value keeps its bits otherwise
    assert np.array_equal(np.abs(got), np.abs(want), equal_nan=True)


@pytest.mark.parametrize("remap", [False, True])
def test_radix_presort_is_an_argsort_with_boundaries(remap):
    from skboostrange._stumps import _presort

    rng = np.random.default_rng(3)
    for n in (1, 5, 700, 5000):
        X = _awkward_rows(rng, 4, n)
        rows = np.sort(rng.choice(3 * n, n, replace=False)).astype(np.int32)
        xs = np.empty_like(X)
        order = np.empty(X.shape, dtype=np.int32)
        boundary = np.empty(X.shape, dtype=np.uint8)
        _presort.presort_rows(X, rows, remap, xs, order, boundary)
        np.testing.assert_array_equal(xs, np.sort(X, axis=1))
        col = np.searchsorted(rows, order) if remap else order
        if remap:
            np.testing.assert_array_equal(rows[col], order)
        # a permutation of each row that puts it in order, bit for bit
        np.testing.assert_array_equal(np.sort(col, axis=1),
                                      np.broadcast_to(np.arange(n), X.shape))
        np.testing.assert_array_equal(
            np.take_along_axis(X, col, axis=1).view(np.int64), xs.view(np.int64))
        with np.errstate(invalid="ignore"):
            want = np.concatenate([xs[:, 1:] != xs[:, :-1], np.zeros((4, 1), bool)], axis=1)
        np.testing.assert_array_equal(boundary.view(bool), want)


# -- the kept histograms of repeated single-column queries -------------------------------

def test_histogram_queries_after_a_reweighting_equal_fresh_ones():
    # a discrete boosting round multiplies its misclassified rows by one factor and
    # the others by another: the search reuses its per-bin sums and reads only the
    # smaller group, and must answer as a search that never saw the earlier queries
    import skboostrange._stumps._search as search_module

    rng = np.random.default_rng(21)
    X = rng.normal(size=(3000, 9)).round(2)
    X[rng.random(X.shape) < 0.05] = np.nan
    sw = rng.random(3000) * (rng.random(3000) > 0.1)
    yy = np.where(rng.random(3000) < 0.4, -1.0, 1.0)
    kept = StumpSearch(X, sw, splitter="hist", max_bins=64)
    w = sw / sw.sum()
    reused = 0
    for t in range(3 * search_module._HIST_REFRESH):
        v = w * yy
        got = kept.halfline(v)
        reused += kept._hist_age.get("halfline", 0) > 0
        want = StumpSearch(X, sw, splitter="hist", max_bins=64).halfline(v)
        np.testing.assert_allclose(got.gain, want.gain, rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(got.nan_mass, want.nan_mass, rtol=1e-12, atol=1e-15)
        np.testing.assert_array_equal(got.threshold, want.threshold)
        np.testing.assert_array_equal(got.right, want.right)
        # the next weights: a random "misclassified" third up by a round's factor
        wrong = rng.random(3000) < 0.33
        w = w * np.exp(rng.uniform(0.05, 1.0) * wrong)
        w /= w.sum()
        if t % 17 == 5:
            w = rng.random(3000) * sw  # an unrelated query: built afresh
            w /= w.sum()
    assert reused > 2 * search_module._HIST_REFRESH  # the reuse did run


def test_boosting_with_kept_histograms_fits_the_same_stumps(monkeypatch):
    import skboostrange._stumps._search as search_module
    from skboostrange import StumpAdaBoost

    rng = np.random.default_rng(8)
    X = rng.normal(size=(4000, 12))
    X[rng.random(X.shape) < 0.02] = np.nan
    y = (X[:, 0] + np.nan_to_num(X[:, 1]) * X[:, 2] > rng.normal(size=4000)).astype(int)
    kept = StumpAdaBoost(n_estimators=80, splitter="hist").fit(X, y)
    monkeypatch.setattr(search_module, "_HIST_REFRESH", 0)  # rebuild at every round
    fresh = StumpAdaBoost(n_estimators=80, splitter="hist").fit(X, y)
    np.testing.assert_array_equal(kept.stump_features_, fresh.stump_features_)
    np.testing.assert_array_equal(kept.stump_thresholds_, fresh.stump_thresholds_)
    np.testing.assert_array_equal(kept.stump_missing_right_, fresh.stump_missing_right_)
    np.testing.assert_allclose(kept.estimator_weights_, fresh.estimator_weights_,
                               rtol=1e-12)


@pytest.mark.parametrize("all_weighted", [True, False])
def test_heavier_side_of_a_binned_feature_against_masks(all_weighted):
    rng = np.random.default_rng(2)
    X = rng.normal(size=(500, 4)).round(1)
    X[rng.random(X.shape) < 0.1] = np.nan
    sw = np.ones(500) if all_weighted else rng.random(500) * (rng.random(500) > 0.3)
    s = StumpSearch(X, sw, splitter="hist", max_bins=16)
    mass = rng.random(500)
    for j in range(4):
        for thr in s.bin_edges[j, : s.n_bin_edges[j]]:
            col = X[:, j]
            ok = (sw > 0) & ~np.isnan(col)
            want = mass[ok & (col > thr)].sum() > mass[ok & (col <= thr)].sum()
            assert s.heavier_side([j], [thr], mass)[0] == want


@pytest.mark.parametrize("max_bins", [2, 3, 16, 255])
def test_edges_and_codes_from_one_argsort_equal_sort_then_search(max_bins):
    # the fast path of a fully weighted histogram search against the plain one:
    # _bin_edges of the sorted column and the branch-free binary search per value
    from skboostrange._stumps import _presort
    from skboostrange._stumps._search import _bin_edges

    rng = np.random.default_rng(max_bins)
    for trial in range(60):
        m, n = int(rng.integers(1, 4)), int(rng.integers(1, 3000))
        X = rng.normal(size=(m, n)) * 10.0 ** int(rng.integers(-30, 30))
        X = [X, X.round(1), (3 * X).round(0)][trial % 3]
        X[rng.random(X.shape) < 0.1 * (trial % 2)] = np.nan
        if trial % 5 == 0:
            X[rng.random(X.shape) < 0.2] = -0.0
        if trial % 7 == 0:
            X[:] = 1.0
        edges, n_edges = np.empty((m, 255)), np.empty(m, dtype=np.int32)
        codes = np.empty((m, n), dtype=np.uint8)
        _presort.bin_sorted_rows(X, max_bins, edges, n_edges, codes)
        want_edges, want_n = np.full((m, 255), np.inf), np.zeros(m, dtype=np.int32)
        for j in range(m):
            col = np.sort(X[j])
            e = _bin_edges(col[: np.searchsorted(col, np.inf, side="right")], max_bins)
            want_edges[j, : e.size], want_n[j] = e, e.size
        np.testing.assert_array_equal(n_edges, want_n)
        np.testing.assert_array_equal(edges, want_edges)
        np.testing.assert_array_equal(codes, _binning.bin_columns(X, want_edges, want_n, 1))


@pytest.mark.parametrize("algorithm", ["real", "gentle"])
def test_confidence_boosting_with_kept_histograms_fits_the_same_stumps(algorithm,
                                                                       monkeypatch):
    # a Real or Gentle round multiplies each row by one of four factors (leaf and
    # class): the class sums per bin are kept, scaled, and the other leaf's rows added
    import skboostrange._stumps._search as search_module
    from skboostrange import StumpAdaBoost

    rng = np.random.default_rng(9)
    X = rng.normal(size=(3000, 10)).round(2)
    X[rng.random(X.shape) < 0.03] = np.nan
    y = (X[:, 0] - np.nan_to_num(X[:, 3]) ** 2 > rng.normal(size=3000) - 1).astype(int)
    sw = rng.random(3000) * (rng.random(3000) > 0.1)
    reused = []
    original = search_module.StumpSearch._kept_sums

    def spy(self, kind, V):
        out = original(self, kind, V)
        reused.append(not out[0])
        return out

    monkeypatch.setattr(search_module.StumpSearch, "_kept_sums", spy)
    kept = StumpAdaBoost(n_estimators=60, algorithm=algorithm, splitter="hist").fit(
        X, y, sample_weight=sw)
    assert np.mean(reused) > 0.8
    monkeypatch.setattr(search_module, "_HIST_REFRESH", 0)  # rebuild at every round
    fresh = StumpAdaBoost(n_estimators=60, algorithm=algorithm, splitter="hist").fit(
        X, y, sample_weight=sw)
    np.testing.assert_array_equal(kept.stump_features_, fresh.stump_features_)
    np.testing.assert_array_equal(kept.stump_thresholds_, fresh.stump_thresholds_)
    np.testing.assert_array_equal(kept.stump_missing_right_, fresh.stump_missing_right_)
    np.testing.assert_allclose(kept.stump_outputs_, fresh.stump_outputs_, rtol=1e-12)


@pytest.mark.skipif(not _split_search.HAVE_AVX2, reason="the grouped pass needs AVX2")
@pytest.mark.parametrize("n, index", [(65536, np.uint16), (65537, np.int32)])
def test_grouped_pass_with_16_and_32_bit_row_numbers(n, index):
    # row numbers fit 16 bits up to 65,536 rows; one more row takes the 32-bit layout,
    # and both give the gains of the plain pass bit for bit
    rng = np.random.default_rng(n)
    X = rng.normal(size=(n, 5)).round(2)
    X[rng.random(X.shape) < 0.01] = np.nan
    v = rng.normal(size=n)
    s = StumpSearch(X, np.ones(n))
    layout = s._grouped_layout()
    assert layout[0].dtype == index
    total = float(v.sum())
    want = [np.empty(5) for _ in range(3)]
    _split_search.halfline_gains_1(s._order, s._boundary, s._n_valid, v, total, 1, *want)
    got = [np.full(5, 7.0) for _ in range(3)]
    _split_search.halfline_gains_1_grouped(*layout, s._order, v, total, 1, *got)
    for a, b in zip(want, got):
        np.testing.assert_array_equal(a, b)


def test_kept_sums_take_the_factor_of_the_larger_group():
    # the first row is in the smaller group (45 %): the factor of the other 55 % is
    # taken, so only the 45 % are added as changed rows, whichever group row 0 is in
    rng = np.random.default_rng(4)
    n = 1000
    prev = rng.random((n, 1)) + 0.1
    small = rng.permutation(n) < 450
    small[0] = True
    v = prev * np.where(small, 2.5, 0.8)[:, None]
    rows = np.arange(n, dtype=np.int32)
    factors, changed, delta = _binning.scaled_rows(prev, v, rows, True, 1e-13, 0.4)
    assert factors[0] == pytest.approx(0.8, rel=1e-12)
    np.testing.assert_array_equal(changed, np.flatnonzero(small))
    np.testing.assert_allclose(delta[:, 0], (v - 0.8 * prev)[small, 0], rtol=1e-12)
    # neither group reaching min_share: no common factor
    thirds = prev * rng.choice([0.5, 1.5, 3.0], size=(n, 1))
    assert _binning.scaled_rows(prev, thirds, rows, True, 1e-13, 0.4) is None
