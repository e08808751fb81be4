"""The 14 segment features with whole-batch numpy segment reductions.

Reference for the compiled kernel behind ``skboostrange.features.segment_features``:
the same definitions (see ``SegmentFeatures``), computed with ``np.add.reduceat`` over
all segments at once instead of one pass per segment.
"""

import numpy as np

from reference.geometry import (
    fit_circle_kasa,
    fit_line_tls,
    group_mean,
    group_median,
    group_sum,
    polyline_steps,
    turning_geometry,
)

_RCOND = 1e-10


def features_numpy(segments, names, max_radius):
    """The selected features with whole-batch numpy segment reductions."""
    wanted = set(names)
    pts = segments.points
    off = segments.offsets
    n = np.diff(off)
    nf = n.astype(np.float64)
    m = len(n)
    cols = {}
    if m == 0:
        return np.zeros((0, len(names)))

    with np.errstate(invalid="ignore", divide="ignore"):
        if "n_points" in wanted:
            cols["n_points"] = nf
        if wanted & {"std", "linearity"}:
            centroid, _, lin = fit_line_tls(pts, off)
            if "linearity" in wanted:
                cols["linearity"] = lin
            if "std" in wanted:
                d = pts - np.repeat(centroid, n, axis=0)
                ss = group_sum(d[:, 0] ** 2 + d[:, 1] ** 2, off)
                cols["std"] = np.sqrt(ss / np.maximum(nf - 1, 1))
        if "mad_from_median" in wanted:
            med = np.column_stack([group_median(pts[:, 0], off),
                                   group_median(pts[:, 1], off)])
            d = pts - np.repeat(med, n, axis=0)
            cols["mad_from_median"] = group_mean(np.hypot(d[:, 0], d[:, 1]), off)
        if "jump_prev" in wanted:
            cols["jump_prev"] = segments.ranges[off[:-1]] - segments.prev_range
        if "jump_next" in wanted:
            cols["jump_next"] = segments.ranges[off[1:] - 1] - segments.next_range
        if "width" in wanted:
            d = pts[off[1:] - 1] - pts[off[:-1]]
            cols["width"] = np.hypot(d[:, 0], d[:, 1])
        if wanted & {"circularity", "radius"}:
            _, rad, circ = fit_circle_kasa(pts, off, max_radius=max_radius, rcond=_RCOND)
            cols["circularity"] = circ
            cols["radius"] = rad
        if wanted & {"boundary_length", "boundary_regularity"}:
            steps, soff = polyline_steps(pts, off)
            ns = np.diff(soff)
            has = ns > 0
            # groups of one point have no step: sum over an empty range is 0
            length = np.zeros(m)
            sq = np.zeros(m)
            if steps.size:
                starts = soff[:-1][has]
                length[has] = np.add.reduceat(steps, starts)
                mean_step = np.zeros(m)
                mean_step[has] = length[has] / ns[has]
                dev = steps - np.repeat(mean_step, ns)
                sq[has] = np.add.reduceat(dev * dev, starts)
            cols["boundary_length"] = length
            cols["boundary_regularity"] = np.sqrt(sq / np.maximum(ns - 1, 1))
        if wanted & {"mean_curvature", "mean_angular_difference"}:
            curv, turn, toff = turning_geometry(pts, off)
            nt = np.diff(toff)
            has = nt > 0
            mc = np.zeros(m)
            ma = np.zeros(m)
            if curv.size:
                starts = toff[:-1][has]
                mc[has] = np.add.reduceat(curv, starts) / nt[has]
                # a leg bulging toward the sensor turns clockwise in counter-clockwise
                # beam order: the sign is flipped so that it is positive
                ma[has] = -np.add.reduceat(turn, starts) / nt[has]
            cols["mean_curvature"] = mc
            cols["mean_angular_difference"] = ma
        if "mean_speed" in wanted:
            prev = segments.prev_scan_ranges
            usable = np.isfinite(prev)
            dt_ok = np.isfinite(segments.dt) & (segments.dt > 0)
            diff = np.where(usable, segments.ranges - np.where(usable, prev, 0.0), 0.0)
            cnt = group_sum(usable.astype(np.float64), off)
            tot = group_sum(diff, off)
            speed = np.zeros(m)
            ok = dt_ok & (cnt > 0)
            speed[ok] = tot[ok] / cnt[ok] / segments.dt[ok]
            cols["mean_speed"] = speed

    return np.column_stack([cols[name] for name in names])
