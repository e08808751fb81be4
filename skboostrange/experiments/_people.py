"""People detection in 2D range data (Arras, Martinez Mozos & Burgard, ICRA 2007, Sec. V)."""

import importlib.util
import time

import numpy as np
import pandas as pd
from sklearn.model_selection import GroupKFold
from sklearn.pipeline import Pipeline

from skboostrange.datasets import get_data_home, load_leg_tracker, make_people_scans
from skboostrange.ensemble import StumpAdaBoost
from skboostrange.experiments._report import ExperimentReport, progress_logger
from skboostrange.features import SEGMENT_FEATURE_NAMES, SegmentFeatures
from skboostrange.pretrained import people_domains, validate_people_model
from skboostrange.scans import Segments, label_segments, segment_scans

__all__ = ["run_people_experiment", "heuristic_people_detector"]

#: Error rates printed in the paper (Table I and Sec. V), in percent.
PAPER_RESULTS = {
    "AdaBoost (paper)": {"false_negatives_%": 3.73, "false_positives_%": 2.54,
                         "total_error_%": 2.63},
    "heuristic (paper)": {"false_negatives_%": 34.67, "false_positives_%": 9.06,
                          "total_error_%": 11.06},
}

_LEG_TRACKER_CITATION = (
    "leg_tracker bags (A. Leigh, BSD-3; Leigh et al., \"Person tracking and following "
    "with 2D laser scanners\", ICRA 2015)")


def heuristic_people_detector(segments, *, min_width=0.05, max_width=0.5, min_points=4,
                              max_std=0.5, min_motion=0.02):
    """The hand-tuned people detector of Arras et al. (2007), as a baseline.

    A segment is a person (leg) when its width lies in ``[min_width, max_width]``, it
    has at least ``min_points`` points, its ``std`` is below ``max_std`` and its points
    moved: the mean absolute range change of its beams since the previous scan
    exceeds ``min_motion`` (beams that were no-returns in the previous scan are left
    out; a segment without a usable beam does not move). The paper pairs it with a
    jump distance of 0.30 m for the segmentation.

    Parameters
    ----------
    segments : Segments
        Segments (from ``segment_scans(..., jump_distance=0.30)`` for the paper's
        setting).
    min_width, max_width, min_points, max_std, min_motion : float
        The thresholds (metres).

    Returns
    -------
    y_pred : ndarray of int of shape (n_segments,)
        1 for detected persons.

    Examples
    --------
    >>> from skboostrange.datasets import make_people_scans
    >>> from skboostrange.scans import segment_scans
    >>> from skboostrange.experiments import heuristic_people_detector
    >>> segs = segment_scans(make_people_scans(n_scans=4, random_state=0),
    ...                      jump_distance=0.3)
    >>> heuristic_people_detector(segs).shape == (len(segs),)
    True
    """
    if not isinstance(segments, Segments):
        raise TypeError(f"segments must be a Segments; got {type(segments).__name__}.")
    if len(segments) == 0:
        return np.zeros(0, dtype=np.int64)
    sf = SegmentFeatures(features=["width", "n_points", "std"]).fit(segments)
    width, n, std = sf.transform(segments).T
    prev = segments.prev_scan_ranges
    ok = np.isfinite(prev)
    starts = segments.offsets[:-1].astype(np.intp)  # no segment is empty
    moved = np.add.reduceat(
        np.where(ok, np.abs(segments.ranges - np.where(ok, prev, 0)), 0), starts)
    cnt = np.add.reduceat(ok.astype(np.float64), starts)
    motion = np.where(cnt > 0, moved / np.maximum(cnt, 1), 0.0)
    return ((width >= min_width) & (width <= max_width) & (n >= min_points)
            & (std < max_std) & (motion > min_motion)).astype(np.int64)


def _confusion(y, pred):
    tp = int(np.sum((y == 1) & (pred == 1)))
    fn = int(np.sum((y == 1) & (pred == 0)))
    fp = int(np.sum((y == 0) & (pred == 1)))
    tn = int(np.sum((y == 0) & (pred == 0)))
    return np.array([[tp, fn], [fp, tn]])


def _rates(cm):
    (tp, fn), (fp, tn) = cm
    pos, neg = tp + fn, fp + tn
    return {
        "false_negatives_%": 100.0 * fn / pos if pos else np.nan,
        "false_positives_%": 100.0 * fp / neg if neg else np.nan,
        "total_error_%": 100.0 * (fn + fp) / (pos + neg) if pos + neg else np.nan,
        "precision": tp / (tp + fp) if tp + fp else np.nan,
        "recall": tp / pos if pos else np.nan,
        "n_persons": pos,
        "n_no_persons": neg,
    }


def _confusion_frame(cm):
    rows = cm.sum(axis=1, keepdims=True)
    pct = 100.0 * cm / np.maximum(rows, 1)
    cells = [[f"{cm[i, j]} ({pct[i, j]:.2f} %)" for j in range(2)] for i in range(2)]
    return pd.DataFrame(cells, index=pd.Index(["person", "no person"], name="true"),
                        columns=["detected person", "detected no person"])


def _real_samples(data_home, quick, jump_distance, radius, n_folds):
    """Segments, labels and fold ids from the leg_tracker bags."""
    data = load_leg_tracker(data_home)
    pos_parts, neg_parts = [], []
    pos_names = [n for n, p in zip(data.names, data.positive) if p]
    for name, scans, positive in zip(data.names, data.scans, data.positive):
        if quick:
            scans = scans[::4]
        segs = segment_scans(scans, jump_distance=jump_distance)
        if positive:
            # only segments at the annotated leg positions are reliable: positives only
            y = label_segments(segs, radius=radius)
            segs = segs[y == 1]
            fold = np.full(len(segs), pos_names.index(name) % n_folds)
            pos_parts.append((segs, fold))
        else:
            # one negative bag: contiguous blocks of scans (time), one block per fold,
            # so no scan (and no stretch of time) is split across train and test
            block = (segs.scan_index * n_folds) // scans.n_scans
            neg_parts.append((segs, block))
    parts = pos_parts + neg_parts
    # the scans of the first positive bag (fold 0), for a figure of whole scans
    example = next(s for s, p in zip(data.scans, data.positive) if p)
    example = example[::4] if quick else example
    segs = Segments.concatenate([p[0] for p in parts])
    y = np.concatenate([np.full(len(p[0]), int(i < len(pos_parts)))
                        for i, p in enumerate(parts)])
    folds = np.concatenate([p[1] for p in parts])
    return segs, y, folds, example


def _simulated_samples(quick, random_state, jump_distance, n_folds):
    scans = make_people_scans(n_scans=240 if quick else 1800, n_sequences=n_folds * 2,
                              random_state=random_state)
    segs = segment_scans(scans, jump_distance=jump_distance)
    # every simulated segment has a reliable label (a merged pair of legs is a person)
    y = label_segments(segs, beam_labels=scans.beam_labels)
    folds = scans.sequence[segs.scan_index] % n_folds
    return segs, y, folds, scans[scans.sequence == 0]


def _example(scans, jump_distance, radius, real, fold_models):
    """Whole scans of fold 0 with their segments, true labels and the held-out
    T=100 model's decisions (for the figures)."""
    segs = segment_scans(scans, jump_distance=jump_distance)
    truth = (label_segments(segs, radius=radius) if real
             else label_segments(segs, beam_labels=scans.beam_labels))
    model = next(m for m, held_out in fold_models if 0 in held_out)
    return {"segments": segs, "truth": truth, "detected": model.predict(segs),
            "fold": 0}


def _cross_validate(make_model, segs, y, folds, n_folds):
    """Out-of-fold predictions, decision scores, mean contributions and the fold
    models with the fold ids each one held out."""
    pred = np.zeros(len(y), dtype=np.int64)
    scores = np.zeros(len(y))
    contributions, models = [], []
    scan_key = segs.scan_index
    for train, test in GroupKFold(n_splits=n_folds).split(np.zeros(len(y)), y, folds):
        assert not set(scan_key[train]) & set(scan_key[test])
        model = make_model().fit(segs[train], y[train])
        # one pass over the test segments: predict is the sign of the decision
        scores[test] = model.decision_function(segs[test])
        pred[test] = model.classes_[(scores[test] > 0).astype(np.intp)]
        names = model[0].get_feature_names_out()
        contributions.append(pd.Series(model[-1].feature_importances_, index=names))
        models.append((model, set(np.unique(folds[test]).tolist())))
    return pred, pd.concat(contributions, axis=1).mean(axis=1), scores, models


#: Subsample of the leave-one-domain-out section, by ``quick``: real scan step,
#: scans per simulated sensor, boosting rounds.
_LODO_SCAN_STEP = {True: 8, False: 6}
_LODO_SIM_SCANS = {True: 40, False: 40}
_LODO_ROUNDS = {True: 50, False: 60}


def _domain_transfer(home, use_real, quick, random_state):
    """Leave-one-domain-out table of the shipped configuration on a subsample."""
    samples = people_domains(home, real=use_real, n_sim_scans=_LODO_SIM_SCANS[quick],
                             scan_step=_LODO_SCAN_STEP[quick], random_state=random_state,
                             context_segments=True)
    table, _ = validate_people_model(samples, n_estimators=_LODO_ROUNDS[quick])
    return table


def run_people_experiment(data_home=None, *, simulated=None, quick=False, random_state=0,
                          verbose=0):
    """People detection with boosted segment features (Arras et al. 2007, Sec. V).

    Scans are segmented (jump distance 0.15 m) and described by the 14 features of
    :class:`~skboostrange.features.SegmentFeatures`; :class:`StumpAdaBoost` learns to
    tell leg segments from the rest, starting, as the paper's algorithm does, from
    equal total weight on both classes (``class_weight="balanced"``; a row with
    uniform initial weights is added for comparison). On the real leg_tracker bags,
    positives are the segments of the positive bags whose centroid lies within 0.1 m of an annotated leg
    cluster (their other segments are unreliable and not used) and negatives are all
    segments of ``negative_2.bag``. Evaluation leaves whole bags out: fold ``f`` tests
    positive bag ``f`` together with the ``f``-th of six contiguous time blocks of the
    single negative bag (the negatives must be split somehow for every training set to
    hold some), so no scan is ever split across train and test. The report gives, as
    the paper does, the pooled confusion matrix with percentages, false negatives,
    false positives, total error, precision and recall, for AdaBoost with T = 10 and
    T = 100, without the motion feature (14), without the jump features (4, 5), and for
    the paper's hand-tuned heuristic (on its own 0.30 m segmentation, and on the
    boosted detectors' 0.15 m segments), plus the five features with the largest
    contribution ratio.

    Parameters
    ----------
    data_home : str or path-like, default=None
        The recorded-data folder (see :func:`~skboostrange.datasets.get_data_home`).
    simulated : bool, default=None
        None: the real bags when found, else the simulator; True/False forces.
    quick : bool, default=False
        Every 4th real scan (or 240 simulated scans) and 3 folds on simulated data:
        well under a minute.
    random_state : int, default=0
        Seed of the simulator and the boosting.
    verbose : int, default=0
        Progress goes to the ``skboostrange.experiments`` logger at level INFO when
        > 0 (DEBUG otherwise); without logging configured, INFO progress is printed
        to stderr.

    Returns
    -------
    report : ExperimentReport
        ``report.results`` holds ``summary`` (DataFrame: one row per detector),
        ``confusion`` (dict of 2x2 arrays, rows true person / no person, columns
        detected person / no person), ``contributions`` (Series), ``top_features``,
        ``data`` ("leg_tracker" or "simulated"), ``n_persons``, ``n_no_persons``, and
        the samples: ``segments`` (Segments), ``y`` (labels) and ``folds`` (the group
        of every segment for ``GroupKFold``); per boosted detector the out-of-fold
        ``predictions`` and ``scores`` (decision function) of every segment, and
        ``example``: the whole scans of fold 0 (the first positive bag, or the first
        simulated room) as ``segments``, their ``truth`` (annotated legs) and the
        ``detected`` labels of the AdaBoost T=100 model that held fold 0 out.

    References
    ----------
    .. [1] K. O. Arras, O. Martinez Mozos and W. Burgard, "Using boosted features for
       the detection of people in 2D range data", ICRA 2007.

    Examples
    --------
    >>> from skboostrange.experiments import run_people_experiment
    >>> report = run_people_experiment(simulated=True, quick=True)  # doctest: +SKIP
    >>> report.results["summary"].loc["AdaBoost T=100", "total_error_%"]  # doctest: +SKIP
    """
    t0 = time.perf_counter()
    home = None if simulated is True else get_data_home(data_home)
    if simulated is False and home is None:
        raise FileNotFoundError(
            "simulated=False but the recorded data was not found (set SKBOOSTRANGE_DATA).")
    use_real = home is not None and (home / "people" / "leg_tracker").is_dir()
    if simulated is False and not use_real:
        raise FileNotFoundError(f"no people/leg_tracker folder under {str(home)!r}.")
    no_rosbags = use_real and importlib.util.find_spec("rosbags") is None
    if no_rosbags:
        if simulated is False:
            raise ImportError(
                "Reading the leg_tracker bags needs the optional package 'rosbags': "
                "pip install 'skboostrange[ros]'.")
        use_real = False  # simulated=None: fall back to the simulator, and say so
    jd, radius = 0.15, 0.1
    n_folds = 6 if (use_real or not quick) else 3

    log = progress_logger("people", verbose)

    def samples(jump):
        if use_real:
            return _real_samples(home, quick, jump, radius, n_folds)
        return _simulated_samples(quick, random_state, jump, n_folds)

    segs, y, folds, example = samples(jd)
    log(f"{len(segs)} segments: {int(y.sum())} persons, {int((y == 0).sum())} others")

    def boost(T, features=None, class_weight="balanced"):
        # the paper's AdaBoost starts from equal total weight per class (1/2l, 1/2m)
        return lambda: Pipeline([
            ("features", SegmentFeatures(features=features)),
            ("boost", StumpAdaBoost(n_estimators=T, class_weight=class_weight,
                                   n_jobs=1, random_state=random_state))])

    all14 = list(SEGMENT_FEATURE_NAMES)
    no_motion = [f for f in all14 if f != "mean_speed"]
    no_jumps = [f for f in all14 if f not in ("jump_prev", "jump_next")]
    variants = {
        "AdaBoost T=10": boost(10),
        "AdaBoost T=100": boost(100),
        "AdaBoost T=100, uniform initial weights": boost(100, class_weight=None),
        "AdaBoost T=100, no motion (14)": boost(100, no_motion),
        "AdaBoost T=100, no jumps (4, 5)": boost(100, no_jumps),
        "AdaBoost T=100, no motion, no jumps": boost(
            100, [f for f in no_motion if f in no_jumps]),
    }
    confusion, rows, contributions = {}, {}, None
    predictions, scores = {}, {}
    for name, make in variants.items():
        pred, contrib, scores[name], models = _cross_validate(make, segs, y, folds,
                                                              n_folds)
        predictions[name] = pred
        confusion[name] = _confusion(y, pred)
        rows[name] = _rates(confusion[name])
        if name == "AdaBoost T=100":
            contributions = contrib.sort_values(ascending=False)
            fold_models = models
        log(f"{name}: total error {rows[name]['total_error_%']:.2f} %")

    # the hand-tuned detector on its own segmentation (jump distance 0.30 m), and on
    # the segments the boosted detectors see (same samples, same counts)
    hsegs, hy, _, _ = samples(0.30)
    hname = "heuristic (jump 0.30 m)"
    confusion[hname] = _confusion(hy, heuristic_people_detector(hsegs))
    rows[hname] = _rates(confusion[hname])
    same = f"heuristic on the {jd} m segments"
    confusion[same] = _confusion(y, heuristic_people_detector(segs))
    rows[same] = _rates(confusion[same])
    log(f"{hname}: total error {rows[hname]['total_error_%']:.2f} %")

    summary = pd.DataFrame(rows).T
    for name, vals in PAPER_RESULTS.items():
        summary.loc[name, list(vals)] = list(vals.values())
    summary.index.name = "detector"
    top = contributions.head(5)

    source = (f"real data: {_LEG_TRACKER_CITATION}; positives from "
              f"positive_{{1,2,3,4,6,7}}_extracted.bag (segments within {radius} m of "
              "/leg_cluster_positions), negatives from negative_2.bag (3 lasers)"
              if use_real else
              "simulated data: skboostrange.datasets.make_people_scans (legs walking in "
              "cluttered rooms; " + ("the 'rosbags' package needed to read the recorded "
                                     "bags is not installed)" if no_rosbags else
                                     "the recorded leg_tracker bags were not found)"))
    report = ExperimentReport("People detection with boosted features (Arras et al. 2007)")
    report.add("Data", f"{source}. {'Quick run (subset). ' if quick else ''}"
               f"{int(y.sum())} person segments and {int((y == 0).sum())} others, "
               f"jump distance {jd} m, {n_folds} folds leaving whole "
               f"{'bags' if use_real else 'rooms'} out.")
    report.add("Error rates (pooled over the folds) and the paper's numbers",
               summary.astype(float).round(4))
    for name in ("AdaBoost T=100", "AdaBoost T=10", hname):
        report.add(f"Confusion matrix: {name}", _confusion_frame(confusion[name]))
    report.add("Five best features (contribution ratio, AdaBoost T=100, mean over folds)",
               top.rename("contribution_ratio").to_frame())
    report.add("Motion and jump features",
               "Without the motion feature (14) the total error goes from "
               f"{rows['AdaBoost T=100']['total_error_%']:.2f} % to "
               f"{rows['AdaBoost T=100, no motion (14)']['total_error_%']:.2f} %; without "
               "the jump features (4, 5), which describe the background as much as the "
               "segment, to "
               f"{rows['AdaBoost T=100, no jumps (4, 5)']['total_error_%']:.2f} %.")
    lodo = _domain_transfer(home, use_real, quick, random_state)
    log(f"leave-one-domain-out: mean AP {lodo.loc['mean', 'average_precision']:.3f}, "
        f"worst {lodo.loc['worst', 'average_precision']:.3f}")
    report.add("Transfer to unseen lidars and recordings (leave one domain out)",
               "The shipped detector's configuration (skboostrange.pretrained, see its "
               "model card), trained on all domains but one and scored on the held-out "
               "one: each recording, and each simulated sensor model of PEOPLE_SENSORS. "
               f"A subsample (every {_LODO_SCAN_STEP[quick]}th real scan, "
               f"{_LODO_SIM_SCANS[quick]} scans per simulated sensor, "
               f"{_LODO_ROUNDS[quick]} rounds per stage): the figures scatter around the "
               "model card's by a few hundredths on the mean and more per domain, and a "
               "simulated sensor whose few scans hold only one class is not held out.")
    report.add("Leave-one-domain-out average precision, precision and recall",
               lodo.astype(float).round(4))
    report.results.update(summary=summary, confusion=confusion, contributions=contributions,
                          leave_one_domain_out=lodo,
                          top_features=list(top.index),
                          data="leg_tracker" if use_real else "simulated",
                          n_persons=int(y.sum()), n_no_persons=int((y == 0).sum()),
                          segments=segs, y=y, folds=folds,
                          predictions=predictions, scores=scores,
                          example=_example(example, jd, radius, use_real, fold_models),
                          seconds=time.perf_counter() - t0)
    log("done")
    return report
