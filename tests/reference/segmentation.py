"""Jump-distance segmentation with whole-batch numpy array operations.

Reference for the compiled walk behind ``skboostrange.scans.segment_scans``: the
same segments, found with cumulative sums, ``lexsort`` and fancy indexing over all
scans at once (no Python loop over scans, beams or segments).
"""

import numpy as np

from skboostrange.scans import Segments
from skboostrange.scans._segments import _check_int, _predecessors


def _walk(scans, valid, full, jump_distance, max_gap_beams, min_points,
                   max_points, far_reach):
    """The segmentation with whole-batch array operations (no loop)."""
    S, B = scans.ranges.shape
    R = scans.ranges
    a = scans.angles
    flat = np.flatnonzero(valid)
    s = flat // B
    b = flat - s * B
    r = R.ravel()[flat]
    px = r * np.cos(a)[b]
    py = r * np.sin(a)[b]
    n = len(flat)

    # first / last valid beam of every scan, in valid order
    first_in_scan = np.ones(n, dtype=bool)
    first_in_scan[1:] = s[1:] != s[:-1]
    last_in_scan = np.ones(n, dtype=bool)
    last_in_scan[:-1] = first_in_scan[1:]
    heads = np.flatnonzero(first_in_scan)
    tails = np.flatnonzero(last_in_scan)

    # previous valid beam (wrapping round the seam on full-circle scans)
    prev_v = np.arange(-1, n - 1)
    prev_v[heads] = tails if full else -1
    has_prev = prev_v >= 0
    pv = np.where(has_prev, prev_v, 0)
    dbeam = b - b[pv] if n else b
    if full:
        dbeam = np.mod(dbeam, B)
    dist2 = (px - px[pv]) ** 2 + (py - py[pv]) ** 2 if n else px
    brk = ~has_prev | (dbeam - 1 > max_gap_beams) | (dist2 > np.float64(jump_distance) ** 2)
    if full:
        # a scan whose points are all joined (a closed loop) still starts at its head
        single = heads == tails
        brk[heads[single]] = True
        n_brk = np.add.reduceat(brk.astype(np.int64), heads) if n else np.zeros(0, int)
        loop = n_brk == 0
        brk[heads[loop]] = True
        merge = ~brk[heads]  # the head continues the scan's last segment
    ids = np.cumsum(brk | first_in_scan) - 1

    order = None
    unwrapped = b
    if full and np.any(merge):
        # the scan's tail segment joins its head segment, placed before it
        tail_id = ids[tails[merge]]
        head_id = ids[heads[merge]]
        relabel = np.arange(ids[-1] + 1 if n else 0)
        relabel[tail_id] = head_id
        is_tail = np.zeros(len(relabel), dtype=bool)
        is_tail[tail_id] = True
        point_tail = is_tail[ids]
        unwrapped = np.where(point_tail, b - B, b)
        ids = relabel[ids]
        order = np.lexsort((unwrapped, ids))
        ids = ids[order]

    def sel(v):
        return v if order is None else v[order]

    # segment boundaries in (possibly reordered) valid order
    if n:
        starts_mask = np.ones(n, dtype=bool)
        starts_mask[1:] = ids[1:] != ids[:-1]
        starts = np.flatnonzero(starts_mask)
    else:
        starts = np.zeros(0, dtype=np.int64)
    counts = np.diff(np.append(starts, n))
    keep = counts >= min_points
    if max_points is not None:
        keep &= counts <= max_points
    pos_first = sel(np.arange(n))[starts[keep]]   # valid-order index of first point
    ends = starts + counts - 1
    pos_last = sel(np.arange(n))[ends[keep]]
    kept_points = np.repeat(keep, counts)

    pos = sel(np.arange(n))[kept_points]
    seg_counts = counts[keep]
    offsets = np.zeros(len(seg_counts) + 1, dtype=np.int64)
    np.cumsum(seg_counts, out=offsets[1:])

    # neighbouring ranges for the jump features
    next_v = np.arange(1, n + 1)
    next_v[tails] = heads if full else -1
    pv_first = prev_v[pos_first]
    nv_last = next_v[pos_last]

    def neighbour_range(nb, ref, reach):
        ok = nb >= 0
        nb0 = np.where(ok, nb, 0)
        d = np.abs(b[ref] - b[nb0]) if len(ref) else b[ref]
        if full:
            d = np.minimum(d, B - d)
        ok &= d <= reach
        return np.where(ok, r[nb0] if n else 0.0, scans.range_max)

    prev_range = neighbour_range(pv_first, pos_first, max_gap_beams + 1)
    next_range = neighbour_range(nv_last, pos_last, max_gap_beams + 1)
    far = max(far_reach, max_gap_beams + 1)
    prev_far = neighbour_range(pv_first, pos_first, far)
    next_far = neighbour_range(nv_last, pos_last, far)

    return (np.column_stack([px[pos], py[pos]]), r[pos], b[pos], offsets, s[pos_first],
            b[pos_first], b[pos_last], prev_range, next_range, prev_far, next_far)


def segment_scans_numpy(scans, *, jump_distance=0.15, max_gap_beams=3, min_points=3,
                        max_points=None, previous=None, far_reach=40):
    """What ``segment_scans`` returns, computed in numpy (same parameters)."""
    max_gap_beams = _check_int("max_gap_beams", max_gap_beams, 0)
    far_reach = _check_int("far_reach", far_reach, 1)
    min_points = _check_int("min_points", min_points, 1)
    if max_points is not None:
        max_points = _check_int("max_points", max_points, min_points)
    S, B = scans.ranges.shape
    R = scans.ranges
    full = scans.is_full_circle and B > 1
    has_prev, first_prev, dt_scan = _predecessors(scans, previous)
    (points, ranges, beams, offsets, seg_scan, first_beam, last_beam, prev_range,
     next_range, prev_far, next_far) = _walk(scans, scans.valid_mask(), full, jump_distance,
                                             max_gap_beams, min_points, max_points,
                                             far_reach)
    if not np.isfinite(scans.range_max):
        # no neighbouring beam and no known maximum range: the scan's farthest return
        far = np.max(R, axis=1, where=scans.valid_mask(), initial=0.0) if B else \
            np.zeros(S)
        prev_range = np.where(np.isinf(prev_range), far[seg_scan], prev_range)
        next_range = np.where(np.isinf(next_range), far[seg_scan], next_range)
        prev_far = np.where(np.isinf(prev_far), far[seg_scan], prev_far)
        next_far = np.where(np.isinf(next_far), far[seg_scan], next_far)
    point_scan = np.repeat(seg_scan, np.diff(offsets))
    prev_scan_ranges = np.full(len(beams), np.nan)
    use = has_prev[point_scan]
    if use.any():
        vals = R[point_scan[use] - 1, beams[use]]
        with np.errstate(invalid="ignore"):
            bad = ~(np.isfinite(vals) & (vals > 0) & (vals >= scans.range_min)
                    & (vals <= scans.range_max))
        vals[bad] = np.nan
        prev_scan_ranges[use] = vals
    if first_prev is not None:
        at0 = point_scan == 0
        prev_scan_ranges[at0] = first_prev[beams[at0]]
    return Segments(points=points, offsets=offsets, scan_index=seg_scan,
                    first_beam=first_beam, last_beam=last_beam, ranges=ranges, beams=beams,
                    prev_scan_ranges=prev_scan_ranges, prev_range=prev_range,
                    next_range=next_range, dt=dt_scan[seg_scan], scans=scans,
                    full_circle=np.full(len(seg_scan), full, dtype=bool),
                    prev_far_range=prev_far, next_far_range=next_far)
