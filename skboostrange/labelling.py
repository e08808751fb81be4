"""Place labels: every free cell of an occupancy grid, or every scan of a recording."""

from __future__ import annotations

import logging
import numbers
from collections.abc import Iterable, Iterator, Mapping

import numpy as np
import pandas as pd
from joblib import cpu_count
from scipy import ndimage as ndi
from sklearn.base import BaseEstimator

from skboostrange._stumps._search import _run_blocks
from skboostrange.maps import LabelledMap
from skboostrange.scans import LaserScans

__all__ = ["IPA_LABEL_VALUES", "PLACE_MODELS", "label_map", "classify_places",
           "iter_classify_places"]

#: The label encoding of ipa_room_segmentation: class name -> grey value (0 obstacle).
IPA_LABEL_VALUES = {"room": 77, "corridor": 115, "doorway": 179}


def _predict_in_threads(model, scans, n_threads):
    """``model.predict(scans)`` on ``n_threads`` contiguous parts of the scans at once.

    The feature kernels release the GIL, so the parts run side by side; each scan is
    classified on its own, so the labels are those of one call.
    """
    n = len(scans)
    parts = min(n_threads, max(1, n // 1000))
    if parts <= 1:
        return np.asarray(model.predict(scans))
    out = np.empty(n, dtype=object)

    def classify(rows):
        out[rows] = np.asarray(model.predict(scans[rows]))

    _run_blocks(classify, n, parts)
    return out


def _n_beams_of(model):
    n = getattr(model, "n_features_in_", None)
    if n is None and hasattr(model, "steps"):
        n = getattr(model.steps[0][1], "n_features_in_", None)
    if n is None:
        raise ValueError("model must be fitted on scans (it has no n_features_in_); "
                         "pass n_beams.")
    return int(n)


#: The shipped place models a ``model`` string of label_map and classify_places
#: may name.
PLACE_MODELS = ("places", "places180")


def _check_full_circle(model):
    """A ValueError when the model's place features see less than the full circle.

    label_map casts full-circle scans from cells that have no heading; a model of
    the front half (``places180``, ``train-places --fov front``) would read them as
    half scans and return labels of nothing it was trained on.
    """
    first = model.steps[0][1] if hasattr(model, "steps") else None
    fov = getattr(first, "field_of_view", None)
    if fov is not None and fov < 2.0 * np.pi - 1e-9:
        raise ValueError(
            f"model sees {np.degrees(fov):.0f} degrees (PlaceScanFeatures("
            f"field_of_view={fov:.4g})); label_map casts full-circle scans from cells "
            "without a heading, so it takes a full-circle place model such as the "
            "shipped 'places'.")


def label_map(
    grid: LabelledMap,
    model: BaseEstimator | None = None,
    *,
    stride: int = 5,
    n_beams: int | None = None,
    max_range: float = 30.0,
    class_values: Mapping[int, str] | None = None,
    batch_size: int = 20000,
    n_jobs: int | None = None,
    return_classes: bool = False,
    verbose: int = 0,
) -> np.ndarray | tuple[np.ndarray, pd.DataFrame]:
    """Label image of a map: every free cell gets the class of a place classifier.

    Scans are ray-cast from the free cells whose row and column are multiples of
    ``stride`` (beam 0 at -pi, counter-clockwise) and classified by ``model``; every
    other free cell takes the class of the nearest cast cell (Euclidean distance in
    the grid, :func:`scipy.ndimage.distance_transform_edt` with ``return_indices``).
    This is the output of the AdaBoost method of ipa_room_segmentation, which
    classifies a scan per cell, at a fraction of the cost (``stride ** 2`` fewer
    scans). Free cells that no stride cell falls in (a narrow gap between two grid
    lines) are cast as well, so every connected piece of free space is classified from
    inside itself.

    Parameters
    ----------
    grid : LabelledMap
        The map (its labels, if any, are not used).
    model : estimator, str or path-like, default=None
        A fitted classifier taking ``(n, n_beams)`` scans, e.g. a pipeline of
        :class:`~skboostrange.features.PlaceScanFeatures` and a boosted classifier;
        the name of a shipped place model (``"places"``, ``"places180"``, loaded
        once per process), or a ``.skops`` file; ``None``: ``"places"``.
    stride : int, default=5
        Step between cast cells, in cells (5 cells = 0.25 m on a 0.05 m map); 1
        classifies a scan at every free cell.
    n_beams : int, default=None
        Beams per scan; ``None`` takes the model's ``n_features_in_``.
    max_range : float, default=30.0
        Range of the simulated sensor, metres.
    class_values : dict, default=None
        Class name -> label value (1..255); ``None`` is the ipa encoding
        :data:`IPA_LABEL_VALUES` (room 77, corridor 115, doorway 179).
    batch_size : int, default=20000
        Scans cast and classified at a time (bounds the memory).
    n_jobs : int, default=None
        Threads of the ray caster and of the classification, which runs on that many
        parts of every batch at once (None or -1: all cores).
    return_classes : bool, default=False
        Also return the class per cast cell.
    verbose : int, default=0
        Report every batch (scans cast and classified so far, seconds): to the
        ``skboostrange.labelling`` logger, or to stderr when logging is not configured.

    Returns
    -------
    image : ndarray of shape grid.shape, dtype uint8
        0 on cells that are not free, the class value elsewhere.
    cast : DataFrame
        Only with ``return_classes=True``: ``row``, ``col`` and ``label`` of every cast
        cell.

    See Also
    --------
    skboostrange.datasets.load_ipa_map : Maps labelled in the same encoding.

    References
    ----------
    .. [1] R. Bormann, F. Jordan, W. Li, J. Hampp and M. Haegele, "Room segmentation:
       survey, implementation, and analysis", ICRA 2016.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn.dummy import DummyClassifier
    >>> from skboostrange.maps import LabelledMap
    >>> from skboostrange.labelling import label_map
    >>> occ = np.ones((40, 60), dtype=np.uint8); occ[1:-1, 1:-1] = 0
    >>> grid = LabelledMap(occ, resolution=0.1)
    >>> model = DummyClassifier(strategy="constant", constant="room").fit(
    ...     np.zeros((2, 16)), ["room", "corridor"])
    >>> image = label_map(grid, model, stride=4)
    >>> sorted(np.unique(image).tolist())
    [0, 77]
    """
    from skboostrange.pretrained._load import check_task, resolve_model

    model = check_task(resolve_model(model, PLACE_MODELS, "place", default="places"),
                       "place", "label_map")
    _check_full_circle(model)
    if not isinstance(stride, numbers.Integral) or isinstance(stride, bool) or stride < 1:
        raise ValueError(f"stride must be a positive integer, got {stride!r}.")
    if not isinstance(batch_size, numbers.Integral) or batch_size < 1:
        raise ValueError(f"batch_size must be a positive integer, got {batch_size!r}.")
    values = dict(IPA_LABEL_VALUES if class_values is None else class_values)
    for name, v in values.items():
        if not isinstance(v, numbers.Integral) or not 1 <= v <= 255:
            raise ValueError(f"class_values[{name!r}] must be an integer in 1..255, "
                             f"got {v!r}.")
    if n_beams is None:
        n_beams = _n_beams_of(model)
    free = np.asarray(grid.free, dtype=bool)
    image = np.zeros(free.shape, dtype=np.uint8)
    if not free.any():
        return image
    on_grid = np.zeros_like(free)
    on_grid[::stride, ::stride] = True
    cast = free & on_grid
    if stride > 1:
        # pieces of free space without a stride cell get one cast cell of their own
        comp, n_comp = ndi.label(free)
        covered = np.zeros(n_comp + 1, dtype=bool)
        covered[comp[cast]] = True
        missing = np.flatnonzero(~covered[1:]) + 1
        if missing.size:
            # the cell deepest inside each uncovered piece
            depth = ndi.distance_transform_edt(free)
            pos = ndi.maximum_position(depth, comp, missing)
            for r, c in pos:
                cast[r, c] = True
    rows, cols = np.nonzero(cast)
    n_threads = cpu_count() if n_jobs is None or n_jobs < 0 else max(1, int(n_jobs))
    if verbose:
        # the experiments' progress messages (imported here: only when asked for)
        from skboostrange.experiments._report import progress_logger

        log = progress_logger("label_map", verbose,
                              logging.getLogger("skboostrange.labelling"))
    x, y = grid.cell_to_world(rows, cols)
    poses = np.column_stack([x, y, np.zeros_like(x)])
    codes = np.zeros(len(rows), dtype=np.uint8)
    labels = np.empty(len(rows), dtype=object)
    for start in range(0, len(rows), int(batch_size)):
        stop = min(start + int(batch_size), len(rows))
        scans = grid.simulate_scans(poses[start:stop], n_beams=int(n_beams),
                                    max_range=max_range, n_jobs=n_jobs)
        labels[start:stop] = _predict_in_threads(model, scans, n_threads)
        if verbose:
            log(f"{stop:,} of {len(rows):,} scans cast and classified "
                f"({100 * stop / len(rows):.0f} %)")
    unknown = sorted(set(labels.tolist()) - set(values))
    if unknown:
        raise ValueError(f"the model predicts classes {unknown!r} that class_values "
                         f"{values!r} has no value for.")
    for name, v in values.items():
        codes[labels == name] = v
    cast_image = np.zeros(free.shape, dtype=np.uint8)
    cast_image[rows, cols] = codes
    if stride == 1:
        image[free] = cast_image[free]
    else:
        _, (ir, ic) = ndi.distance_transform_edt(~cast, return_indices=True)
        image[free] = cast_image[ir[free], ic[free]]
    if return_classes:
        import pandas as pd

        return image, pd.DataFrame({"row": rows, "col": cols,
                                    "label": labels.astype(str)})
    return image


# ---------------------------------------------------------------- recorded scans

def _resolve_place_model(model, scans):
    """The estimator: ``None`` picks ``places`` for full-circle scans and
    ``places180`` for the others; a shipped name, a file or an estimator."""
    from skboostrange.pretrained._load import check_task, resolve_model

    default = None
    if model is None:  # by the field of view
        default = "places" if scans.is_full_circle else "places180"
    return check_task(resolve_model(model, PLACE_MODELS, "place", default=default),
                      "place", "classifying places")


def _place_features(model):
    """The model's first step, a fitted :class:`~skboostrange.PlaceScanFeatures`."""
    from skboostrange.features import PlaceScanFeatures

    first = model.steps[0][1] if hasattr(model, "steps") else model
    if not isinstance(first, PlaceScanFeatures) or not hasattr(first, "n_features_in_"):
        got = (f"a pipeline whose first step is {type(first).__name__}"
               if hasattr(model, "steps") else type(model).__name__)
        raise ValueError(
            "model must be a fitted pipeline whose first step is PlaceScanFeatures "
            "(as the shipped place models), whose beam geometry tells how to resample "
            f"the scans; got {got}.")
    return first


def _place_geometry(model):
    """``(n_beams, angle_min, angle_increment)`` of the scans the model takes."""
    first = _place_features(model)
    n = first.n_features_in_
    fov = first.field_of_view
    span = 2.0 * np.pi if fov is None or fov >= 2.0 * np.pi else float(fov)
    return int(n), float(first.angle_min), span / int(n)


def _deg(a):
    return f"{np.degrees(a):.1f}"


def _model_scans(scans, model):
    """The scans resampled to the model's beams; a ValueError when they do not
    cover the model's field of view."""
    n, angle_min, inc = _place_geometry(model)
    if (scans.n_beams == n and abs(scans.angle_increment - inc) * n <= 1e-3 * inc
            and abs((scans.angle_min - angle_min + np.pi) % (2 * np.pi) - np.pi)
            <= 1e-3 * inc):
        return scans
    probe = LaserScans(np.ones(scans.n_beams), angle_min=scans.angle_min,
                       angle_increment=scans.angle_increment)
    outside = np.isnan(probe.resample(n, angle_min, inc).ranges[0])
    if outside.any():
        lo = scans.angle_min
        hi = lo + (scans.n_beams - 1) * scans.angle_increment
        lo, hi = min(lo, hi), max(lo, hi)
        raise ValueError(
            f"the scans' beams span {_deg(lo)} to {_deg(hi)} degrees, which leaves "
            f"{int(outside.sum())} of the model's {n} beams ({_deg(angle_min)} to "
            f"{_deg(angle_min + (n - 1) * inc)} degrees) unseen; the shipped "
            f"'places180' needs the front half (-90 to 90 degrees), 'places' the full "
            f"circle.")
    return scans.resample(n, angle_min, inc)


def _check_min_returns(min_returns):
    if (not isinstance(min_returns, numbers.Real) or isinstance(min_returns, bool)
            or not 0.0 <= min_returns <= 1.0):
        raise ValueError(f"min_returns must be a number in [0, 1]; got {min_returns!r}.")
    return float(min_returns)


def classify_places(
    scans: LaserScans,
    model: BaseEstimator | str | None = None,
    *,
    min_returns: float = 0.1,
    smooth: int = 1,
    first_scan: int = 0,
) -> pd.DataFrame:
    """The place (room, corridor or doorway) of every scan of a recording.

    Each scan is brought to the beams of the model by
    :meth:`~skboostrange.LaserScans.resample` (nearest beams) and classified on its
    own. The sensor's no-returns (NaN, inf, 0, beyond ``range_max`` or below
    ``range_min``) stay no-returns, which the features read as the model's maximum
    range (30 m for the shipped models); returns beyond that range read as it.

    Parameters
    ----------
    scans : LaserScans
        The scans, x forward (the robot's heading) and counter-clockwise as a ROS
        ``LaserScan`` (a negative ``angle_increment`` counts clockwise).
    model : estimator, str or path-like, default=None
        A fitted pipeline whose first step is
        :class:`~skboostrange.PlaceScanFeatures` (its beam geometry tells how to
        resample), a ``.skops`` file of one, or a shipped model's name: ``"places"``
        (full-circle scans) or ``"places180"`` (the front half, -90 to 90 degrees).
        ``None`` picks ``places`` for scans that cover the full circle and
        ``places180`` for all others.
    min_returns : float in [0, 1], default=0.1
        Smallest share of the model's beams that must hold a return within the
        model's maximum range (30 m for the shipped models; a farther return reads
        as none to the features). A scan with
        fewer (a blinded or covered laser, or an empty hall beyond a short-range
        lidar) gets the label ``"unknown"`` and NaN probabilities instead of the
        class its few beams would suggest.
    smooth : int, default=1
        Average the class probabilities over each scan and the ``smooth - 1``
        classified scans before it (of the same ``scans.sequence``): a steadier
        label along a trajectory, a little later at every change of place. 1: each
        scan alone. Needs a model with ``predict_proba``.
    first_scan : int, default=0
        Number of the first scan in the ``scan`` column (for a stream in batches).

    Returns
    -------
    places : DataFrame
        One row per scan, in input order: ``scan`` (its number), ``time`` (its
        stamp, NaN when unknown), ``label``, ``returns`` (the share of the model's
        beams with a return within its maximum range), ``proba_<class>`` for each
        of the model's classes when it has ``predict_proba`` (averaged with
        ``smooth``; the label is the largest), and ``x``, ``y``, ``theta`` when
        the scans carry poses (e.g. a CARMEN log's odometry).

    Raises
    ------
    ValueError
        When the scans do not cover the model's field of view (a 90-degree lidar
        for ``places180``; any partial scan for ``places``).

    See Also
    --------
    iter_classify_places : The same over a stream of scan batches.
    label_map : Places of every free cell of a map.
    skboostrange.plotting.plot_trajectory_classes : The labels along the poses.

    Notes
    -----
    By default every scan is classified alone. Along trajectories through four
    generated buildings outside training (scans 0.1 m apart, the shipped
    ``places``), ``smooth=3`` keeps the accuracy (0.882 against 0.882 on exact
    scans, 0.869 against 0.865 on perturbed ones) and cuts the label changes
    between consecutive scans from 5.5 % to 3.9 % (8.0 % to 4.3 % perturbed);
    longer windows lag behind at every door (``smooth=5``: 0.866 and 0.854;
    10: 0.804 and 0.801). See the model card.

    Examples
    --------
    >>> import numpy as np
    >>> from skboostrange import LaserScans
    >>> from skboostrange.labelling import classify_places
    >>> angles = np.linspace(-np.pi, np.pi, 720, endpoint=False)
    >>> wall = 1.0 / np.maximum(np.abs(np.sin(angles)), 1e-9)   # walls 1 m either side
    >>> scans = LaserScans(np.minimum(wall, 20.0)[None], angle_min=-np.pi,
    ...                    angle_increment=np.pi / 360, range_max=20.0)
    >>> classify_places(scans)[["scan", "label"]].to_dict("records")
    [{'scan': 0, 'label': 'corridor'}]
    """
    if not isinstance(scans, LaserScans):
        raise TypeError(f"scans must be LaserScans; got {type(scans).__name__}.")
    if (not isinstance(first_scan, numbers.Integral) or isinstance(first_scan, bool)
            or first_scan < 0):
        raise ValueError(f"first_scan must be a non-negative integer; got "
                         f"{first_scan!r}.")
    stream = _PlaceStream(_resolve_place_model(model, scans), min_returns, smooth)
    return stream.classify(scans, first_scan)


def _check_smooth(smooth):
    if not isinstance(smooth, numbers.Integral) or isinstance(smooth, bool) or smooth < 1:
        raise ValueError(f"smooth must be a positive integer; got {smooth!r}.")
    return int(smooth)


class _PlaceStream:
    """classify_places over consecutive batches: the trailing window of ``smooth``
    scans' probabilities is carried from one batch to the next."""

    def __init__(self, model, min_returns, smooth):
        self.model = model
        self.min_returns = _check_min_returns(min_returns)
        self.smooth = _check_smooth(smooth)
        self.max_range = float(_place_features(model).max_range)
        self.classes = getattr(model, "classes_", None)
        self.proba = hasattr(model, "predict_proba") and self.classes is not None
        if self.smooth > 1 and not self.proba:
            raise ValueError("smooth > 1 averages predict_proba: the model has none.")
        # the last smooth - 1 known scans' probabilities and sequence ids
        self._tail = np.empty((0, len(self.classes) if self.proba else 0))
        self._tail_seq = np.empty(0, dtype=np.int64)

    def _smoothed(self, P, seq):
        """Mean of every row and the rows of up to smooth - 1 known scans before it
        (carried ones included), within its sequence."""
        rows = np.vstack([self._tail, P])
        sq = np.concatenate([self._tail_seq, seq])
        total, count = rows.copy(), np.ones(len(rows))
        for j in range(1, self.smooth):
            # sequences are contiguous runs of ids, so equal ids j rows apart mean
            # that every row between is of the same sequence too
            same = np.flatnonzero(sq[j:] == sq[:-j]) + j
            total[same] += rows[same - j]
            count[same] += 1
        start = max(len(rows) - (self.smooth - 1), 0)
        self._tail, self._tail_seq = rows[start:], sq[start:]
        return (total / count[:, None])[len(rows) - len(P):]

    def classify(self, scans, first_scan):
        model, classes, proba = self.model, self.classes, self.proba
        frame = pd.DataFrame({"scan": np.arange(first_scan, first_scan + len(scans),
                                                dtype=np.int64),
                              "time": np.asarray(scans.timestamps, dtype=np.float64)})
        if len(scans):
            resampled = _model_scans(scans, model)
            # a return beyond the model's range reads as none to its features
            with np.errstate(invalid="ignore"):
                usable = resampled.valid_mask() & (resampled.ranges <= self.max_range)
            returns = usable.mean(axis=1)
            known = returns >= self.min_returns
        else:
            returns = np.empty(0)
            known = np.zeros(0, bool)
        labels = np.full(len(scans), "unknown", dtype=object)
        p = np.full((len(scans), len(classes) if proba else 0), np.nan)
        if known.any():
            part = resampled[np.flatnonzero(known)]
            if proba:
                p[known] = model.predict_proba(part)
                if self.smooth > 1:
                    seq = (np.zeros(len(scans), np.int64) if scans.sequence is None
                           else scans.sequence)
                    p[known] = self._smoothed(p[known], seq[known])
                labels[known] = np.asarray(classes, dtype=object)[
                    p[known].argmax(axis=1)]
            else:
                labels[known] = np.asarray(model.predict(part), dtype=object)
        frame["label"] = labels.astype(str) if len(labels) else np.empty(0, dtype=object)
        frame["returns"] = returns
        for j, c in enumerate(classes if proba else ()):
            frame[f"proba_{c}"] = p[:, j]
        if scans.poses is not None:
            frame[["x", "y", "theta"]] = np.asarray(scans.poses, dtype=np.float64)
        return frame


def iter_classify_places(
    scan_batches: Iterable[LaserScans],
    model: BaseEstimator | str | None = None,
    *,
    min_returns: float = 0.1,
    smooth: int = 1,
) -> Iterator[pd.DataFrame]:
    """:func:`classify_places` over a stream of scan batches.

    The model is resolved on the first batch (``None``: by its field of view) and
    kept; the ``scan`` column counts on across the batches, and ``smooth`` reaches
    back into the batches before, so that the stream gives the table of one call
    over all its scans.

    Parameters
    ----------
    scan_batches : iterable of LaserScans
        E.g. :func:`~skboostrange.scans.iter_rosbag` or
        :func:`~skboostrange.scans.iter_carmen_log`.
    model : estimator, str or path-like, default=None
        As in :func:`classify_places`.
    min_returns : float in [0, 1], default=0.1
        As in :func:`classify_places`.
    smooth : int, default=1
        As in :func:`classify_places`.

    Yields
    ------
    places : DataFrame
        The table of :func:`classify_places` of each batch.
    """
    _check_min_returns(min_returns)
    _check_smooth(smooth)
    n = 0
    stream = None
    for batch in scan_batches:
        if stream is None:
            stream = _PlaceStream(_resolve_place_model(model, batch), min_returns, smooth)
        frame = stream.classify(batch, n)
        n += len(batch)
        yield frame
