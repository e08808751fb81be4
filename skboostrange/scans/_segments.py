"""Jump-distance segmentation of scan batches and the columnar Segments collection."""

from __future__ import annotations

import numbers
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from skboostrange.scans._scan import LaserScans

from skboostrange.scans._segmentation import segment_kernel

__all__ = ["Segments", "segment_scans", "label_segments"]


def _gather_index(offsets, idx):
    """Flat point indices of the segments ``idx`` (in that order) and their new offsets."""
    starts = offsets[idx]
    counts = offsets[idx + 1] - starts
    new_offsets = np.zeros(len(idx) + 1, dtype=np.int64)
    np.cumsum(counts, out=new_offsets[1:])
    flat = np.arange(new_offsets[-1], dtype=np.int64) + np.repeat(
        starts - new_offsets[:-1], counts)
    return flat, new_offsets


def _run_means(points, offsets):
    """Mean of each run ``points[offsets[i]:offsets[i + 1]]``, shape (n_runs, 2)."""
    if len(offsets) < 2:
        return np.empty((0, 2))
    return np.add.reduceat(points, offsets[:-1], axis=0) / np.diff(offsets)[:, None]


def _centroids_of(segments, idx):
    """``segments.take(idx).centroids`` (the same values) without building the subset:
    only the points of the segments ``idx`` (non-negative indices) are gathered."""
    flat, offsets = _gather_index(segments.offsets, np.asarray(idx, dtype=np.int64))
    return _run_means(segments.points[flat], offsets)


class Segments:
    """Segments of laser scans, stored column-wise, usable as sklearn's ``X``.

    Each segment is a run of consecutive valid beams of one scan. Points of all
    segments are stored in flat arrays; ``offsets[i]:offsets[i + 1]`` are segment
    ``i``'s points in beam order. The collection behaves as a sequence: ``len``,
    integer, slice, integer-array and boolean indexing all return a ``Segments``;
    it has a 1-D ``shape`` so scikit-learn's splitters (``train_test_split``,
    ``cross_val_score``, ``GridSearchCV``) index it as ``X[idx, ...]`` and get a
    ``Segments`` back.

    Usually built by :func:`segment_scans`.

    Parameters
    ----------
    points : ndarray of shape (n_points, 2)
        Cartesian points (sensor frame) of all segments, concatenated.
    offsets : ndarray of int of shape (n_segments + 1,)
        Segment boundaries into the point arrays (strictly increasing, from 0).
    scan_index : ndarray of int of shape (n_segments,)
        Index of each segment's scan in ``scans``.
    first_beam, last_beam : ndarray of int of shape (n_segments,)
        Beam index of the first and last point (for a segment across the 360-degree
        seam, ``first_beam > last_beam``).
    ranges : ndarray of shape (n_points,)
        Range of every point.
    beams : ndarray of int of shape (n_points,)
        Beam index of every point.
    prev_scan_ranges : ndarray of shape (n_points,)
        Range of the same beam in the previous scan of the sequence (NaN when that
        beam was a no-return or there is no previous scan).
    prev_range, next_range : ndarray of shape (n_segments,)
        Range of the neighbouring valid beam before the first / after the last point.
        When there is none within ``max_gap_beams + 1`` beams (a scan edge or a run
        of no-returns): the scans' ``range_max``, or, when ``range_max`` is infinite
        (unknown), the largest valid range of the segment's scan.
    dt : ndarray of shape (n_segments,)
        Time since the previous scan (NaN when unknown).
    scans : LaserScans, default=None
        The scans the segments came from (kept as a reference, not copied).
    full_circle : ndarray of bool of shape (n_segments,), default=None
        Whether each segment's scan covers the full circle (its last beam neighbours
        its first); None: False for all. Kept per segment so that it survives
        indexing and joining scans of different geometries.
    prev_far_range, next_far_range : ndarray of shape (n_segments,), default=None
        Range of the nearest valid beam before the first / after the last point
        within ``far_reach`` beams (see :func:`segment_scans`), whatever lies between:
        the same beam as ``prev_range`` / ``next_range`` when that one exists, and
        across a run of no-returns the surface behind it. When there is none, the
        value ``prev_range`` / ``next_range`` take then. None: copies of
        ``prev_range`` / ``next_range`` (no look across runs of no-returns).

    Attributes
    ----------
    n_points : ndarray of int of shape (n_segments,)
        Points per segment.
    shape : tuple
        ``(n_segments,)``.

    See Also
    --------
    segment_scans : Build Segments from scans.
    label_segments : Labels from annotated positions or per-beam labels.
    SegmentFeatures : The 14 features of Arras et al. (2007) for every segment.

    Examples
    --------
    >>> from skboostrange.datasets import make_people_scans
    >>> from skboostrange.scans import segment_scans
    >>> segs = segment_scans(make_people_scans(n_scans=3, n_sequences=1,
    ...                                      random_state=0))
    >>> sub = segs[[0, 2]]
    >>> type(sub).__name__, len(sub)
    ('Segments', 2)
    """

    _per_segment = ("scan_index", "first_beam", "last_beam", "prev_range", "next_range",
                    "dt", "full_circle", "prev_far_range", "next_far_range")
    _per_point = ("points", "ranges", "beams", "prev_scan_ranges")

    def __init__(self, points: np.ndarray, offsets: np.ndarray, scan_index: np.ndarray,
                 first_beam: np.ndarray, last_beam: np.ndarray, ranges: np.ndarray,
                 beams: np.ndarray, prev_scan_ranges: np.ndarray,
                 prev_range: np.ndarray, next_range: np.ndarray, dt: np.ndarray,
                 scans: LaserScans | None = None,
                 full_circle: np.ndarray | None = None,
                 prev_far_range: np.ndarray | None = None,
                 next_far_range: np.ndarray | None = None) -> None:
        self.points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        self.offsets = np.asarray(offsets, dtype=np.int64)
        if (self.offsets.ndim != 1 or len(self.offsets) < 1 or self.offsets[0] != 0
                or self.offsets[-1] != len(self.points)
                or np.any(np.diff(self.offsets) <= 0)):
            raise ValueError(
                "offsets must start at 0, increase strictly (no empty segment) and end "
                f"at n_points={len(self.points)}."
            )
        n_seg = len(self.offsets) - 1
        full_circle = (np.zeros(n_seg, dtype=bool) if full_circle is None
                       else np.asarray(full_circle, dtype=bool))
        if prev_far_range is None:
            prev_far_range = np.array(prev_range, dtype=np.float64)
        if next_far_range is None:
            next_far_range = np.array(next_range, dtype=np.float64)
        for name in self._per_segment:
            value = np.asarray(locals()[name])
            if value.shape != (n_seg,):
                raise ValueError(f"{name} must have shape ({n_seg},); got {value.shape}.")
            setattr(self, name, value)
        for name in self._per_point[1:]:
            value = np.asarray(locals()[name])
            if value.shape != (len(self.points),):
                raise ValueError(
                    f"{name} must have shape ({len(self.points)},); got {value.shape}.")
            setattr(self, name, value)
        self.scans = scans

    def __setstate__(self, state):
        # Segments pickled before the far neighbours existed: those are the near ones
        state = dict(state)
        for far, near in (("prev_far_range", "prev_range"), ("next_far_range", "next_range")):
            if far not in state:
                state[far] = np.array(state[near], dtype=np.float64)
        self.__dict__.update(state)

    # -- sequence protocol ----------------------------------------------------------------
    def __len__(self):
        return len(self.offsets) - 1

    @property
    def shape(self):
        return (len(self),)

    @property
    def n_points(self):
        return np.diff(self.offsets)

    @property
    def segment_id(self):
        """Segment number of every point, shape (n_points,)."""
        return np.repeat(np.arange(len(self)), self.n_points)

    def __getitem__(self, key):
        if isinstance(key, tuple):  # sklearn's X[idx, ...]
            rest = [k for k in key[1:] if k is not Ellipsis]
            if len(key) == 0 or rest:
                raise IndexError(f"Segments support one index; got {key!r}.")
            key = key[0]
        n = len(self)
        if isinstance(key, numbers.Integral):
            if not -n <= key < n:
                raise IndexError(f"segment index {key} out of range for {n} segments")
            idx = np.array([key % n])
        elif isinstance(key, slice):
            idx = np.arange(n)[key]
        else:
            idx = np.asarray(key)
            if idx.dtype == bool:
                if idx.shape != (n,):
                    raise IndexError(
                        f"boolean index of shape {idx.shape} for {n} segments")
                idx = np.flatnonzero(idx)
            elif idx.size == 0:
                idx = idx.astype(np.int64)
            elif not np.issubdtype(idx.dtype, np.integer):
                raise IndexError(
                    f"Segments are indexed by int, slice, int or bool arrays; got "
                    f"dtype {idx.dtype}.")
            idx = idx.reshape(-1).astype(np.int64, copy=False)
            if idx.size and (idx.max() >= n or idx.min() < -n):
                raise IndexError(f"segment index out of range for {n} segments")
            idx = idx % max(n, 1)
        return self.take(idx)

    def take(self, idx):
        """Return the segments ``idx`` (an integer array) as a new Segments."""
        idx = np.asarray(idx, dtype=np.int64)
        flat, new_offsets = _gather_index(self.offsets, idx)
        seg = {name: getattr(self, name)[idx] for name in self._per_segment}
        pts = {name: getattr(self, name)[flat] for name in self._per_point}
        return Segments(offsets=new_offsets, scans=self.scans, **seg, **pts)

    def __iter__(self):
        for i in range(len(self)):
            yield self.take(np.array([i]))

    def points_of(self, i):
        """The (n_i, 2) points of segment ``i``."""
        return self.points[self.offsets[i]:self.offsets[i + 1]]

    @property
    def centroids(self):
        """Mean point of every segment, shape (n_segments, 2)."""
        return _run_means(self.points, self.offsets)

    @classmethod
    def concatenate(cls, parts):
        """Join Segments; ``scan_index`` is shifted so it indexes the joined scans.

        The joined ``scans`` is :meth:`LaserScans.concatenate` of the parts' scans (each
        part becoming its own sequence) when every part has scans of one geometry,
        else None.
        """
        parts = list(parts)
        if not parts:
            raise ValueError("concatenate needs at least one Segments; got none.")
        scans = [p.scans for p in parts]
        shift = np.zeros(len(parts), dtype=np.int64)
        joined = None
        if all(s is not None for s in scans):
            shift[1:] = np.cumsum([s.n_scans for s in scans])[:-1]
            try:
                joined = LaserScans.concatenate(scans, new_sequences=True)
            except ValueError:
                joined = None
        counts = np.concatenate([p.n_points for p in parts])
        offsets = np.concatenate([[0], np.cumsum(counts)])
        seg = {name: np.concatenate([getattr(p, name) for p in parts])
               for name in cls._per_segment}
        seg["scan_index"] = np.concatenate(
            [p.scan_index + s for p, s in zip(parts, shift)])
        pts = {name: np.concatenate([getattr(p, name) for p in parts])
               for name in cls._per_point}
        return cls(offsets=offsets, scans=joined, **seg, **pts)

    def __repr__(self):
        return (f"Segments(n_segments={len(self)}, n_points={len(self.points)}, "
                f"n_scans={len(np.unique(self.scan_index))})")


_INT_MAX = int(np.iinfo(np.intp).max)


def _check_int(name, value, low):
    if not isinstance(value, numbers.Integral) or isinstance(value, bool) or value < low:
        raise ValueError(f"{name} must be an int >= {low}; got {value!r}.")
    if value > _INT_MAX:
        raise ValueError(f"{name} must be an int <= {_INT_MAX}; got {value!r}.")
    return int(value)


def _no_neighbour_range(scans):
    """Per scan, the range a segment edge without a neighbouring beam is compared with.

    ``range_max`` when it is finite (the paper's rule); when the sensor's maximum range
    is unknown (infinite), the largest valid range of that scan (0 for a scan without
    valid beams), so that the jump stays finite and, as with a finite ``range_max``,
    never positive.
    """
    if np.isfinite(scans.range_max):
        return np.full(scans.n_scans, float(scans.range_max))
    valid = scans.valid_mask()
    if scans.n_beams == 0:
        return np.zeros(scans.n_scans)
    return np.where(valid, scans.ranges, 0.0).max(axis=1)


def _predecessors(scans, previous):
    """For the motion feature: which scans follow their predecessor in the sequence.

    Returns ``has_prev`` (bool, per scan: scan ``s - 1`` precedes scan ``s``),
    ``first_prev`` (the ranges of the scan before ``scans[0]``, no-returns as NaN, or
    None) and ``dt`` (time since the predecessor, NaN when there is none).
    """
    S = scans.n_scans
    # the predecessor of every scan (same sequence), for the motion feature
    prev_t = np.full(S, np.nan)
    has_prev = np.zeros(S, dtype=bool)
    if S > 1:
        prev_t[1:] = scans.timestamps[:-1]
        has_prev[1:] = True
        if scans.sequence is not None:
            cut = scans.sequence[1:] != scans.sequence[:-1]
            has_prev[1:][cut] = False
            prev_t[1:][cut] = np.nan
    first_prev = None
    if previous is not None and previous.n_scans and S:
        same = (scans.sequence is None or previous.sequence is None
                or previous.sequence[-1] == scans.sequence[0])
        if same:
            first_prev = np.where(previous.valid_mask()[-1], previous.ranges[-1], np.nan)
            prev_t[0] = previous.timestamps[-1]
    # infinite timestamps on both sides have no time step between them: NaN, as
    # for a scan without a predecessor (no warning for what is a documented state)
    with np.errstate(invalid="ignore"):
        dt_scan = scans.timestamps - prev_t

    return has_prev, first_prev, dt_scan


def segment_scans(scans: LaserScans, *, jump_distance: float = 0.15,
                  max_gap_beams: int = 3, min_points: int = 3,
                  max_points: int | None = None,
                  previous: LaserScans | None = None,
                  far_reach: int = 40) -> Segments:
    """Split every scan of a batch into segments by jump distance.

    Valid beams are walked in index order; a new segment starts when more than
    ``max_gap_beams`` no-returns lie between a beam and the previous valid beam, or
    when their points are more than ``jump_distance`` apart. Segments with fewer than
    ``min_points`` points (or more than ``max_points``) are dropped after the split, so
    they still separate their neighbours. When the scan covers the full circle, the
    last beam neighbours the first and a segment across the seam is one segment
    (stored with its points in angular order, ``first_beam > last_beam``).

    For the jump features every segment records the range of the valid beam next to
    its first and last point (``prev_range``, ``next_range``). A segment at the edge of
    the scan, or next to more than ``max_gap_beams`` no-returns, has no such beam; it
    then records ``scans.range_max``, the paper's rule, or, when ``range_max`` is
    infinite (unknown, the default of :class:`LaserScans` and ``read_scan_csv``), the
    largest valid range of its scan: the farthest surface the sensor saw stands in for
    its reach, so the jump is finite and never positive.

    Next to a run of no-returns (a dark or far surface, glass, a dropped edge) that
    rule makes a piece of wall look like an object standing in front of open space.
    Every segment therefore also records the range of the nearest valid beam within
    ``far_reach`` beams beyond each end, whatever lies between (``prev_far_range``,
    ``next_far_range``): the wall the piece belongs to, seen across the gap. It is the
    same beam as ``prev_range`` / ``next_range`` when that one exists, and takes the
    same value as they do when no valid beam lies within reach.

    The batch is segmented by a compiled walk over each scan's beams (the tests
    compare it with an independent implementation in whole-batch numpy operations).

    Parameters
    ----------
    scans : LaserScans
        The scans.
    jump_distance : float, default=0.15
        Largest distance in metres between consecutive valid points of one segment.
    max_gap_beams : int, default=3
        Largest run of no-returns bridged inside a segment.
    min_points : int, default=3
        Smallest number of points kept (at least 1).
    max_points : int, default=None
        Largest number of points kept (None: no limit).
    previous : LaserScans, default=None
        The batch read just before ``scans`` (its last scan is the predecessor of
        ``scans[0]`` for the motion feature when streaming in batches). Ignored when
        the sequence ids differ.
    far_reach : int, default=40
        How many beams beyond each end of a segment ``prev_far_range`` and
        ``next_far_range`` look for a valid beam (at least 1, and never less than
        ``max_gap_beams + 1``, the reach of ``prev_range`` / ``next_range``; at 0.25-1
        degree per beam, 10-40 degrees).

    Returns
    -------
    segments : Segments
        The segments, ordered by scan then beam.

    See Also
    --------
    Segments, label_segments, SegmentFeatures

    References
    ----------
    .. [1] K. O. Arras, O. Martinez Mozos and W. Burgard, "Using boosted features for
       the detection of people in 2D range data", ICRA 2007.

    Examples
    --------
    >>> import numpy as np
    >>> from skboostrange.scans import LaserScans, segment_scans
    >>> r = np.array([[2.0, 2.0, 2.0, 2.0, 5.0, 5.0, 5.0, np.nan]])
    >>> segs = segment_scans(LaserScans(r, -0.04, 0.01, range_max=10.0))
    >>> segs.n_points, segs.first_beam, segs.last_beam
    (array([4, 3]), array([0, 4]), array([3, 6]))
    """
    if not isinstance(scans, LaserScans):
        raise TypeError(f"scans must be a LaserScans; got {type(scans).__name__}.")
    if not isinstance(jump_distance, numbers.Real) or not jump_distance > 0:
        raise ValueError(f"jump_distance must be a positive number; got {jump_distance!r}.")
    max_gap_beams = _check_int("max_gap_beams", max_gap_beams, 0)
    far_reach = _check_int("far_reach", far_reach, 1)
    min_points = _check_int("min_points", min_points, 1)
    if max_points is not None:
        max_points = _check_int("max_points", max_points, min_points)
    if previous is not None and not isinstance(previous, LaserScans):
        raise TypeError(f"previous must be a LaserScans or None; got {type(previous)}.")
    if previous is not None and previous.n_beams != scans.n_beams:
        raise ValueError(
            f"previous has {previous.n_beams} beams, scans have {scans.n_beams}.")

    S, B = scans.ranges.shape
    full = scans.is_full_circle and B > 1
    has_prev, first_prev, dt_scan = _predecessors(scans, previous)
    a = scans.angles
    # no segment has more than B points and no gap is longer than B beams: the kernel
    # gets the same limits clipped to B + 1, which keeps its integer arithmetic exact
    (points, ranges, beams, prev_scan_ranges, offsets, seg_scan, first_beam, last_beam,
     prev_range, next_range, prev_far_range, next_far_range) = segment_kernel(
        np.ascontiguousarray(scans.ranges, dtype=np.float64), np.cos(a), np.sin(a),
        scans.range_min, scans.range_max, float(jump_distance), min(max_gap_beams, B + 1),
        min(min_points, B + 1), 0 if max_points is None else min(max_points, B + 1),
        full, has_prev.view(np.uint8),
        np.zeros(0) if first_prev is None else np.ascontiguousarray(first_prev),
        min(max(far_reach, max_gap_beams + 1), B + 1))
    if not np.isfinite(scans.range_max):
        # the kernel marks a missing neighbour with range_max (infinite here)
        fill = _no_neighbour_range(scans)[seg_scan]
        prev_range = np.where(np.isinf(prev_range), fill, prev_range)
        next_range = np.where(np.isinf(next_range), fill, next_range)
        prev_far_range = np.where(np.isinf(prev_far_range), fill, prev_far_range)
        next_far_range = np.where(np.isinf(next_far_range), fill, next_far_range)

    return Segments(
        points=points,
        offsets=offsets,
        scan_index=seg_scan,
        first_beam=first_beam,
        last_beam=last_beam,
        ranges=ranges,
        beams=beams,
        prev_scan_ranges=prev_scan_ranges,
        prev_range=prev_range,
        next_range=next_range,
        dt=dt_scan[seg_scan],
        scans=scans,
        full_circle=np.full(len(seg_scan), full, dtype=bool),
        prev_far_range=prev_far_range,
        next_far_range=next_far_range,
    )


def label_segments(segments: Segments, positions: Sequence[ArrayLike] | None = None, *,
                   radius: float = 0.1, beam_labels: ArrayLike | None = None,
                   min_fraction: float = 0.5) -> np.ndarray:
    """Label segments from annotated positions (radius rule) or per-beam labels.

    With positions, a segment is positive (1) when its centroid lies within
    ``radius`` of an annotated position of its scan. With per-beam labels, a segment
    is positive when at least ``min_fraction`` of its beams carry a label > 0.

    Parameters
    ----------
    segments : Segments
        The segments (``scan_index`` refers to the scans the labels describe).
    positions : list of array-like of shape (m_k, 2), default=None
        Annotated positions per scan. When both ``positions`` and ``beam_labels`` are
        None, the annotations or else the beam labels of ``segments.scans`` are used.
    radius : float, default=0.1
        Radius of the position rule in metres (positive; ``inf`` makes every segment
        of a scan with a finite annotated position positive).
    beam_labels : array-like of int of shape (n_scans, n_beams), default=None
        Per-beam labels; with ``segments.scans`` known, exactly its (n_scans, n_beams).
    min_fraction : float, default=0.5
        Fraction of labelled beams that makes a segment positive, in [0, 1].

    Returns
    -------
    y : ndarray of int of shape (n_segments,)
        1 for positive segments, 0 otherwise.

    Examples
    --------
    >>> from skboostrange.datasets import make_people_scans
    >>> from skboostrange.scans import segment_scans, label_segments
    >>> scans = make_people_scans(n_scans=5, random_state=0)
    >>> y = label_segments(segment_scans(scans))
    >>> sorted(set(y.tolist())) in ([0, 1], [0], [1])
    True
    """
    if not isinstance(segments, Segments):
        raise TypeError(f"segments must be a Segments; got {type(segments).__name__}.")
    if not isinstance(radius, numbers.Real) or not radius > 0:
        raise ValueError(f"radius must be a positive number; got {radius!r}.")
    if (not isinstance(min_fraction, numbers.Real) or isinstance(min_fraction, bool)
            or not 0 <= min_fraction <= 1):
        raise ValueError(f"min_fraction must be a number in [0, 1]; got {min_fraction!r}.")
    scans = segments.scans
    if positions is None and beam_labels is None:
        if scans is None:
            raise ValueError(
                "segments carry no scans: pass positions= or beam_labels= explicitly.")
        if scans.annotation_points is not None:
            pts, offs = scans.annotation_points, scans.annotation_offsets
        elif scans.beam_labels is not None:
            beam_labels = scans.beam_labels
        else:
            raise ValueError(
                "the scans have neither annotations nor beam_labels: pass positions= or "
                "beam_labels=.")
    elif positions is not None:
        n_scans = int(segments.scan_index.max()) + 1 if len(segments) else 0
        if scans is not None:
            n_scans = max(n_scans, scans.n_scans)
        from skboostrange.scans._scan import _as_flat_annotations
        try:
            n_given = len(positions)
            pts, offs = _as_flat_annotations(positions, n_given)
        except (TypeError, ValueError) as exc:
            raise ValueError(
                f"positions must be a list of (m_k, 2) arrays of positions, one per "
                f"scan; got {type(positions).__name__} ({exc}).") from None
        if n_given < n_scans:
            raise ValueError(
                f"positions has {n_given} entries; the segments refer to "
                f"{n_scans} scans.")
    if beam_labels is not None:
        lab = np.asarray(beam_labels)
        if not (lab.dtype == bool or np.issubdtype(lab.dtype, np.integer)
                or np.issubdtype(lab.dtype, np.floating)):
            raise ValueError(
                f"beam_labels must hold integer labels; got dtype {lab.dtype}.")
        if scans is not None:
            expected = (scans.n_scans, scans.n_beams)
            ok = lab.shape == expected
            want = f"shape {expected} (n_scans, n_beams) of segments.scans"
        else:
            need = ((int(segments.scan_index.max()) + 1, int(segments.beams.max()) + 1)
                    if len(segments) else (0, 0))
            ok = lab.ndim == 2 and lab.shape[0] >= need[0] and lab.shape[1] >= need[1]
            want = (f"2-D with at least {need[0]} rows (scans) and {need[1]} columns "
                    f"(beams)")
        if not ok:
            raise ValueError(f"beam_labels must be {want}; got shape {lab.shape}.")
        hits = (lab[segments.scan_index[segments.segment_id], segments.beams] > 0)
        frac = np.add.reduceat(hits.astype(np.float64), segments.offsets[:-1]) \
            / segments.n_points if len(segments) else np.zeros(0)
        return (frac >= min_fraction).astype(np.int64)
    # radius rule: every (segment, annotation of its scan) pair
    cent = segments.centroids
    k = segments.scan_index
    cnt = offs[k + 1] - offs[k]
    pair_seg = np.repeat(np.arange(len(segments)), cnt)
    within = np.arange(cnt.sum()) - np.repeat(np.cumsum(cnt) - cnt, cnt)
    ann = pts[np.repeat(offs[k], cnt) + within]
    with np.errstate(over="ignore", invalid="ignore"):
        # squares beyond float64 are inf, never an OverflowError
        d2 = np.sum((cent[pair_seg] - ann) ** 2, axis=1)
        r2 = np.float64(radius) ** 2
    hit = np.zeros(len(segments), dtype=bool)
    hit[pair_seg[d2 <= r2]] = True
    return hit.astype(np.int64)
