# cython: language_level=3
"""Jump-distance segmentation of segment_scans: one walk per scan over its valid beams.

Produces exactly the segments of the whole-batch numpy implementation the tests
compare it with (tests/reference), at several times its speed.
"""

import numpy as np

cimport numpy as cnp
from libc.math cimport NAN, isfinite
from libc.stdlib cimport malloc, free

cnp.import_array()


cdef inline bint _valid(double r, double range_min, double range_max) noexcept nogil:
    # the four tests combined with & rather than `and`: one branch instead of four,
    # on beams whose validity follows no pattern a branch predictor could learn
    return isfinite(r) & (r > 0) & (r >= range_min) & (r <= range_max)


cdef inline Py_ssize_t _wrap(Py_ssize_t k, Py_ssize_t nv) noexcept nogil:
    """``k % nv`` for ``0 <= k < 2 nv`` (a position past the end of the valid beams
    wraps round to the start), without the integer division."""
    return k - nv if k >= nv else k


cdef inline double _neighbour_range(const long long[::1] idx, const double[::1] rr,
                                    Py_ssize_t pos, Py_ssize_t q, Py_ssize_t B, bint full,
                                    Py_ssize_t max_gap, double range_max) noexcept nogil:
    """Range of the valid beam at position ``q``, the neighbour of position ``pos``;
    ``range_max`` when there is none (``q < 0``) or more than ``max_gap`` beams lie
    between them (counted round the circle on a full scan)."""
    if q < 0:
        return range_max
    cdef long long d = idx[pos] - idx[q]
    if d < 0:
        d = -d
    if full and B - d < d:
        d = B - d
    return rr[q] if d <= max_gap + 1 else range_max


def segment_kernel(const double[:, ::1] R, const double[::1] cosa, const double[::1] sina,
                   double range_min, double range_max, double jump_distance,
                   Py_ssize_t max_gap, Py_ssize_t min_points, Py_ssize_t max_points,
                   bint full, const unsigned char[::1] has_prev,
                   const double[::1] first_prev, Py_ssize_t far_reach):
    """Segment every scan.

    ``has_prev[s]``: scan ``s - 1`` is the predecessor of scan ``s``; ``first_prev``
    (empty or one row of valid-or-NaN ranges) precedes scan 0; ``far_reach`` (>= 1):
    how many beams beyond each end the far neighbour may lie. Returns (points,
    ranges, beams, prev_scan_ranges, offsets, scan_index, first, last, prev_r, next_r,
    prev_far_r, next_far_r).
    """
    cdef Py_ssize_t S = R.shape[0], B = R.shape[1]
    cdef Py_ssize_t s, i, nv, k, q, start, cnt, m = 0, npt = 0, nbrk, pstart, pos, nb
    # room for every beam of the batch: no more points than beams and no more segments
    # than points. The results are views of the first npt (m) entries; the pages past
    # them are never written, so they cost address space, not memory, and counting
    # the valid beams first would cost a whole extra pass over the ranges.
    cdef Py_ssize_t n_valid = S * B
    cdef double jd2 = jump_distance * jump_distance, r, dx, dy, pr
    cdef bint use_first = first_prev.shape[0] == B
    cdef long long[::1] idx = np.empty(max(B, 1), dtype=np.int64)
    cdef double[::1] px = np.empty(max(B, 1)), py = np.empty(max(B, 1))
    cdef double[::1] rr = np.empty(max(B, 1))
    cdef unsigned char[::1] brk = np.empty(max(B, 1), dtype=np.uint8)
    pts_a = np.empty((n_valid, 2))
    ran_a = np.empty(n_valid)
    pscan_a = np.empty(n_valid)
    beam_a = np.empty(n_valid, dtype=np.int64)
    off_a = np.zeros(n_valid + 1, dtype=np.int64)
    scan_a = np.empty(n_valid, dtype=np.int64)
    first_a = np.empty(n_valid, dtype=np.int64)
    last_a = np.empty(n_valid, dtype=np.int64)
    prev_a = np.empty(n_valid)
    next_a = np.empty(n_valid)
    prev_far_a = np.empty(n_valid)
    next_far_a = np.empty(n_valid)
    cdef double[:, ::1] pts = pts_a
    cdef double[::1] ran = ran_a, prv = prev_a, nxt = next_a, pscan = pscan_a
    cdef double[::1] prv_far = prev_far_a, nxt_far = next_far_a
    cdef long long[::1] beam = beam_a, off = off_a, scan = scan_a, first = first_a
    cdef long long[::1] last = last_a
    with nogil:
        for s in range(S):
            nv = 0
            for i in range(B):
                r = R[s, i]
                if _valid(r, range_min, range_max):
                    idx[nv] = i
                    rr[nv] = r
                    px[nv] = r * cosa[i]
                    py[nv] = r * sina[i]
                    nv += 1
            if nv == 0:
                continue
            # break flags (position k starts a segment), with the seam on full circles
            nbrk = 0
            for k in range(nv):
                if k == 0:
                    if not full or nv == 1:
                        brk[k] = 1
                        nbrk += 1
                        continue
                    q = nv - 1
                    nb = (idx[k] - idx[q]) % B
                    if nb < 0:
                        nb += B
                else:
                    q = k - 1
                    nb = idx[k] - idx[q]
                dx = px[k] - px[q]
                dy = py[k] - py[q]
                brk[k] = (nb - 1 > max_gap) or (dx * dx + dy * dy > jd2)
                nbrk += brk[k]
            if nbrk == 0:
                brk[0] = 1  # a closed loop starts at its first beam
            # walk cyclically from the last break so a seam segment comes out first
            pstart = 0
            if full and not brk[0]:
                for k in range(nv - 1, -1, -1):
                    if brk[k]:
                        pstart = k
                        break
            k = 0
            while k < nv:
                start = k
                cnt = 1
                k += 1
                while k < nv and not brk[_wrap(pstart + k, nv)]:
                    cnt += 1
                    k += 1
                if cnt < min_points or (max_points > 0 and cnt > max_points):
                    continue
                off[m] = npt
                for i in range(cnt):
                    pos = _wrap(pstart + start + i, nv)
                    pts[npt, 0] = px[pos]
                    pts[npt, 1] = py[pos]
                    ran[npt] = rr[pos]
                    beam[npt] = idx[pos]
                    pr = NAN
                    if s > 0 and has_prev[s]:
                        pr = R[s - 1, idx[pos]]
                        if not _valid(pr, range_min, range_max):
                            pr = NAN
                    elif s == 0 and use_first:
                        pr = first_prev[idx[pos]]
                    pscan[npt] = pr
                    npt += 1
                scan[m] = s
                pos = _wrap(pstart + start, nv)
                first[m] = idx[pos]
                # the valid beams before the first point and after the last (-1: none)
                q = pos - 1 if pos > 0 else (nv - 1 if full else -1)
                prv[m] = _neighbour_range(idx, rr, pos, q, B, full, max_gap, range_max)
                prv_far[m] = _neighbour_range(idx, rr, pos, q, B, full, far_reach - 1,
                                              range_max)
                pos = _wrap(pstart + start + cnt - 1, nv)
                last[m] = idx[pos]
                q = pos + 1 if pos < nv - 1 else (0 if full else -1)
                nxt[m] = _neighbour_range(idx, rr, pos, q, B, full, max_gap, range_max)
                nxt_far[m] = _neighbour_range(idx, rr, pos, q, B, full, far_reach - 1,
                                              range_max)
                m += 1
        off[m] = npt
    # the per-segment arrays are copied out: a few segments per scan against room for
    # every beam, so views would keep far more than they use for as long as the
    # Segments live; the per-point views keep at most the batch's beams
    return (pts_a[:npt], ran_a[:npt], beam_a[:npt], pscan_a[:npt], off_a[:m + 1].copy(),
            scan_a[:m].copy(), first_a[:m].copy(), last_a[:m].copy(), prev_a[:m].copy(),
            next_a[:m].copy(), prev_far_a[:m].copy(), next_far_a[:m].copy())
