"""Every estimator and transformer round-trips through skops, trusting only our types."""

import numpy as np
import pandas as pd
import pytest
from sklearn.datasets import load_iris
from sklearn.pipeline import make_pipeline

import skboostrange as sb

sio = pytest.importorskip("skops.io")

TRUSTED_ROOTS = ("skboostrange", "sklearn", "numpy")


def _round_trip(obj):
    data = sio.dumps(obj)
    untrusted = sio.get_untrusted_types(data=data)
    foreign = [t for t in untrusted if t.split(".")[0] not in TRUSTED_ROOTS]
    assert foreign == []
    return sio.loads(data, trusted=untrusted)


def _iris(binary):
    X, y = load_iris(return_X_y=True)
    return X, ((y > 0).astype(int) if binary else y)


@pytest.mark.parametrize("est, binary", [
    (sb.StumpAdaBoost(n_estimators=8), False),
    (sb.StumpAdaBoost(n_estimators=8, algorithm="real"), True),
    (sb.StumpAdaBoost(n_estimators=8, algorithm="gentle"), True),
    (sb.ViolaJonesBoost(n_estimators=8), True),
    (sb.GentleTreeBoost(n_estimators=8, min_samples_leaf=5), True),
    (sb.GentleTreeBoost(n_estimators=8, min_samples_leaf=5), False),
    (sb.AdaBoostM2(n_estimators=8), False),
    (sb.SequentialDecisionList(sb.StumpAdaBoost(n_estimators=8)), False),
], ids=lambda e: type(e).__name__ if not isinstance(e, bool) else "")
def test_estimators(est, binary):
    X, y = _iris(binary)
    est.fit(X, y)
    back = _round_trip(est)
    np.testing.assert_array_equal(back.predict_proba(X), est.predict_proba(X))
    if hasattr(est, "order_scores_"):
        assert back.order_scores_ == est.order_scores_
        assert all(isinstance(k, tuple) for k in back.order_scores_)
        np.testing.assert_array_equal(back.order_, est.order_)


def test_transformers():
    scans = sb.make_people_scans(n_scans=6, n_sequences=1, random_state=0)
    segs = sb.segment_scans(scans)
    seg = sb.SegmentFeatures().fit(segs)
    np.testing.assert_array_equal(_round_trip(seg).transform(segs), seg.transform(segs))

    plan = sb.make_floor_plan(random_state=0)
    pscans = plan.labelled_scans(stride=20, n_beams=90)
    place = sb.PlaceScanFeatures(n_fourier=20).fit(pscans)
    np.testing.assert_array_equal(_round_trip(place).transform(pscans),
                                  place.transform(pscans))

    frame = sb.make_leader_tracks(n_runs=2, random_state=0)
    lead = sb.LeaderTrackFeatures().fit(frame)
    pd.testing.assert_frame_equal(
        pd.DataFrame(_round_trip(lead).transform(frame)), pd.DataFrame(lead.transform(frame)))


def test_a_pipeline_of_both():
    scans = sb.make_people_scans(n_scans=20, n_sequences=2, random_state=1)
    segs = sb.segment_scans(scans)
    y = sb.label_segments(segs)
    model = make_pipeline(sb.SegmentFeatures(), sb.StumpAdaBoost(n_estimators=10))
    model.fit(segs, y)
    np.testing.assert_array_equal(_round_trip(model).decision_function(segs),
                                  model.decision_function(segs))
