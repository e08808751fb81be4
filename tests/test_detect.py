"""detect_people, iter_detect_people and PeopleDetector."""

import numpy as np
import pandas as pd
import pytest
from sklearn.pipeline import Pipeline

from skboostrange._detect import PeopleDetector, detect_people, iter_detect_people
from skboostrange.datasets import make_people_scans
from skboostrange.ensemble import StumpAdaBoost
from skboostrange.features import SegmentFeatures
from skboostrange.scans import label_segments, segment_scans

COLUMNS = ["scan", "time", "x", "y", "score", "segment"]


@pytest.fixture(scope="module")
def scans():
    return make_people_scans(n_scans=30, n_sequences=1, sensor="leg_tracker",
                             random_state=0)


@pytest.fixture(scope="module")
def training():
    train = make_people_scans(n_scans=60, n_sequences=3, sensor="leg_tracker",
                              random_state=1)
    segs = segment_scans(train)
    return segs, label_segments(segs, beam_labels=train.beam_labels)


@pytest.fixture(scope="module")
def model(training):
    segs, y = training
    return Pipeline([("f", SegmentFeatures(features=["n_points", "width", "radius",
                                                     "std", "mean_speed"])),
                     ("b", StumpAdaBoost(n_estimators=20, random_state=0))]).fit(segs, y)


def test_detections_match_the_model_on_the_segments(scans, model):
    det = detect_people(scans, model=model)
    assert list(det.columns) == COLUMNS
    segs = segment_scans(scans)
    p = model.predict_proba(segs)[:, 1]
    expected = np.flatnonzero(p >= 0.5)
    np.testing.assert_array_equal(det["segment"].to_numpy(), expected)
    np.testing.assert_allclose(det["score"].to_numpy(), p[expected])
    np.testing.assert_allclose(det[["x", "y"]].to_numpy(), segs.centroids[expected])
    np.testing.assert_array_equal(det["scan"].to_numpy(), segs.scan_index[expected])
    np.testing.assert_allclose(det["time"].to_numpy(),
                               scans.timestamps[segs.scan_index[expected]])
    # the model's predict is the default threshold
    np.testing.assert_array_equal(np.flatnonzero(model.predict(segs) == 1), expected)


def test_threshold(scans, model):
    lo = detect_people(scans, model=model, threshold=0.0)
    hi = detect_people(scans, model=model, threshold=0.9)
    assert len(lo) == len(segment_scans(scans))
    assert len(hi) <= len(detect_people(scans, model=model)) <= len(lo)
    assert (hi["score"] >= 0.9).all()
    with pytest.raises(ValueError, match="threshold"):
        detect_people(scans, model=model, threshold="high")
    # probabilities: a threshold outside [0, 1] would detect nothing or everything
    for bad in (-0.1, 1.5, np.inf):
        with pytest.raises(ValueError, match=r"threshold must be in \[0, 1\]"):
            detect_people(scans, model=model, threshold=bad)
    assert (detect_people(scans, model=model, threshold=1.0)["score"] == 1.0).all()


def _streamed(scans, model, cuts):
    """The frames of iter_detect_people over ``scans`` cut at ``cuts``, and joined."""
    frames = list(iter_detect_people([scans[a:b] for a, b in zip(cuts, cuts[1:])],
                                     model=model, threshold=0.0))
    return frames, pd.concat(frames, ignore_index=True)


def test_stream_equals_one_batch(scans, model):
    # the previous scan is carried across batches: same scores as one batch
    whole = detect_people(scans, model=model, threshold=0.0)
    frames, joined = _streamed(scans, model, [0, 7, 8, 20, 30])
    np.testing.assert_array_equal(joined["scan"], whole["scan"])
    np.testing.assert_allclose(joined["score"], whole["score"])
    np.testing.assert_allclose(joined[["x", "y"]], whole[["x", "y"]])
    # without carrying the previous scan, the first scan of a batch has no motion
    alone = detect_people(scans[7:8], model=model, threshold=0.0)
    carried = detect_people(scans[7:8], model=model, threshold=0.0, previous=scans[:7])
    np.testing.assert_allclose(carried["score"], frames[1]["score"])
    assert not np.allclose(alone["score"], carried["score"])


@pytest.fixture(scope="module", params=[2, 3], ids=["two stages", "three stages"])
def temporal_model(training, request):
    from skboostrange.ensemble import AutoContextClassifier, GentleTreeBoost
    segs, y = training
    return AutoContextClassifier(estimator=GentleTreeBoost(n_estimators=10, random_state=0),
                                 cv=2, temporal_lags=(1, 3),
                                 n_stages=request.param).fit(segs, y)


def test_stream_equals_one_batch_with_temporal_context(scans, temporal_model):
    # the model reads the scores of the scans 1 and 3 back (with three stages, the
    # second stage's, which read the first stage's 1 and 3 scans further back): the
    # detector carries those scans (and the predecessor of the first of them)
    # across batches
    assert temporal_model.n_scans_back_ == 3 * (temporal_model.n_stages - 1)
    whole = detect_people(scans, model=temporal_model, threshold=0.0)
    np.testing.assert_array_equal(whole["score"],
                                  temporal_model.predict_proba(segment_scans(scans))[:, 1])
    for cuts in ([0, 1, 2, 3, 4, 5, 30], [0, 7, 8, 20, 30], list(range(31))):
        frames, joined = _streamed(scans, temporal_model, cuts)
        np.testing.assert_array_equal(joined["scan"], whole["scan"])
        np.testing.assert_array_equal(joined["score"], whole["score"])
        np.testing.assert_array_equal(joined[["x", "y"]], whole[["x", "y"]])
        # "segment" indexes each batch's own segments
        for f, a, b in zip(frames, cuts, cuts[1:]):
            segs = segment_scans(scans[a:b])
            np.testing.assert_allclose(f[["x", "y"]], segs.centroids[f["segment"]])
    carried = detect_people(scans[9:12], model=temporal_model, threshold=0.0,
                            previous=scans[:9])
    np.testing.assert_array_equal(carried["score"], whole["score"][whole["scan"].between(9, 11)])
    # another sequence in the next batch: nothing is carried over
    other = make_people_scans(n_scans=5, n_sequences=1, sensor="leg_tracker",
                              random_state=4)
    other.sequence[:] = 7
    det = PeopleDetector(temporal_model, threshold=0.0)
    det.update(scans)
    np.testing.assert_array_equal(det.update(other)["score"],
                                  detect_people(other, model=temporal_model,
                                                threshold=0.0)["score"])


def test_detector_object(scans, model):
    det = PeopleDetector(model)
    a = det.update(scans[:10])
    b = det.update(scans[10:])
    assert det.n_scans_seen_ == 30
    assert a["scan"].max() < 10 <= b["scan"].min()
    det.reset()
    assert det.n_scans_seen_ == 0


def test_empty_batch(scans, model):
    for det in (detect_people(scans[:0], model=model),
                PeopleDetector(model).update(scans[:0])):
        assert list(det.columns) == COLUMNS and len(det) == 0
        assert det["scan"].dtype == np.int64 and det["score"].dtype == np.float64
    # scans without any segment
    empty = make_people_scans(n_scans=2, n_sequences=1, random_state=0)
    empty.ranges[:] = np.inf
    assert len(detect_people(empty, model=model)) == 0


def test_bad_model_file_is_named(tmp_path):
    bad = tmp_path / "broken.skops"
    bad.write_bytes(b"not a model")
    with pytest.raises(ValueError, match="broken.skops"):
        detect_people(make_people_scans(n_scans=2, n_sequences=1), model=bad)
    with pytest.raises(ValueError, match="missing.skops"):
        detect_people(make_people_scans(n_scans=2, n_sequences=1),
                      model=str(tmp_path / "missing.skops"))
    with pytest.raises(TypeError, match="model"):
        detect_people(make_people_scans(n_scans=2, n_sequences=1), model=3)


def test_default_model_detects_people():
    pytest.importorskip("skops")
    scans = make_people_scans(n_scans=20, n_sequences=2, sensor="sick_270_05deg",
                              random_state=3)
    det = detect_people(scans)
    assert list(det.columns) == COLUMNS
    from skboostrange.pretrained._train_people import shipped_threshold
    assert (det["score"] >= shipped_threshold()).all()
    # a model passed explicitly keeps its own threshold too
    from skboostrange.pretrained import load_pretrained
    again = detect_people(scans, model=load_pretrained("people"))
    np.testing.assert_array_equal(again["segment"], det["segment"])
    segs = segment_scans(scans)
    y = label_segments(segs, beam_labels=scans.beam_labels)
    hit = det["segment"].to_numpy()
    # detections are people far more often than a random pick of segments
    assert len(hit) > 0 and y[hit].mean() > 2 * y.mean()


def test_a_shipped_model_by_name():
    pytest.importorskip("skops")
    from skboostrange.pretrained import load_pretrained
    from skboostrange.pretrained._train_people import shipped_threshold

    scans = make_people_scans(n_scans=10, n_sequences=1, sensor="hokuyo_utm30",
                              random_state=4)
    fast = load_pretrained("people_fast")
    det = detect_people(scans, model="people_fast")
    segs = segment_scans(scans)
    p = fast.predict_proba(segs)[:, 1]
    np.testing.assert_array_equal(det["segment"],
                                  np.flatnonzero(p >= shipped_threshold("people_fast")))
    np.testing.assert_allclose(det["score"], p[det["segment"]])
    # a name is loaded once per process, as the default is
    from skboostrange._detect import _resolve_model

    assert _resolve_model("people_fast") is _resolve_model("people_fast")
    assert _resolve_model(None) is _resolve_model("people")
    assert _resolve_model("people") is not _resolve_model("people_fast")
    # a name that is not a shipped people model is named with the ones there are
    with pytest.raises(ValueError, match="'places' is neither a model file nor a "
                                         "shipped people model .people, people_fast."):
        detect_people(scans, model="places")
    # the other tasks' shipped models, passed by mistake, are named as such
    from skboostrange import load_pretrained

    for task in ("places", "leader"):
        with pytest.raises(ValueError, match=f"model is a {task.rstrip('s')} model"):
            detect_people(scans, model=load_pretrained(task))


# -- lidars finer than the training sensors: every k-th beam --------------------------


def test_beam_step_for_closed_form():
    from skboostrange._detect import beam_step_for

    deg = np.radians
    # the smallest k with k * spacing >= 0.25 degrees, whichever way the beams count
    for spacing, k in ((1.0, 1), (0.25, 1), (0.2499999999, 1), (0.24, 2), (0.17, 2),
                       (0.125, 2), (0.1, 3), (0.05, 5), (0.01, 25)):
        assert beam_step_for(deg(spacing)) == k
        assert beam_step_for(-deg(spacing)) == k
    # the 2160 beams of a 270-degree lidar, as LaserScans stores them
    assert beam_step_for(np.radians(270.0) / 2160) == 2
    for bad in (0.0, np.nan, np.inf):
        with pytest.raises(ValueError, match="angle_increment"):
            beam_step_for(bad)


def _fine_scans(n_beams, fov_deg, n_scans=12, seed=5):
    return make_people_scans(n_scans=n_scans, n_sequences=1, n_beams=n_beams,
                             fov=np.radians(fov_deg), range_max=12.0, randomize=True,
                             random_state=seed)


def test_thin_beams_partial_and_full_circle():
    from skboostrange._detect import thin_beams

    s = _fine_scans(2701, 270.0, n_scans=3)
    t = thin_beams(s, 3)
    # a partial scan: beams 0, 3, 6, ... with their labels, the rest unchanged
    assert t.n_beams == 901
    np.testing.assert_array_equal(t.ranges, s.ranges[:, ::3])
    np.testing.assert_array_equal(t.beam_labels, s.beam_labels[:, ::3])
    assert t.angle_min == s.angle_min
    assert t.angle_increment == pytest.approx(3 * s.angle_increment)
    np.testing.assert_array_equal(t.timestamps, s.timestamps)
    assert thin_beams(s, 1) is s
    # a full circle stays one, whether or not the step divides the beams
    c = _fine_scans(3600, 360.0, n_scans=2)
    assert c.is_full_circle
    t = thin_beams(c, 3)
    assert t.n_beams == 1200 and t.is_full_circle
    np.testing.assert_array_equal(t.ranges, c.ranges[:, ::3])
    c = _fine_scans(1001, 360.0, n_scans=2)
    t = thin_beams(c, 2)
    assert t.n_beams == round(1001 / 2) and t.is_full_circle
    assert t.n_beams * abs(t.angle_increment) == pytest.approx(
        c.n_beams * abs(c.angle_increment))
    # every new beam is the old beam nearest in angle
    old = c.angle_min + c.angle_increment * np.arange(c.n_beams)
    new = t.angle_min + t.angle_increment * np.arange(t.n_beams)
    nearest = np.abs(new[:, None] - old[None, :]).argmin(axis=1)
    np.testing.assert_array_equal(t.ranges, c.ranges[:, nearest])


def test_fine_lidar_is_thinned_by_default(model):
    from skboostrange._detect import thin_beams

    fine = _fine_scans(2700, 270.0)                 # 0.1 degrees: every 3rd beam
    det = PeopleDetector(model, threshold=0.0)
    got = det.update(fine)
    assert det.beam_step_ == 3
    thinned = thin_beams(fine, 3)
    ref = detect_people(thinned, model=model, threshold=0.0, beam_step=1)
    pd.testing.assert_frame_equal(got, ref)
    segs = segment_scans(thinned)
    np.testing.assert_array_equal(got["score"], model.predict_proba(segs)[:, 1])
    # beam_step=1: every beam, as the model scores them itself
    every = detect_people(fine, model=model, threshold=0.0, beam_step=1)
    np.testing.assert_array_equal(every["score"],
                                  model.predict_proba(segment_scans(fine))[:, 1])
    assert len(every) > len(got)
    # an explicit step is used as given
    two = PeopleDetector(model, threshold=0.0, beam_step=2)
    pd.testing.assert_frame_equal(two.update(fine),
                                  detect_people(thin_beams(fine, 2), model=model,
                                                threshold=0.0, beam_step=1))
    assert two.beam_step_ == 2


def test_coarse_lidar_is_not_thinned(scans, model):
    # the 768-beam, 0.35-degree leg_tracker geometry: auto keeps every beam
    det = PeopleDetector(model, threshold=0.0)
    pd.testing.assert_frame_equal(det.update(scans),
                                  detect_people(scans, model=model, threshold=0.0,
                                                beam_step=1))
    assert det.beam_step_ == 1


def test_thinned_stream_equals_one_batch(temporal_model):
    fine = _fine_scans(2160, 270.0, n_scans=10)     # 0.125 degrees: every 2nd beam
    whole = detect_people(fine, model=temporal_model, threshold=0.0)
    frames, joined = _streamed(fine, temporal_model, [0, 1, 4, 5, 10])
    np.testing.assert_array_equal(joined["scan"], whole["scan"])
    np.testing.assert_array_equal(joined["score"], whole["score"])
    carried = detect_people(fine[5:], model=temporal_model, threshold=0.0,
                            previous=fine[:5])
    np.testing.assert_array_equal(carried["score"], whole["score"][whole["scan"] >= 5])


@pytest.mark.parametrize("bad", [0, -1, 1.5, True, "none", None])
def test_bad_beam_step_is_named(model, bad):
    with pytest.raises(ValueError, match="beam_step"):
        PeopleDetector(model, beam_step=bad)
    with pytest.raises(ValueError, match="beam_step"):
        detect_people(_fine_scans(100, 90.0, n_scans=1), model=model, beam_step=bad)


@pytest.mark.needs_rosbags
def test_train_from_bags_thins_as_the_detector(shared_data, monkeypatch):
    # A bag's scans upsampled three times (nearest beams, 0.117 degrees) and thinned
    # by the detector's rule (auto: every 3rd beam) are the bag's own scans again, so
    # training on them must give the model trained on the original bag; with every
    # beam kept (beam_step=1) it must not.
    import skboostrange.scans as scans_module
    from skboostrange._detect import beam_step_for
    from skboostrange.pretrained._train_people import train_from_bags

    bags = shared_data / "people" / "leg_tracker"
    read = scans_module.read_rosbag

    def upsampled(path, *args, **kwargs):
        s = read(path, *args, **kwargs)
        return s.resample(3 * s.n_beams - 2, angle_min=s.angle_min,
                          angle_increment=s.angle_increment / 3)

    kw = dict(negatives=[bags / "negative_2.bag"], n_estimators=10, cv=2)
    bag = bags / "positive_2_extracted.bag"
    plain = train_from_bags([bag], **kw)
    monkeypatch.setattr(scans_module, "read_rosbag", upsampled)
    assert beam_step_for(read(bag).angle_increment / 3) == 3
    auto = train_from_bags([bag], **kw)
    every = train_from_bags([bag], beam_step=1, **kw)
    pd.testing.assert_frame_equal(auto, plain)
    assert every.loc["all", "segments"] > plain.loc["all", "segments"]
    with pytest.raises(ValueError, match="beam_step"):
        train_from_bags([bag], beam_step=0, **kw)


class _MarginOnly:
    """A fitted model with decision_function and no predict_proba."""

    def __init__(self, model):
        self.model = model

    def decision_function(self, segments):
        return self.model.decision_function(segments)


def test_a_model_without_probabilities_takes_any_threshold(scans, model):
    margin = _MarginOnly(model)
    f = model.decision_function(segment_scans(scans))
    for t in (-5.0, 0.0, 2.0):
        det = detect_people(scans, model=margin, threshold=t)
        np.testing.assert_array_equal(det["segment"], np.flatnonzero(f >= t))
        np.testing.assert_allclose(det["score"], f[f >= t])
    assert PeopleDetector(margin).threshold_ == 0.0
