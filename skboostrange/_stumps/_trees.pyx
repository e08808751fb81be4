# Small regression trees for Gentle AdaBoost: a level-wise split search on the
# presorted layout of the exact stump search, and prediction with complete trees.
#
# Growing a tree one level at a time, every node of the level is searched in the same
# pass over a feature's presorted rows: a row adds its class weights to the running
# sums of its own node only, and a threshold of a node lies between two consecutive
# values of that node's rows. So a level costs one pass per feature whatever the
# number of nodes, and the thresholds are the midpoints of the node's own values (not
# of the whole training set's, as masking the weights of a stump search would give).
#
# The criterion of a side is Gentle AdaBoost's weighted squared error of y in
# {-1, +1} about the side's weighted mean, 4 W+ W- / (W+ + W-), as in the stump
# search. Each feature is handled by one thread from start to end, so the result does
# not depend on the number of threads.

from cython.parallel cimport prange, threadid
from libc.math cimport INFINITY, NAN
from libc.stdint cimport int32_t, uint8_t

import numpy as np

ctypedef Py_ssize_t intp

#: The smallest normal double: the floor of a side's total weight (an empty side
#: scores 0 / tiny = 0).
cdef double TINY = 2.2250738585072014e-308

cdef enum:
    # doubles of per-node work space per feature: NaN (W+, W-, count), left running
    # (W+, W-, count), the last value seen
    WORK = 7


cdef inline bint _goes_right(double x, double t, uint8_t nan_r) noexcept nogil:
    return (x > t) | ((x != x) & (nan_r != 0))


cdef inline double _midpoint(double a, double b) noexcept nogil:
    # A threshold strictly between a < b such that a <= thr < b holds in floating point.
    cdef double m = a + (b - a) * 0.5
    if m >= b:
        m = a
    return m


cdef inline double _sq(double p, double n) noexcept nogil:
    # One side's weighted squared error; sums that round to about -1e-17 count as 0.
    cdef double x = p * n, t = p + n
    if not x > 0.0:
        x = 0.0
    if not t > TINY:
        t = TINY
    return (x * 4.0) / t


cdef inline void _candidate(const double* b, const double* tot, double threshold,
                            double min_leaf, double tol, double* loss, double* thr,
                            uint8_t* nan_right) noexcept nogil:
    # The split of a node at ``threshold``: left sums b[3:6], NaN sums b[0:3], node
    # totals tot[0:3] (W+, W-, count). Kept when it beats
    # the node's best so far by more than tol (so among near-ties the lowest threshold
    # stays). The NaN rows go to the side with the strictly lower criterion (left on a
    # tie); a side with fewer than min_leaf rows rules its option out.
    cdef double nap = b[0], nan_ = b[1], nac = b[2]
    cdef double lp = b[3], ln = b[4], lc = b[5]
    cdef double rp = tot[0] - nap - lp, rn = tot[1] - nan_ - ln
    cdef double rc = tot[2] - nac - lc
    cdef double best = INFINITY, c
    cdef uint8_t side = 0
    if lc + nac >= min_leaf and rc >= min_leaf:
        best = _sq(lp + nap, ln + nan_) + _sq(rp, rn)
    if nac > 0.0 and lc >= min_leaf and rc + nac >= min_leaf:
        c = _sq(lp, ln) + _sq(rp + nap, rn + nan_)
        if c < best:
            best = c
            side = 1
    if best < loss[0] - tol:
        loss[0] = best
        thr[0] = threshold
        if nac > 0.0:
            nan_right[0] = side
        else:
            # no NaN row here: unseen NaN goes to the heavier side, as in the stumps
            nan_right[0] = (rp + rn) > (lp + ln)


cdef void _level_feature(intp j, const double[:, ::1] xs, const int32_t[:, ::1] order,
                         const int32_t[::1] n_valid, const int32_t[::1] node,
                         const double[:, ::1] w2, const double[:, ::1] node_tot,
                         double min_leaf, double tol, double[:, ::1] loss,
                         double[:, ::1] thr, uint8_t[:, ::1] nan_right,
                         double[:, ::1] work) noexcept nogil:
    cdef intp m = node_tot.shape[0], na = xs.shape[1], p, r, k, q
    cdef double* b
    cdef double x
    for k in range(m):
        b = &work[j, WORK * k]
        for q in range(WORK - 1):
            b[q] = 0.0
        b[WORK - 1] = NAN
        loss[j, k] = INFINITY
        thr[j, k] = NAN
        nan_right[j, k] = 0
    # NaN sorts last: the node's NaN sums first, since every split needs them
    for p in range(n_valid[j], na):
        r = order[j, p]
        k = node[r]
        if k < 0:
            continue
        b = &work[j, WORK * k]
        b[0] += w2[r, 0]
        b[1] += w2[r, 1]
        b[2] += 1.0
    for p in range(n_valid[j]):
        r = order[j, p]
        k = node[r]
        if k < 0:
            continue
        b = &work[j, WORK * k]
        x = xs[j, p]
        if b[5] > 0.0 and x > b[6]:
            # between the node's last value seen and this one
            _candidate(b, &node_tot[k, 0], _midpoint(b[6], x), min_leaf, tol,
                       &loss[j, k], &thr[j, k], &nan_right[j, k])
        b[3] += w2[r, 0]
        b[4] += w2[r, 1]
        b[5] += 1.0
        b[6] = x


def tree_level_exact(const double[:, ::1] xs, const int32_t[:, ::1] order,
                     const int32_t[::1] n_valid, const int32_t[::1] node,
                     const double[:, ::1] w2, const double[:, ::1] node_tot,
                     double min_leaf, double tol, int n_threads, double[:, ::1] loss,
                     double[:, ::1] thr, uint8_t[:, ::1] nan_right):
    """Best split per (feature, node) of one tree level.

    ``xs``, ``order``, ``n_valid``: the presorted layout of a ``StumpSearch``; ``node``:
    the node (0 .. m-1) of every row of X, -1 for rows outside the tree; ``w2``: the
    rows' (W+, W-); ``node_tot``: per node (W+, W-, rows). Writes ``loss``, ``thr`` and
    ``nan_right`` of shape (n_features, m): +inf, NaN and 0 where no split leaves
    ``min_leaf`` rows on each side.
    """
    cdef intp d = xs.shape[0], m = node_tot.shape[0], j
    cdef double[:, ::1] work = np.empty((d, WORK * max(m, 1)))
    if n_threads <= 1 or d == 1:
        with nogil:
            for j in range(d):
                _level_feature(j, xs, order, n_valid, node, w2, node_tot, min_leaf, tol,
                               loss, thr, nan_right, work)
    else:
        for j in prange(d, nogil=True, num_threads=n_threads, schedule="dynamic"):
            _level_feature(j, xs, order, n_valid, node, w2, node_tot, min_leaf, tol,
                           loss, thr, nan_right, work)


cdef void _build_feature(intp j, const uint8_t[:, ::1] binned, const int32_t[::1] rows,
                         const int32_t[::1] node, const int32_t[::1] slot,
                         const double[:, ::1] w2, double[:, :, :, ::1] H) noexcept nogil:
    cdef intp q, r, s, b, c
    cdef double* h
    for s in range(slot.shape[0]):
        if slot[s] >= 0:
            for b in range(256):
                for c in range(3):
                    H[j, slot[s], b, c] = 0.0
    for q in range(rows.shape[0]):
        r = rows[q]
        s = slot[node[r]]
        if s < 0:
            continue
        h = &H[j, s, binned[j, r], 0]
        h[0] += w2[r, 0]
        h[1] += w2[r, 1]
        h[2] += 1.0


def hist_build(const uint8_t[:, ::1] binned, const int32_t[::1] rows,
               const int32_t[::1] node, const int32_t[::1] slot,
               const double[:, ::1] w2, double[:, :, :, ::1] H, int n_threads):
    """Histograms of (W+, W-, rows) per feature, node and bin: ``H[j, slot[k], b]`` for
    the nodes ``k`` with ``slot[k] >= 0`` (zeroed first), from the rows ``rows``."""
    cdef intp d = binned.shape[0], j
    if n_threads <= 1 or d == 1:
        with nogil:
            for j in range(d):
                _build_feature(j, binned, rows, node, slot, w2, H)
    else:
        for j in prange(d, nogil=True, num_threads=n_threads, schedule="dynamic"):
            _build_feature(j, binned, rows, node, slot, w2, H)


cdef void _splits_feature(intp j, const double[:, :, :, ::1] H, const double[:, ::1] edges,
                          const int32_t[::1] n_edges, const double[:, ::1] node_tot,
                          double min_leaf, double tol, double[:, ::1] loss,
                          double[:, ::1] thr, uint8_t[:, ::1] nan_right) noexcept nogil:
    cdef intp k, bn
    cdef double b[WORK]
    cdef const double* h
    for k in range(node_tot.shape[0]):
        loss[j, k] = INFINITY
        thr[j, k] = NAN
        nan_right[j, k] = 0
        h = &H[j, k, 0, 0]
        b[0] = h[255 * 3]
        b[1] = h[255 * 3 + 1]
        b[2] = h[255 * 3 + 2]
        b[3] = 0.0
        b[4] = 0.0
        b[5] = 0.0
        for bn in range(n_edges[j]):
            if h[3 * bn + 2] == 0.0:
                continue
            b[3] += h[3 * bn]
            b[4] += h[3 * bn + 1]
            b[5] += h[3 * bn + 2]
            _candidate(b, &node_tot[k, 0], edges[j, bn], min_leaf, tol, &loss[j, k],
                       &thr[j, k], &nan_right[j, k])


def hist_splits(const double[:, :, :, ::1] H, const double[:, ::1] edges,
                const int32_t[::1] n_edges, const double[:, ::1] node_tot,
                double min_leaf, double tol, int n_threads, double[:, ::1] loss,
                double[:, ::1] thr, uint8_t[:, ::1] nan_right):
    """Best split per (feature, node) from the histograms ``H[j, k]`` of a level (as
    :func:`tree_level_exact` writes them); a split after each non-empty bin, at the
    bin's upper edge."""
    cdef intp d = H.shape[0], j
    if n_threads <= 1 or d == 1:
        with nogil:
            for j in range(d):
                _splits_feature(j, H, edges, n_edges, node_tot, min_leaf, tol, loss, thr,
                                nan_right)
    else:
        for j in prange(d, nogil=True, num_threads=n_threads, schedule="dynamic"):
            _splits_feature(j, H, edges, n_edges, node_tot, min_leaf, tol, loss, thr,
                            nan_right)


cdef inline void _move(int32_t[::1] node, intp r, intp c, const double[:, ::1] w2,
                       double[:, ::1] child_tot) noexcept nogil:
    # row r into child c, and its weights into the child's sums
    node[r] = <int32_t> c
    child_tot[c, 0] += w2[r, 0]
    child_tot[c, 1] += w2[r, 1]
    child_tot[c, 2] += 1.0


def route_rows(const double[:, ::1] X, const int32_t[::1] rows, int32_t[::1] node,
               const intp[::1] feature, const double[::1] threshold,
               const uint8_t[::1] nan_right, const double[:, ::1] w2,
               double[:, ::1] child_tot):
    """Move every row of ``rows`` from its node ``k`` to child ``2k`` (left) or
    ``2k + 1`` (right) of the next level, in place, and sum the children's (W+, W-,
    rows) into ``child_tot`` (zeroed by the caller). A node with feature -1 sends all
    its rows left."""
    cdef intp q, r, k, j, c
    with nogil:
        for q in range(rows.shape[0]):
            r = rows[q]
            k = node[r]
            j = feature[k]
            c = 2 * k
            if j >= 0 and _goes_right(X[r, j], threshold[k], nan_right[k]):
                c = c + 1
            _move(node, r, c, w2, child_tot)


def route_rows_binned(const uint8_t[:, ::1] binned, const int32_t[::1] rows,
                      int32_t[::1] node, const intp[::1] feature,
                      const intp[::1] split_bin, const uint8_t[::1] nan_right,
                      const double[:, ::1] w2, double[:, ::1] child_tot):
    """:func:`route_rows` from the bin codes of a histogram search: a row goes right
    when its bin is above the split's bin (``x > edges[bin]``), NaN (bin 255) to
    ``nan_right``; one byte read per row instead of a double of X."""
    cdef intp q, r, k, j, c
    cdef uint8_t code
    with nogil:
        for q in range(rows.shape[0]):
            r = rows[q]
            k = node[r]
            j = feature[k]
            c = 2 * k
            if j >= 0:
                code = binned[j, r]
                if code == 255:
                    c = c + (nan_right[k] != 0)
                else:
                    c = c + (code > split_bin[k])
            _move(node, r, c, w2, child_tot)


cdef inline double _own_loss(const double* t) noexcept nogil:
    # A node's weighted squared error before splitting, 4 max(W+ W-, 0) / (W+ + W-);
    # 0 for an empty node.
    cdef double s = t[0] + t[1], x = t[0] * t[1]
    if not s > 0.0:
        return 0.0
    if not x > 0.0:
        x = 0.0
    return (4.0 * x) / s


cdef inline intp _lower_bound(const double* a, intp n, double v) noexcept nogil:
    # The first index with a[i] >= v (numpy.searchsorted, side="left").
    cdef intp lo = 0, hi = n, mid
    while lo < hi:
        mid = (lo + hi) >> 1
        if a[mid] < v:
            lo = mid + 1
        else:
            hi = mid
    return lo


cdef void _hist_segments(intp j, const uint8_t[:, ::1] binned, const int32_t* idx,
                         const double* wq, const uint8_t* cls, const intp* starts,
                         const intp* build, intp n_build, double* H, intp m) noexcept nogil:
    # Feature j's histograms of the nodes build[0 .. n_build - 1] of a level of m
    # nodes, from their rows idx[starts[c] .. starts[c + 1] - 1], into H laid out as
    # (n_features, m, 256, 3). A row has weight in one class only: wq[q] is it and
    # cls[q] its column (0: W+, 1: W-), aligned with idx; the other column would add
    # an exact 0, so one addition fewer per row gives the same sums.
    cdef intp t, c, q
    cdef double* hc
    cdef double* h
    cdef const uint8_t* col = &binned[j, 0]
    for t in range(n_build):
        c = build[t]
        hc = H + (j * m + c) * 768
        for q in range(768):
            hc[q] = 0.0
        for q in range(starts[c], starts[c + 1]):
            h = hc + 3 * col[idx[q]]
            h[cls[q]] += wq[q]
            h[2] += 1.0


cdef void _hist_block(intp jb, intp d, const uint8_t[:, ::1] binned, const int32_t* idx,
                      const double* wq, const uint8_t* cls, const intp* starts,
                      const intp* build, intp n_build, double* H, intp m) noexcept nogil:
    # _hist_segments of features 4 jb .. 4 jb + 3: four at a time where there are
    # four, so that a row's index and weights are read once for the four and the
    # four independent additions overlap. Each feature's sums still run over the
    # rows in the same order, so the histograms are those of _hist_segments.
    cdef intp j0 = 4 * jb, t, c, q, r, k, k0, k1, k2, k3
    cdef double a
    cdef intp b
    cdef double* h0
    cdef double* h1
    cdef double* h2
    cdef double* h3
    cdef double* h
    cdef const uint8_t* c0
    cdef const uint8_t* c1
    cdef const uint8_t* c2
    cdef const uint8_t* c3
    if j0 + 4 > d:
        for k in range(j0, d):
            _hist_segments(k, binned, idx, wq, cls, starts, build, n_build, H, m)
        return
    c0 = &binned[j0, 0]
    c1 = &binned[j0 + 1, 0]
    c2 = &binned[j0 + 2, 0]
    c3 = &binned[j0 + 3, 0]
    for t in range(n_build):
        c = build[t]
        h0 = H + (j0 * m + c) * 768
        h1 = H + ((j0 + 1) * m + c) * 768
        h2 = H + ((j0 + 2) * m + c) * 768
        h3 = H + ((j0 + 3) * m + c) * 768
        for q in range(768):
            h0[q] = 0.0
            h1[q] = 0.0
            h2[q] = 0.0
            h3[q] = 0.0
        for q in range(starts[c], starts[c + 1]):
            # every load before the first store: a byte may alias a double, so the
            # compiler would not move a later code's load ahead of a store itself
            r = idx[q]
            a = wq[q]
            b = cls[q]
            k0 = 3 * c0[r]
            k1 = 3 * c1[r]
            k2 = 3 * c2[r]
            k3 = 3 * c3[r]
            h0[k0 + b] += a
            h0[k0 + 2] += 1.0
            h1[k1 + b] += a
            h1[k1 + 2] += 1.0
            h2[k2 + b] += a
            h2[k2 + 2] += 1.0
            h3[k3 + b] += a
            h3[k3 + 2] += 1.0


cdef void _subtract_feature(intp j, const double* H, double* Hc, intp m,
                            const intp* feature_of_node, const intp* small) noexcept nogil:
    # Feature j's histograms of the children of a level of m nodes: the smaller child
    # of a split is built already (_hist_segments); its sibling is the parent's minus
    # it (weights that cancel leave rounding residue: floored at 0, counts are exact).
    # A node without a split hands its histogram to its left child, an empty one to
    # its right child.
    cdef intp k, q, s, big
    cdef const double* hp
    cdef const double* hs
    cdef double* hb
    cdef double x
    for k in range(m):
        hp = H + (j * m + k) * 768
        if feature_of_node[k] < 0:
            hb = Hc + (j * 2 * m + 2 * k) * 768
            for q in range(768):
                hb[q] = hp[q]
                hb[768 + q] = 0.0
            continue
        s = small[k]
        big = 4 * k + 1 - s
        hs = Hc + (j * 2 * m + s) * 768
        hb = Hc + (j * 2 * m + big) * 768
        for q in range(768):
            x = hp[q] - hs[q]
            hb[q] = x if x > 0.0 else 0.0


cdef void _children_block(intp jb, intp d, const uint8_t[:, ::1] binned,
                          const int32_t* idx, const double* wq, const uint8_t* cls,
                          const intp* starts, const intp* build, intp n_build,
                          const double* H, double* Hc, intp m, const intp* feature_of_node,
                          const intp* small) noexcept nogil:
    # The children's histograms of features 4 jb .. 4 jb + 3 (one thread's work).
    cdef intp j
    _hist_block(jb, d, binned, idx, wq, cls, starts, build, n_build, Hc, 2 * m)
    for j in range(4 * jb, min(4 * jb + 4, d)):
        _subtract_feature(j, H, Hc, m, feature_of_node, small)


cdef inline void _gather(const double[:, ::1] w2, intp r, double* wq,
                         uint8_t* cls) noexcept nogil:
    # Row r's weight and class column: a row of class +1 has w2[r, 1] = w - w = 0.
    cdef uint8_t c = w2[r, 1] != 0.0
    wq[0] = w2[r, c]
    cls[0] = c


def grow_hist_tree(const uint8_t[:, ::1] binned, const double[:, ::1] edges,
                   const int32_t[::1] n_edges, const int32_t[::1] active,
                   const double[:, ::1] w2, const double[::1] root_tot, int max_depth,
                   double min_leaf, double tol, int n_threads, intp[::1] features,
                   double[::1] thresholds, uint8_t[::1] nan_right, double[::1] gains,
                   double[::1] values, int32_t[::1] node):
    """A whole depth-``max_depth`` tree of the histogram splitter in one call.

    The same tree as growing it level by level with :func:`hist_build`,
    :func:`hist_splits` and :func:`route_rows_binned` and the sibling subtraction
    (bit for bit: every sum runs over the same rows in the same order), without the
    interpreter between the steps. The active rows are kept partitioned by node
    (stably, so each node's rows stay in ascending order) and their weights gathered
    alongside, so a histogram reads its node's rows contiguously; it fills four
    features per pass over them, and a row adds its weight to its own class's column
    only. ``active`` must be ascending (as ``StumpSearch.active`` is).

    ``root_tot``: (W+, W-, rows) of the active rows. Writes the split nodes
    (``features`` -1 where a node does not split), the leaf ``values`` and ``node``,
    the leaf of every active row (-1 elsewhere, untouched).
    """
    cdef intp d = binned.shape[0], n_act = active.shape[0], D = max_depth
    cdef intp nb = (d + 3) // 4
    cdef intp level, m, k, q, r, j, h, c, nl, nrr, s0, s1, n_build, sb
    cdef double top, own, best, lp, ln, rp, rn, fl, fr
    cdef uint8_t code
    cdef intp right, nanr
    idx_a = np.array(active, dtype=np.int32)
    buf_a = np.empty(max(n_act, 1), dtype=np.int32)
    wq_a = np.empty(max(n_act, 1))
    cls_a = np.empty(max(n_act, 1), dtype=np.uint8)
    cdef intp leaves = 1 << D
    starts_a = np.zeros(leaves + 1, dtype=np.intp)
    nstarts_a = np.zeros(leaves + 1, dtype=np.intp)
    tot_a = np.zeros((leaves, 3))
    ntot_a = np.zeros((leaves, 3))
    lf_a = np.full(leaves, -1, dtype=np.intp)
    sbin_a = np.zeros(leaves, dtype=np.intp)
    small_a = np.zeros(leaves, dtype=np.intp)
    build_a = np.zeros(leaves, dtype=np.intp)
    cdef int32_t[::1] idx = idx_a, buf = buf_a
    cdef double[::1] wq = wq_a
    cdef uint8_t[::1] cls = cls_a
    cdef intp[::1] starts = starts_a, nstarts = nstarts_a, lf = lf_a, sbin = sbin_a
    cdef intp[::1] small = small_a, build = build_a
    cdef double[:, ::1] tot = tot_a, ntot = ntot_a
    cdef double[:, ::1] loss, thr
    cdef uint8_t[:, ::1] nr
    cdef double[:, :, :, ::1] H, Hc
    cdef double* Hp
    tot[0, 0], tot[0, 1], tot[0, 2] = root_tot[0], root_tot[1], root_tot[2]
    starts[1] = n_act
    with nogil:
        for q in range(n_act):
            r = idx[q]
            _gather(w2, r, &wq[q], &cls[q])
    H = np.empty((d, 1, 256, 3))
    Hp = &H[0, 0, 0, 0]
    build[0] = 0
    if n_threads <= 1 or nb == 1:
        with nogil:
            for j in range(nb):
                _hist_block(j, d, binned, &idx[0], &wq[0], &cls[0], &starts[0], &build[0],
                            1, Hp, 1)
    else:
        for j in prange(nb, nogil=True, num_threads=n_threads, schedule="dynamic"):
            _hist_block(j, d, binned, &idx[0], &wq[0], &cls[0], &starts[0], &build[0], 1,
                        Hp, 1)
    for level in range(D):
        m = 1 << level
        loss = np.empty((d, m))
        thr = np.empty((d, m))
        nr = np.empty((d, m), dtype=np.uint8)
        hist_splits(H, edges, n_edges, tot[:m], min_leaf, tol, n_threads, loss, thr, nr)
        with nogil:
            # each node's split: the lowest feature within tol of the lowest loss,
            # kept when it beats the node's own error by more than tol
            n_build = 0
            for k in range(m):
                lf[k] = -1
                top = -INFINITY
                for j in range(d):
                    if loss[j, k] < INFINITY and -loss[j, k] > top:
                        top = -loss[j, k]
                if top == -INFINITY:
                    continue
                for j in range(d):
                    if -loss[j, k] >= top - tol:
                        break
                own = _own_loss(&tot[k, 0])
                if not loss[j, k] < own - tol:
                    continue
                h = m - 1 + k
                lf[k] = j
                features[h] = j
                thresholds[h] = thr[j, k]
                nan_right[h] = nr[j, k]
                gains[h] = own - loss[j, k]
                sbin[k] = _lower_bound(&edges[j, 0], n_edges[j], thr[j, k])
            # every row moves to its child 2k (left) or 2k + 1, stably
            for k in range(m):
                s0 = starts[k]
                s1 = starts[k + 1]
                j = lf[k]
                nl = 0
                nrr = 0
                # the children's sums in registers: a row adds its weights times 1 to
                # its side and times 0 (an exact 0) to the other
                lp = 0.0
                ln = 0.0
                rp = 0.0
                rn = 0.0
                if j < 0:
                    for q in range(s0, s1):
                        r = idx[q]
                        lp += w2[r, 0]
                        ln += w2[r, 1]
                    nl = s1 - s0
                else:
                    nanr = nan_right[m - 1 + k] != 0
                    sb = sbin[k]
                    for q in range(s0, s1):
                        # without a branch on the side, which is a coin toss for the
                        # predictor: the row is written to both places and one count
                        # advances (idx is rewritten behind the read position only)
                        r = idx[q]
                        code = binned[j, r]
                        right = (code > sb) if code != 255 else nanr
                        idx[s0 + nl] = <int32_t> r
                        buf[nrr] = <int32_t> r
                        nl = nl + 1 - right
                        nrr = nrr + right
                        fr = <double> right
                        fl = 1.0 - fr
                        lp += w2[r, 0] * fl
                        ln += w2[r, 1] * fl
                        rp += w2[r, 0] * fr
                        rn += w2[r, 1] * fr
                for q in range(nrr):
                    idx[s0 + nl + q] = buf[q]
                ntot[2 * k, 0] = lp
                ntot[2 * k, 1] = ln
                ntot[2 * k, 2] = <double> nl
                ntot[2 * k + 1, 0] = rp
                ntot[2 * k + 1, 1] = rn
                ntot[2 * k + 1, 2] = <double> nrr
                nstarts[2 * k] = s0
                nstarts[2 * k + 1] = s0 + nl
                if j >= 0:
                    small[k] = 2 * k if ntot[2 * k, 2] <= ntot[2 * k + 1, 2] else 2 * k + 1
                    build[n_build] = small[k]
                    n_build = n_build + 1
            nstarts[2 * m] = n_act
            for c in range(2 * m + 1):
                starts[c] = nstarts[c]
            for c in range(2 * m):
                tot[c, 0] = ntot[c, 0]
                tot[c, 1] = ntot[c, 1]
                tot[c, 2] = ntot[c, 2]
        if level + 1 == D:
            break
        # the next level's histograms: the smaller child of every split built, its
        # sibling by subtraction
        Hc = np.empty((d, 2 * m, 256, 3))
        with nogil:
            if n_build:
                for q in range(n_act):
                    r = idx[q]
                    _gather(w2, r, &wq[q], &cls[q])
        if n_threads <= 1 or nb == 1:
            with nogil:
                for j in range(nb):
                    _children_block(j, d, binned, &idx[0], &wq[0], &cls[0], &starts[0],
                                    &build[0], n_build, &H[0, 0, 0, 0], &Hc[0, 0, 0, 0],
                                    m, &lf[0], &small[0])
        else:
            for j in prange(nb, nogil=True, num_threads=n_threads, schedule="dynamic"):
                _children_block(j, d, binned, &idx[0], &wq[0], &cls[0], &starts[0],
                                &build[0], n_build, &H[0, 0, 0, 0], &Hc[0, 0, 0, 0], m,
                                &lf[0], &small[0])
        H = Hc
    with nogil:
        for k in range(leaves):
            best = tot[k, 0] + tot[k, 1]
            values[k] = (tot[k, 0] - tot[k, 1]) / best if best > 0.0 else 0.0
            for q in range(starts[k], starts[k + 1]):
                node[idx[q]] = <int32_t> k


cdef inline intp _leaf(const double[:, :] X, intp i, const intp* f, const double* th,
                       const uint8_t* nr, intp depth) noexcept nogil:
    # The leaf (0 .. 2**depth - 1) of row i in a complete tree stored in heap order
    # (children of node h: 2h + 1 and 2h + 2); a node with feature -1 sends every row
    # left.
    cdef intp h = 0, level, j
    for level in range(depth):
        j = f[h]
        if j < 0:
            h = 2 * h + 1
        else:
            h = 2 * h + 1 + _goes_right(X[i, j], th[h], nr[h])
    return h - ((1 << depth) - 1)


cdef enum:
    # rows whose walks through a tree are interleaved
    LANES = 8


cdef inline void _scores_lanes(const double[:, ::1] X, intp i, const intp[:, ::1] f,
                               const double[:, ::1] th, const uint8_t[:, ::1] nr,
                               const double[:, ::1] values, intp depth, intp n_rows,
                               double* out) noexcept nogil:
    # The scores of rows i .. i + n_rows - 1 (n_rows <= LANES) into out[0 .. n_rows - 1].
    # Every split node has a feature here (see trees_decision), so a level is one
    # branch-free step per row; the walks of the rows are independent, so the loads of
    # one do not wait for those of another (a short block repeats its first row).
    cdef intp t, level, q, inner = (1 << depth) - 1
    cdef intp h[LANES]
    cdef const double* x[LANES]
    cdef double s[LANES]
    cdef const intp* ft
    cdef const double* tt
    cdef const uint8_t* nt
    cdef const double* vt
    for q in range(LANES):
        x[q] = &X[i + (q if q < n_rows else 0), 0]
        s[q] = 0.0
    for t in range(f.shape[0]):
        ft = &f[t, 0]
        tt = &th[t, 0]
        nt = &nr[t, 0]
        vt = &values[t, 0]
        for q in range(LANES):
            h[q] = 0
        for level in range(depth):
            for q in range(LANES):
                h[q] = 2 * h[q] + 1 + _goes_right(x[q][ft[h[q]]], tt[h[q]], nt[h[q]])
        for q in range(LANES):
            s[q] += vt[h[q] - inner]
    for q in range(n_rows):
        out[q] = s[q]


cdef extern from *:
    """
    /* Depth-3 trees, eight rows at a time in AVX2 where the compiler and the processor
       have it. The rows' features are read from a transposed block (feature-major),
       so every split node of a tree is a vector load and compare for four rows; the
       leaf is then chosen with blends instead of a walk, and its value added to the
       rows' sums in tree order, from 0: the very sums of the walking predictor, bit
       for bit. Per tree and per four rows: 7 loads, 7 compares (NaN goes right only
       where the node says so), 10 blends and an add, with no dependent loads. */
    #include <stddef.h>
    #include <stdint.h>
    #if defined(__GNUC__) && defined(__x86_64__)
    #include <immintrin.h>
    #define SKB_TREES_AVX2 1
    static int skb_trees_have_avx2(void) {
        __builtin_cpu_init();
        return __builtin_cpu_supports("avx2");
    }
    #define SKB_T3_BIT(K, X, OUT) {                                                \
        __m256d x_ = (X);                                                          \
        OUT = _mm256_or_pd(_mm256_cmp_pd(x_, thr##K, _CMP_GT_OQ),                  \
                           _mm256_and_pd(_mm256_cmp_pd(x_, x_, _CMP_UNORD_Q), nm##K)); }
    #define SKB_T3_NODE(K)                                                         \
        const __m256d thr##K = _mm256_set1_pd(tt[K]);                              \
        const __m256d nm##K = nt[K] ? ones : zero;                                 \
        {   const double* col = xt + ft[K] * stride + r;                           \
            SKB_T3_BIT(K, _mm256_loadu_pd(col), a##K)                              \
            SKB_T3_BIT(K, _mm256_loadu_pd(col + 4), c##K) }
    #define SKB_T3_LEAF(B0, B1, B2, B3, B4, B5, B6, ACC) {                         \
        __m256d l1 = _mm256_blendv_pd(B1, B2, B0);                                 \
        __m256d l2 = _mm256_blendv_pd(_mm256_blendv_pd(B3, B4, l1),                \
                                      _mm256_blendv_pd(B5, B6, l1), B0);           \
        __m256d q0 = _mm256_blendv_pd(_mm256_blendv_pd(v0, v1, l2),                \
                                      _mm256_blendv_pd(v2, v3, l2), l1);           \
        __m256d q1 = _mm256_blendv_pd(_mm256_blendv_pd(v4, v5, l2),                \
                                      _mm256_blendv_pd(v6, v7, l2), l1);           \
        ACC = _mm256_add_pd(ACC, _mm256_blendv_pd(q0, q1, B0)); }
    /* xt: (n_features, stride) block, rows 0 .. nb - 1 (nb a multiple of 8); trees in
       heap order: f, th, nr (T, 7), v (T, 8); the rows' sums into s[0 .. nb - 1] */
    __attribute__((target("avx2")))
    static void skb_depth3_avx2(const double* xt, ptrdiff_t stride, ptrdiff_t nb,
                                const ptrdiff_t* f, const double* th, const uint8_t* nr,
                                const double* v, ptrdiff_t T, double* s) {
        const __m256d ones = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
        const __m256d zero = _mm256_setzero_pd();
        for (ptrdiff_t r = 0; r < nb; r += 8) {
            __m256d accA = _mm256_setzero_pd(), accB = _mm256_setzero_pd();
            for (ptrdiff_t t = 0; t < T; t++) {
                const ptrdiff_t* ft = f + 7 * t;
                const double* tt = th + 7 * t;
                const uint8_t* nt = nr + 7 * t;
                const double* vt = v + 8 * t;
                __m256d a0, a1, a2, a3, a4, a5, a6, c0, c1, c2, c3, c4, c5, c6;
                SKB_T3_NODE(0) SKB_T3_NODE(1) SKB_T3_NODE(2) SKB_T3_NODE(3)
                SKB_T3_NODE(4) SKB_T3_NODE(5) SKB_T3_NODE(6)
                const __m256d v0 = _mm256_set1_pd(vt[0]), v1 = _mm256_set1_pd(vt[1]),
                              v2 = _mm256_set1_pd(vt[2]), v3 = _mm256_set1_pd(vt[3]),
                              v4 = _mm256_set1_pd(vt[4]), v5 = _mm256_set1_pd(vt[5]),
                              v6 = _mm256_set1_pd(vt[6]), v7 = _mm256_set1_pd(vt[7]);
                SKB_T3_LEAF(a0, a1, a2, a3, a4, a5, a6, accA)
                SKB_T3_LEAF(c0, c1, c2, c3, c4, c5, c6, accB)
            }
            _mm256_storeu_pd(s + r, accA);
            _mm256_storeu_pd(s + r + 4, accB);
        }
    }
    #else
    #define SKB_TREES_AVX2 0
    static int skb_trees_have_avx2(void) { return 0; }
    static void skb_depth3_avx2(const double* xt, ptrdiff_t stride, ptrdiff_t nb,
                                const ptrdiff_t* f, const double* th, const uint8_t* nr,
                                const double* v, ptrdiff_t T, double* s) {}
    #endif
    """
    int skb_trees_have_avx2() nogil
    void skb_depth3_avx2(const double* xt, intp stride, intp nb, const intp* f,
                         const double* th, const uint8_t* nr, const double* v, intp T,
                         double* s) noexcept nogil

cdef enum:
    # rows of a transposed block of the depth-3 path (its features stay in L1)
    BLOCK = 64

cdef bint _HAVE_AVX2 = skb_trees_have_avx2()


cdef void _depth3_block(const double[:, ::1] X, intp i0, const intp[:, ::1] f,
                        const double[:, ::1] th, const uint8_t[:, ::1] nr,
                        const double[:, ::1] values, double* xt, double* s,
                        double[::1] out) noexcept nogil:
    # rows i0 .. i0 + BLOCK - 1 (fewer at the end: the block repeats row i0)
    cdef intp n = X.shape[0], d = X.shape[1], nb = min(<intp>BLOCK, n - i0)
    cdef intp nbp = (nb + 7) // 8 * 8, r, j, row
    for r in range(nbp):
        row = i0 + r if r < nb else i0
        for j in range(d):
            xt[j * BLOCK + r] = X[row, j]
    skb_depth3_avx2(xt, BLOCK, nbp, &f[0, 0], &th[0, 0], &nr[0, 0], &values[0, 0],
                    f.shape[0], s)
    for r in range(nb):
        out[i0 + r] = s[r]


def trees_decision(const double[:, ::1] X, const intp[:, ::1] features,
                   const double[:, ::1] thresholds, const uint8_t[:, ::1] nan_right,
                   const double[:, ::1] values, int n_threads=1):
    """Sum over the trees of the leaf value of every row: (n,).

    ``features``, ``thresholds``, ``nan_right``: (T, 2**depth - 1) split nodes in heap
    order, prepared by ``_tree.kernel_trees`` (every node has a feature ``>= 0``: a
    node that does not split is "feature 0 > +inf, NaN left", so every row goes left
    without a branch); ``values``: (T, 2**depth) leaf values. Each row's sum is built
    from 0 in tree order, whatever the threads.
    """
    cdef intp n = X.shape[0], b, depth = 0
    while (1 << depth) < values.shape[1]:
        depth += 1
    out_arr = np.zeros(n, dtype=np.float64)
    cdef double[::1] out = out_arr
    if features.shape[0] == 0 or n == 0:
        return out_arr
    cdef const intp[:, ::1] f = features
    cdef const double[:, ::1] th = thresholds
    cdef const uint8_t[:, ::1] nr = nan_right
    cdef intp nb = (n + LANES - 1) // LANES
    cdef intp n_blocks = (n + BLOCK - 1) // BLOCK, d = X.shape[1], tid
    cdef int nt = max(1, n_threads) if n >= 256 else 1
    cdef double[:, ::1] work
    if depth == 3 and _HAVE_AVX2 and d > 0:
        # per thread: its transposed block and the block's sums
        work = np.empty((nt, (d + 1) * BLOCK))
        for b in prange(n_blocks, nogil=True, num_threads=nt, schedule="static"):
            tid = threadid()
            _depth3_block(X, BLOCK * b, f, th, nr, values, &work[tid, 0],
                          &work[tid, d * BLOCK], out)
        return out_arr
    if n_threads <= 1 or n < 256:
        with nogil:
            for b in range(nb):
                _scores_lanes(X, LANES * b, f, th, nr, values, depth,
                              min(LANES, n - LANES * b), &out[LANES * b])
    else:
        for b in prange(nb, nogil=True, num_threads=n_threads, schedule="static"):
            _scores_lanes(X, LANES * b, f, th, nr, values, depth,
                          min(LANES, n - LANES * b), &out[LANES * b])
    return out_arr


def trees_leaves(const double[:, :] X, const intp[:, ::1] features,
                 const double[:, ::1] thresholds, const uint8_t[:, ::1] nan_right,
                 intp depth, int n_threads=1):
    """(n, T) int32: the leaf of every row in every tree."""
    cdef intp n = X.shape[0], T = features.shape[0], i, t
    out_arr = np.zeros((n, T), dtype=np.int32)
    cdef int32_t[:, ::1] out = out_arr
    for i in prange(n, nogil=True, num_threads=n_threads if n >= 256 else 1,
                    schedule="static"):
        for t in range(T):
            out[i, t] = _leaf(X, i, &features[t, 0], &thresholds[t, 0], &nan_right[t, 0],
                              depth)
    return out_arr
