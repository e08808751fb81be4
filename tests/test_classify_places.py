"""classify_places: a recording's scans brought to a place model's beams and labelled."""

import numpy as np
import pandas as pd
import pytest
from sklearn.dummy import DummyClassifier
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler

from skboostrange import (LaserScans, classify_places, iter_classify_places,
                          load_pretrained, make_floor_plan)


@pytest.fixture(scope="module")
def plan_scans():
    """Full-circle scans of a generated building, 720 beams (0.5 degrees), with random
    headings so that the front half of each scan differs from the map's axes."""
    plan = make_floor_plan(n_rooms=5, random_state=4)
    poses = plan.sample_poses("stride", stride=14)
    poses[:, 2] = np.random.RandomState(0).uniform(-np.pi, np.pi, len(poses))
    scans = plan.simulate_scans(poses, n_beams=720, max_range=30.0)
    labels = plan.labels_at(poses).astype(str)
    return scans, labels


@pytest.fixture(scope="module")
def places():
    return load_pretrained("places")


@pytest.fixture(scope="module")
def places180():
    return load_pretrained("places180")


def test_full_circle_is_every_second_beam_for_places(plan_scans, places):
    scans, labels = plan_scans
    got = classify_places(scans)
    # the model's 360 beams at -180, -179, ... degrees are beams 0, 2, 4, ... here
    ref = places.predict_proba(scans.ranges[:, ::2])
    cols = [f"proba_{c}" for c in places.classes_]
    np.testing.assert_allclose(got[cols].to_numpy(), ref)
    np.testing.assert_array_equal(got["label"], places.classes_[ref.argmax(axis=1)])
    # and the model is right on most poses of a building it never saw
    assert np.mean(got["label"].to_numpy() == labels) > 0.8


def test_a_clockwise_or_rotated_scan_is_the_same_scan(plan_scans):
    scans, _ = plan_scans
    inc = scans.angle_increment
    cw = LaserScans(scans.ranges[:, ::-1], angle_min=scans.angle_min + 719 * inc,
                    angle_increment=-inc, range_max=30.0)
    a, b = classify_places(scans), classify_places(cw)
    pd.testing.assert_frame_equal(a.drop(columns=["x", "y", "theta"]), b)
    # a lidar whose beam 0 looks forward (angle_min 0, as many 360-degree ones)
    ahead = LaserScans(np.roll(scans.ranges, -360, axis=1), angle_min=0.0,
                       angle_increment=inc, range_max=30.0)
    pd.testing.assert_frame_equal(classify_places(ahead), b)


def test_a_full_circle_with_its_first_direction_repeated_goes_to_places(plan_scans,
                                                                       places):
    # a Gazebo ray sensor from -pi to pi with 721 samples: beam 720 looks where beam 0
    # does, so the increment is 2 pi / 720 and the scan is the 720 beams plus a copy
    scans, _ = plan_scans
    r = np.hstack([scans.ranges, scans.ranges[:, :1]])
    inclusive = LaserScans(r, angle_min=-np.pi, angle_increment=2 * np.pi / 720,
                           range_max=30.0)
    assert inclusive.is_full_circle
    got = classify_places(inclusive)
    ref = places.predict_proba(scans.ranges[:, ::2])
    np.testing.assert_allclose(got[[f"proba_{c}" for c in places.classes_]], ref)


def test_a_270_degree_lidar_goes_to_places180(plan_scans, places180):
    scans, _ = plan_scans
    # beams from -135 to 134.5 degrees: the 540 middle beams of the full scans
    part = LaserScans(scans.ranges[:, 90:630], angle_min=-0.75 * np.pi,
                      angle_increment=scans.angle_increment, range_max=30.0)
    got = classify_places(part)
    # places180 reads -90 ... 89.5 degrees, 0.5 degrees apart: beams 90 ... 449 here
    ref = places180.predict_proba(part.ranges[:, 90:450])
    cols = [f"proba_{c}" for c in places180.classes_]
    np.testing.assert_allclose(got[cols].to_numpy(), ref)
    # the same with the shipped model named, and with the model object
    pd.testing.assert_frame_equal(classify_places(part, "places180"), got)
    pd.testing.assert_frame_equal(classify_places(part, places180), got)


def test_a_coarser_front_laser_repeats_its_beams(plan_scans, places180):
    scans, _ = plan_scans
    # 180 beams of 1 degree from -90 degrees (the intel log's laser)
    one = LaserScans(scans.ranges[:, 180:540:2], angle_min=-0.5 * np.pi,
                     angle_increment=np.pi / 180, range_max=30.0)
    ref = places180.predict_proba(np.repeat(one.ranges, 2, axis=1))
    got = classify_places(one)
    np.testing.assert_allclose(got[[f"proba_{c}" for c in places180.classes_]], ref)


def test_fields_of_view_the_model_cannot_see(plan_scans):
    scans, _ = plan_scans
    narrow = LaserScans(scans.ranges[:, 270:450], angle_min=-0.25 * np.pi,
                        angle_increment=scans.angle_increment)   # 90 degrees
    with pytest.raises(ValueError, match=r"-45\.0 to 44\.5 degrees.*front half"):
        classify_places(narrow)
    half = LaserScans(scans.ranges[:, 180:540], angle_min=-0.5 * np.pi,
                      angle_increment=scans.angle_increment)
    with pytest.raises(ValueError, match="180 of the model's 360 beams"):
        classify_places(half, "places")


def test_returns_share_and_unknown_scans(plan_scans, places180):
    scans, _ = plan_scans
    r = scans.ranges[:4, 180:540].copy()
    r[1, ::2] = np.nan            # half the beams missing: still classified
    r[2] = np.inf                 # a blinded laser: no return at all
    r[3, 5:] = 0.0                # 5 returns of 360
    front = LaserScans(r, angle_min=-0.5 * np.pi, angle_increment=np.pi / 360,
                       range_max=30.0, timestamps=[0.0, 0.1, 0.2, 0.3])
    got = classify_places(front)
    np.testing.assert_allclose(got["returns"], [1.0, 0.5, 0.0, 5 / 360])
    assert got["label"].tolist()[2:] == ["unknown", "unknown"]
    assert got.filter(like="proba_").iloc[2:].isna().all(axis=None)
    assert got.filter(like="proba_").iloc[:2].notna().all(axis=None)
    np.testing.assert_allclose(got["time"], [0.0, 0.1, 0.2, 0.3])
    # min_returns=0 classifies every scan, 1 only the complete ones
    assert "unknown" not in classify_places(front, min_returns=0.0)["label"].tolist()
    assert classify_places(front, min_returns=1.0)["label"].tolist()[1:] == ["unknown"] * 3
    # readings beyond the sensor's range_max are no-returns as well
    short = LaserScans(r[:1], angle_min=-0.5 * np.pi, angle_increment=np.pi / 360,
                       range_max=2.0)
    assert classify_places(short)["returns"].item() == pytest.approx(
        np.mean(r[0] <= 2.0))


def test_poses_and_scan_numbers(plan_scans):
    scans, _ = plan_scans
    got = classify_places(scans[:5], first_scan=10)
    assert got["scan"].tolist() == list(range(10, 15))
    np.testing.assert_array_equal(got[["x", "y", "theta"]], scans.poses[:5])
    bare = LaserScans(scans.ranges[:5], scans.angle_min, scans.angle_increment)
    assert not {"x", "y", "theta"} & set(classify_places(bare).columns)


def test_the_stream_form_equals_one_call(plan_scans):
    scans, _ = plan_scans
    batches = [scans[i:min(i + 7, 30)] for i in range(0, 30, 7)]
    whole = classify_places(scans[:30])
    streamed = pd.concat(list(iter_classify_places(batches)), ignore_index=True)
    pd.testing.assert_frame_equal(streamed, whole)


def test_no_scans_gives_an_empty_table(plan_scans):
    scans, _ = plan_scans
    got = classify_places(scans[:0])
    assert len(got) == 0
    assert list(got.columns)[:4] == ["scan", "time", "label", "returns"]


class _LabelsOnly:
    """A place pipeline without predict_proba: the shipped one's steps and labels."""

    def __init__(self, model):
        self.steps = model.steps
        self._model = model

    def predict(self, X):
        return self._model.predict(X)


def test_a_model_without_predict_proba_gives_labels_only(plan_scans, places):
    scans, _ = plan_scans
    got = classify_places(scans[:6], _LabelsOnly(places))
    np.testing.assert_array_equal(got["label"], places.predict(scans.ranges[:6, ::2]))
    assert not got.filter(like="proba_").columns.size


@pytest.mark.parametrize("kwargs, error, match", [
    (dict(min_returns=1.5), ValueError, "min_returns"),
    (dict(min_returns="0.1"), ValueError, "min_returns"),
    (dict(min_returns=True), ValueError, "min_returns"),
    (dict(first_scan=-1), ValueError, "first_scan"),
    (dict(first_scan=2.0), ValueError, "first_scan"),
    (dict(model="placess"), ValueError, "neither a model file nor a shipped place"),
    (dict(model="missing.skops"), (ValueError, OSError), "missing.skops"),
    (dict(model=object()), TypeError, "model must be"),
])
def test_bad_parameters_are_named(plan_scans, kwargs, error, match):
    scans, _ = plan_scans
    with pytest.raises(error, match=match):
        classify_places(scans[:2], **kwargs)


def test_a_model_that_is_not_a_place_pipeline(plan_scans):
    scans, labels = plan_scans
    X = scans.ranges[:20, ::2]
    model = make_pipeline(StandardScaler(), DummyClassifier()).fit(X, labels[:20])
    with pytest.raises(ValueError, match="first step is PlaceScanFeatures.*got a "
                                         "pipeline whose first step is StandardScaler"):
        classify_places(scans[:2], model)
    # another task's shipped model, passed by mistake, is named as such
    for name, task in (("people", "people"), ("leader", "leader")):
        with pytest.raises(ValueError, match=f"model is a {task} model; classifying "
                                             "places takes a place model"):
            classify_places(scans[:2], load_pretrained(name))
    with pytest.raises(TypeError, match="LaserScans"):
        classify_places(scans.ranges[:2])


def test_a_folder_named_as_a_shipped_model_does_not_shadow_it(plan_scans, tmp_path,
                                                              monkeypatch, places):
    # e.g. run from a data folder that holds places/ and people/ subfolders
    scans, _ = plan_scans
    (tmp_path / "places").mkdir()
    (tmp_path / "people").mkdir()
    monkeypatch.chdir(tmp_path)
    ref = places.predict(scans.ranges[:3, ::2])
    for model in (None, "places"):
        np.testing.assert_array_equal(classify_places(scans[:3], model)["label"], ref)
    from skboostrange._detect import _resolve_model
    assert _resolve_model(None) is _resolve_model("people")


def _rolling(frame, k, groups=None):
    """The trailing mean of k rows of the probability columns (pandas, per group)."""
    cols = [c for c in frame.columns if c.startswith("proba_")]
    known = frame[cols].dropna()
    g = np.zeros(len(known)) if groups is None else np.asarray(groups)[known.index]
    return (known.groupby(g, group_keys=False)
            .apply(lambda part: part.rolling(k, min_periods=1).mean()))


def test_smooth_is_the_trailing_mean_of_the_probabilities(plan_scans):
    scans, _ = plan_scans
    part = scans[:40]
    r = part.ranges.copy()
    r[[5, 6, 20]] = np.nan                        # three blind scans in the window
    part = LaserScans(r, part.angle_min, part.angle_increment, range_max=30.0)
    alone = classify_places(part)
    for k in (2, 3, 5):
        got = classify_places(part, smooth=k)
        ref = _rolling(alone, k)
        cols = list(ref.columns)
        np.testing.assert_allclose(got.loc[ref.index, cols].to_numpy(), ref.to_numpy())
        assert got["label"].tolist()[5:7] == ["unknown", "unknown"]
        labels = np.array([c[len("proba_"):] for c in cols])[ref.to_numpy().argmax(1)]
        np.testing.assert_array_equal(got.loc[ref.index, "label"], labels)
    pd.testing.assert_frame_equal(classify_places(part, smooth=1), alone)


def test_smooth_restarts_with_every_sequence_and_carries_across_batches(plan_scans):
    scans, _ = plan_scans
    seq = np.repeat([0, 1, 2], [10, 13, 7])
    part = LaserScans(scans.ranges[:30], scans.angle_min, scans.angle_increment,
                      range_max=30.0, sequence=seq)
    got = classify_places(part, smooth=4)
    ref = _rolling(classify_places(part), 4, groups=seq)
    np.testing.assert_allclose(got.filter(like="proba_").to_numpy(), ref.to_numpy())
    # a stream in batches of 7 gives the table of one call
    batches = [part[i:i + 7] for i in range(0, 30, 7)]
    streamed = pd.concat(list(iter_classify_places(batches, smooth=4)), ignore_index=True)
    pd.testing.assert_frame_equal(streamed, got)
    # and so does a stream of single scans (a node's messages), shorter than the window
    one_by_one = pd.concat(list(iter_classify_places([part[i] for i in range(30)],
                                                     smooth=4)), ignore_index=True)
    pd.testing.assert_frame_equal(one_by_one, got)


def test_smooth_needs_probabilities(plan_scans, places):
    scans, _ = plan_scans
    with pytest.raises(ValueError, match="smooth > 1 averages predict_proba"):
        classify_places(scans[:3], _LabelsOnly(places), smooth=2)
    for bad in (0, 1.5, True, "3"):
        with pytest.raises(ValueError, match="smooth"):
            classify_places(scans[:3], smooth=bad)


def test_returns_beyond_the_models_range_count_as_none(plan_scans):
    scans, _ = plan_scans
    r = np.full((2, 720), 5.0)
    r[0, :300] = 45.0            # beyond the shipped models' 30 m: open space to them
    r[1] = 1e300                 # nothing within range at all
    got = classify_places(LaserScans(r, scans.angle_min, scans.angle_increment))
    np.testing.assert_allclose(got["returns"], [210 / 360, 0.0])
    assert got["label"].iloc[1] == "unknown" and got["label"].iloc[0] != "unknown"
