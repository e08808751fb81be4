"""Label every free cell of an occupancy grid with a place classifier."""

from __future__ import annotations

import logging
import numbers
from collections.abc import Mapping

import numpy as np
import pandas as pd
from joblib import cpu_count
from scipy import ndimage as ndi
from sklearn.base import BaseEstimator

from skboostrange._stumps._search import _run_blocks
from skboostrange.maps import LabelledMap

__all__ = ["IPA_LABEL_VALUES", "label_map"]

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
    model : estimator, default=None
        A fitted classifier taking ``(n, n_beams)`` scans, e.g. a pipeline of
        :class:`~skboostrange.features.PlaceScanFeatures` and a boosted classifier;
        ``None`` loads ``load_pretrained("places")``.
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
    if model is None:
        from skboostrange.pretrained import load_pretrained

        model = load_pretrained("places")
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
