"""The shipped people detectors: their data, leave-one-domain-out study and training.

``python -m skboostrange.pretrained people`` calls :func:`train`, which writes
``people.skops`` and ``people_validation.json`` (the validation figures the tests
check the shipped file against); ``people_fast`` (:mod:`._train_people_fast`) writes
the single-stage model ``people_fast.skops`` and ``people_fast_validation.json``.
:func:`people_domains` builds the samples and :func:`people_domain_study` the
leave-one-domain-out table of the model card.
"""

import json
import logging
import time
from pathlib import Path

import numpy as np
import pandas as pd
from sklearn.pipeline import Pipeline

from skboostrange.datasets._base import get_data_home
from skboostrange.datasets._people import (PEOPLE_SENSORS, load_leg_tracker,
                                           make_people_scans)
from skboostrange.ensemble import (AutoContextClassifier, GentleTreeBoost, StumpAdaBoost,
                                   scan_blocks)
from skboostrange.features._segment import (CONTEXT_FEATURE_NAMES, SEGMENT_FEATURE_NAMES,
                                            SegmentFeatures)
from skboostrange.model_selection._domain import _add_mean_and_worst
from skboostrange.scans._segments import Segments, label_segments, segment_scans

__all__ = ["PEOPLE_FEATURES", "PEOPLE_CONTEXT", "make_people_model", "people_domains",
           "people_domain_study", "people_simulator_ceiling", "validate_people_model",
           "shipped_threshold", "train", "train_from_bags"]

log = logging.getLogger(__name__)

#: Features of the shipped model, chosen by leave-one-domain-out validation (see the
#: model card): all 14 of the paper (with the jump features 4, 5 both the mean and the
#: worst held-out average precision are higher than without them) ...
PEOPLE_FEATURES = list(SEGMENT_FEATURE_NAMES)
#: ... followed by the eleven context features (``SegmentFeatures(context=True)``):
#: the leg pairing and wall-line cues lift the held-out average precision, mean and
#: worst domain, by more than a simulator redraw moves them, and so do the larger and
#: the smaller of the two jumps, on two simulator draws, and of the two far jumps
#: across runs of no-returns, on three (see the model card).
PEOPLE_CONTEXT = True
#: Domain suffix of the segments of a positive bag that are neither legs nor used
#: negatives: kept only so that the context features see whole scans.
CONTEXT_ONLY = ":context"

#: Leg annotations: a segment whose centroid lies within this radius of an annotated
#: leg position is a leg.
LABEL_RADIUS = 0.1
#: Segments of the positive bags more than 30 degrees off the sensor's axis but
#: within 5 m are used as negatives (the annotated window is +-15 degrees, < 5 m):
#: outside the window, so not people, and in the positives' range band, so that
#: range-dependent features (point count, width, ...) cannot separate the classes by
#: range alone; that band lifts the held-out average precision (see the model card).
FAR_BEARING, NEGATIVE_MAX_RANGE = np.radians(30.0), 5.0

#: The shipped learner, chosen by leave-one-domain-out validation (see the model card):
#: Gentle AdaBoost with depth-3 regression trees beats boosted stumps by more than a
#: simulator redraw moves either, on the mean and on the worst domain. A tree combines
#: up to three features (narrow *and* round *and* near), which a sum of stumps cannot.
#: Those trees in two auto-context stages ("auto-context") raise the held-out average
#: precision of 12 and 11 of the 14 domains on two simulator draws, and every recorded
#: bag's but one: the second stage sees how leg-like the first stage found the
#: segments around each segment. It costs a second pass of trees ("people_fast" keeps
#: the single stage).
PEOPLE_LEARNER = "auto-context"
#: The learner of the "people_fast" model.
FAST_LEARNER = "trees"
#: Folds of the auto-context model's cross-fitted first stage, grouped by domain.
AUTO_CONTEXT_CV = 4
#: Its second stage also reads the first stage's best score near the segment 1 and 3
#: scans earlier (``temporal_score_context``, within ``TEMPORAL_RADIUS`` metres): a
#: leg merged with the other leg for a moment, or half hidden, was seen plainly a
#: fraction of a second before. Chosen by leave-one-domain-out validation on three
#: simulator draws (see the model card).
TEMPORAL_LAGS = (1, 3)
TEMPORAL_RADIUS = 0.5
#: Its settings: shrinkage 0.3 over 150 rounds, and at least 20 segments per leaf so
#: that no leaf follows a handful of heavily weighted segments.
TREE_PARAMS = {"max_depth": 3, "learning_rate": 0.3, "min_samples_leaf": 20}

SEED = 0


def shipped_threshold(name="people"):
    """The detection threshold recorded with a shipped model (on predict_proba).

    Parameters
    ----------
    name : {"people", "people_fast"}, default="people"
        The shipped model.
    """
    from importlib import resources

    rec = json.loads((resources.files("skboostrange.pretrained")
                      / f"{name}_validation.json").read_text())
    return float(rec["threshold"])


def make_people_model(features=None, n_estimators=150, context=None, learner=None):
    """The detector: segment features then boosting.

    Parameters
    ----------
    features : list of str, default=None
        Segment features; None: ``PEOPLE_FEATURES``.
    n_estimators : int, default=150
        Boosting rounds (of each stage, for ``"auto-context"``).
    context : bool, default=None
        Append the context features; None: ``PEOPLE_CONTEXT``.
    learner : {"auto-context", "trees", "stumps"}, default=None
        ``"trees"``: ``GentleTreeBoost(**TREE_PARAMS)``; ``"auto-context"``: those
        trees in the two stages of an :class:`~skboostrange.ensemble.AutoContextClassifier`
        (``cv=AUTO_CONTEXT_CV``, ``temporal_lags=TEMPORAL_LAGS``); ``"stumps"``:
        discrete ``StumpAdaBoost`` (the shipped learner before trees); None:
        ``PEOPLE_LEARNER``.

    Returns
    -------
    model : Pipeline or AutoContextClassifier
        ``SegmentFeatures`` followed by the booster (``class_weight="balanced"``) as
        a Pipeline, or both inside an ``AutoContextClassifier``.
    """
    feats = list(PEOPLE_FEATURES if features is None else features)
    context = PEOPLE_CONTEXT if context is None else bool(context)
    learner = PEOPLE_LEARNER if learner is None else learner
    if learner in ("trees", "auto-context"):
        boost = GentleTreeBoost(n_estimators=n_estimators, class_weight="balanced",
                                random_state=SEED, **TREE_PARAMS)
    elif learner == "stumps":
        boost = StumpAdaBoost(n_estimators=n_estimators, class_weight="balanced",
                              random_state=SEED)
    else:
        raise ValueError("learner must be 'auto-context', 'trees' or 'stumps', got "
                         f"{learner!r}.")
    # any lidar: a scan stored clockwise gets the features of the same scan stored
    # counter-clockwise (all training scans count counter-clockwise)
    feature_step = SegmentFeatures(features=feats, context=context,
                                   beam_order="counter-clockwise")
    if learner == "auto-context":
        return AutoContextClassifier(features=feature_step, estimator=boost,
                                     cv=AUTO_CONTEXT_CV, temporal_lags=TEMPORAL_LAGS,
                                     temporal_radius=TEMPORAL_RADIUS)
    return Pipeline([("features", feature_step), ("boost", boost)])


def model_parts(model):
    """The fitted feature step and the (last) booster of a people model."""
    if isinstance(model, AutoContextClassifier):
        return model.features_, model.estimator_
    return model[0], model[-1]


def _parent_domains(domains):
    """Every segment's domain, the context-only segments in their bag's."""
    return np.array([str(d)[:-len(CONTEXT_ONLY)] if str(d).endswith(CONTEXT_ONLY)
                     else str(d) for d in domains], dtype=object)


def _fit_people_model(model, segs, y, domains, weights):
    """Fit ``model`` on ``segs``; ``weights`` 0 for the context-only segments.

    A Pipeline computes the features on all of ``segs`` (whole scans, for the
    context features) and boosts on the weighted segments only; an
    ``AutoContextClassifier`` takes them all, its zero-weight segments in the
    context only, with its cross-fitted folds grouped by domain.
    """
    if isinstance(model, AutoContextClassifier):
        return model.fit(segs, y, sample_weight=weights, groups=_parent_domains(domains))
    used = weights > 0
    X = model[0].fit(segs).transform(segs)
    model[-1].fit(X[used], y[used], sample_weight=weights[used])
    return model


def _positive_bag_samples(segs, mask=False):
    """Legs and the negatives of a positive bag: (Segments, y); with ``mask`` (the
    boolean mask of those in ``segs``, the labels of all)."""
    y = label_segments(segs, radius=LABEL_RADIUS)
    c = segs.centroids
    negative = ((np.abs(np.arctan2(c[:, 1], c[:, 0])) > FAR_BEARING)
                & (np.hypot(c[:, 0], c[:, 1]) < NEGATIVE_MAX_RANGE) & (y == 0))
    keep = (y == 1) | negative
    if mask:
        return keep, y
    return segs[keep], y[keep]


def _real_parts(data_home, scan_step=1, context_segments=False):
    """(domain, Segments, y) of the leg_tracker bags."""
    data = load_leg_tracker(data_home)
    parts = []
    for name, scans, positive in zip(data.names, data.scans, data.positive):
        scans = scans[::scan_step]
        segs = segment_scans(scans)
        if positive and context_segments:
            # one part, so that the segments keep sharing their scans
            keep, y = _positive_bag_samples(segs, mask=True)
            dom = np.where(keep, name, name + CONTEXT_ONLY).astype(object)
            parts.append((name, segs, np.where(keep, y, 0), dom))
        elif positive:
            parts.append((name, *_positive_bag_samples(segs)))
        else:
            parts.append((name, segs, np.zeros(len(segs), dtype=np.int64)))
    return parts


def _sim_parts(n_scans, random_state):
    """(domain, Segments, y) of the simulator: one domain per sensor preset."""
    rng = np.random.RandomState(random_state)
    parts = []
    for name in PEOPLE_SENSORS:
        scans = make_people_scans(n_scans=n_scans, n_sequences=max(2, n_scans // 25),
                                  sensor=name, randomize=True, max_people=5,
                                  random_state=rng.randint(2**31 - 1))
        segs = segment_scans(scans)
        parts.append((f"sim:{name}", segs, label_segments(segs,
                                                         beam_labels=scans.beam_labels)))
    # random geometries: training only (no fixed sensor to hold out)
    for k in range(4):
        scans = make_people_scans(n_scans=n_scans, n_sequences=max(2, n_scans // 25),
                                  sensor="random", randomize=True, max_people=5,
                                  random_state=rng.randint(2**31 - 1))
        segs = segment_scans(scans)
        parts.append((f"sim:random{k}", segs,
                      label_segments(segs, beam_labels=scans.beam_labels)))
    return parts


def people_domains(data_home=None, *, real=True, n_sim_scans=300, scan_step=1,
                   random_state=SEED, context_segments=False):
    """Samples of the people detector with their domain.

    Real domains, one per recording (``load_leg_tracker``): a positive bag holds its
    annotated leg segments (positives) and its segments outside the annotated window
    but in its range band (negatives: more than 30 degrees off the sensor's axis and
    nearer than 5 m, where the window is +-15 degrees and < 5 m); each
    ``negative_2`` topic holds negatives only. Simulated domains, one per sensor of
    ``PEOPLE_SENSORS`` (``sim:NAME``, ``randomize=True``), and four of random
    geometries (``sim:random0..3``).

    Parameters
    ----------
    data_home : str or path-like, default=None
        The recorded-data folder; without it only the simulated domains are built.
    real : bool, default=True
        Include the recorded bags when they are found (False: simulated domains only).
    n_sim_scans : int, default=300
        Scans per simulated domain.
    scan_step : int, default=1
        Use every ``scan_step``-th real scan.
    random_state : int, default=0
        Seed of the simulator.
    context_segments : bool, default=False
        Also return the other segments of the positive bags' scans (domain
        ``NAME:context``, label 0), which are never trained on nor scored but let the
        context features see whole scans (see :func:`validate_people_model`).

    Returns
    -------
    segments : Segments
    y : ndarray of int
    domains : ndarray of str
    testable : list of str
        The domains holding both classes (the ones held out by the study).
    """
    parts = []
    home = get_data_home(data_home) if real else None
    if home is not None and (Path(home) / "people" / "leg_tracker").is_dir():
        parts += _real_parts(home, scan_step, context_segments)
    parts += _sim_parts(n_sim_scans, random_state)
    segs = Segments.concatenate([p[1] for p in parts])
    y = np.concatenate([p[2] for p in parts]).astype(np.int64)
    domains = np.concatenate([p[3] if len(p) > 3 else np.full(len(p[1]), p[0], dtype=object)
                              for p in parts])
    testable = [p[0] for p in parts if 0 < p[2].sum() < len(p[2])
                and not p[0].startswith("sim:random")]
    return segs, y, domains, testable


def _context_only(domains):
    """Mask of the segments kept only for the context features (see people_domains)."""
    return np.array([str(d).endswith(CONTEXT_ONLY) for d in domains], dtype=bool)


def domain_weights(y, domains, sim_share=0.5):
    """Sample weights: every class of every domain the same weight within its group.

    The real recordings together get ``1 - sim_share`` of each class's weight and the
    simulated domains (names starting with ``"sim:"``) ``sim_share``; within a group
    every domain has the same total weight per class.
    """
    domains = np.asarray(domains, dtype=object)
    sim = np.array([str(d).startswith("sim:") for d in domains])
    w = np.zeros(len(y))
    for cls in np.unique(y):
        for grp, share in ((sim, sim_share), (~sim, 1.0 - sim_share)):
            sel = grp & (y == cls)
            if not sel.any():
                continue
            names, inv, counts = np.unique(domains[sel], return_inverse=True,
                                           return_counts=True)
            w[sel] = share / len(names) / counts[inv]
    return w * len(y) / w.sum()


def people_domain_study(data_home=None, *, candidates=None, n_sim_scans=300, scan_step=1,
                        n_estimators=150, sim_share=0.5, samples=None, verbose=0):
    """Leave-one-domain-out average precision of candidate people detectors.

    Every domain holding both classes is held out in turn (see
    :func:`people_domains`); the model is trained on all other domains with every
    domain given the same total weight per class, and scored on the held-out
    domain's own positives and negatives.

    Parameters
    ----------
    data_home : str or path-like, default=None
        The recorded-data folder.
    candidates : dict, default=None
        Name -> feature subset, or name -> (feature subset, ``sim_share``); None: the
        candidates of the model card.
    n_sim_scans, scan_step : int
        See :func:`people_domains`.
    n_estimators : int, default=150
        Boosting rounds.
    sim_share : float, default=0.5
        Share of the simulated domains in the training weight (see
        :func:`domain_weights`).
    samples : tuple, default=None
        The output of :func:`people_domains`, to reuse.
    verbose : int, default=0
        Log progress.

    Returns
    -------
    table : DataFrame
        One row per held-out domain plus ``mean`` and ``worst``, one column of
        average precision per candidate.
    """
    from skboostrange.model_selection import leave_one_domain_out

    if candidates is None:
        all14 = list(SEGMENT_FEATURE_NAMES)
        candidates = {
            "all 14": all14,
            "no jumps": [f for f in all14 if f not in ("jump_prev", "jump_next")],
        }
    segs, y, domains, testable = (people_domains(data_home, n_sim_scans=n_sim_scans,
                                                 scan_step=scan_step)
                                  if samples is None else samples)
    cols = {}
    for name, cand in candidates.items():
        feats, share = cand if isinstance(cand, tuple) else (cand, sim_share)
        w = domain_weights(y, domains, share)
        t0 = time.perf_counter()
        rep = leave_one_domain_out(make_people_model(feats, n_estimators, learner="trees"),
                                   segs, y, domains,
                                   scoring="average_precision", test_domains=testable,
                                   params={"boost__sample_weight": w})
        cols[name] = rep["score"]
        if verbose:
            log.info("%s: mean %.3f worst %.3f (%.0f s)", name, rep.loc["mean", "score"],
                     rep.loc["worst", "score"], time.perf_counter() - t0)
    table = pd.DataFrame(cols)
    table.insert(0, "n_test", rep["n_test"])
    return table


def people_simulator_ceiling(sensors=None, *, n_scans=3000, n_sequences=120, n_splits=5,
                             learners=None, random_state=7, verbose=0):
    """In-domain average precision of each simulated sensor: what a learner can reach.

    Every sensor of ``sensors`` gets one large draw of
    ``make_people_scans(randomize=True, max_people=5)``; its segments, with the shipped
    model's features, are scored by grouped cross-validation inside that draw
    (``GroupKFold`` over the scenes, so a scene is never on both sides). Train and test
    then share the sensor, its nuisances and the simulator's objects: no transfer is
    asked of the learner, and the average precision is an upper reference for what a
    leave-one-domain-out study can show on that sensor with these features.

    Parameters
    ----------
    sensors : list of str, default=None
        Names of ``PEOPLE_SENSORS``; None: all of them.
    n_scans, n_sequences : int, default=3000, 120
        Size of every sensor's draw (scans, and scenes they are split over).
    n_splits : int, default=5
        Folds of the grouped cross-validation.
    learners : dict, default=None
        Name -> unfitted classifier with ``predict_proba``, fitted to the features
        (not to Segments). None: 150 boosted stumps, the shipped boosted depth-3 trees
        and, as a yardstick, a ``HistGradientBoostingClassifier`` with 300 iterations
        of 31-leaf trees, all with balanced class weights.
    random_state : int, default=7
        Seed of the draws (another seed than the shipped model's training scenes).
    verbose : int, default=0
        Log every sensor.

    Returns
    -------
    table : DataFrame
        One row per sensor plus ``mean`` and ``worst``: ``n_segments``, ``n_legs`` and
        one column of average precision per learner.
    """
    from sklearn.base import clone
    from sklearn.ensemble import HistGradientBoostingClassifier
    from sklearn.metrics import average_precision_score
    from sklearn.model_selection import GroupKFold

    sensors = list(PEOPLE_SENSORS) if sensors is None else list(sensors)
    unknown = [s for s in sensors if s not in PEOPLE_SENSORS]
    if unknown:
        raise ValueError(f"sensors: unknown sensor(s) {unknown}; expected names of "
                         f"PEOPLE_SENSORS: {sorted(PEOPLE_SENSORS)}.")
    if learners is None:
        learners = {
            "boosted stumps": make_people_model(learner="stumps")[-1],
            "Gentle AdaBoost, depth-3 trees (shipped)":
                make_people_model(learner="trees")[-1],
            "gradient boosting, 31 leaves": HistGradientBoostingClassifier(
                max_iter=300, class_weight="balanced", random_state=0),
        }
    features = make_people_model(learner="trees")[0]
    rng = np.random.RandomState(random_state)
    rows = {}
    for sensor in sensors:
        t0 = time.perf_counter()
        scans = make_people_scans(n_scans=n_scans, n_sequences=n_sequences, sensor=sensor,
                                  randomize=True, max_people=5,
                                  random_state=rng.randint(2**31 - 1))
        segs = segment_scans(scans)
        y = label_segments(segs, beam_labels=scans.beam_labels)
        X = clone(features).fit(segs).transform(segs)
        groups = scans.sequence[segs.scan_index]
        row = {"n_segments": len(y), "n_legs": int(y.sum())}
        for name, learner in learners.items():
            scores = np.zeros(len(y))
            for tr, te in GroupKFold(n_splits).split(X, y, groups):
                scores[te] = clone(learner).fit(X[tr], y[tr]).predict_proba(X[te])[:, 1]
            row[name] = average_precision_score(y, scores)
        rows[sensor] = row
        if verbose:
            log.info("%s: %s (%.0f s)", sensor, ", ".join(
                f"{k} {row[k]:.3f}" for k in learners), time.perf_counter() - t0)
    table = pd.DataFrame(rows).T
    table.index.name = "sensor"
    table = table.astype({"n_segments": "float64", "n_legs": "float64"})
    return _add_mean_and_worst(table, list(learners))


#: Scans per simulated domain of the shipped model, and its simulated weight share.
N_SIM_SCANS = 300
SIM_SHARE = 0.5
N_ESTIMATORS = 150


def check_subsets(data_home=None):
    """The small fixed samples on which the shipped model's figures are recorded.

    Returns
    -------
    subsets : dict of str to (Segments, y)
        ``"sim:lidar360_05deg"`` and ``"sim:hokuyo_86deg"`` (seeded simulator calls,
        always available) and, with the recorded data, ``"positive_2"`` (every 4th
        scan, positives and negatives as in :func:`people_domains`).
    """
    out = {}
    for k, name in enumerate(("lidar360_05deg", "hokuyo_86deg")):
        scans = make_people_scans(n_scans=40, n_sequences=4, sensor=name, randomize=True,
                                  max_people=5, random_state=1000 + k)
        segs = segment_scans(scans)
        out[f"sim:{name}"] = (segs, label_segments(segs, beam_labels=scans.beam_labels))
    home = get_data_home(data_home)
    if home is not None and (Path(home) / "people" / "leg_tracker").is_dir():
        import importlib.util
        if importlib.util.find_spec("rosbags") is not None:
            data = load_leg_tracker(home, bags=["positive_2"])
            scans = data.scans[0][::4]
            out["positive_2"] = _positive_bag_samples(segment_scans(scans))
    return out


def subset_figures(model, threshold, data_home=None):
    """Average precision and detections of ``model`` on :func:`check_subsets`."""
    from sklearn.metrics import average_precision_score

    figs = {}
    for name, (segs, y) in check_subsets(data_home).items():
        p = model.predict_proba(segs)[:, 1]
        figs[name] = {"n_segments": int(len(y)), "n_positive": int(y.sum()),
                      "average_precision": float(average_precision_score(y, p)),
                      "n_detected": int((p >= threshold).sum()),
                      "sum_proba": float(p.sum())}
    return figs


def _held_out_scores(model, samples, weights, held_out):
    """Labels and scores of the used segments of ``held_out``, trained without it."""
    from sklearn.base import clone

    segs, y, domains, _ = samples
    parent = _parent_domains(domains)
    tr, te = parent != held_out, parent == held_out
    fitted = _fit_people_model(clone(model), segs[tr], y[tr], domains[tr], weights[tr])
    keep = domains[te] == held_out  # not the context-only segments
    return y[te][keep], fitted.predict_proba(segs[te])[keep, 1]


def validate_people_model(samples, *, features=None, n_estimators=None,
                          sim_share=None, learner=None, n_jobs=None, verbose=0):
    """Leave-one-domain-out table of one configuration and its detection threshold.

    Every testable domain is held out in turn (see :func:`people_domains`): the
    model is trained on whole scans of the other domains (the ``NAME:context``
    segments of ``people_domains(context_segments=True)`` are in them, for the
    context features, but never trained on nor scored) and scores the held-out
    domain's scans; the held-out scores (``predict_proba``) give the average
    precision per domain, and the threshold is the one maximising the mean over the
    held-out domains of the F1 score (each domain counted once, whatever its size);
    precision and recall at that threshold are reported per domain.

    Parameters
    ----------
    samples : tuple
        The output of :func:`people_domains`.
    features, n_estimators, sim_share, learner
        The configuration (``learner``: see :func:`make_people_model`); None: the
        shipped model's.
    n_jobs : int, default=None
        Held-out domains fitted in parallel (joblib); the figures do not depend on it.
    verbose : int, default=0
        Log progress.

    Returns
    -------
    table : DataFrame
        ``n_test``, ``average_precision``, ``precision``, ``recall`` per held-out
        domain, with ``mean`` and ``worst`` rows.
    threshold : float
        The chosen threshold on ``predict_proba``.
    """
    from joblib import Parallel, delayed
    from sklearn.metrics import average_precision_score

    features = PEOPLE_FEATURES if features is None else features
    n_estimators = N_ESTIMATORS if n_estimators is None else n_estimators
    sim_share = SIM_SHARE if sim_share is None else sim_share

    segs, y, domains, testable = samples
    used = ~_context_only(domains)
    # the weights of all domains, held-out ones included, as the figures of the
    # model card were computed
    w = np.zeros(len(y))
    w[used] = domain_weights(y[used], domains[used], sim_share)
    model = make_people_model(features, n_estimators, learner=learner)
    results = Parallel(n_jobs=n_jobs)(delayed(_held_out_scores)(model, samples, w, d)
                                      for d in testable)
    scores = dict(zip(testable, results))
    if verbose:
        for d, (yt, p) in scores.items():
            log.info("held out %s: AP %.3f", d, average_precision_score(yt, p))
    pooled = np.concatenate([p for _, p in scores.values()])
    grid = np.unique(np.round(np.quantile(pooled, np.linspace(0.5, 0.999, 250)), 4))

    def f1(yt, p, t):
        pred = p >= t
        tp_ = np.sum(pred & (yt == 1))
        return 2 * tp_ / max(pred.sum() + yt.sum(), 1)

    mean_f1 = [np.mean([f1(yt, p, t) for yt, p in scores.values()]) for t in grid]
    threshold = float(grid[int(np.argmax(mean_f1))])
    rows = {}
    for d, (yt, p) in scores.items():
        pred = p >= threshold
        rows[d] = {"n_test": len(yt), "average_precision": average_precision_score(yt, p),
                   "precision": np.sum(pred & (yt == 1)) / max(pred.sum(), 1),
                   "recall": np.sum(pred & (yt == 1)) / max(yt.sum(), 1)}
    table = pd.DataFrame(rows).T
    table.index.name = "domain"
    return _add_mean_and_worst(table, list(table.columns.drop("n_test"))), threshold


def train(out_dir, *, data_home=None, n_jobs=-1, verbose=0, name="people",
          learner=None):
    """Train a shipped people detector and write ``NAME.skops``.

    Deterministic (seeded simulator and boosting): the leave-one-domain-out study of
    the chosen configuration, then the final model on every domain (all recorded
    bags, every simulated sensor and random geometries), then its figures on the
    check subsets. Writes ``NAME.skops`` and ``NAME_validation.json`` into
    ``out_dir``.

    Parameters
    ----------
    out_dir : path-like
        Output folder.
    data_home : str or path-like, default=None
        The recorded-data folder (required: the model is trained on the bags).
    n_jobs : int, default=-1
        Held-out domains validated in parallel (the files do not depend on it).
    verbose : int, default=0
        Log progress.
    name : str, default="people"
        The files' name.
    learner : str, default=None
        See :func:`make_people_model`; None: ``PEOPLE_LEARNER``.

    Returns
    -------
    table : DataFrame
        The leave-one-domain-out table of :func:`validate_people_model`.
    """
    from skboostrange.pretrained._common import dump_reproducible

    t0 = time.perf_counter()
    home = get_data_home(data_home, required=True)
    out_dir = Path(out_dir)
    samples = people_domains(home, n_sim_scans=N_SIM_SCANS, context_segments=PEOPLE_CONTEXT)
    segs, y, domains, testable = samples
    used = ~_context_only(domains)
    if not any(not d.startswith("sim:") for d in testable):
        raise FileNotFoundError("the people model is trained on the leg_tracker bags; "
                                f"none found under {str(home)!r}.")
    if verbose:
        log.info("%d segments (%d legs) in %d domains, %.0f s", int(used.sum()),
                 int(y.sum()), len(set(domains[used])), time.perf_counter() - t0)
    table, threshold = validate_people_model(samples, learner=learner, n_jobs=n_jobs,
                                             verbose=verbose)
    if verbose:
        log.info("validation done, %.0f s", time.perf_counter() - t0)
    model = make_people_model(PEOPLE_FEATURES, N_ESTIMATORS, learner=learner)
    # features of whole scans (context), boosting on the used segments only
    w = np.zeros(len(y))
    w[used] = domain_weights(y[used], domains[used], SIM_SHARE)
    _fit_people_model(model, segs, y, domains, w)
    # the detection threshold travels with the model (detect_people's default)
    model.detection_threshold_ = threshold
    out_dir.mkdir(parents=True, exist_ok=True)
    dump_reproducible(model, out_dir / f"{name}.skops")
    feature_step, booster = model_parts(model)
    record = {
        "features": [str(f) for f in feature_step.get_feature_names_out()],
        "n_estimators": N_ESTIMATORS,
        "model": type(model).__name__,
        "learner": type(booster).__name__,
        "learner_params": {k: v for k, v in booster.get_params().items()
                           if k in TREE_PARAMS},
        "sim_share": SIM_SHARE,
        "n_sim_scans": N_SIM_SCANS,
        "n_segments": int(used.sum()),
        "n_positive": int(y.sum()),
        "threshold": threshold,
        "leave_one_domain_out": {col: {str(k): float(v) for k, v in table[col].items()}
                                 for col in ("average_precision", "precision",
                                             "recall")},
        "check_subsets": subset_figures(model, threshold, home),
    }
    (out_dir / f"{name}_validation.json").write_text(json.dumps(record, indent=1) + "\n")
    if verbose:
        log.info("wrote %s, %.0f s", out_dir / f"{name}.skops", time.perf_counter() - t0)
    return table


def train_from_bags(bags, *, negatives=(), out=None, topic=None, annotation_topic="auto",
                    radius=LABEL_RADIUS, n_estimators=N_ESTIMATORS, cv=5,
                    random_state=SEED, beam_step="auto", verbose=0):
    """Train the shipped detector's model on a user's own annotated bags.

    The model is ``make_people_model()`` (the shipped configuration; its first
    stage's folds are blocks of scans of every bag, ``scan_blocks``). Positives are
    the segments whose centroid lies within ``radius`` of a
    ``geometry_msgs/PoseArray`` annotation of their scan; the other segments of those
    scans are negatives, and so is every segment of every ``sensor_msgs/LaserScan``
    topic of the ``negatives`` bags. The figures are out of fold: ``cv`` folds of blocks
    of consecutive scans of every bag (``scan_blocks``: a scan's segments are never
    split between training and test, nearly identical neighbouring scans seldom are,
    and the model's temporal context sees the scans before each one), the
    detection threshold is the one with the best out-of-fold F1 and travels with the
    model as ``detection_threshold_`` (what :func:`~skboostrange.detect_people` uses).

    Parameters
    ----------
    bags : list of path-like
        Bags with leg annotations.
    negatives : list of path-like, default=()
        Bags without people.
    out : path-like, default=None
        Write the fitted model there (skops).
    topic : str, default=None
        LaserScan topic of the annotated bags (None: the only one).
    annotation_topic : str, default="auto"
        PoseArray topic (see :func:`~skboostrange.scans.iter_rosbag`).
    radius : float, default=0.1
        Annotation radius, metres.
    n_estimators : int, default=150
        Boosting rounds.
    cv : int, default=5
        Folds of the cross-validated figures.
    random_state : int, default=0
        Seed of the fold assignment.
    beam_step : "auto" or int, default="auto"
        Every ``beam_step``-th beam of each bag only, as
        :class:`~skboostrange.PeopleDetector` takes them (``"auto"``: lidars finer
        than 0.25 degrees are thinned, :func:`~skboostrange.beam_step_for`). Detect
        with the same ``beam_step`` as in training: the model learns segments of the
        thinned scans.
    verbose : int, default=0
        Log progress.

    Returns
    -------
    table : DataFrame
        Per bag and for all of them: segments, legs, out-of-fold average precision,
        precision and recall at the chosen threshold.
    """
    from sklearn.metrics import average_precision_score
    from sklearn.model_selection import GroupKFold, cross_val_predict

    from skboostrange._detect import _check_beam_step, _thin_for_model
    from skboostrange.pretrained._common import dump_reproducible
    from skboostrange.scans import read_rosbag, rosbag_topics

    if not bags:
        raise ValueError("bags must name at least one annotated bag.")
    if not (isinstance(cv, (int, np.integer)) and cv >= 2):
        raise ValueError(f"cv must be an int >= 2; got {cv!r}.")
    beam_step = _check_beam_step(beam_step)

    def thinned(scans, name):
        scans, step = _thin_for_model(scans, beam_step)
        if verbose and step > 1:
            log.info("%s: every %d-th beam (%d left)", name, step, scans.n_beams)
        return scans

    parts = []
    for bag in bags:
        scans = read_rosbag(bag, topic, annotation_topic=annotation_topic)
        if scans.annotations is None:
            raise ValueError(f"{bag}: no PoseArray annotations found (annotation_topic="
                             f"{annotation_topic!r}); positives come from them.")
        segs = segment_scans(thinned(scans, Path(bag).name))
        parts.append((Path(bag).name, segs, label_segments(segs, radius=radius)))
    for bag in negatives:
        laser = [t for t, (msgtype, _) in rosbag_topics(bag).items()
                 if msgtype == "sensor_msgs/msg/LaserScan"]
        if not laser:
            raise ValueError(f"{bag}: no sensor_msgs/LaserScan topic.")
        for t in laser:
            segs = segment_scans(thinned(read_rosbag(bag, t, annotation_topic=None),
                                         f"{Path(bag).name}:{t}"))
            parts.append((f"{Path(bag).name}:{t}", segs, np.zeros(len(segs), dtype=np.int64)))
    segs = Segments.concatenate([p[1] for p in parts])
    y = np.concatenate([p[2] for p in parts])
    source = np.concatenate([np.full(len(p[2]), i) for i, p in enumerate(parts)])
    if y.sum() == 0 or y.sum() == len(y):
        raise ValueError("the bags give segments of one class only: check radius and "
                         "the annotation topic, or add negatives.")
    # the out-of-fold folds: blocks of consecutive scans of every source, dealt to the
    # folds in turn (one group per scan would score scans whose neighbours, nearly the
    # same, were trained on, and without the scans before them)
    def blocks(n_folds):
        # scan_blocks of every source: each fold holds blocks of every bag
        folds = np.zeros(len(y), dtype=np.int64)
        for i in range(len(parts)):
            folds[source == i] = scan_blocks(segs.scan_index[source == i], n_folds)
        return folds

    group = blocks(cv)
    if verbose:
        log.info("%d segments (%d legs) from %d sources", len(y), int(y.sum()),
                 len(parts))
    model = make_people_model(PEOPLE_FEATURES, n_estimators)
    fit_params = {}
    if isinstance(model, AutoContextClassifier):
        model.set_params(estimator__random_state=random_state)
        # the first stage's folds: blocks of every source, so that each fold sees
        # every bag (a bag of negatives alone must not make a fold of one class)
        fit_params["groups"] = blocks(model.cv)
    else:
        model.set_params(boost__random_state=random_state)
    folds = GroupKFold(n_splits=min(cv, len(np.unique(group))))
    proba = cross_val_predict(model, segs, y, groups=group, cv=folds,
                              method="predict_proba", params=fit_params)[:, 1]
    grid = np.unique(np.quantile(proba, np.linspace(0.5, 0.999, 250)))
    pos = y == 1
    f1 = [2 * np.sum((proba >= t) & pos) / max(np.sum(proba >= t) + pos.sum(), 1)
          for t in grid]
    threshold = float(grid[int(np.argmax(f1))])

    def figures(mask):
        yt, p = y[mask], proba[mask]
        pred = p >= threshold
        both = 0 < yt.sum() < len(yt)
        return {"segments": int(mask.sum()), "legs": int(yt.sum()),
                "average_precision": average_precision_score(yt, p) if both else np.nan,
                "precision": np.sum(pred & (yt == 1)) / max(pred.sum(), 1),
                "recall": np.sum(pred & (yt == 1)) / max(yt.sum(), 1) if yt.sum() else np.nan}

    rows = {name: figures(source == i) for i, (name, _, _) in enumerate(parts)}
    rows["all"] = figures(np.ones(len(y), dtype=bool))
    table = pd.DataFrame(rows).T.astype({"segments": np.int64, "legs": np.int64})
    table.index.name = "source"
    model.fit(segs, y, **fit_params)
    model.detection_threshold_ = threshold
    if out is not None:
        dump_reproducible(model, Path(out))
    return table
