"""One scan model: LaserScans with poses and labels, from the maps to the place features."""

import numpy as np
import pytest
from sklearn.model_selection import cross_val_predict, train_test_split
from sklearn.pipeline import make_pipeline

from skboostrange import LaserScans, PlaceScanFeatures, StumpAdaBoost
from skboostrange.datasets import make_floor_plan


def small_batch(n=5, m=6, labels=True):
    rng = np.random.RandomState(0)
    return LaserScans(
        rng.uniform(0.5, 4.0, (n, m)), angle_min=-np.pi, angle_increment=2 * np.pi / m,
        timestamps=np.arange(n, dtype=float), poses=rng.normal(size=(n, 3)),
        labels=np.array(["room", "corridor", "room", "doorway", "room"][:n]) if labels
        else None)


def test_labels_follow_indexing_and_concatenation():
    scans = small_batch()
    assert len(scans) == len(scans.labels) == 5 and scans.shape == (5, 6)
    for key in (2, slice(1, 4), np.array([4, 0, 0]), scans.labels == "room"):
        sub = scans[key]
        idx = np.arange(5)[key] if not isinstance(key, int) else [key]
        np.testing.assert_array_equal(sub.labels, scans.labels[idx])
        np.testing.assert_array_equal(sub.poses, scans.poses[idx])
        np.testing.assert_array_equal(sub.ranges, scans.ranges[idx])
        assert len(sub) == len(sub.labels) == len(sub.poses)
    # scikit-learn's X[idx, ...] selects scans too
    np.testing.assert_array_equal(scans[np.array([1, 3]), ...].labels, ["corridor", "doorway"])
    with pytest.raises(IndexError, match="one index"):
        scans[0, 1]
    both = LaserScans.concatenate([scans[:2], scans[2:]])
    np.testing.assert_array_equal(both.labels, scans.labels)
    # labels only survive when every batch has them
    assert LaserScans.concatenate([scans, small_batch(labels=False)]).labels is None
    with pytest.raises(ValueError, match="labels must have shape"):
        LaserScans(np.ones((3, 4)), 0.0, 0.1, labels=[1, 2])
    # any dtype is kept: numbers, strings, objects
    assert LaserScans(np.ones((2, 4)), 0.0, 0.1, labels=[0, 1]).labels.dtype.kind == "i"


def test_asarray_is_the_ranges():
    scans = small_batch()
    np.testing.assert_array_equal(np.asarray(scans), scans.ranges)
    assert np.asarray(scans, dtype=np.float32).dtype == np.float32
    copy = np.array(scans, copy=True)
    copy[0, 0] = -1
    assert scans.ranges[0, 0] != -1


def test_place_features_same_for_scans_and_arrays():
    plan = make_floor_plan(n_rooms=3, clutter=1.0, random_state=0)
    scans = plan.labelled_scans(stride=30, n_beams=90, max_range=8.0)
    t = PlaceScanFeatures(max_range=8.0)
    from_scans = t.fit_transform(scans)
    from_array = PlaceScanFeatures(max_range=8.0).fit_transform(scans.ranges)
    np.testing.assert_array_equal(from_scans, from_array)
    assert t.n_features_in_ == 90
    # fitted on arrays, transforms scans, and the other way round
    np.testing.assert_array_equal(PlaceScanFeatures(max_range=8.0).fit(scans.ranges)
                                  .transform(scans), from_array)
    np.testing.assert_array_equal(t.transform(scans.ranges), from_scans)


def test_place_features_read_the_scans_no_returns():
    rng = np.random.RandomState(1)
    ranges = rng.uniform(0.5, 5.0, (4, 36))
    ranges[0, 3] = 0.2  # below range_min: a no-return of the scans
    scans = LaserScans(ranges, angle_min=-np.pi, angle_increment=2 * np.pi / 36,
                       range_min=0.3)
    expected = ranges.copy()
    expected[0, 3] = np.nan  # the array convention of a no-return
    np.testing.assert_array_equal(PlaceScanFeatures().fit_transform(scans),
                                  PlaceScanFeatures().fit_transform(expected))
    assert not np.array_equal(PlaceScanFeatures().fit_transform(scans)[0],
                              PlaceScanFeatures().fit_transform(ranges)[0])


def test_place_features_check_the_beam_geometry():
    ranges = np.full((2, 36), 2.0)
    inc = 2 * np.pi / 36
    half = LaserScans(ranges, angle_min=-np.pi, angle_increment=np.pi / 36)
    with pytest.raises(ValueError, match="full circle"):
        PlaceScanFeatures().fit(half)
    clockwise = LaserScans(ranges, angle_min=np.pi, angle_increment=-inc)
    with pytest.raises(ValueError, match="full circle"):
        PlaceScanFeatures().fit(clockwise)
    turned = LaserScans(ranges, angle_min=0.0, angle_increment=inc)
    with pytest.raises(ValueError, match=r"angle_min=0 differs"):
        PlaceScanFeatures().fit(turned)
    fitted = PlaceScanFeatures().fit(ranges)
    with pytest.raises(ValueError, match="angle_min"):
        fitted.transform(turned)
    # the same start angle one turn away, and a float32 increment, are accepted
    PlaceScanFeatures(angle_min=0.0).fit(turned)
    PlaceScanFeatures().fit(LaserScans(ranges, angle_min=np.pi,
                                       angle_increment=float(np.float32(inc))))


def test_place_features_name_the_resampling_of_other_lidars():
    rng = np.random.RandomState(3)
    fine = LaserScans(rng.uniform(1, 6, (2, 72)), angle_min=-np.pi,
                      angle_increment=2 * np.pi / 72)
    fitted = PlaceScanFeatures().fit(fine.ranges[:, ::2])
    with pytest.raises(ValueError, match=r"fitted on scans of 36 beams; got 72\. "
                       r"scans\.resample\(36, angle_min=-3\.14159, "
                       r"angle_increment=0\.174533\)"):
        fitted.transform(fine)
    # following the advice gives the features of every other beam
    coarse = fine.resample(36, angle_min=-np.pi, angle_increment=2 * np.pi / 36)
    np.testing.assert_array_equal(fitted.transform(coarse),
                                  fitted.transform(fine.ranges[:, ::2]))
    front = PlaceScanFeatures(field_of_view=np.pi, angle_min=-np.pi / 2)
    half = LaserScans(np.ones((1, 10)), angle_min=-np.pi / 2, angle_increment=np.pi / 20)
    with pytest.raises(ValueError, match=r"resample\(10, angle_min=-1\.5708, "
                       r"angle_increment=0\.314159\)"):
        front.fit(half)


def test_pipeline_and_splitters_take_laser_scans():
    plan = make_floor_plan(n_rooms=4, random_state=7)
    scans = plan.labelled_scans(stride=10, n_beams=60, classes=["room", "corridor"])
    pipe = make_pipeline(PlaceScanFeatures(), StumpAdaBoost(n_estimators=10))
    # the splitters hand a LaserScans to every fold: same predictions as the array
    pred_scans = cross_val_predict(pipe, scans, scans.labels, cv=3)
    pred_array = cross_val_predict(pipe, scans.ranges, scans.labels, cv=3)
    np.testing.assert_array_equal(pred_scans, pred_array)
    train, test = train_test_split(scans, random_state=0)
    assert isinstance(train, LaserScans) and len(train) + len(test) == len(scans)
    assert len(train.labels) == len(train.poses) == len(train)
