"""A batch of 2D laser scans that share one beam geometry."""

from __future__ import annotations

import numbers
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["LaserScans"]


def _as_flat_annotations(annotations, n_scans):
    """Return (points (m, 2), offsets (n_scans + 1,)) from a list or a (points, offsets) pair."""
    if annotations is None:
        return None, None
    if isinstance(annotations, tuple) and len(annotations) == 2:
        points = np.asarray(annotations[0], dtype=np.float64).reshape(-1, 2)
        offsets = np.asarray(annotations[1], dtype=np.int64)
    else:
        if len(annotations) != n_scans:
            raise ValueError(
                f"annotations must hold one array of positions per scan: got "
                f"{len(annotations)} entries for {n_scans} scans."
            )
        arrays = [np.asarray(a, dtype=np.float64).reshape(-1, 2) for a in annotations]
        counts = np.array([len(a) for a in arrays], dtype=np.int64)
        offsets = np.concatenate([[0], np.cumsum(counts)])
        points = np.concatenate(arrays) if arrays else np.empty((0, 2))
        points = points.reshape(-1, 2)
    if offsets.shape != (n_scans + 1,) or offsets[0] != 0 or np.any(np.diff(offsets) < 0) \
            or offsets[-1] != len(points):
        raise ValueError(
            "annotations=(points, offsets) needs offsets of length n_scans + 1, starting at "
            "0, non-decreasing and ending at len(points)."
        )
    return points, offsets


#: How many increments ``n_beams * |angle_increment|`` may exceed 2 pi by: one for a
#: last beam that repeats the first one's direction (drivers that give
#: ``angle_max - angle_min = 2 pi`` with both ends), half for rounding. Beyond it a
#: scan is refused (span_problem); up to it a scan that reaches round is a full
#: circle (LaserScans.is_full_circle).
_TURN_OVERLAP = 1.5


def _beyond_turn(n_beams, inc):
    """How far ``n_beams`` beams ``inc`` apart (inc > 0) reach past a full turn."""
    return n_beams * inc - 2 * np.pi


def span_problem(n_beams, angle_increment):
    """Why beams ``angle_increment`` apart cannot be one scan, or None.

    A 2D lidar turns once per scan: beams that cover more than a full turn (a wrong
    ``angle_increment`` or beam count) would put two different ranges in one
    direction, and the segmentation and the features would read them as neighbours.
    The last beam may repeat the first one's direction, and half a beam more is
    rounding (``_TURN_OVERLAP``).
    """
    inc = abs(float(angle_increment))
    span = (int(n_beams) - 1) * inc
    if _beyond_turn(int(n_beams), inc) > _TURN_OVERLAP * inc + 1e-9:
        return (f"{n_beams} beams {inc:.6g} rad apart cover {np.degrees(span):.1f} "
                f"degrees, more than a full turn")
    return None


class LaserScans:
    """A batch of 2D laser scans with one beam geometry (ROS LaserScan convention).

    Beam ``i`` of every scan points at ``angle_min + i * angle_increment`` (radians,
    counter-clockwise, x forward). A beam is a *no-return* when its range is NaN,
    +-inf, <= 0, < ``range_min`` or > ``range_max``; no-returns have no point.

    Parameters
    ----------
    ranges : array-like of shape (n_scans, n_beams)
        Measured ranges in metres (a 1-D array is one scan).
    angle_min : float
        Angle of beam 0 in radians.
    angle_increment : float
        Angle between consecutive beams in radians (non-zero; negative for a scan
        stored clockwise). The beams cover at most one full turn:
        ``(n_beams - 1) * |angle_increment|`` up to 2 pi (plus half an increment),
        so that the last beam may repeat the first one's direction.
    range_min : float, default=0.0
        Smallest valid range.
    range_max : float, default=np.inf
        Largest valid range; also the value the jump features use where a segment has
        no neighbour.
    timestamps : array-like of shape (n_scans,), default=None
        Acquisition times in seconds; NaN (the default) when unknown.
    frame_id : str, default=""
        The sensor's coordinate frame.
    poses : array-like of shape (n_scans, 3), default=None
        Optional robot (or sensor) poses ``(x, y, theta)`` in a world frame.
    sequence : array-like of int of shape (n_scans,), default=None
        Optional recording id per scan; a scan's predecessor (for the motion feature)
        is the previous scan of the batch only when both carry the same id. None means
        the whole batch is one sequence.
    annotations : list of array-like of shape (m_k, 2) or (points, offsets), default=None
        Optional annotated positions (e.g. leg centroids) in the sensor frame, one array
        per scan; also accepted in flat form ``(points (m, 2), offsets (n_scans + 1,))``.
    beam_labels : array-like of int of shape (n_scans, n_beams), default=None
        Optional per-beam labels (0 = background, > 0 = the labelled class).
    labels : array-like of shape (n_scans,), default=None
        Optional label of every scan (e.g. the place class under its pose); kept with
        its dtype (strings stay strings), usable as ``y``.
    intensities : array-like of float of shape (n_scans, n_beams), default=None
        Optional return intensity of every beam (``sensor_msgs/LaserScan.intensities``,
        in the sensor's own units); NaN where a scan of the batch has none.

    Attributes
    ----------
    n_scans, n_beams : int
        The batch's size.
    shape : tuple of int
        ``(n_scans, n_beams)``, the shape of ``ranges``.
    angles : ndarray of shape (n_beams,)
        Beam angles.
    is_full_circle : bool
        Whether the beams go once round the sensor: ``n_beams * |angle_increment|``
        is 2 pi within half an increment, or up to one increment more, where the
        last beam repeats the first one's direction (a driver or simulator giving
        ``angle_max - angle_min = 2 pi`` with the ends included, as Gazebo's ray
        sensors configured from -pi to pi do).

    Notes
    -----
    Indexing with an int, a slice, an integer array or a boolean mask returns a
    ``LaserScans`` of the selected scans (an int gives a batch of one), keeping
    timestamps, poses, sequence ids, annotations, beam labels, labels and
    intensities. Like
    scikit-learn's arrays it also takes ``scans[idx, ...]``, so the splitters of
    ``cross_val_score`` and ``GridSearchCV`` hand a ``LaserScans`` to every fold.
    ``np.asarray(scans)`` is the ``(n_scans, n_beams)`` array of ranges.

    See Also
    --------
    segment_scans : Split every scan into segments.
    read_rosbag, read_carmen_log, read_scan_csv : Readers that return LaserScans.

    Examples
    --------
    >>> import numpy as np
    >>> from skboostrange.scans import LaserScans
    >>> scans = LaserScans(np.array([[1.0, np.nan, 2.0]]), angle_min=-0.1,
    ...                    angle_increment=0.1, range_max=5.0)
    >>> scans.valid_mask()
    array([[ True, False,  True]])
    >>> scans.to_points()[0, 2].round(3).tolist()
    [1.99, 0.2]
    >>> two = LaserScans(np.ones((2, 3)), angle_min=0.0, angle_increment=0.1,
    ...                  labels=["room", "corridor"])
    >>> len(two), two[1:].labels.tolist(), np.asarray(two).shape
    (2, ['corridor'], (2, 3))
    """

    def __init__(
        self,
        ranges: ArrayLike,
        angle_min: float,
        angle_increment: float,
        range_min: float = 0.0,
        range_max: float = np.inf,
        timestamps: ArrayLike | None = None,
        frame_id: str = "",
        poses: ArrayLike | None = None,
        sequence: ArrayLike | None = None,
        annotations: Sequence[ArrayLike] | tuple[ArrayLike, ArrayLike] | None = None,
        beam_labels: ArrayLike | None = None,
        labels: ArrayLike | None = None,
        intensities: ArrayLike | None = None,
    ) -> None:
        ranges = np.asarray(ranges, dtype=np.float64)
        if ranges.ndim == 1:
            ranges = ranges[None, :]
        if ranges.ndim != 2:
            raise ValueError(
                f"ranges must be 2-D (n_scans, n_beams); got shape {ranges.shape}."
            )
        n_scans, n_beams = ranges.shape
        if n_beams < 1:
            raise ValueError("ranges must hold at least one beam per scan; got 0 beams.")
        for name, value in (("angle_min", angle_min), ("angle_increment", angle_increment),
                            ("range_min", range_min), ("range_max", range_max)):
            if not isinstance(value, numbers.Real) or np.isnan(value):
                raise ValueError(f"{name} must be a real number; got {value!r}.")
        if not np.isfinite(angle_increment) or angle_increment == 0:
            raise ValueError(
                f"angle_increment must be finite and non-zero; got {angle_increment!r}."
            )
        problem = span_problem(n_beams, angle_increment)
        if problem is not None:
            raise ValueError(f"{problem}; check angle_increment.")
        if range_max <= range_min:
            raise ValueError(
                f"range_max={range_max!r} must be larger than range_min={range_min!r}."
            )
        self.ranges = ranges
        self.angle_min = float(angle_min)
        self.angle_increment = float(angle_increment)
        self.range_min = float(range_min)
        self.range_max = float(range_max)
        self.frame_id = str(frame_id)
        if timestamps is None:
            timestamps = np.full(n_scans, np.nan)
        self.timestamps = self._check_rows(timestamps, "timestamps", np.float64)
        self.poses = None if poses is None else self._check_rows(
            poses, "poses", np.float64, (3,))
        self.sequence = None if sequence is None else self._check_rows(
            sequence, "sequence", np.int64)
        self._ann_points, self._ann_offsets = _as_flat_annotations(annotations, n_scans)
        if beam_labels is not None:
            beam_labels = np.asarray(beam_labels)
            if beam_labels.shape != ranges.shape:
                raise ValueError(
                    f"beam_labels must have the shape of ranges {ranges.shape}; got "
                    f"{beam_labels.shape}."
                )
            beam_labels = beam_labels.astype(np.int64, copy=False)
        self.beam_labels = beam_labels
        self.labels = None if labels is None else self._check_rows(labels, "labels", None)
        if intensities is not None:
            intensities = np.asarray(intensities, dtype=np.float64)
            if intensities.ndim == 1 and n_scans == 1:
                intensities = intensities[None, :]
            if intensities.shape != ranges.shape:
                raise ValueError(
                    f"intensities must have the shape of ranges {ranges.shape}; got "
                    f"{intensities.shape}."
                )
        self.intensities = intensities

    def _check_rows(self, values, name, dtype, trailing=()):
        values = np.asarray(values, dtype=dtype)
        expected = (self.ranges.shape[0], *trailing)
        if values.shape != expected:
            raise ValueError(f"{name} must have shape {expected}; got {values.shape}.")
        return values

    # -- sizes and geometry -------------------------------------------------------------
    @property
    def n_scans(self):
        return self.ranges.shape[0]

    @property
    def n_beams(self):
        return self.ranges.shape[1]

    @property
    def shape(self):
        return self.ranges.shape

    def __len__(self):
        return self.n_scans

    def __array__(self, dtype=None, copy=None):
        """The ranges as an ndarray of shape (n_scans, n_beams)."""
        if copy is False and dtype is not None and np.dtype(dtype) != self.ranges.dtype:
            raise ValueError("the ranges cannot be converted to another dtype without a copy")
        out = self.ranges if dtype is None else self.ranges.astype(dtype, copy=False)
        return out.copy() if copy else out

    @property
    def angles(self):
        return self.angle_min + np.arange(self.n_beams) * self.angle_increment

    @property
    def is_full_circle(self):
        """True when the beams cover 360 degrees (beam n-1 then neighbours beam 0)."""
        inc = abs(self.angle_increment)
        extra = _beyond_turn(self.n_beams, inc)
        # up to half a beam short, or as far past the turn as span_problem allows
        return bool(self.n_beams > 1 and -0.5 * inc <= extra <= _TURN_OVERLAP * inc + 1e-9)

    @property
    def annotations(self):
        """Annotated positions as a list of (m_k, 2) arrays, or None."""
        if self._ann_points is None:
            return None
        o = self._ann_offsets
        return [self._ann_points[o[k]:o[k + 1]] for k in range(self.n_scans)]

    @property
    def annotation_points(self):
        """Flat (m, 2) annotated positions (see ``annotation_offsets``), or None."""
        return self._ann_points

    @property
    def annotation_offsets(self):
        """Offsets (n_scans + 1,) into ``annotation_points``, or None."""
        return self._ann_offsets

    def valid_mask(self):
        """Boolean (n_scans, n_beams): True where the beam returned a point."""
        r = self.ranges
        with np.errstate(invalid="ignore"):
            return np.isfinite(r) & (r > 0) & (r >= self.range_min) & (r <= self.range_max)

    def to_points(self):
        """Cartesian points (n_scans, n_beams, 2) in the sensor frame; NaN at no-returns."""
        a = self.angles
        r = np.where(self.valid_mask(), self.ranges, np.nan)
        return np.stack([r * np.cos(a), r * np.sin(a)], axis=-1)

    def resample(self, n_beams: int, angle_min: float, angle_increment: float
                 ) -> LaserScans:
        """The scans as a sensor of another beam geometry would give them.

        Every new beam ``j``, at ``angle_min + j * angle_increment``, takes the range
        of the beam nearest to it in angle (of two equally near, the one of lower
        index). A new beam outside the scans' field of view (more than half an
        increment beyond the first or the last beam, unless the scans cover the full
        circle) is a no-return (NaN).

        Nearest-beam sampling, not interpolation: between a leg and the wall behind
        it an interpolated range would be a point in mid-air, and a ray-cast scan,
        which the shipped place models are trained on, samples the exact angle too.
        Going to fewer beams drops beams; to more, repeats them (a 180-beam scan
        over 180 degrees resampled to 360 beams repeats every beam once).

        Parameters
        ----------
        n_beams : int
            Number of beams of the new geometry.
        angle_min : float
            Angle of the new beam 0 (radians).
        angle_increment : float
            Angle between consecutive new beams (radians, non-zero; negative counts
            clockwise).

        Returns
        -------
        scans : LaserScans
            The same scans (times, poses, sequence ids, annotations and labels
            unchanged), with ranges, intensities and beam labels taken from the
            nearest beams (NaN intensities and label 0 outside the field of view).

        Examples
        --------
        A 1-degree scan over 180 degrees as the 360 beams of the front-laser place
        model (``places180``: beam 0 at -pi/2, 0.5 degrees apart):

        >>> import numpy as np
        >>> from skboostrange.scans import LaserScans
        >>> scans = LaserScans(np.arange(1.0, 181.0), angle_min=-np.pi / 2,
        ...                    angle_increment=np.pi / 180)
        >>> half = scans.resample(360, angle_min=-np.pi / 2, angle_increment=np.pi / 360)
        >>> half.ranges[0, :5].tolist()
        [1.0, 1.0, 2.0, 2.0, 3.0]
        >>> full = scans.resample(4, angle_min=-np.pi, angle_increment=np.pi / 2)
        >>> full.ranges.tolist()   # beams at -180, -90, 0 and 90 degrees
        [[nan, 1.0, 91.0, nan]]
        """
        if (not isinstance(n_beams, numbers.Integral) or isinstance(n_beams, bool)
                or n_beams < 1):
            raise ValueError(f"n_beams must be a positive integer; got {n_beams!r}.")
        for name, value in (("angle_min", angle_min), ("angle_increment", angle_increment)):
            if not isinstance(value, numbers.Real) or not np.isfinite(value):
                raise ValueError(f"{name} must be a finite real number; got {value!r}.")
        if angle_increment == 0:
            raise ValueError("angle_increment must be non-zero; got 0.")
        step = abs(self.angle_increment)
        sign = 1.0 if self.angle_increment > 0 else -1.0
        # position of every new beam among the old ones, in old increments from beam 0
        d = sign * (angle_min + np.arange(n_beams) * float(angle_increment)
                    - self.angle_min)
        d = np.mod(d + 0.5 * step, 2.0 * np.pi) - 0.5 * step
        u = d / step
        # nearest old beam, of two equally near (to rounding) the lower
        idx = np.ceil(u - 0.5 - 1e-9).astype(np.int64)
        if self.is_full_circle:
            # past the last beam: it or beam 0 (once round), whichever is nearer (the
            # last increment of a coarse "full" circle can be up to 1.5 increments)
            last = self.n_beams - 1
            past = idx > last
            to_first = 2.0 * np.pi - d[past]
            to_last = d[past] - last * step
            idx[past] = np.where(to_first <= to_last + 1e-9 * step, 0, last)
            idx = np.clip(idx, 0, last)
            inside = np.ones(n_beams, dtype=bool)
        else:
            inside = (idx >= 0) & (idx < self.n_beams) & (u <= self.n_beams - 0.5 + 1e-9)
            idx = np.clip(idx, 0, self.n_beams - 1)

        def take(values, fill):
            out = values[:, idx]
            if not inside.all():
                out = out.astype(np.result_type(out.dtype, type(fill)), copy=True)
                out[:, ~inside] = fill
            return out

        def copy(values):
            return None if values is None else values.copy()

        ann = None
        if self._ann_points is not None:
            ann = (self._ann_points.copy(), self._ann_offsets.copy())
        return LaserScans(
            take(self.ranges, np.nan), angle_min=float(angle_min),
            angle_increment=float(angle_increment), range_min=self.range_min,
            range_max=self.range_max, timestamps=self.timestamps.copy(),
            frame_id=self.frame_id, poses=copy(self.poses), sequence=copy(self.sequence),
            annotations=ann,
            beam_labels=None if self.beam_labels is None else take(self.beam_labels, 0),
            labels=copy(self.labels),
            intensities=None if self.intensities is None else take(self.intensities,
                                                                   np.nan))

    # -- subsets and joins ----------------------------------------------------------------
    def _meta(self):
        return dict(angle_min=self.angle_min, angle_increment=self.angle_increment,
                    range_min=self.range_min, range_max=self.range_max,
                    frame_id=self.frame_id)

    def __getitem__(self, key):
        if isinstance(key, tuple):  # scikit-learn's X[idx, ...]
            rest = [k for k in key[1:] if k is not Ellipsis]
            if len(key) == 0 or rest:
                raise IndexError(f"LaserScans support one index (the scans); got {key!r}.")
            key = key[0]
        if isinstance(key, numbers.Integral):
            if not -self.n_scans <= key < self.n_scans:
                raise IndexError(f"scan index {key} out of range for {self.n_scans} scans")
            key = slice(key % self.n_scans, key % self.n_scans + 1)
        if isinstance(key, slice):
            idx = np.arange(self.n_scans)[key]
        else:
            idx = np.asarray(key)
            if idx.dtype == bool:
                if idx.shape != (self.n_scans,):
                    raise IndexError(
                        f"boolean index of length {idx.shape} for {self.n_scans} scans")
                idx = np.flatnonzero(idx)
            idx = idx.astype(np.int64, copy=False)
        ann = None
        if self._ann_points is not None:
            o = self._ann_offsets
            counts = o[idx + 1] - o[idx]
            starts = np.repeat(o[idx], counts)
            within = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
            ann = (self._ann_points[starts + within],
                   np.concatenate([[0], np.cumsum(counts)]))
        return LaserScans(
            self.ranges[idx], timestamps=self.timestamps[idx],
            poses=None if self.poses is None else self.poses[idx],
            sequence=None if self.sequence is None else self.sequence[idx],
            annotations=ann,
            beam_labels=None if self.beam_labels is None else self.beam_labels[idx],
            labels=None if self.labels is None else self.labels[idx],
            intensities=None if self.intensities is None else self.intensities[idx],
            **self._meta())

    @classmethod
    def concatenate(cls, batches, *, new_sequences=False):
        """Join batches with the same beam geometry into one.

        Parameters
        ----------
        batches : list of LaserScans
            Batches with equal ``n_beams``, ``angle_min`` and ``angle_increment``.
        new_sequences : bool, default=False
            Give every batch its own ``sequence`` id (so that no scan of one batch is
            taken as the predecessor of a scan of another).

        Returns
        -------
        scans : LaserScans
            Intensities are kept when any batch has them (NaN for the scans of the
            batches without); the other optional fields only when every batch has
            them (sequence ids: see ``new_sequences``).
        """
        batches = list(batches)
        if not batches:
            raise ValueError("concatenate needs at least one batch; got none.")
        first = batches[0]
        for b in batches[1:]:
            if (b.n_beams != first.n_beams or not np.isclose(b.angle_min, first.angle_min)
                    or not np.isclose(b.angle_increment, first.angle_increment)):
                raise ValueError(
                    "cannot concatenate scans with different beam geometry: "
                    f"({first.n_beams}, {first.angle_min}, {first.angle_increment}) vs "
                    f"({b.n_beams}, {b.angle_min}, {b.angle_increment})."
                )
        if new_sequences:
            seq = np.concatenate([np.full(b.n_scans, i) for i, b in enumerate(batches)])
        elif any(b.sequence is not None for b in batches):
            seq = np.concatenate([np.zeros(b.n_scans, np.int64) if b.sequence is None
                                  else b.sequence for b in batches])
        else:
            seq = None
        poses = (np.concatenate([b.poses for b in batches])
                 if all(b.poses is not None for b in batches) else None)
        ann = None
        if all(b._ann_points is not None for b in batches):
            pts = np.concatenate([b._ann_points for b in batches])
            counts = np.concatenate([np.diff(b._ann_offsets) for b in batches])
            ann = (pts, np.concatenate([[0], np.cumsum(counts)]))
        beam_labels = (np.concatenate([b.beam_labels for b in batches])
                       if all(b.beam_labels is not None for b in batches) else None)
        labels = (np.concatenate([b.labels for b in batches])
                  if all(b.labels is not None for b in batches) else None)
        intensities = None
        if any(b.intensities is not None for b in batches):
            intensities = np.concatenate([
                np.full(b.ranges.shape, np.nan) if b.intensities is None
                else b.intensities for b in batches])
        return cls(np.concatenate([b.ranges for b in batches]),
                   timestamps=np.concatenate([b.timestamps for b in batches]),
                   poses=poses, sequence=seq, annotations=ann, beam_labels=beam_labels,
                   labels=labels, intensities=intensities,
                   angle_min=first.angle_min, angle_increment=first.angle_increment,
                   range_min=min(b.range_min for b in batches),
                   range_max=max(b.range_max for b in batches), frame_id=first.frame_id)

    def __repr__(self):
        return (f"LaserScans(n_scans={self.n_scans}, n_beams={self.n_beams}, "
                f"angle_min={self.angle_min:.4f}, angle_increment={self.angle_increment:.6f}, "
                f"range_max={self.range_max:g}, frame_id={self.frame_id!r})")
