"""Detect people in 2D laser scans with a trained segment classifier."""

from __future__ import annotations

import numbers
from collections.abc import Iterable, Iterator
from os import PathLike

import numpy as np
import pandas as pd
from sklearn.base import BaseEstimator

from skboostrange.scans._scan import LaserScans
from skboostrange.scans._segments import _centroids_of, segment_scans

__all__ = ["detect_people", "iter_detect_people", "PeopleDetector", "beam_step_for",
           "thin_beams"]

COLUMNS = ["scan", "time", "x", "y", "score", "segment"]
_DTYPES = {"scan": np.int64, "time": np.float64, "x": np.float64, "y": np.float64,
           "score": np.float64, "segment": np.int64}

#: The shipped people models a ``model`` string may name (when no such file exists).
PEOPLE_MODELS = ("people", "people_fast")

#: The finest beam spacing of the shipped models' simulated training sensors (0.25
#: degrees). Scans of finer lidars score lower (a 0.1-degree scan: average precision
#: 0.82 against 0.88 with every third beam, on simulated scans; see the model card),
#: so by default the detector takes every k-th beam, the smallest k that brings the
#: spacing to at least this.
MIN_BEAM_SPACING = float(np.radians(0.25))


def beam_step_for(angle_increment: float) -> int:
    """The ``beam_step="auto"`` of scans with this beam spacing (radians).

    The smallest ``k`` with ``k * |angle_increment| >= MIN_BEAM_SPACING`` (0.25
    degrees): 1 for a spacing of 0.25 degrees or more, 2 for 0.125-0.25, 3 for
    0.1 and so on.

    >>> import numpy as np
    >>> [beam_step_for(np.radians(d)) for d in (0.5, 0.25, 0.17, 0.125, 0.1)]
    [1, 1, 2, 2, 3]
    """
    inc = abs(float(angle_increment))
    if not np.isfinite(inc) or inc <= 0:
        raise ValueError(f"angle_increment must be a finite non-zero number; got "
                         f"{angle_increment!r}.")
    # the tolerance keeps a spacing of 0.25 degrees given to rounding at one step
    return max(int(np.ceil(MIN_BEAM_SPACING / inc - 1e-6)), 1)


def _check_beam_step(beam_step):
    if isinstance(beam_step, str) and beam_step == "auto":
        return beam_step
    if (isinstance(beam_step, numbers.Integral) and not isinstance(beam_step, bool)
            and beam_step >= 1):
        return int(beam_step)
    raise ValueError(f"beam_step must be 'auto' or a positive integer; got "
                     f"{beam_step!r}.")


def thin_beams(scans: LaserScans, step: int) -> LaserScans:
    """Every ``step``-th beam of ``scans``, from beam 0 (the scans themselves for 1).

    A partial scan keeps beams ``0, step, 2 step, ...`` (its last beam when
    ``n_beams - 1`` is a multiple of ``step``). A full circle stays a full circle:
    ``round(n_beams / step)`` beams spread evenly over the same span, each the
    nearest old beam (beams ``0, step, ...`` exactly when ``step`` divides
    ``n_beams``). Times, poses, sequence ids, annotations and beam labels are kept
    (see :meth:`~skboostrange.LaserScans.resample`).
    """
    if step == 1 or scans.n_beams <= 1:
        return scans
    n, inc = scans.n_beams, scans.angle_increment
    if scans.is_full_circle:
        n_new = max(int(round(n / step)), 1)
        new_inc = inc * step if n % step == 0 else inc * n / n_new
    else:
        n_new, new_inc = -(-n // step), inc * step
    return scans.resample(n_new, angle_min=scans.angle_min, angle_increment=new_inc)


def _thin_for_model(scans, beam_step):
    """``scans`` thinned as ``beam_step`` (checked: "auto" or an int) asks, and the
    step used. The detector and ``skboostrange train-people`` share it, so a model
    trained on a lidar's own bags sees that lidar's scans thinned the same way when
    it detects."""
    step = beam_step_for(scans.angle_increment) if beam_step == "auto" else beam_step
    return thin_beams(scans, step), step


def _resolve_model(model):
    """The estimator: a shipped model (None: "people"; loaded once per process), a
    shipped model's name, a model file, or an estimator."""
    from skboostrange.pretrained._load import check_task, resolve_model

    model = resolve_model(model, PEOPLE_MODELS, "people", default="people",
                          methods=("predict_proba", "decision_function"))
    return check_task(model, "people", "detecting people")


def _scores(model, segments):
    if hasattr(model, "predict_proba"):
        return model.predict_proba(segments)[:, 1]
    return model.decision_function(segments)


def _scans_back(model):
    """How many earlier scans the model's temporal context reads (0: none)."""
    est = model.steps[-1][1] if hasattr(model, "steps") else model
    back = getattr(est, "n_scans_back_", None)
    if back is not None:
        return int(back)
    lags = getattr(est, "temporal_lags", None)
    return max(lags) if lags is not None and len(lags) else 0


def _empty():
    return pd.DataFrame({c: np.empty(0, dtype=t) for c, t in _DTYPES.items()})


class PeopleDetector:
    """Detect people (leg segments) in a stream of scan batches.

    Each batch is segmented with :func:`~skboostrange.scans.segment_scans` (default
    parameters), the last scan of the previous batch serving as the predecessor of
    the first one for the motion feature, and every segment is scored by the model;
    segments scoring at least ``threshold`` are detections. A model that reads
    earlier scans (an :class:`~skboostrange.AutoContextClassifier` with
    ``temporal_lags``, such as the shipped ``"people"``) is given the last
    ``max(temporal_lags)`` scans of the stream in front of each batch, so that a
    stream cut into batches of any size gets the scores of one batch. The history is
    dropped when the beam geometry or range limits change (another sensor).

    Scans of a lidar finer than the shipped models' training sensors (beams less
    than 0.25 degrees apart) are thinned to every k-th beam first (``beam_step``):
    on simulated 0.1-0.17 degree lidars that raises the average precision of
    ``people`` by 0.02-0.09 and of ``people_fast`` by 0.04-0.12 (see the model card).

    Parameters
    ----------
    model : estimator, str or path-like, default=None
        A fitted classifier taking ``Segments`` (``predict_proba`` or, failing that,
        ``decision_function``), or a skops model file (see
        :func:`~skboostrange.pretrained.load_model`), or the name of a shipped people
        model (``"people"``, ``"people_fast"``: the single-stage model, faster; see
        the model card); None: the shipped ``load_pretrained("people")``. A shipped
        model is loaded once per process and shared by every detector and call.
    threshold : float, default=None
        Smallest score of a detection; None: the model's ``detection_threshold_``
        when it has one (the shipped model carries the threshold chosen by its
        leave-one-domain-out validation, see the model card), else 0.5 for
        ``predict_proba`` scores (the model's ``predict``) and 0 for
        ``decision_function`` scores. With ``predict_proba`` scores it must lie in
        [0, 1].
    beam_step : "auto" or int, default="auto"
        Take every ``beam_step``-th beam of each batch (from beam 0) before
        segmenting it; ``"auto"``: :func:`~skboostrange.beam_step_for` of the
        batch's spacing (1, every beam, for spacings of 0.25 degrees and more); 1:
        every beam. The detections' ``x``, ``y`` and ``segment`` are those of the
        thinned scans.

    Attributes
    ----------
    model_ : estimator
        The model used.
    threshold_ : float
        The threshold used.
    n_scans_seen_ : int
        Scans processed so far (the ``scan`` numbers continue across batches).
    beam_step_ : int
        The beam step of the last batch (1 before the first).

    See Also
    --------
    detect_people : One batch.
    iter_detect_people : A generator over batches.

    Examples
    --------
    >>> from skboostrange import PeopleDetector
    >>> from skboostrange.datasets import make_people_scans
    >>> scans = make_people_scans(n_scans=20, n_sequences=1, random_state=0)
    >>> det = PeopleDetector()
    >>> first = det.update(scans[:10])
    >>> second = det.update(scans[10:])
    >>> list(second.columns)
    ['scan', 'time', 'x', 'y', 'score', 'segment']
    >>> bool(second["scan"].min() >= 10) if len(second) else True
    True
    """

    def __init__(self, model: BaseEstimator | str | PathLike[str] | None = None,
                 threshold: float | None = None, *,
                 beam_step: str | int = "auto") -> None:
        self.beam_step = _check_beam_step(beam_step)
        self.model_ = _resolve_model(model)
        use_proba = hasattr(self.model_, "predict_proba")
        if threshold is None:
            threshold = getattr(self.model_, "detection_threshold_", None)
            if threshold is None:
                threshold = 0.5 if use_proba else 0.0
        if not isinstance(threshold, numbers.Real) or np.isnan(threshold):
            raise ValueError(f"threshold must be a real number; got {threshold!r}.")
        if use_proba and not 0 <= threshold <= 1:
            # a threshold on another scale (say the boosted decision_function's)
            # would detect nothing or everything without a word
            raise ValueError(f"threshold must be in [0, 1]: the model's scores are "
                             f"predict_proba probabilities; got {threshold!r}.")
        self.threshold_ = float(threshold)
        self.n_scans_seen_ = 0
        self.beam_step_ = 1
        # the last scans of the stream: the earlier scans the model looks back to
        # (n_back of them, see _scans_back), then the predecessor of the first of
        # those for the motion feature
        self._n_back = _scans_back(self.model_)
        self._history = None

    def reset(self):
        """Forget the earlier scans and restart the scan count."""
        self.n_scans_seen_ = 0
        self._history = None
        return self

    def _thin(self, scans):
        """The scans as the model sees them (every ``beam_step``-th beam)."""
        scans, self.beam_step_ = _thin_for_model(scans, self.beam_step)
        return scans

    def _remember(self, hist, scans):
        # hist: the usable history the batch ``scans`` was scored with (or None)
        keep = self._n_back + 1
        joined = scans if hist is None else LaserScans.concatenate([hist, scans])
        self._history = joined[max(joined.n_scans - keep, 0):]

    def _usable_history(self, scans):
        hist = self._history
        if hist is None or hist.n_scans == 0:
            return None
        if (hist.n_beams != scans.n_beams or hist.angle_min != scans.angle_min
                or hist.angle_increment != scans.angle_increment
                or hist.range_min != scans.range_min or hist.range_max != scans.range_max):
            return None  # another sensor: no earlier scans
        return hist

    def update(self, scans: LaserScans) -> pd.DataFrame:
        """Detect people in the next batch of scans.

        Parameters
        ----------
        scans : LaserScans
            The batch (possibly empty).

        Returns
        -------
        detections : DataFrame
            One row per detected segment: ``scan`` (number since the start of the
            stream), ``time`` (the scan's timestamp), ``x``, ``y`` (the segment's
            centroid in the sensor frame, metres), ``score`` and ``segment`` (the
            segment's index in ``segment_scans(scans)``, of the thinned scans when
            ``beam_step_ > 1``). Empty (with these columns) when nothing is detected.
        """
        if not isinstance(scans, LaserScans):
            raise TypeError(f"scans must be a LaserScans; got {type(scans).__name__}.")
        start = self.n_scans_seen_
        if scans.n_scans == 0:
            return _empty()
        scans = self._thin(scans)
        hist = self._usable_history(scans)
        prev, batch, n_pre = None, scans, 0
        if hist is not None:
            # the scans the model looks back to go in front of the batch, so that
            # their segments are scored as they were in their own batch (with their
            # own predecessor, the scan before them); their rows are dropped below
            # (a history shorter than n_back + 1 scans is the whole stream so far)
            n_pre = min(self._n_back, hist.n_scans)
            if hist.n_scans > n_pre:
                prev = hist[hist.n_scans - n_pre - 1:hist.n_scans - n_pre]
            if n_pre:
                batch = LaserScans.concatenate([hist[hist.n_scans - n_pre:], scans])
        segs = segment_scans(batch, previous=prev)
        self._remember(hist, scans)
        self.n_scans_seen_ += scans.n_scans
        if len(segs) == 0:
            return _empty()
        score = np.asarray(_scores(self.model_, segs), dtype=np.float64)
        first = int(np.searchsorted(segs.scan_index, n_pre)) if n_pre else 0
        hit = first + np.flatnonzero(score[first:] >= self.threshold_)
        if len(hit) == 0:
            return _empty()
        c = _centroids_of(segs, hit)
        si = segs.scan_index[hit] - n_pre
        return pd.DataFrame({
            "scan": (si + start).astype(np.int64),
            "time": scans.timestamps[si],
            "x": c[:, 0], "y": c[:, 1],
            "score": score[hit],
            "segment": (hit - first).astype(np.int64),
        })


def detect_people(scans: LaserScans,
                  model: BaseEstimator | str | PathLike[str] | None = None,
                  threshold: float | None = None, *,
                  previous: LaserScans | None = None,
                  beam_step: str | int = "auto") -> pd.DataFrame:
    """Detect people in a batch of 2D laser scans.

    The scans are split into segments by :func:`~skboostrange.scans.segment_scans`
    with its default parameters and each segment is scored by the model; every
    segment scoring at least ``threshold`` is a detection (a leg, or a person's two
    legs seen as one segment). By default the shipped model
    (``load_pretrained("people")``, see its model card) is used; it works with any 2D
    lidar (field of view, resolution, ``range_max``).

    Parameters
    ----------
    scans : LaserScans
        The scans (one sequence or several; see ``LaserScans.sequence``).
    model : estimator, str or path-like, default=None
        A fitted classifier taking ``Segments``, a skops model file, a shipped people
        model's name (``"people_fast"``, loaded once per process), or None for the
        shipped ``"people"``. A file that cannot be loaded raises a ``ValueError``
        naming it.
    threshold : float, default=None
        Smallest score of a detection; None: the model's ``detection_threshold_``
        (the shipped model's validated threshold), else 0.5 on ``predict_proba``
        (the model's ``predict``), or 0 on ``decision_function`` for models without
        probabilities.
    previous : LaserScans, default=None
        The batch just before ``scans`` in the same stream: its last scan is the
        predecessor of ``scans[0]`` for the motion feature, and the model's
        temporal context (the shipped ``"people"``: 1 and 3 scans back) reads its
        last scans. For a stream, prefer :func:`iter_detect_people` or
        :class:`PeopleDetector`, which carry them.
    beam_step : "auto" or int, default="auto"
        Every ``beam_step``-th beam only; ``"auto"`` thins the scans of lidars finer
        than 0.25 degrees (see :class:`PeopleDetector`), 1 keeps every beam.

    Returns
    -------
    detections : DataFrame
        Columns ``scan`` (index in ``scans``), ``time``, ``x``, ``y`` (segment
        centroid in the sensor frame), ``score``, ``segment`` (index in
        ``segment_scans(scans)``, of the thinned scans when the beams were thinned);
        one row per detection, empty for an empty batch.

    See Also
    --------
    PeopleDetector, iter_detect_people

    Examples
    --------
    >>> from skboostrange import detect_people
    >>> from skboostrange.datasets import make_people_scans
    >>> scans = make_people_scans(n_scans=5, n_sequences=1, random_state=0)
    >>> det = detect_people(scans)
    >>> list(det.columns)
    ['scan', 'time', 'x', 'y', 'score', 'segment']
    >>> len(detect_people(scans[:0]))
    0
    """
    det = PeopleDetector(model, threshold, beam_step=beam_step)
    if previous is not None:
        if not isinstance(previous, LaserScans):
            raise TypeError(
                f"previous must be a LaserScans; got {type(previous).__name__}.")
        if previous.n_scans:
            previous = previous[max(previous.n_scans - det._n_back - 1, 0):]
            det._history = det._thin(previous)
    return det.update(scans)


def iter_detect_people(scan_batches: Iterable[LaserScans],
                       model: BaseEstimator | str | PathLike[str] | None = None,
                       threshold: float | None = None, *,
                       beam_step: str | int = "auto") -> Iterator[pd.DataFrame]:
    """Detect people in a stream of scan batches, one DataFrame per batch.

    Parameters
    ----------
    scan_batches : iterable of LaserScans
        Consecutive batches of one stream (e.g. from a reader in chunks).
    model, threshold, beam_step
        As for :func:`detect_people`.

    Yields
    ------
    detections : DataFrame
        The detections of each batch, as :meth:`PeopleDetector.update` gives them
        (``scan`` numbers continue across batches).

    Examples
    --------
    >>> from skboostrange import iter_detect_people
    >>> from skboostrange.datasets import make_people_scans
    >>> scans = make_people_scans(n_scans=9, n_sequences=1, random_state=0)
    >>> frames = list(iter_detect_people([scans[:3], scans[3:6], scans[6:]]))
    >>> len(frames)
    3
    """
    det = PeopleDetector(model, threshold, beam_step=beam_step)
    for batch in scan_batches:
        yield det.update(batch)
