"""The weak-learner engine: repeated best-stump searches over one training set."""

from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

from skboostrange._stumps import (
    _binning,
    _confidence_search,
    _predict,
    _presort,
    _split_search,
)

__all__ = ["StumpSearch", "HalflineSplits", "SammeStump", "ConfidenceSplits",
           "stumps_decision", "stumps_sides"]

#: Relative tolerance under which two candidate gains count as tied.
RTOL = 1e-10
#: Searches over fewer entries (rows x features) than this run on one thread: below
#: it a pass takes well under a millisecond and thread start-up and imbalance dominate.
SMALL_PROBLEM = 250_000
#: features transposed and sorted together when presorting
_SORT_CHUNK = 16

#: Histogram queries: a row of a new query counts as "the last one times the common
#: factor" within this relative difference, and the kept sums are rebuilt from scratch
#: every _HIST_REFRESH queries (see StumpSearch._hist_changes).
_SAME_RATIO = 1e-13
_HIST_REFRESH = 32


class HalflineSplits:
    """Per feature and weight column, the best region and its summed weight.

    ``gain``, ``nan_in_region`` and ``nan_mass`` have shape ``(n_features, K)``,
    ``total`` shape ``(K,)``. Where the region lies (``threshold``, and ``right``: True
    for ``{x > thr}``) is found by :meth:`locate` for the features that need it, since
    a boosting round uses one; the ``threshold`` and ``right`` arrays locate all.
    ``winner``: see :meth:`StumpSearch.halfline_columns` (None unless asked for).
    """

    winner = None

    def __init__(self, gain, nan_mass, total, threshold=None, right=None, locate=None):
        self.gain = gain
        self.nan_mass = nan_mass
        self.nan_in_region = nan_mass > 0
        self.total = total
        self._threshold, self._right, self._locate = threshold, right, locate

    def locate(self, j, k=0):
        """``(threshold, right)`` of feature ``j``'s best region for column ``k``."""
        if self.winner is not None and k == 0 and j == self.winner[0]:
            return self.winner[1], self.winner[2]
        if self._threshold is not None:
            return float(self._threshold[j, k]), bool(self._right[j, k])
        return self._locate(j, k)

    def _locate_all(self):
        if self._threshold is None:
            d, K = self.gain.shape
            thr, right = np.full((d, K), np.nan), np.zeros((d, K), dtype=bool)
            for j, k in zip(*np.nonzero(np.isfinite(self.gain))):
                thr[j, k], right[j, k] = self._locate(j, k)
            self._threshold, self._right = thr, right

    @property
    def threshold(self):
        self._locate_all()
        return self._threshold

    @property
    def right(self):
        self._locate_all()
        return self._right


@dataclass
class SammeStump:
    """The best two-leaf stump for class weights: leaves predict class indices."""

    feature: int
    threshold: float
    nan_right: bool
    left_class: int
    right_class: int
    correct: float


@dataclass
class ConfidenceSplits:
    """Per feature, the best confidence-rated split (:meth:`StumpSearch.confidence`).

    Attributes
    ----------
    loss : ndarray of shape (n_features,)
        The lowest criterion over the feature's thresholds, +inf without threshold.
    threshold : ndarray of shape (n_features,)
        The lowest threshold whose criterion is within ``tol`` of ``loss`` (NaN
        without threshold).
    nan_right : ndarray of shape (n_features,), dtype bool
        Whether the NaN rows go right at that threshold: True when NaN right gives the
        strictly lower criterion. False when the NaN rows weigh nothing
        (``nan_weighted``), in which case the side of NaN is the caller's choice.
    nan_weighted : ndarray of shape (n_features,), dtype bool
        Whether the feature's NaN rows carry weight.
    sums : ndarray of shape (n_features, 6)
        ``(left W+, left W-, valid W+, valid W-, NaN W+, NaN W-)`` at the threshold:
        the class weights left of it (NaN excluded), of the non-NaN rows, of the NaN
        rows.
    tol : float
        The tie tolerance used: ``rtol`` times the total weight.
    """

    loss: np.ndarray
    threshold: np.ndarray
    nan_right: np.ndarray
    nan_weighted: np.ndarray
    sums: np.ndarray
    tol: float


class StumpSearch:
    """A training set prepared once for many best-stump searches.

    Parameters
    ----------
    X : ndarray of shape (n_samples, n_features), dtype float64
        Finite values or NaN (validated by the caller).
    sample_weight : ndarray of shape (n_samples,)
        Rows with zero weight are left out of the search altogether: they create no
        thresholds, so a zero weight is the same as removing the row.
    splitter : {"exact", "hist"}
        ``"exact"`` sorts every feature once (thresholds are midpoints between consecutive
        distinct values); ``"hist"`` bins every feature once into at most ``max_bins``
        quantile bins (thresholds are bin edges; with few distinct values the two agree).
    max_bins : int
        At most 255 (one more bin holds NaN).
    n_threads : int
        OpenMP threads over features (one thread for problems of fewer than 250,000
        entries); results do not depend on it.
    """

    rtol = RTOL

    def __init__(self, X, sample_weight, *, splitter="exact", max_bins=255, n_threads=1):
        self.X = X
        self.n_samples, self.n_features = X.shape
        self.splitter = splitter
        active = np.flatnonzero(np.asarray(sample_weight) > 0).astype(np.int32)
        # below this many entries a pass takes microseconds and threads only add overhead
        small = active.size * self.n_features < SMALL_PROBLEM
        self.n_threads = 1 if small else max(1, int(n_threads))
        self.active = active
        self._all_active = active.size == self.n_samples
        Xa = X if self._all_active else X[active]
        if splitter == "exact":
            self._prepare_exact(Xa, active)
        else:
            self._prepare_hist(Xa, active, max_bins)

    # -- preparation -----------------------------------------------------------------
    def _prepare_exact(self, Xa, active):
        n, d = Xa.shape
        self._xs = np.empty((d, n))
        self._order = np.empty((d, n), dtype=np.int32)
        self._boundary = np.empty((d, n), dtype=np.uint8)
        self._n_valid = np.empty(d, dtype=np.int32)
        self._groups = None  # see _grouped_layout
        remap = not self._all_active

        def sort_rows(rows):
            # each thread transposes and sorts its features a few at a time (the
            # radix sort releases the GIL): the small buffers stay in cache, where a
            # whole transposed copy and argsort of X would be 2 x 8 bytes per entry of
            # fresh memory. The sort is stable: tied values keep their row order, so
            # the running sums at boundaries are the same on every processor
            for a in range(rows.start, rows.stop, _SORT_CHUNK):
                b = min(a + _SORT_CHUNK, rows.stop)
                Xb = np.ascontiguousarray(Xa[:, a:b].T)
                self._n_valid[a:b] = np.count_nonzero(~np.isnan(Xb), axis=1)
                # a radix sort, three times numpy's argsort here (see _presort.pyx)
                _presort.presort_rows(Xb, active, remap, self._xs[a:b], self._order[a:b],
                                      self._boundary[a:b])  # NaN sorts last

        _run_blocks(sort_rows, d, self.n_threads)

    def _grouped_layout(self):
        """The presorted order of four features side by side (built once, when a
        single-column exact pass first runs on an AVX2 processor; see
        ``_split_search.halfline_gains_1_grouped``).

        Features are grouped by valid count, since a group runs one loop, and within
        a count by their number of ties, so that the groups of features without ties
        skip the boundary masks at every step; a short last group repeats its first
        feature. Costs a second copy of the order (16-bit row numbers up to 65,536
        rows, else 32-bit) and of the boundaries.
        """
        if self._groups is None:
            nv = self._n_valid
            ties = np.array([max(k - 1, 0) - np.count_nonzero(b[: max(k - 1, 0)])
                             for k, b in zip(nv, self._boundary)])
            features = np.lexsort((ties, nv)).astype(np.int32)
            groups, counts = [], []
            for k in np.unique(nv):
                same = features[nv[features] == k]
                for a in range(0, same.size, 4):
                    g = same[a:a + 4]
                    groups.append(np.concatenate([g, np.repeat(g[:1], 4 - g.size)]))
                    counts.append(k)
            group_features = np.array(groups, dtype=np.int32).reshape(-1, 4)
            n = self._order.shape[1]
            # row numbers fit 16 bits below 65,537 rows: the pass then reads 8 bytes of
            # order a step instead of 16
            index = np.uint16 if self.n_samples <= 65536 else np.int32
            order4 = np.empty((len(groups), n, 4), dtype=index)
            bd4 = np.empty((len(groups), n, 4), dtype=np.int8)
            _presort.interleave_presort(self._order, self._boundary, group_features,
                                        self.n_threads, order4, bd4)
            self._groups = (order4, bd4, group_features, np.array(counts, dtype=np.int32))
        return self._groups

    def _prepare_hist(self, Xa, active, max_bins):
        d = self.n_features
        edges = np.full((d, 255), np.inf)
        n_edges = np.zeros(d, dtype=np.int32)

        binned = np.empty((d, self.n_samples), dtype=np.uint8) if self._all_active else None

        def make_edges(rows):
            # each thread transposes and sorts its features a few at a time, in place
            # (the radix sort releases the GIL): no whole transposed copy of X is made,
            # and the small buffer stays in cache instead of faulting in fresh memory
            for a in range(rows.start, rows.stop, _SORT_CHUNK):
                b = min(a + _SORT_CHUNK, rows.stop)
                cols = np.array(Xa[:, a:b].T, order="C")  # a copy, even of a
                if binned is not None:                      # column-major X
                    # every row is weighted: edges and codes from one argsort
                    _presort.bin_sorted_rows(cols, max_bins, edges[a:b], n_edges[a:b],
                                             binned[a:b])
                    continue
                _presort.sort_rows(cols)
                for j, col in zip(range(a, b), cols):
                    e = _bin_edges(col[: np.searchsorted(col, np.inf, side="right")],
                                   max_bins)
                    edges[j, : e.size] = e
                    n_edges[j] = e.size

        _run_blocks(make_edges, d, self.n_threads)
        self.bin_edges = edges
        self.n_bin_edges = n_edges
        if binned is not None:
            self._binned = binned
        elif self.X.flags.f_contiguous and not self.X.flags.c_contiguous:
            # rows without weight are binned too (the sides of every row are read)
            self._binned = _binning.bin_columns(self.X.T, edges, n_edges, self.n_threads)
        else:
            self._binned = _binning.bin_rows(np.ascontiguousarray(self.X), edges, n_edges,
                                             self.n_threads)
        self._rows = active
        counts_src = self._binned if self._all_active else self._binned[:, active]
        nonempty = np.zeros((d, 256), dtype=np.uint8)
        for j in range(d):
            nonempty[j] = np.bincount(counts_src[j], minlength=256) > 0
        value_bins = nonempty[:, :255]
        last = np.where(value_bins.any(axis=1), 254 - np.argmax(value_bins[:, ::-1], axis=1), -1)
        self._nonempty = nonempty
        self._last_bin = last.astype(np.int32)
        # per-bin sums of the last single-column query, updated by the next one
        # (see _hist_changes)
        self._hist = np.zeros((d, 256))
        self._conf_hist = np.zeros((d, 512))
        self._hist_prev = {}  # the last query of each kind
        self._hist_age = {}   # queries since each kind's sums were built afresh

    def _hist_changes(self, v):
        """How the single-column histogram query ``v`` differs from the last one.

        Returns ``(rebuild, scale, changed, delta)`` for ``halfline_hist_1``: the
        kept per-bin sums are reused when at least 40 % of the weighted rows of ``v``
        are one factor times the last query's (as after a discrete boosting round,
        which multiplies its misclassified rows by one factor and the rest by
        another: the factor of the larger group is taken); the other rows are added
        as ``delta``. Rows whose ratio is within
        ``_SAME_RATIO`` of the factor count as scaled: their neglected difference is
        the rounding of the weights' normalisation (a few ulps), and a rebuild every
        ``_HIST_REFRESH`` queries keeps the sums within about 1e-14 of sums built
        afresh, far inside the ``rtol`` (1e-10) within which the search treats gains
        as ties: the same splits, unless two gains differ by that tolerance to 1e-14.
        """
        rebuild, factors, changed, delta = self._kept_sums("halfline", v[:, None])
        return rebuild, float(factors[0]), changed, delta[:, 0]

    def _kept_sums(self, kind, V):
        """:meth:`_hist_changes` for the ``kind`` of query (its own kept sums) with
        ``V`` of shape (n, K): one factor per column. Returns ``(rebuild, factors,
        changed, delta)``, ``delta`` of shape (len(changed), K)."""
        prev = self._hist_prev.get(kind)
        self._hist_prev[kind] = np.array(V, dtype=np.float64, order="C")
        K = V.shape[1]
        none = np.ones(K), np.empty(0, dtype=np.int32), np.empty((0, K))
        age = self._hist_age.get(kind, 0)
        found = None
        if prev is not None and age < _HIST_REFRESH:
            found = _binning.scaled_rows(prev, self._hist_prev[kind], self._rows,
                                         self._all_active, _SAME_RATIO, 0.4)
        if found is None:
            self._hist_age[kind] = 0
            return (True, *none)
        self._hist_age[kind] = age + 1
        return (False, *found)

    def subset(self, rows, sample_weight):
        """The search over ``X[rows]`` with ``sample_weight``, without sorting again.

        Exact mode only: the presorted order of this search is filtered to the rows
        kept (and weighted), which is O(n d) instead of the O(n d log n) of a fresh
        sort and gives the same search as ``StumpSearch(X[rows], sample_weight)``.
        ``rows`` must not repeat, and a row with zero weight here cannot get a weight
        in the subset (it was never sorted).
        """
        if self.splitter != "exact":
            raise ValueError("subset needs splitter='exact'.")
        rows = np.asarray(rows, dtype=np.intp)
        child = object.__new__(StumpSearch)
        child.X = self.X[rows]
        child.n_samples, child.n_features = child.X.shape
        child.splitter = "exact"
        child.active = np.flatnonzero(np.asarray(sample_weight) > 0).astype(np.int32)
        child._all_active = child.active.size == child.n_samples
        small = child.active.size * child.n_features < SMALL_PROBLEM
        child.n_threads = 1 if small else self.n_threads
        parent_active = np.zeros(self.n_samples, dtype=bool)
        parent_active[self.active] = True
        if not parent_active[rows[child.active]].all():
            raise ValueError("subset: a row without weight in this search got a weight.")
        # parent row -> child row, -1 for rows left out or without weight
        new_index = np.full(self.n_samples, -1, dtype=np.int32)
        new_index[rows[child.active]] = child.active
        shape = (self.n_features, child.active.size)
        child._xs = np.empty(shape)
        child._order = np.empty(shape, dtype=np.int32)
        child._boundary = np.empty(shape, dtype=np.uint8)
        _presort.filter_presort(self._xs, self._order, new_index, child.n_threads,
                               child._xs, child._order, child._boundary)
        child._n_valid = (~np.isnan(child._xs)).sum(axis=1).astype(np.int32)
        child._groups = None
        return child

    # -- searches --------------------------------------------------------------------
    def _total(self, v):
        return (v if self._all_active else v[self.active]).sum(axis=0)

    def halfline(self, v):
        """Best region ``{x > thr}`` or ``{x <= thr}`` per feature and column of ``v``.

        The gains of every feature come from one pass per column (per four columns for
        an (n, K) query); the threshold of a feature is located when asked for
        (``HalflineSplits.locate``), as a boosting round needs only its winner's.
        """
        v = np.ascontiguousarray(v, dtype=np.float64)
        if v.ndim == 1:
            v = v[:, None]
        d, K = self.n_features, v.shape[1]
        total = self._total(v)
        absv = v if self._all_active else v[self.active]
        tol = self.rtol * np.abs(absv).sum(axis=0)
        gain = np.empty((d, K))
        nan_mass = np.empty((d, K))
        if self.splitter == "exact":
            # per column, one pass for the gains of every feature (no positions: the
            # fastest loop), then the threshold only where it is asked for
            cols = [np.ascontiguousarray(v[:, k]) for k in range(K)]
            if K == 1:
                g_right, g_left, m = np.empty(d), np.empty(d), np.empty(d)
                if _split_search.avx2_active():
                    _split_search.halfline_gains_1_grouped(
                        *self._grouped_layout(), self._order, cols[0], float(total[0]),
                        self.n_threads, g_right, g_left, m)
                else:
                    _split_search.halfline_gains_1(
                        self._order, self._boundary, self._n_valid, cols[0],
                        float(total[0]), self.n_threads, g_right, g_left, m)
                gain[:, 0] = np.maximum(g_right, g_left) + np.maximum(m, 0.0)
                nan_mass[:, 0] = m
            else:
                # four columns per pass, the last group padded with zero columns
                for k0 in range(0, K, 4):
                    width = min(4, K - k0)
                    v4 = np.zeros((v.shape[0], 4))
                    v4[:, :width] = v[:, k0:k0 + width]
                    low, high, m = np.empty((d, 4)), np.empty((d, 4)), np.empty((d, 4))
                    _split_search.halfline_gains_4(self._order, self._boundary,
                                                   self._n_valid, v4, self.n_threads,
                                                   low, high, m)
                    ks = slice(k0, k0 + width)
                    low, high, m = low[:, :width], high[:, :width], m[:, :width]
                    best = np.maximum(total[ks] - m - low, high)  # right, left regions
                    gain[:, ks] = np.where(np.isfinite(high), best + np.maximum(m, 0.0),
                                           -np.inf)
                    nan_mass[:, ks] = m

            def locate(j, k):
                _, t, r = _split_search.locate_1(self._xs, self._order, self._boundary,
                                                 self._n_valid, cols[k], float(total[k]),
                                                 float(tol[k]), int(j))
                return t, r

            return HalflineSplits(gain, nan_mass, total, locate=locate)
        thr = np.empty((d, K))
        right = np.empty((d, K), dtype=np.uint8)
        if K == 1:
            g, t, r, m = gain[:, 0], thr[:, 0], right[:, 0], nan_mass[:, 0]
            col = np.ascontiguousarray(v[:, 0])
            rebuild, scale, changed, delta = self._hist_changes(col)
            _split_search.halfline_hist_1(self._binned, self._rows, self._all_active,
                                          self.bin_edges, self._nonempty, self._last_bin,
                                          col, float(tol[0]), self.n_threads, g, t, r, m,
                                          self._hist, rebuild, scale, changed, delta)
            gain, thr, right, nan_mass = g[:, None], t[:, None], r[:, None], m[:, None]
        else:
            _split_search.halfline_hist(self._binned, self._rows, self.bin_edges,
                                        self._nonempty, self._last_bin, v, tol,
                                        self.n_threads, gain, thr, right, nan_mass)
        return HalflineSplits(gain, nan_mass, total, thr, right.astype(bool))

    def halfline_columns(self, V, locate=False):
        """Several independent :meth:`halfline` queries answered in one fused pass.

        ``V`` has shape (m, n_samples), one query per row (the weights of m binary
        boosting problems on the same rows). Returns m HalflineSplits, the i-th equal
        bit for bit to ``halfline(V[i])``: in exact mode every four queries share one
        pass over the sorted order (the (n, 4) kernel), and each column's gains, totals
        and tolerances are formed with the arithmetic of the single-column pass.

        ``locate=True`` (exact mode) also names each query's winner, as a boosting
        round on ``v = w y`` (``y`` in {-1, +1}) picks it: the split's ``winner`` is
        ``(feature, threshold, right, heavier, nan_right, sides)``, with the feature
        that ``best_index`` picks within ``rtol * sum(|v|)`` (-1 when no feature has a
        threshold), its region (:meth:`HalflineSplits.locate`), whether ``{x > thr}``
        holds more of ``|v|`` (:meth:`heavier_side`), the side of NaN that
        ``best_region_stump`` chooses and the side of every row (:meth:`goes_right`).
        """
        V = np.ascontiguousarray(V, dtype=np.float64)
        if self.splitter != "exact":
            return [self.halfline(v) for v in V]
        m, d = V.shape[0], self.n_features
        # totals and tolerances per column, as halfline(V[i]) forms them (the row sums
        # of a C-ordered array are the sums of its rows taken one by one)
        absV = np.abs(V)
        Va = V if self._all_active else np.ascontiguousarray(V[:, self.active])
        totals = Va.sum(axis=1)
        abs_sum = absV.sum(axis=1)
        tols = self.rtol * (abs_sum if self._all_active
                            else np.ascontiguousarray(absV[:, self.active]).sum(axis=1))
        pick_tols = self.rtol * abs_sum if locate else np.empty(0)
        gain, nan_mass = np.empty((m, d)), np.empty((m, d))
        best = np.full(m, -1, dtype=np.intp)
        thr = np.full(m, np.nan)
        right, heavier, nan_right = (np.zeros(m, dtype=np.uint8) for _ in range(3))
        sides = np.zeros((m, self.n_samples) if locate else (0, 0), dtype=np.uint8)
        _split_search.halfline_columns_exact(
            self._xs, self._order, self._boundary, self._n_valid, V, totals, tols,
            pick_tols, self.n_threads, gain, nan_mass, best, thr, right, heavier,
            nan_right, sides)
        out = []
        for i in range(m):
            split = HalflineSplits(gain[i][:, None], nan_mass[i][:, None],
                                   totals[i:i + 1],
                                   locate=self._locator(V[i], totals[i], tols[i]))
            if locate:
                split.winner = (int(best[i]), float(thr[i]), bool(right[i]),
                                bool(heavier[i]), bool(nan_right[i]), sides[i].view(bool))
            out.append(split)
        return out

    def _locator(self, v, total, tol):
        def locate(j, k=0):
            _, t, r = _split_search.locate_1(self._xs, self._order, self._boundary,
                                             self._n_valid, v, float(total), float(tol),
                                             int(j))
            return t, r

        return locate

    def samme(self, v):
        """Best two-leaf stump for nonnegative class weights ``v`` of shape (n, K).

        Each leaf predicts its heaviest class; the stump maximises the correctly
        classified weight. Returns None when no feature has a threshold.
        """
        v = np.ascontiguousarray(v, dtype=np.float64)
        d = self.n_features
        total = self._total(v)
        tol = self.rtol * float(total.sum())
        gain = np.empty(d)
        thr = np.empty(d)
        nan_right = np.empty(d, dtype=np.uint8)
        if self.splitter == "exact":
            _split_search.samme_exact(self._xs, self._order, self._n_valid, v, total, tol,
                                      self.n_threads, gain, thr, nan_right)
        else:
            _split_search.samme_hist(self._binned, self._rows, self.bin_edges,
                                     self._nonempty, self._last_bin, v, tol,
                                     self.n_threads, gain, thr, nan_right)
        j = best_index(gain, tol)
        if j < 0:
            return None
        col = self.X[:, j] if self._all_active else self.X[self.active, j]
        va = v if self._all_active else v[self.active]
        nan = np.isnan(col)
        go_right = col > thr[j]
        nan_mass = va[nan].sum(axis=0)
        nan_r = bool(nan_right[j])
        if not nan_mass.any():
            mass = va.sum(axis=1)
            nan_r = bool(mass[go_right].sum() > mass[~go_right & ~nan].sum())
        go_right = go_right | (nan & nan_r)
        right_w = va[go_right].sum(axis=0)
        left_w = va[~go_right].sum(axis=0)
        lc, rc = int(np.argmax(left_w)), int(np.argmax(right_w))
        return SammeStump(j, float(thr[j]), nan_r, lc, rc, float(left_w[lc] + right_w[rc]))

    def confidence(self, w_pos, w_neg, criterion):
        """Best confidence-rated split per feature for the class weights of the rows.

        A split sends the rows with ``x > thr`` right, the others left and the NaN rows
        to the side that gives the lower criterion (left on a tie). With ``W+`` and
        ``W-`` the summed ``w_pos`` and ``w_neg`` of a side, the criterion is a sum over
        the two sides of

        - ``2 sqrt(W+ W-)`` for ``criterion="real"`` (Real AdaBoost's normaliser Z);
        - ``4 W+ W- / (W+ + W-)`` for ``criterion="gentle"`` (the weighted squared error
          of the side's weighted mean of y in {-1, +1}, that is
          ``W - (W+ - W-)^2 / W``, written without the cancellation), 0 for an empty
          side.

        One compiled pass of running sums per feature scores every threshold. Per
        feature the lowest criterion is found, and the lowest threshold whose criterion
        is within ``tol = rtol * sum(w_pos + w_neg)`` of it is returned. The numbers do
        not depend on ``n_threads``.

        Parameters
        ----------
        w_pos, w_neg : ndarray of shape (n_samples,)
            Nonnegative weights of the positive and negative class (a row's weight in
            one of them, 0 in the other). Rows without sample weight are ignored.
        criterion : {"real", "gentle"}

        Returns
        -------
        ConfidenceSplits
        """
        if criterion not in ("real", "gentle"):
            raise ValueError(f"criterion must be 'real' or 'gentle', got {criterion!r}.")
        w_pos = np.asarray(w_pos, dtype=np.float64)
        w_neg = np.asarray(w_neg, dtype=np.float64)
        d = self.n_features
        tol = self.rtol * float(np.add(w_pos, w_neg).sum())
        w2 = np.empty((self.n_samples, 2))
        w2[:, 0] = w_pos
        w2[:, 1] = w_neg
        loss = np.full(d, np.inf)
        thr = np.full(d, np.nan)
        nan_right = np.zeros(d, dtype=np.uint8)
        sums = np.zeros((d, 6))
        gentle = criterion == "gentle"
        if self.splitter == "exact":
            if self._order.shape[1] >= 2:  # else no threshold anywhere
                _confidence_search.confidence_exact(
                    self._xs, self._order, self._boundary, self._n_valid, w2, gentle, tol,
                    self.n_threads, loss, thr, nan_right, sums)
        else:
            # a round multiplies each row by one of four factors (its leaf and class):
            # the kept per-bin sums of each class are scaled and the rows of the
            # other leaf added (see _hist_changes)
            rebuild, factors, changed, delta = self._kept_sums("confidence", w2)
            _confidence_search.confidence_hist(
                self._binned, self._rows, self._all_active, self.bin_edges,
                self._nonempty, self._last_bin, w2, gentle, tol, self.n_threads, loss, thr,
                nan_right, sums, self._conf_hist, rebuild, float(factors[0]),
                float(factors[1]), changed, delta)
        return ConfidenceSplits(loss, thr, nan_right.astype(bool),
                                (sums[:, 4] > 0) | (sums[:, 5] > 0), sums, tol)

    def goes_right(self, feature, threshold, nan_right):
        """Boolean (n_samples,): the rows that go right at one stump.

        Read from the prepared (sorted or binned) data instead of the column of X,
        which in a C-ordered X is a strided, cache-unfriendly read. In exact mode rows
        with zero sample weight are not in the prepared data and come out False.
        """
        if self.splitter == "exact":
            out = np.zeros(self.n_samples, dtype=np.uint8)
            _presort.presorted_sides(self._xs, self._order, self._n_valid, int(feature),
                                    float(threshold), bool(nan_right), out)
            return out.view(bool)
        col = self._binned[feature]
        b = np.searchsorted(self.bin_edges[feature, : self.n_bin_edges[feature]],
                            threshold)
        return np.where(col == 255, bool(nan_right), col > b)

    def heavier_side(self, features, thresholds, mass):
        """For each (feature, threshold): does ``x > thr`` carry more mass than ``x <= thr``?

        NaN rows and rows with zero sample weight are ignored. In exact mode the masses
        are summed in sorted order (as :meth:`halfline_columns` sums them for its
        winners).
        """
        mass = np.asarray(mass, dtype=np.float64)
        features = np.asarray(features, dtype=np.intp)
        thresholds = np.asarray(thresholds, dtype=np.float64)
        if self.splitter == "exact":
            # the sorted order holds the weighted rows, NaN last: x > thr is a suffix
            out = np.empty(features.shape[0], dtype=np.uint8)
            _split_search.heavier_exact(self._xs, self._order, self._n_valid,
                                        np.ascontiguousarray(features),
                                        np.ascontiguousarray(thresholds),
                                        np.ascontiguousarray(mass), out)
            return out.view(bool)
        mass = np.ascontiguousarray(mass)
        out = []
        for j, t in zip(features, thresholds):
            b = np.searchsorted(self.bin_edges[j, : self.n_bin_edges[j]], t)
            out.append(_binning.heavier_binned(self._binned[j], int(b), mass, self._rows,
                                               self._all_active))
        return np.array(out, dtype=bool)


def _run_blocks(func, n, n_threads):
    """Call ``func(slice)`` over ``n_threads`` contiguous blocks of ``range(n)``."""
    bounds = np.linspace(0, n, min(n_threads, max(n, 1)) + 1).astype(int)
    blocks = [slice(a, b) for a, b in zip(bounds[:-1], bounds[1:]) if b > a]
    if len(blocks) <= 1:
        for b in blocks:
            func(b)
        return
    with ThreadPoolExecutor(len(blocks)) as pool:
        list(pool.map(func, blocks))


def best_index(gain, tol):
    """Index of the largest gain; within ``tol`` of it the lowest index wins; -1 if none."""
    gain = np.asarray(gain)
    if gain.size == 0 or not np.isfinite(gain).any():
        return -1
    top = np.max(gain[np.isfinite(gain)])
    return int(np.flatnonzero(gain >= top - tol)[0])


def _bin_edges(col, max_bins):
    """Bin edges of one sorted column without NaN: at most ``max_bins - 1``.

    Midpoints between consecutive distinct values when there are at most ``max_bins``
    of them (then binning loses nothing), else the ``max_bins - 1`` inner quantiles
    (method "midpoint"), deduplicated.
    """
    if col.size == 0:
        return np.empty(0)
    distinct = col[np.concatenate(([True], col[1:] != col[:-1]))]
    if distinct.size <= max_bins:
        a, b = distinct[:-1], distinct[1:]
        mid = a + (b - a) * 0.5
        return np.where(mid >= b, a, mid)
    pos = np.linspace(0, 1, max_bins + 1)[1:-1] * (col.size - 1)
    lo, hi = np.floor(pos).astype(np.intp), np.ceil(pos).astype(np.intp)
    edges = np.unique(col[lo] + (col[hi] - col[lo]) * 0.5)
    # an edge must lie below the largest value, or the last bin would be empty
    return edges[edges < distinct[-1]]


def _as_u8(mask):
    return np.ascontiguousarray(mask, dtype=np.uint8)


def stumps_decision(X, features, thresholds, nan_right, left_values, right_values,
                    n_threads=1, table=None):
    """Sum of the stumps' leaf values for every row of X: shape (n_samples, K).

    ``table``: ``leaf_table(left_values, right_values)``, if the caller keeps it.
    """
    if table is None:
        table = leaf_table(left_values, right_values)
    return _predict.stumps_decision(
        X, np.ascontiguousarray(features, dtype=np.intp),
        np.ascontiguousarray(thresholds, dtype=np.float64), _as_u8(nan_right), table,
        int(n_threads))


def leaf_table(left_values, right_values):
    """The (T, 2, K) table of both leaves of every stump that the predictor reads."""
    return np.ascontiguousarray(np.stack([left_values, right_values], axis=1),
                                dtype=np.float64)


def stumps_sides(X, features, thresholds, nan_right, n_threads=1):
    """Boolean (n_samples, T): True where a row goes right at stump t."""
    return _predict.stumps_sides(
        X, np.ascontiguousarray(features, dtype=np.intp),
        np.ascontiguousarray(thresholds, dtype=np.float64), _as_u8(nan_right),
        int(n_threads)).view(bool)
