"""The people simulator, the leg_tracker loader, the heuristic detector and the
people-detection experiment (quick mode)."""

import numpy as np
import pandas as pd
import pytest

from skboostrange.datasets import LEG_TRACKER_BAGS, load_leg_tracker, make_people_scans
from skboostrange.experiments import heuristic_people_detector, run_people_experiment
from skboostrange.features import SEGMENT_FEATURE_NAMES, segment_features
from skboostrange.ensemble import AutoContextClassifier, StumpAdaBoost
from skboostrange.scans import Segments, label_segments, segment_scans

needs_rosbags = pytest.mark.needs_rosbags  # skipped without rosbags (conftest.py)


def test_simulator_shapes_and_determinism():
    a = make_people_scans(n_scans=30, n_beams=300, n_sequences=3, random_state=4)
    b = make_people_scans(n_scans=30, n_beams=300, n_sequences=3, random_state=4)
    np.testing.assert_array_equal(a.ranges, b.ranges)
    assert a.ranges.shape == (30, 300) and a.beam_labels.shape == (30, 300)
    assert sorted(set(a.sequence.tolist())) == [0, 1, 2]
    assert np.bincount(a.sequence).tolist() == [10, 10, 10]
    assert a.n_beams * a.angle_increment == pytest.approx(1.5 * np.pi)
    assert np.all(np.diff(a.timestamps) > 0)
    valid = a.valid_mask()
    assert np.all(a.beam_labels[~valid] == 0)  # no-returns are never leg beams
    assert a.beam_labels.sum() > 0


def test_simulated_legs_are_small_circles():
    scans = make_people_scans(n_scans=60, random_state=1, noise=0.002, dropout=0.0)
    segs = segment_scans(scans)
    y = label_segments(segs, beam_labels=scans.beam_labels)
    X = pd.DataFrame(segment_features(segs), columns=SEGMENT_FEATURE_NAMES)
    legs = X[(y == 1) & (X["n_points"] >= 8)]
    assert len(legs) > 20
    # fitted radius ~ the simulated leg radii (0.045-0.07 m), clearly below the walls'
    assert 0.035 < legs["radius"].median() < 0.08
    assert legs["width"].median() < 0.16
    assert X.loc[y == 0, "width"].median() > legs["width"].median()
    # annotations (centroids of the visible leg points) label the same segments
    y_ann = label_segments(segs, radius=0.1)
    single = (y == 1) & (X["width"].to_numpy() < 0.16)  # one leg, not a merged pair
    assert np.mean(y_ann[single] == 1) > 0.9


def test_simulator_errors():
    with pytest.raises(ValueError, match="n_scans"):
        make_people_scans(n_scans=0)
    with pytest.raises(ValueError, match="fov"):
        make_people_scans(n_scans=5, fov=7.0)
    with pytest.raises(ValueError, match="n_sequences"):
        make_people_scans(n_scans=2, n_sequences=3)


def _toy_segments(widths, n, motion):
    """One straight segment per entry, at 2 m, with a given width and motion."""
    polys, prev = [], []
    for w, k, mv in zip(widths, n, motion):
        y = np.linspace(-w / 2, w / 2, k)
        p = np.column_stack([np.full(k, 2.0), y])
        polys.append(p)
        prev.append(np.hypot(*p.T) + mv)
    counts = np.array([len(p) for p in polys])
    pts = np.concatenate(polys)
    m = len(polys)
    return Segments(points=pts, offsets=np.r_[0, np.cumsum(counts)],
                    scan_index=np.zeros(m, int), first_beam=np.zeros(m, int),
                    last_beam=counts - 1, ranges=np.hypot(*pts.T),
                    beams=np.concatenate([np.arange(k) for k in counts]),
                    prev_scan_ranges=np.concatenate(prev), prev_range=np.full(m, 5.0),
                    next_range=np.full(m, 5.0), dt=np.full(m, 0.1))


def test_heuristic_detector_rules():
    segs = _toy_segments(widths=[0.2, 0.2, 0.02, 0.8, 0.2, 0.2],
                         n=[6, 3, 6, 6, 6, 6],
                         motion=[0.05, 0.05, 0.05, 0.05, 0.0, -0.03])
    # moving leg-sized: yes; too few points, too narrow, too wide, static: no;
    # motion is the absolute range change, so moving away counts too
    assert heuristic_people_detector(segs).tolist() == [1, 0, 0, 0, 0, 1]
    assert heuristic_people_detector(segs, min_motion=0.04).tolist() == [1, 0, 0, 0, 0, 0]
    with pytest.raises(TypeError, match="Segments"):
        heuristic_people_detector(np.zeros((2, 14)))


def _check_report(report, data):
    res = report.results
    assert res["data"] == data
    summary = res["summary"]
    for name in ("AdaBoost T=10", "AdaBoost T=100", "AdaBoost T=100, no motion (14)",
                 "AdaBoost T=100, no jumps (4, 5)", "heuristic (jump 0.30 m)",
                 "AdaBoost (paper)", "heuristic (paper)"):
        assert name in summary.index
    for name, cm in res["confusion"].items():
        (tp, fn), (fp, tn) = cm
        row = summary.loc[name]
        assert row["n_persons"] == tp + fn and row["n_no_persons"] == fp + tn
        assert row["false_negatives_%"] == pytest.approx(100 * fn / (tp + fn))
        assert row["false_positives_%"] == pytest.approx(100 * fp / (fp + tn))
        assert row["total_error_%"] == pytest.approx(100 * (fn + fp) / cm.sum())
        assert row["recall"] == pytest.approx(1 - row["false_negatives_%"] / 100)
        if tp + fp:
            assert row["precision"] == pytest.approx(tp / (tp + fp))
    n_pos, n_neg = res["n_persons"], res["n_no_persons"]
    for name in res["confusion"]:
        if name != "heuristic (jump 0.30 m)":  # the others share the samples
            assert res["confusion"][name].sum() == n_pos + n_neg
    assert len(res["top_features"]) == 5
    assert set(res["top_features"]) <= set(SEGMENT_FEATURE_NAMES)
    assert res["contributions"].sum() == pytest.approx(1.0)
    # the boosted detector beats the hand-tuned one (as in the paper)
    assert (summary.loc["AdaBoost T=100", "total_error_%"]
            < summary.loc["heuristic (jump 0.30 m)", "total_error_%"])
    text = str(report)
    assert "Confusion matrix" in text and "paper" in text
    # leave-one-domain-out section: one row per held-out domain, then mean and worst
    lodo = res["leave_one_domain_out"]
    assert list(lodo.index[-2:]) == ["mean", "worst"]
    per = lodo.drop(index=["mean", "worst"])
    assert all(d.startswith("sim:") for d in per.index) == (data == "simulated")
    if data == "leg_tracker":
        assert {f"positive_{i}" for i in (1, 2, 3, 4, 6, 7)} <= set(per.index)
    for col in ("average_precision", "precision", "recall"):
        assert lodo.loc["mean", col] == pytest.approx(per[col].mean())
        assert lodo.loc["worst", col] == pytest.approx(per[col].min())
        assert per[col].between(0, 1).all()
    assert "leave one domain out" in text


def test_experiment_quick_simulated():
    report = run_people_experiment(simulated=True, quick=True, random_state=0)
    _check_report(report, "simulated")
    assert "simulated" in report.sections[0][1]
    # one held-out domain recomputed by hand: train on the others, score it
    from sklearn.metrics import average_precision_score

    from skboostrange.experiments._people import (_LODO_ROUNDS, _LODO_SCAN_STEP,
                                                  _LODO_SIM_SCANS)
    from skboostrange.pretrained import _train_people as tp
    segs, y, domains, testable = tp.people_domains(
        real=False, n_sim_scans=_LODO_SIM_SCANS[True], scan_step=_LODO_SCAN_STEP[True],
        random_state=0)
    held = testable[0]
    w = tp.domain_weights(y, domains, tp.SIM_SHARE)
    tr = domains != held
    m = tp.make_people_model(n_estimators=_LODO_ROUNDS[True])
    assert isinstance(m, AutoContextClassifier)  # the shipped learner
    m.fit(segs[tr], y[tr], sample_weight=w[tr], groups=domains[tr])
    ap = average_precision_score(y[~tr], m.predict_proba(segs[~tr])[:, 1])
    lodo = report.results["leave_one_domain_out"]
    assert lodo.loc[held, "average_precision"] == pytest.approx(ap)
    assert lodo.loc[held, "n_test"] == (~tr).sum()


@needs_rosbags
def test_experiment_quick_real(shared_data):
    report = run_people_experiment(shared_data, simulated=False, quick=True)
    _check_report(report, "leg_tracker")
    assert "Leigh" in report.sections[0][1]  # the data source is cited
    assert report.results["n_persons"] > 300


@needs_rosbags
def test_load_leg_tracker(shared_data):
    data = load_leg_tracker(shared_data, bags=["positive_2", "negative_2"], max_scans=20)
    assert data.names == ["positive_2", "negative_2:/left_scan", "negative_2:/right_scan",
                          "negative_2:/rear_scan"]
    assert data.positive.tolist() == [True, False, False, False]
    assert all(s.n_scans == 20 and s.n_beams == 768 for s in data.scans)
    assert data.scans[0].annotations is not None and data.scans[1].annotations is None
    with pytest.raises(ValueError, match="unknown"):
        load_leg_tracker(shared_data, bags=["positive_5"])
    assert set(LEG_TRACKER_BAGS) == {"positive_1", "positive_2", "positive_3", "positive_4",
                                     "positive_6", "positive_7", "negative_2"}


@needs_rosbags
def test_positive_bag_labels_match_annotations(shared_data):
    data = load_leg_tracker(shared_data, bags=["positive_1"], max_scans=100)
    scans = data.scans[0]
    segs = segment_scans(scans)
    y = label_segments(segs, radius=0.1)
    n_ann = sum(len(a) for a in scans.annotations)
    # nearly every annotated leg cluster is matched by one segment of our segmentation
    assert 0.85 * n_ann <= y.sum() <= n_ann


def test_people_simulator_ceiling():
    from sklearn.dummy import DummyClassifier
    from sklearn.metrics import average_precision_score
    from sklearn.model_selection import GroupKFold

    from skboostrange.pretrained import people_simulator_ceiling
    from skboostrange.pretrained import _train_people as tp

    learners = {"constant": DummyClassifier(strategy="constant", constant=1),
                "stumps": StumpAdaBoost(n_estimators=10, class_weight="balanced",
                                        random_state=0)}
    table = people_simulator_ceiling(["hokuyo_86deg", "sick_180_1deg"], n_scans=40,
                                     n_sequences=4, n_splits=2, learners=learners,
                                     random_state=3)
    assert list(table.index) == ["hokuyo_86deg", "sick_180_1deg", "mean", "worst"]
    sensors = table.iloc[:2]
    # a constant score ranks nothing: its average precision is the share of legs
    assert np.allclose(sensors["constant"], sensors["n_legs"] / sensors["n_segments"])
    assert table.loc["mean", "stumps"] == pytest.approx(sensors["stumps"].mean())
    assert table.loc["worst", "stumps"] == pytest.approx(sensors["stumps"].min())
    # the second sensor recomputed by hand from the same draw
    rng = np.random.RandomState(3)
    rng.randint(2**31 - 1)
    scans = make_people_scans(n_scans=40, n_sequences=4, sensor="sick_180_1deg",
                              randomize=True, max_people=5,
                              random_state=rng.randint(2**31 - 1))
    segs = segment_scans(scans)
    y = label_segments(segs, beam_labels=scans.beam_labels)
    X = tp.make_people_model(learner="trees")[0].fit(segs).transform(segs)
    scores = np.zeros(len(y))
    for tr, te in GroupKFold(2).split(X, y, scans.sequence[segs.scan_index]):
        m = StumpAdaBoost(n_estimators=10, class_weight="balanced", random_state=0)
        scores[te] = m.fit(X[tr], y[tr]).predict_proba(X[te])[:, 1]
    assert table.loc["sick_180_1deg", "n_segments"] == len(y)
    assert table.loc["sick_180_1deg", "stumps"] == pytest.approx(
        average_precision_score(y, scores))
    with pytest.raises(ValueError, match="sensors: unknown sensor"):
        people_simulator_ceiling(["velodyne"])
