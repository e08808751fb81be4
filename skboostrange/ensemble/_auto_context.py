"""Auto-context for segments: a second classifier that sees the first one's scores."""

from __future__ import annotations

from collections.abc import Sequence
from numbers import Integral, Real

import numpy as np
from numpy.typing import ArrayLike
from sklearn.base import (BaseEstimator, ClassifierMixin, TransformerMixin,
                          _fit_context, clone)
from sklearn.model_selection import GroupKFold
from sklearn.utils._param_validation import HasMethods, Interval
from sklearn.utils.validation import _check_sample_weight, check_is_fitted

from skboostrange._doc_link import DocLinkMixin
from skboostrange.ensemble._base import check_binary_target, check_two_classes
from skboostrange.ensemble._gentle_trees import GentleTreeBoost
from skboostrange.features._segment import SegmentFeatures, _scan_order
from skboostrange.features._segment_kernels import (score_context_kernel,
                                                    temporal_score_kernel)
from skboostrange.scans._segments import Segments

__all__ = ["AutoContextClassifier", "SCORE_CONTEXT_NAMES", "score_context", "scan_blocks",
           "temporal_score_context", "temporal_context_names"]

#: The columns each stage after the first adds to its input, in this order.
SCORE_CONTEXT_NAMES = ("score", "max_score_near", "max_score_neighbour",
                       "min_score_neighbour")

#: The neighbour score of a segment at the end of a partial scan: below every score.
NO_NEIGHBOUR = -1.0


def score_context(segments: Segments, scores: ArrayLike, radius: float = 0.6) -> np.ndarray:
    """The score context of every segment, from the scores of its scan's segments.

    Parameters
    ----------
    segments : Segments
        The segments (all segments of each scan).
    scores : array-like of shape (n_segments,)
        A score per segment in [0, 1] (a first classifier's ``predict_proba``).
    radius : float, default=0.6
        Centroid distance within which another segment counts as near, metres.

    Returns
    -------
    context : ndarray of shape (n_segments, 4)
        Columns ``SCORE_CONTEXT_NAMES``: the segment's own score; the largest score
        of another segment of its scan whose centroid lies within ``radius`` (0
        without one); the larger and the smaller score of the two segments adjacent
        in beam order (-1 for a missing one, at the ends of a partial scan; on a
        full circle, ``Segments.full_circle``, the first and last are adjacent).
    """
    if not isinstance(segments, Segments):
        raise TypeError(f"score_context takes a Segments (see segment_scans); got "
                        f"{type(segments).__name__}.")
    scores = np.ascontiguousarray(scores, dtype=np.float64)
    n = len(segments)
    if scores.shape != (n,):
        raise ValueError(f"scores must have shape ({n},), one per segment; got "
                         f"{scores.shape}.")
    out = np.empty((n, len(SCORE_CONTEXT_NAMES)))
    if n == 0:
        return out
    out[:, 0] = scores
    order, starts, wrap = _scan_order(segments)
    c = segments.centroids
    score_context_kernel(np.ascontiguousarray(c[:, 0]), np.ascontiguousarray(c[:, 1]),
                         order, starts, wrap, scores, float(radius), NO_NEIGHBOUR,
                         out[:, 1:])
    return out


def temporal_context_names(lags: Sequence[int]) -> list[str]:
    """The names of the columns of :func:`temporal_score_context` for ``lags``."""
    return [f"max_score_{int(lag)}_back" for lag in lags]


def _check_lags(lags, name="lags"):
    """``lags`` as a tuple of increasing ints >= 1 (a ValueError naming ``name``)."""
    try:
        out = tuple(lags)
    except TypeError:
        raise ValueError(f"{name} must be a sequence of ints >= 1; got {lags!r}.") from None
    if not out or not all(isinstance(v, Integral) and not isinstance(v, bool) and v >= 1
                          for v in out) or any(b <= a for a, b in zip(out, out[1:])):
        raise ValueError(f"{name} must be a non-empty sequence of increasing ints >= 1; "
                         f"got {lags!r}.")
    return tuple(int(v) for v in out)


def _earlier_scans(segments, order, starts, lags):
    """Per lag, the scan (index into ``starts``) ``lag`` scans before each scan, or -1.

    Scan ``g`` follows scan ``g - 1`` when their ``scan_index`` values are
    consecutive, the segments of ``g`` have a finite ``dt`` (``segment_scans`` found
    a predecessor) and, when ``segments.scans`` has sequence ids, both scans are of
    one sequence. ``lag`` scans back is that step taken ``lag`` times, so a scan
    without segments breaks the chain.
    """
    first = order[starts[:-1]]
    scan = np.asarray(segments.scan_index, dtype=np.int64)[first]
    follows = np.isfinite(np.asarray(segments.dt, dtype=np.float64)[first])
    follows[0] = False
    follows[1:] &= scan[1:] == scan[:-1] + 1
    scans = segments.scans
    if scans is not None and scans.sequence is not None and len(scan):
        seq = np.asarray(scans.sequence)
        if scan.max() < len(seq):
            follows[1:] &= seq[scan[1:]] == seq[scan[:-1]]
    link = np.where(follows, np.arange(len(scan)) - 1, -1)
    out, back, done = [], np.arange(len(scan)), 0
    for lag in lags:
        for _ in range(lag - done):
            back = np.where(back >= 0, link[np.maximum(back, 0)], -1)
        done = lag
        out.append(back.astype(np.int64))
    return out


def temporal_score_context(segments: Segments, scores: ArrayLike,
                           lags: Sequence[int] = (1,), radius: float = 0.5) -> np.ndarray:
    """The scores of the earlier scans near every segment.

    A leg is a leg in the scans before too: where the two legs of a walking person
    merge into one wide segment for a moment, or a leg is half hidden, the scans a
    fraction of a second earlier saw it plainly. For each lag, the column holds the
    largest score of a segment of the scan ``lag`` scans earlier whose centroid lies
    within ``radius`` of the segment's (in the sensor frame: the radius allows for
    the person's and the robot's motion in between), 0 without one, and -1 when the
    batch does not hold that earlier scan (the start of a recording or of a batch,
    a break in the sequence).

    Parameters
    ----------
    segments : Segments
        The segments of consecutive scans (``segment_scans`` of a batch; scan ``s``
        follows scan ``s - 1`` when its segments have a finite ``dt`` and, when
        known, both scans are of one sequence).
    scores : array-like of shape (n_segments,)
        A score per segment in [0, 1].
    lags : sequence of int, default=(1,)
        How many scans back each column looks (increasing, >= 1).
    radius : float, default=0.5
        Centroid distance in metres within which an earlier segment counts.

    Returns
    -------
    context : ndarray of shape (n_segments, len(lags))
        Columns :func:`temporal_context_names` of ``lags``.
    """
    if not isinstance(segments, Segments):
        raise TypeError(f"temporal_score_context takes a Segments (see segment_scans); "
                        f"got {type(segments).__name__}.")
    lags = _check_lags(lags)
    if not isinstance(radius, Real) or not radius > 0:
        raise ValueError(f"radius must be a positive number; got {radius!r}.")
    scores = np.ascontiguousarray(scores, dtype=np.float64)
    n = len(segments)
    if scores.shape != (n,):
        raise ValueError(f"scores must have shape ({n},), one per segment; got "
                         f"{scores.shape}.")
    out = np.empty((len(lags), n))
    if n == 0:
        return out.T.copy()
    order, starts, _ = _scan_order(segments)
    c = segments.centroids
    cx, cy = np.ascontiguousarray(c[:, 0]), np.ascontiguousarray(c[:, 1])
    for k, earlier in enumerate(_earlier_scans(segments, order, starts, lags)):
        temporal_score_kernel(cx, cy, order, starts, earlier, scores, float(radius),
                              NO_NEIGHBOUR, out[k])
    return out.T.copy()


def _positive_proba(estimator, X, positive):
    """``estimator``'s probability of the class ``positive`` for the rows of ``X``."""
    return estimator.predict_proba(X)[:, list(estimator.classes_).index(positive)]


#: Blocks per fold of scan_blocks.
BLOCKS_PER_FOLD = 5


def scan_blocks(scan_index: ArrayLike, n_folds: int) -> np.ndarray:
    """Fold labels for blocks of consecutive scans, dealt to the folds in turn.

    The scans (distinct values of ``scan_index``, in increasing order) are cut into
    ``BLOCKS_PER_FOLD * n_folds`` blocks of consecutive scans (as equal as possible),
    and block ``b`` goes to fold ``b % n_folds``: every fold holds parts of the whole
    recording, and consecutive scans, which look almost the same, share a fold
    except at the block ends.

    Parameters
    ----------
    scan_index : array-like of int of shape (n_segments,)
        The scan of every segment.
    n_folds : int
        Number of folds.

    Returns
    -------
    folds : ndarray of int of shape (n_segments,)
        A fold in ``0 .. n_folds - 1`` per segment (fewer folds with fewer scans).
    """
    uniq, inv = np.unique(np.asarray(scan_index), return_inverse=True)
    n_blocks = BLOCKS_PER_FOLD * n_folds
    block = np.arange(len(uniq)) * n_blocks // max(len(uniq), 1)
    return (block % n_folds)[inv]


class AutoContextClassifier(DocLinkMixin, ClassifierMixin, BaseEstimator):
    """Segment classifier in stages: each stage sees the scores of the one before.

    A single segment of a few points often looks like a leg and like a short wall
    piece or a pole alike; whether the segments around it look like legs tells
    them apart (a leg has the other leg near it, a wall piece has more wall beside
    it). Auto-context (Tu & Bai 2010) learns that from the data: a first classifier
    scores every segment from its features, and a second one is trained on the
    features together with :func:`score_context` of those scores (the segment's own
    score, the best score of a segment within ``radius``, and the scores of its two
    neighbours in beam order).

    The second stage must be trained on scores like those it will see at
    prediction, not on the first stage's over-confident scores of its own training
    segments: the training scores are cross-fitted, each fold of ``groups`` scored
    by a first-stage model trained on the other folds. The first stage used at
    prediction is then fitted on everything.

    With ``n_stages > 2`` the iteration goes on, as in Tu & Bai's auto-context: stage
    ``k`` is trained on the features and the score context of every stage before it,
    the scores of stage ``k - 1`` cross-fitted on the same folds (from the
    cross-fitted scores of the stages before it). A stage's context of a segment
    then carries what the stage before found around the segments around it.

    Parameters
    ----------
    features : transformer, default=None
        Turns ``Segments`` into a feature array (fitted on the training segments);
        None: ``SegmentFeatures(context=True)``.
    estimator : classifier, default=None
        Binary classifier with ``predict_proba``, cloned for every stage and the
        cross-fitted folds; None: ``GentleTreeBoost()``.
    cv : int, default=4
        Folds of the cross-fitted scores of every stage but the last (at most the
        number of groups).
    radius : float, default=0.6
        Centroid distance within which a segment's neighbours count as near, metres.
    temporal_lags : sequence of int, default=None
        Also give every stage after the first :func:`temporal_score_context` of the
        scores of the stages before it: for each lag, the best score near the
        segment ``lag`` scans earlier. None: the scan alone. The earlier scans must
        be in the batch passed (:class:`~skboostrange.PeopleDetector` carries them
        across batches).
    temporal_radius : float, default=0.5
        The ``radius`` of :func:`temporal_score_context`, metres.
    n_stages : int, default=2
        Number of stages (at least 2). With ``temporal_lags``, every stage after the
        first reads the scores of the stage before in the earlier scans, so a
        segment's score depends on the ``(n_stages - 1) * max(temporal_lags)``
        scans before it (``n_scans_back_``).

    Attributes
    ----------
    features_ : transformer
        The fitted ``features``.
    estimators_ : list of classifier
        The stages in order, each fitted on all training segments: the first on the
        features, each later one on the features and the score context of the
        stages before it.
    first_estimator_ : classifier
        The first stage (``estimators_[0]``).
    estimator_ : classifier
        The last stage (``estimators_[-1]``), whose scores the model returns.
    n_scans_back_ : int
        How many scans before its own a segment's score reads, which a stream must
        carry from batch to batch (0 without ``temporal_lags``).
    classes_ : ndarray of shape (2,)
        The class labels; ``predict_proba[:, 1]`` is the score of ``classes_[1]``.
    feature_names_ : list of str
        The last stage's columns: the feature names (when ``features`` has
        ``get_feature_names_out``), then ``SCORE_CONTEXT_NAMES`` and
        :func:`temporal_context_names` of ``temporal_lags`` of the first stage's
        scores, then the same of each later stage's but the last, suffixed
        ``_stage2``, ``_stage3``, ...

    See Also
    --------
    score_context : The columns each later stage adds.
    scan_blocks : The default groups of the cross-fitted first stage.
    skboostrange.features.SegmentFeatures : The default features.

    Notes
    -----
    A scan's segments must be passed together, in fitting and in prediction, since
    the score context of a segment comes from the other segments of its scan (and,
    with ``temporal_lags``, from the scans before it).
    Segments of zero ``sample_weight`` are not fitted on, but they do take part in
    the context of their scans: that is how whole scans are passed when only some of
    their segments are labelled. The input is not a 2-D array, so sklearn's generic
    estimator checks are skipped (``input_tags.two_d_array = False``).

    References
    ----------
    .. [1] Z. Tu and X. Bai, "Auto-context and its application to high-level vision
       tasks and 3D brain image segmentation", IEEE TPAMI 32(10), 2010.

    Examples
    --------
    >>> from skboostrange.datasets import make_people_scans
    >>> from skboostrange.ensemble import AutoContextClassifier, GentleTreeBoost
    >>> from skboostrange.scans import label_segments, segment_scans
    >>> scans = make_people_scans(n_scans=40, random_state=0)
    >>> segs = segment_scans(scans)
    >>> model = AutoContextClassifier(estimator=GentleTreeBoost(n_estimators=20))
    >>> model.fit(segs, label_segments(segs, beam_labels=scans.beam_labels)).feature_names_[-4:]
    ['score', 'max_score_near', 'max_score_neighbour', 'min_score_neighbour']
    >>> model.predict_proba(segs).shape == (len(segs), 2)
    True
    """

    _parameter_constraints = {
        "features": [HasMethods(["fit", "transform"]), None],
        "estimator": [HasMethods(["fit", "predict_proba"]), None],
        "cv": [Interval(Integral, 2, None, closed="left")],
        "radius": [Interval(Real, 0, None, closed="neither")],
        "temporal_lags": ["array-like", None],
        "temporal_radius": [Interval(Real, 0, None, closed="neither")],
        "n_stages": [Interval(Integral, 2, None, closed="left")],
    }

    def __init__(self, features: TransformerMixin | None = None,
                 estimator: ClassifierMixin | None = None, cv: int = 4,
                 radius: float = 0.6, temporal_lags: Sequence[int] | None = None,
                 temporal_radius: float = 0.5, n_stages: int = 2) -> None:
        self.features = features
        self.estimator = estimator
        self.cv = cv
        self.radius = radius
        self.temporal_lags = temporal_lags
        self.temporal_radius = temporal_radius
        self.n_stages = n_stages

    def __setstate__(self, state):
        # models saved before the temporal context have neither parameter, and
        # those saved before n_stages two stages
        state = dict(state)
        state.setdefault("temporal_lags", None)
        state.setdefault("temporal_radius", 0.5)
        state.setdefault("n_stages", 2)
        old_layout = "estimator_" in state  # the two stages were attributes of their own
        if old_layout:
            state["estimators_"] = [state.pop("first_estimator_"), state.pop("estimator_")]
        super().__setstate__(state)
        if old_layout:
            self.n_scans_back_ = self._scans_back()

    def _scans_back(self):
        # each stage after the first reads the scores of the stage before, max(lags)
        # scans back
        return (self.n_stages - 1) * max(self._lags(), default=0)

    # the first and the last stage are views of estimators_, so that a saved model
    # holds every stage once
    @property
    def first_estimator_(self):
        return self.estimators_[0]

    @property
    def estimator_(self):
        return self.estimators_[-1]

    def _lags(self):
        # (models saved before the temporal context get None from __setstate__)
        lags = self.temporal_lags
        return () if lags is None else _check_lags(lags, "temporal_lags")

    def _context(self, X, scores):
        # the score context, then the temporal one, of the first-stage scores
        parts = [score_context(X, scores, self.radius)]
        lags = self._lags()
        if lags:
            parts.append(temporal_score_context(X, scores, lags, self.temporal_radius))
        return np.hstack(parts)

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.input_tags.two_d_array = False
        tags.classifier_tags.multi_class = False
        return tags

    def _check_segments(self, X):
        if not isinstance(X, Segments):
            raise TypeError(f"{type(self).__name__} takes a Segments (see segment_scans); "
                            f"got {type(X).__name__}.")

    @_fit_context(prefer_skip_nested_validation=False)
    def fit(self, X: Segments, y: ArrayLike, sample_weight: ArrayLike | None = None,
            groups: ArrayLike | None = None) -> AutoContextClassifier:
        """Fit the features, the cross-fitted stages and the last stage.

        Parameters
        ----------
        X : Segments
            The training segments, whole scans.
        y : array-like of shape (n_segments,)
            Two classes.
        sample_weight : array-like of shape (n_segments,), default=None
            Weights of the segments; a zero weight keeps a segment out of the fits
            but in its scan's context.
        groups : array-like of shape (n_segments,), default=None
            Group of every segment for the cross-fitted folds (``GroupKFold``): the
            first-stage scores of a group come from a model trained without it. Give
            recordings or scenes, so that the scores are those of data the model has
            not seen. None: :func:`scan_blocks` of ``scan_index`` (every fold holds
            blocks of consecutive scans from all over the data, so that the nearly
            identical consecutive scans of a recording seldom sit on both sides and
            every fold sees both classes).

        Returns
        -------
        self : AutoContextClassifier
        """
        self._check_segments(X)
        n = len(X)
        y = np.asarray(y)
        if y.shape != (n,):
            raise ValueError(f"y must have shape ({n},), one label per segment; got "
                             f"{y.shape}.")
        check_binary_target(y, "AutoContextClassifier scores one class against the "
                               "other.")
        w = _check_sample_weight(sample_weight, np.empty((n, 0)), dtype=np.float64)
        fitted = w > 0
        self.classes_ = np.unique(y)
        check_two_classes(np.unique(y[fitted]), type(self).__name__)
        if groups is None:
            groups = scan_blocks(X.scan_index, self.cv)
        else:
            groups = np.asarray(groups)
            if groups.shape != (n,):
                raise ValueError(f"groups must have shape ({n},), one per segment; got "
                                 f"{groups.shape}.")
        n_groups = len(np.unique(groups[fitted]))
        if n_groups < 2:
            raise ValueError("groups: the weighted segments hold one group only; the "
                             "cross-fitted first stage needs at least two.")
        lags = self._lags()
        features = SegmentFeatures(context=True) if self.features is None else self.features
        estimator = GentleTreeBoost() if self.estimator is None else self.estimator
        self.features_ = clone(features).fit(X, y)
        Z = np.asarray(self.features_.transform(X), dtype=np.float64)
        positive = self.classes_[1]

        def fit_on(mask, A):
            est = clone(estimator)
            if sample_weight is None:
                return est.fit(A[mask], y[mask])
            return est.fit(A[mask], y[mask], sample_weight=w[mask])

        folds = []
        for k, (train, test) in enumerate(
                GroupKFold(n_splits=min(self.cv, n_groups)).split(Z, y, groups)):
            mask = np.zeros(n, dtype=bool)
            mask[train] = True
            mask &= fitted
            if len(np.unique(y[mask])) < 2:
                raise ValueError(
                    f"groups: fold {k} of the cross-fitted first stage trains on one "
                    "class only; give groups that mix both classes, or fewer folds (cv).")
            folds.append((mask, test))
        # stage k's input: the features, then the score context of every stage
        # before it, computed from that stage's cross-fitted scores
        A = Z
        self.estimators_ = []
        for _ in range(self.n_stages - 1):
            scores = np.empty(n)
            for mask, test in folds:
                scores[test] = _positive_proba(fit_on(mask, A), A[test], positive)
            self.estimators_.append(fit_on(fitted, A))
            A = np.hstack([A, self._context(X, scores)])
        self.estimators_.append(fit_on(fitted, A))
        self.n_scans_back_ = self._scans_back()
        if hasattr(self.features_, "get_feature_names_out"):
            names = [str(f) for f in self.features_.get_feature_names_out()]
        else:
            names = [f"x{i}" for i in range(Z.shape[1])]
        context = list(SCORE_CONTEXT_NAMES) + temporal_context_names(lags)
        self.feature_names_ = names + context
        for stage in range(2, self.n_stages):
            self.feature_names_ += [f"{c}_stage{stage}" for c in context]
        return self

    def _second_stage_input(self, X, Z=None):
        # the last stage's input: the features of X (``Z`` when already computed)
        # and the score context of every stage before it
        check_is_fitted(self)
        self._check_segments(X)
        if Z is None:
            Z = self.features_.transform(X)
        A = np.asarray(Z, dtype=np.float64)
        stages = self.estimators_
        if len(X) == 0:
            width = len(SCORE_CONTEXT_NAMES) + len(self._lags())
            return np.empty((0, A.shape[1] + width * (len(stages) - 1)))
        for est in stages[:-1]:
            A = np.hstack([A, self._context(X, _positive_proba(est, A, self.classes_[1]))])
        return A

    def predict_proba(self, X: Segments) -> np.ndarray:
        """Class probabilities of the last stage.

        Parameters
        ----------
        X : Segments
            The segments, whole scans.

        Returns
        -------
        proba : ndarray of shape (n_segments, 2)
            Columns in the order of ``classes_``.
        """
        A = self._second_stage_input(X)
        if len(A) == 0:
            return np.empty((0, 2))
        return self._reorder(self.estimator_.predict_proba(A))

    def _reorder(self, proba):
        # the stages were fitted on the same labels, so their classes_ agree; kept
        # general for an estimator that orders its classes otherwise
        idx = [list(self.estimator_.classes_).index(c) for c in self.classes_]
        return proba[:, idx]

    def decision_function(self, X: Segments) -> np.ndarray:
        """The last stage's decision function (positive for ``classes_[1]``).

        Parameters
        ----------
        X : Segments
            The segments, whole scans.

        Returns
        -------
        scores : ndarray of shape (n_segments,)
        """
        A = self._second_stage_input(X)
        if len(A) == 0:
            return np.empty(0)
        if hasattr(self.estimator_, "decision_function"):
            return self.estimator_.decision_function(A)
        p = self._reorder(self.estimator_.predict_proba(A))[:, 1]
        return p - 0.5

    def predict(self, X: Segments) -> np.ndarray:
        """The more probable class of every segment.

        Parameters
        ----------
        X : Segments
            The segments, whole scans.

        Returns
        -------
        y : ndarray of shape (n_segments,)
        """
        p = self.predict_proba(X)
        return self.classes_[(p[:, 1] > p[:, 0]).astype(np.intp)]
