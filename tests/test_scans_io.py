"""LaserScans data model and the readers (CSV, CARMEN, ROS bags)."""

import gzip

import numpy as np
import pytest

from skboostrange.scans import (
    LaserScans,
    iter_carmen_log,
    iter_rosbag,
    iter_scan_csv,
    read_carmen_log,
    read_rosbag,
    read_scan_csv,
    rosbag_topics,
    write_scan_csv,
)


# --------------------------------------------------------------------------- data model
def test_no_return_rule_and_points():
    r = np.array([[np.nan, np.inf, -np.inf, 0.0, -1.0, 0.05, 0.5, 5.0, 10.0, 10.5]])
    scans = LaserScans(r, angle_min=0.0, angle_increment=0.1, range_min=0.1,
                       range_max=10.0)
    assert scans.valid_mask().tolist() == [[False] * 6 + [True] * 3 + [False]]
    pts = scans.to_points()
    assert np.all(np.isnan(pts[0, :6]))
    a = 0.7
    np.testing.assert_allclose(pts[0, 7], [5 * np.cos(a), 5 * np.sin(a)])


def test_full_circle_flag():
    assert LaserScans(np.ones((1, 360)), 0.0, np.deg2rad(1.0)).is_full_circle
    assert not LaserScans(np.ones((1, 360)), 0.0, np.deg2rad(0.5)).is_full_circle
    # the ends included (angle_max - angle_min = 2 pi, as Gazebo's -pi..pi sensors
    # and TurtleBot3's 0..6.28 one give): the last beam repeats the first direction
    assert LaserScans(np.ones((1, 360)), -np.pi, 2 * np.pi / 359).is_full_circle
    assert LaserScans(np.ones((1, 360)), 0.0, 6.28 / 359).is_full_circle
    # less than half a beam short is still a circle, a whole beam short is not
    assert LaserScans(np.ones((1, 360)), 0.0, np.deg2rad(359.6 / 360)).is_full_circle
    assert not LaserScans(np.ones((1, 359)), 0.0, np.deg2rad(1.0)).is_full_circle
    assert not LaserScans(np.ones((1, 1)), 0.0, 2 * np.pi).is_full_circle


def test_beams_cover_at_most_a_full_turn():
    # 360 beams 1 degree apart, or 361 with the first direction repeated: accepted
    for n, inc in ((360, 2 * np.pi / 360), (361, 2 * np.pi / 360), (360, -2 * np.pi / 359),
                   (1, 10.0)):
        assert LaserScans(np.ones((1, n)), -np.pi, inc).n_beams == n
    # a wrong increment that wraps the beams round the sensor more than once
    for n, inc in ((1000, 0.1), (3, -5.0), (363, 2 * np.pi / 360)):
        with pytest.raises(ValueError, match="more than a full turn; check angle_incr"):
            LaserScans(np.ones((1, n)), 0.0, inc)


def test_indexing_keeps_annotations_and_labels():
    r = np.arange(12, dtype=float).reshape(4, 3) + 1
    ann = [np.zeros((1, 2)), np.ones((2, 2)), np.empty((0, 2)), 2 * np.ones((3, 2))]
    scans = LaserScans(r, 0.0, 0.1, range_max=100, timestamps=np.arange(4.0),
                       annotations=ann, beam_labels=(r > 6).astype(int))
    sub = scans[[3, 1]]
    assert sub.n_scans == 2
    np.testing.assert_array_equal(sub.ranges, r[[3, 1]])
    assert [len(a) for a in sub.annotations] == [3, 2]
    np.testing.assert_array_equal(sub.annotations[0], 2 * np.ones((3, 2)))
    np.testing.assert_array_equal(sub.beam_labels, (r[[3, 1]] > 6).astype(int))
    assert scans[np.array([False, True, False, False])].timestamps.tolist() == [1.0]
    both = LaserScans.concatenate([scans, sub], new_sequences=True)
    assert both.n_scans == 6 and both.sequence.tolist() == [0, 0, 0, 0, 1, 1]
    assert [len(a) for a in both.annotations] == [1, 2, 0, 3, 3, 2]


@pytest.mark.parametrize("kwargs, match", [
    (dict(ranges=np.ones((2, 2, 2))), "2-D"),
    (dict(angle_increment=0.0), "angle_increment"),
    (dict(range_max=-1.0), "range_max"),
    (dict(timestamps=np.zeros(3)), "timestamps"),
    (dict(beam_labels=np.zeros((2, 4))), "beam_labels"),
    (dict(annotations=[np.zeros((1, 2))]), "annotations"),
])
def test_data_model_errors(kwargs, match):
    base = dict(ranges=np.ones((2, 3)), angle_min=0.0, angle_increment=0.1)
    base.update(kwargs)
    with pytest.raises(ValueError, match=match):
        LaserScans(**base)


def test_concatenate_rejects_other_geometry():
    a = LaserScans(np.ones((1, 3)), 0.0, 0.1)
    b = LaserScans(np.ones((1, 4)), 0.0, 0.1)
    with pytest.raises(ValueError, match="geometry"):
        LaserScans.concatenate([a, b])


# --------------------------------------------------------------------------------- CSV
def test_csv_round_trip(tmp_path):
    rng = np.random.RandomState(0)
    r = rng.uniform(0.5, 5, size=(3, 7))
    r[1, 2] = np.nan
    scans = LaserScans(r, -0.3, 0.1, range_max=8.0, timestamps=[0.0, 0.1, 0.2],
                       beam_labels=(r > 2).astype(int))
    path = tmp_path / "scans.csv"
    write_scan_csv(scans, path)
    back = read_scan_csv(path)  # range_max from the file's geometry comment
    # exact: 17 significant digits and the recorded geometry
    np.testing.assert_array_equal(back.ranges, r)
    assert back.angle_min == -0.3 and back.angle_increment == 0.1
    assert back.range_max == 8.0
    np.testing.assert_array_equal(back.timestamps, [0.0, 0.1, 0.2])
    np.testing.assert_array_equal(back.beam_labels, scans.beam_labels)
    batches = list(iter_scan_csv(path, batch_size=2, range_max=8.0))
    assert [b.n_scans for b in batches] == [2, 1]


def test_csv_writer_names_the_per_scan_data_it_leaves_out(tmp_path, recwarn):
    r = np.ones((2, 4))
    plain = LaserScans(r, 0.0, 0.1, timestamps=[0.0, 0.1], beam_labels=np.zeros((2, 4)))
    write_scan_csv(plain, tmp_path / "plain.csv")  # everything it has is written
    assert not [w for w in recwarn if issubclass(w.category, UserWarning)]
    rich = LaserScans(r, 0.0, 0.1, poses=[[0, 0, 0], [1, 0, 0]], labels=["room", "corridor"],
                      annotations=[np.zeros((1, 2)), np.zeros((0, 2))])
    with pytest.warns(UserWarning, match=r"poses, labels, annotations are not written"):
        write_scan_csv(rich, tmp_path / "rich.csv")
    back = read_scan_csv(tmp_path / "rich.csv")
    np.testing.assert_array_equal(back.ranges, r)
    assert back.poses is None and back.labels is None


def test_csv_single_scan_without_scan_column(tmp_path):
    path = tmp_path / "one.csv"
    path.write_text("# a comment\ntheta,range\n0.0,1.0\n0.01,1.1\n0.02,1.2\n")
    scans = read_scan_csv(path)
    assert scans.ranges.shape == (1, 3) and scans.beam_labels is None


def test_csv_one_file_per_scan(tmp_path):
    paths = []
    for k in range(3):
        p = tmp_path / f"scan_{k}.csv"
        p.write_text("theta,range,label\n" + "".join(
            f"{-0.1 + 0.05 * i:.2f},{1.0 + k + 0.1 * i},{int(i == 2)}\n" for i in range(5)))
        paths.append(p)
    scans = read_scan_csv(paths, range_max=10.0)
    assert scans.ranges.shape == (3, 5)
    np.testing.assert_allclose(scans.ranges[2], 3.0 + 0.1 * np.arange(5))
    assert scans.beam_labels[:, 2].tolist() == [1, 1, 1]
    bad = tmp_path / "other.csv"
    bad.write_text("theta,range\n0.0,1.0\n0.1,1.0\n")
    with pytest.raises(ValueError, match="geometry|beams"):
        read_scan_csv([paths[0], bad])


def test_csv_errors_name_file_and_line(tmp_path):
    path = tmp_path / "bad.csv"
    path.write_text("theta,range,label\n0.0,1.0,0\n0.1,oops,0\n0.2,1.0,1\n0.3,1.0,1\n")
    with pytest.raises(ValueError, match=r"bad\.csv: line 3"):
        read_scan_csv(path)
    # skipping the bad line leaves uneven angles: that is an error too, never silent
    with pytest.raises(ValueError, match="evenly"):
        read_scan_csv(path, errors="skip")
    path.write_text("theta,range,label\n0.0,1.0,0\n0.1,1.0,0\n0.2,1.0\n0.2,1.0,1\n")
    with pytest.warns(UserWarning, match=r"skipped 1 malformed row"):
        scans = read_scan_csv(path, errors="skip")
    assert scans.n_skipped == 1 and scans.n_beams == 3
    path.write_text("angle,range\n0.0,1.0\n")
    with pytest.raises(ValueError, match="unknown column"):
        read_scan_csv(path)


# ------------------------------------------------------------------------------ CARMEN
def _flaser(ranges, x=1.0, y=2.0, th=0.5, ts=10.0, new=True, kind="FLASER"):
    vals = " ".join(f"{v:g}" for v in ranges)
    tail = f" {ts} myhost {ts + 0.01}" if new else f" {ts}"
    return f"{kind} {len(ranges)} {vals} {x} {y} {th} {x} {y} {th}{tail}\n"


def test_carmen_old_and_new_flaser(tmp_path):
    r1, r2 = [1.0, 2.0, 3.0, 81.91], [1.5, 2.5, 3.5, 4.5]
    text = ("# comment\nPARAM foo 1 nohost 0\nODOM 0 0 0 0 0 0 1.0 h 1.0\n"
            + _flaser(r1, ts=1.0) + "NEFF 10\n" + _flaser(r2, ts=2.0, new=False)
            + _flaser([9, 9, 9], kind="RLASER"))
    path = tmp_path / "a.log"
    path.write_text(text)
    scans = read_carmen_log(path)
    assert scans.ranges.shape == (2, 4) and scans.frame_id == "FLASER"
    np.testing.assert_allclose(scans.ranges, [r1, r2])
    np.testing.assert_allclose(scans.timestamps, [1.0, 2.0])
    np.testing.assert_allclose(scans.poses[0], [1.0, 2.0, 0.5])
    assert scans.angle_min == pytest.approx(-np.pi / 2)
    assert scans.angle_increment == pytest.approx(np.pi / 4)
    assert scans.valid_mask().sum() == 7  # 81.91 is a no-return
    rear = read_carmen_log(path, "RLASER")
    assert rear.ranges.shape == (1, 3)
    assert rear.angle_increment == pytest.approx(np.pi / 2)  # odd count: fov/(n-1)


def test_carmen_gzip_and_batches(tmp_path):
    path = tmp_path / "b.log.gz"
    with gzip.open(path, "wt") as fh:
        for k in range(5):
            fh.write(_flaser([1.0 + k, 2.0, 3.0], ts=float(k)))
    batches = list(iter_carmen_log(path, batch_size=2))
    assert [b.n_scans for b in batches] == [2, 2, 1]
    assert read_carmen_log(path, max_scans=3).n_scans == 3


def test_carmen_robotlaser_and_rawlaser(tmp_path):
    rl = ("ROBOTLASER1 0 -1.5708 3.14159 0.0174533 30.0 0.01 0 3 1.0 2.0 3.0 0 "
          "0.1 0.0 0.0 5.0 6.0 0.7 0 0 0 0 0 4.25 host 4.26\n")
    raw = "RAWLASER2 0 -0.5 1.0 0.5 20.0 0.01 0 3 1.0 25.0 3.0 2 7 7 8.5 host 8.6\n"
    path = tmp_path / "c.log"
    path.write_text(rl + raw + rl)
    scans = read_carmen_log(path)
    assert scans.frame_id == "ROBOTLASER1" and scans.n_scans == 2
    np.testing.assert_allclose(scans.poses[0], [5.0, 6.0, 0.7])
    np.testing.assert_allclose(scans.timestamps, [4.25, 4.25])
    assert scans.range_max == 30.0
    raws = read_carmen_log(path, "RAWLASER2")
    assert raws.angle_min == -0.5 and raws.angle_increment == 0.5
    assert raws.valid_mask().tolist() == [[True, False, True]]  # 25 > max range 20
    assert raws.timestamps.tolist() == [8.5]
    path.write_text(raw.replace(" 2 7 7 ", " 1 7 7 "))  # one remission too many
    with pytest.raises(ValueError, match="line 1.*remission"):
        read_carmen_log(path)
    path.write_text(raw.replace(" 3 1.0 25.0 3.0 2 ", " 2 1.0 25.0 3.0 2 "))
    with pytest.raises(ValueError, match="line 1: malformed RAWLASER2"):
        read_carmen_log(path)


def test_carmen_malformed_line_is_named(tmp_path):
    path = tmp_path / "bad.log"
    path.write_text(_flaser([1, 2, 3]) + "FLASER 3 1.0 2.0\n" + _flaser([1, 2, 3]))
    with pytest.raises(ValueError, match=r"bad\.log: line 2"):
        read_carmen_log(path)
    with pytest.warns(UserWarning, match=r"skipped 1 malformed line"):
        scans = read_carmen_log(path, errors="skip")
    assert scans.n_scans == 2 and scans.n_skipped == 1
    path.write_text(_flaser([1, 2, 3]) + _flaser([1, 2, 3, 4]))
    with pytest.raises(ValueError, match="line 2"):
        read_carmen_log(path)
    # a reading count that does not match the number of readings on the line
    good = _flaser([1, 2, 3])
    path.write_text(good + good.replace("FLASER 3 ", "FLASER 2 ", 1))
    with pytest.raises(ValueError, match="line 2.*count"):
        read_carmen_log(path)
    path.write_text(good + good.replace("FLASER 3 ", "FLASER 4 ", 1))
    with pytest.raises(ValueError, match="line 2"):
        read_carmen_log(path)


@pytest.mark.parametrize("name, n_scans, n_beams", [
    ("freiburg-079-corrected.log.gz", 4791, 360),
    ("freiburg-101-corrected.log.gz", 292, 360),
    ("intel-corrected.log.gz", 910, 180),
])
def test_real_carmen_logs(shared_data, name, n_scans, n_beams):
    path = shared_data / "places" / "carmen" / name
    scans = read_carmen_log(path)
    assert scans.ranges.shape == (n_scans, n_beams)
    assert scans.n_skipped == 0
    assert scans.angle_min == pytest.approx(-np.pi / 2)
    assert scans.angle_increment * n_beams == pytest.approx(np.pi)
    # the intel log itself has a few stamps out of order
    assert np.mean(np.diff(scans.timestamps) > 0) > 0.99
    valid = scans.valid_mask()
    assert 0.8 < valid.mean() <= 1.0
    assert np.all(scans.ranges[valid] > 0) and np.all(scans.ranges[valid] < 81.0)
    assert np.all(np.isfinite(scans.poses))


# ---------------------------------------------------------------------------- ROS bags
needs_rosbags = pytest.mark.needs_rosbags  # skipped without rosbags (conftest.py)


def _write_bag(path, n, ros2, annotate=True, bad_at=None, skip_annotations=()):
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_HUMBLE if ros2 else Stores.ROS1_NOETIC)
    Scan = store.types["sensor_msgs/msg/LaserScan"]
    Header = store.types["std_msgs/msg/Header"]
    Time = store.types["builtin_interfaces/msg/Time"]
    PoseArray = store.types["geometry_msgs/msg/PoseArray"]
    Pose = store.types["geometry_msgs/msg/Pose"]
    Point = store.types["geometry_msgs/msg/Point"]
    Quat = store.types["geometry_msgs/msg/Quaternion"]

    def header(k):
        kw = dict(stamp=Time(sec=100 + k, nanosec=500_000_000), frame_id="laser")
        if not ros2:
            kw["seq"] = k
        return Header(**kw)

    if ros2:
        from rosbags.rosbag2 import Writer
        writer = Writer(path, version=8)
        ser = store.serialize_cdr
    else:
        from rosbags.rosbag1 import Writer
        writer = Writer(path)
        ser = store.serialize_ros1
    with writer:
        sc = writer.add_connection("/scan", Scan.__msgtype__, typestore=store)
        pc = writer.add_connection("/legs", PoseArray.__msgtype__, typestore=store)
        for k in range(n):
            nb = 6 if k == bad_at else 5
            ranges = np.arange(1, nb + 1, dtype=np.float32) + k
            msg = Scan(header=header(k), angle_min=-0.5, angle_max=0.5,
                       angle_increment=0.25, time_increment=0.0, scan_time=0.1,
                       range_min=0.1, range_max=30.0, ranges=ranges,
                       intensities=np.zeros(0, np.float32))
            t = (1_000 + k) * 10**9
            if annotate and k not in skip_annotations:
                poses = [Pose(position=Point(x=float(k), y=float(j), z=0.0),
                              orientation=Quat(x=0.0, y=0.0, z=0.0, w=1.0))
                         for j in range(k % 3)]
                writer.write(pc, t - 1000, ser(PoseArray(header=header(k), poses=poses),
                                               PoseArray.__msgtype__))
            writer.write(sc, t, ser(msg, Scan.__msgtype__))


@needs_rosbags
@pytest.mark.parametrize("ros2", [False, True])
def test_rosbag_round_trip(tmp_path, ros2):
    path = tmp_path / ("bag2" if ros2 else "one.bag")
    _write_bag(path, 7, ros2)
    topics = rosbag_topics(path)
    assert topics["/scan"] == ("sensor_msgs/msg/LaserScan", 7)
    scans = read_rosbag(path)
    assert scans.ranges.shape == (7, 5)
    np.testing.assert_allclose(scans.ranges[3], np.arange(1, 6) + 3)
    np.testing.assert_allclose(scans.timestamps, 100.5 + np.arange(7))
    assert scans.angle_min == pytest.approx(-0.5) and scans.range_max == 30.0
    assert [len(a) for a in scans.annotations] == [k % 3 for k in range(7)]
    np.testing.assert_allclose(scans.annotations[5], [[5, 0], [5, 1]])
    batches = list(iter_rosbag(path, batch_size=3))
    assert [b.n_scans for b in batches] == [3, 3, 1]
    assert [len(a) for a in batches[2].annotations] == [0]
    assert read_rosbag(path, annotation_topic=None).annotations is None


@needs_rosbags
def test_rosbag_annotations_matched_by_time(tmp_path):
    # annotations missing for scans 2 and 5: pairing by order is impossible, so each
    # scan takes the annotation message nearest in bag time (within half a period)
    path = tmp_path / "gaps.bag"
    _write_bag(path, 7, False, skip_annotations=(2, 5))
    scans = read_rosbag(path)
    counts = [len(a) for a in scans.annotations]
    assert counts == [0, 1, 0, 0, 1, 0, 0]
    np.testing.assert_allclose(scans.annotations[4], [[4, 0]])


@needs_rosbags
def test_rosbag_bad_message_is_named(tmp_path):
    path = tmp_path / "bad.bag"
    _write_bag(path, 5, False, annotate=False, bad_at=2)
    with pytest.raises(ValueError, match=r"bad\.bag: /scan message 2"):
        read_rosbag(path)
    with pytest.warns(UserWarning, match=r"skipped 1 malformed message"):
        scans = read_rosbag(path, errors="skip")
    assert scans.n_scans == 4 and scans.n_skipped == 1
    with pytest.raises(ValueError, match="no topic"):
        read_rosbag(path, "/nope")


@needs_rosbags
def test_real_bag_counts(shared_data):
    folder = shared_data / "people" / "leg_tracker"
    expected = {"positive_1_extracted.bag": 197, "positive_2_extracted.bag": 83,
                "positive_3_extracted.bag": 175, "positive_4_extracted.bag": 295,
                "positive_6_extracted.bag": 187, "positive_7_extracted.bag": 267}
    for name, n in expected.items():
        topics = rosbag_topics(folder / name)
        assert topics["/training_scan"] == ("sensor_msgs/msg/LaserScan", n)
        assert topics["/leg_cluster_positions"] == ("geometry_msgs/msg/PoseArray", n)
    assert sum(expected.values()) == 1204
    neg = rosbag_topics(folder / "negative_2.bag")
    assert {t: c for t, (_, c) in neg.items()} == {
        "/left_scan": 435, "/right_scan": 434, "/rear_scan": 435}
    demo = rosbag_topics(folder / "demo_stationary_simple_environment.bag")
    assert demo["/scan"][1] == 1265


@needs_rosbags
def test_real_bag_scans(shared_data):
    folder = shared_data / "people" / "leg_tracker"
    scans = read_rosbag(folder / "positive_2_extracted.bag")  # 83 scans, all of it
    assert scans.ranges.shape == (83, 768)
    assert scans.angle_min == pytest.approx(-2.356, abs=1e-3)
    assert np.rad2deg(scans.angle_increment) == pytest.approx(0.3516, abs=1e-4)
    assert np.rad2deg(scans.n_beams * scans.angle_increment) == pytest.approx(270)
    assert scans.range_max == pytest.approx(11.0)
    counts = [len(a) for a in scans.annotations]
    assert min(counts) >= 1 and max(counts) <= 3
    # annotations lie in the +-15 degree, < 5 m window in front of the sensor
    pts = np.concatenate(scans.annotations)
    assert np.all(np.hypot(*pts.T) < 5.0)
    assert np.all(np.abs(np.arctan2(pts[:, 1], pts[:, 0])) < np.deg2rad(16))
    left = read_rosbag(folder / "negative_2.bag", "/left_scan", max_scans=50)
    assert left.ranges.shape == (50, 768) and left.annotations is None
    with pytest.raises(ValueError, match="LaserScan topics"):
        read_rosbag(folder / "negative_2.bag", max_scans=5)
    demo = read_rosbag(folder / "demo_stationary_simple_environment.bag", max_scans=200)
    assert demo.ranges.shape == (200, 512)
    assert np.rad2deg(demo.n_beams * demo.angle_increment) == pytest.approx(180)


@needs_rosbags
@pytest.mark.parametrize("ros2", [False, True])
def test_fast_decoder_matches_rosbags(tmp_path, monkeypatch, ros2):
    import skboostrange.scans._io_rosbag as mod

    path = tmp_path / ("b2" if ros2 else "b.bag")
    _write_bag(path, 4, ros2)
    fast = read_rosbag(path)
    monkeypatch.setattr(mod, "_fast_decode", False)
    slow = read_rosbag(path)
    np.testing.assert_array_equal(fast.ranges, slow.ranges)
    np.testing.assert_array_equal(fast.timestamps, slow.timestamps)
    assert (fast.angle_min, fast.angle_increment, fast.range_min, fast.range_max,
            fast.frame_id) == (slow.angle_min, slow.angle_increment, slow.range_min,
                               slow.range_max, slow.frame_id)


@needs_rosbags
def test_fast_decoder_matches_rosbags_on_real_bags(shared_data, monkeypatch):
    import skboostrange.scans._io_rosbag as mod

    folder = shared_data / "people" / "leg_tracker"
    for name, topic in (("positive_6_extracted.bag", "/training_scan"),
                        ("negative_2.bag", "/rear_scan"),
                        ("demo_stationary_simple_environment.bag", "/scan")):
        monkeypatch.setattr(mod, "_fast_decode", True)
        fast = read_rosbag(folder / name, topic, max_scans=60)
        monkeypatch.setattr(mod, "_fast_decode", False)
        slow = read_rosbag(folder / name, topic, max_scans=60)
        np.testing.assert_array_equal(fast.ranges, slow.ranges)
        np.testing.assert_array_equal(fast.timestamps, slow.timestamps)
        assert fast.frame_id == slow.frame_id and fast.range_max == slow.range_max


def test_missing_rosbags_names_the_extra(tmp_path, monkeypatch):
    import sys

    path = tmp_path / "x.bag"
    path.write_bytes(b"")
    monkeypatch.setitem(sys.modules, "rosbags.highlevel", None)  # import fails
    with pytest.raises(ImportError, match=r"skboostrange\[ros\]"):
        read_rosbag(path)
