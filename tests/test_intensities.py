"""Beam intensities: the data model, the ROS bag reader (ROS 1, ROS 2 sqlite3 and
mcap) and the CSV round trip."""

import numpy as np
import pytest

from skboostrange.scans import (
    LaserScans,
    iter_rosbag,
    read_rosbag,
    read_scan_csv,
    write_scan_csv,
)

needs_rosbags = pytest.mark.needs_rosbags  # skipped without rosbags (conftest.py)

N_BEAMS = 5


def _intensity_of(k, n=N_BEAMS):
    """Scan k's intensities: empty for k % 4 == 1, one too many for k % 4 == 2."""
    if k % 4 == 1:
        return np.zeros(0, np.float32)
    size = n + 1 if k % 4 == 2 else n
    return (100.0 * k + np.arange(size)).astype(np.float32) + np.float32(0.25)


def _write_bag(path, n, kind, intensities=True):
    """A bag of n scans and n PoseArrays; kind: "ros1", "sqlite3" or "mcap"."""
    from rosbags.typesys import Stores, get_typestore

    ros2 = kind != "ros1"
    store = get_typestore(Stores.ROS2_HUMBLE if ros2 else Stores.ROS1_NOETIC)
    T = store.types
    Scan, PoseArray = T["sensor_msgs/msg/LaserScan"], T["geometry_msgs/msg/PoseArray"]

    def header(k):
        kw = dict(stamp=T["builtin_interfaces/msg/Time"](sec=100 + k, nanosec=0),
                  frame_id="laser")
        if not ros2:
            kw["seq"] = k
        return T["std_msgs/msg/Header"](**kw)

    if ros2:
        from rosbags.rosbag2 import StoragePlugin, Writer

        plugin = StoragePlugin.MCAP if kind == "mcap" else StoragePlugin.SQLITE3
        writer = Writer(path, version=8, storage_plugin=plugin)
        ser = store.serialize_cdr
    else:
        from rosbags.rosbag1 import Writer

        writer, ser = Writer(path), store.serialize_ros1
    with writer:
        sc = writer.add_connection("/scan", Scan.__msgtype__, typestore=store)
        pc = writer.add_connection("/legs", PoseArray.__msgtype__, typestore=store)
        for k in range(n):
            inten = _intensity_of(k) if intensities else np.zeros(0, np.float32)
            msg = Scan(header=header(k), angle_min=-0.5, angle_max=0.5,
                       angle_increment=0.25, time_increment=0.0, scan_time=0.1,
                       range_min=0.1, range_max=30.0,
                       ranges=np.arange(1, N_BEAMS + 1, dtype=np.float32) + k,
                       intensities=inten)
            t = (1_000 + k) * 10**9
            pose = T["geometry_msgs/msg/Pose"](
                position=T["geometry_msgs/msg/Point"](x=float(k), y=1.0, z=0.0),
                orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0))
            writer.write(pc, t - 1000, ser(PoseArray(header=header(k), poses=[pose]),
                                           PoseArray.__msgtype__))
            writer.write(sc, t, ser(msg, Scan.__msgtype__))


def _expected_intensities(n):
    out = np.full((n, N_BEAMS), np.nan)
    for k in range(n):
        v = _intensity_of(k)
        if len(v) == N_BEAMS:
            out[k] = v
    return out


# ------------------------------------------------------------------------ data model
def _scans(n=4, intensities=True):
    r = np.arange(n * 3, dtype=float).reshape(n, 3) + 1.0
    return LaserScans(r, angle_min=0.0, angle_increment=0.1, timestamps=np.arange(n),
                      intensities=r * 10.0 if intensities else None)


def test_intensities_default_to_none_and_are_checked():
    assert _scans(intensities=False).intensities is None
    s = _scans()
    assert s.intensities.dtype == np.float64
    np.testing.assert_array_equal(s.intensities, s.ranges * 10.0)
    with pytest.raises(ValueError, match=r"intensities must have the shape of ranges"):
        LaserScans(np.ones((2, 3)), 0.0, 0.1, intensities=np.ones((2, 4)))
    one = LaserScans(np.ones(3), 0.0, 0.1, intensities=[1.0, 2.0, 3.0])
    assert one.intensities.shape == (1, 3)


def test_slicing_keeps_intensities():
    s = _scans(5)
    for key in (2, slice(1, 4), np.array([4, 0]), s.timestamps % 2 == 0, (slice(3), ...)):
        part = s[key]
        np.testing.assert_array_equal(part.intensities, part.ranges * 10.0)
    assert _scans(intensities=False)[1:].intensities is None


def test_concatenate_keeps_intensities_and_fills_the_unknown():
    a, b = _scans(2), _scans(3, intensities=False)
    both = LaserScans.concatenate([a, a])
    np.testing.assert_array_equal(both.intensities, np.vstack([a.intensities] * 2))
    mixed = LaserScans.concatenate([a, b])
    np.testing.assert_array_equal(mixed.intensities[:2], a.intensities)
    assert np.isnan(mixed.intensities[2:]).all()
    assert LaserScans.concatenate([b, b]).intensities is None


# ------------------------------------------------------------------------------- CSV
def test_csv_round_trip_of_intensities(tmp_path):
    s = _scans(3)
    inten = s.intensities.copy()
    inten[1] = np.nan  # a scan without intensities
    inten[2, 0] = 0.1 + 0.2  # needs all 17 digits
    s.intensities = inten
    path = tmp_path / "scans.csv"
    write_scan_csv(s, path)
    assert path.read_text().splitlines()[1] == "scan,timestamp,theta,range,intensity"
    back = read_scan_csv(path)
    np.testing.assert_array_equal(back.intensities, inten)  # NaN where NaN, bit for bit
    np.testing.assert_array_equal(back.ranges, s.ranges)
    plain = tmp_path / "plain.csv"
    write_scan_csv(_scans(intensities=False), plain)
    assert "intensity" not in plain.read_text()
    assert read_scan_csv(plain).intensities is None


def test_csv_intensity_beside_labels_in_any_column_order(tmp_path):
    path = tmp_path / "hand.csv"
    path.write_text("intensity,theta,label,range\n5.5,0.0,1,1.0\nnan,0.1,0,2.0\n")
    s = read_scan_csv(path)
    np.testing.assert_array_equal(s.intensities, [[5.5, np.nan]])
    np.testing.assert_array_equal(s.beam_labels, [[1, 0]])
    bad = tmp_path / "bad.csv"
    bad.write_text("theta,range,intensity\n0.0,1.0,bright\n")
    with pytest.raises(ValueError,
                       match=r"bad\.csv: line 2: intensity bright is not a number"):
        read_scan_csv(bad)


# -------------------------------------------------------------------------- ROS bags
KINDS = ["ros1", "sqlite3", "mcap"]


def _bag_path(tmp_path, kind):
    return tmp_path / ("scans.bag" if kind == "ros1" else f"bag_{kind}")


@needs_rosbags
@pytest.mark.parametrize("kind", KINDS)
def test_rosbag_intensities(tmp_path, kind, monkeypatch):
    import skboostrange.scans._io_rosbag as mod

    path = _bag_path(tmp_path, kind)
    _write_bag(path, 9, kind)
    scans = read_rosbag(path)
    # float32 in the message: exact in float64; NaN where empty or of another length
    np.testing.assert_array_equal(scans.intensities, _expected_intensities(9))
    monkeypatch.setattr(mod, "_fast_decode", False)  # rosbags' own deserializer
    np.testing.assert_array_equal(read_rosbag(path).intensities, scans.intensities)


@needs_rosbags
@pytest.mark.parametrize("kind", KINDS)
def test_rosbag_without_intensities(tmp_path, kind):
    path = _bag_path(tmp_path, kind)
    _write_bag(path, 4, kind, intensities=False)
    assert read_rosbag(path).intensities is None
    assert all(b.intensities is None for b in iter_rosbag(path, batch_size=2))


@needs_rosbags
def test_rosbag_batches_without_any_intensity_and_their_join(tmp_path):
    path = _bag_path(tmp_path, "ros1")
    _write_bag(path, 9, "ros1")
    # batches of one: scans 1 and 2 (empty, mis-sized) have none, the others do
    batches = list(iter_rosbag(path, batch_size=1))
    assert [b.intensities is None for b in batches] == [k % 4 in (1, 2) for k in range(9)]
    joined = LaserScans.concatenate(batches)
    np.testing.assert_array_equal(joined.intensities, _expected_intensities(9))


@needs_rosbags
def test_mcap_bag_reads_as_the_sqlite3_bag(tmp_path):
    _write_bag(tmp_path / "a", 6, "sqlite3")
    _write_bag(tmp_path / "b", 6, "mcap")
    assert any(p.suffix == ".mcap" for p in (tmp_path / "b").iterdir())
    a, b = read_rosbag(tmp_path / "a"), read_rosbag(tmp_path / "b")
    for field in ("ranges", "timestamps", "intensities", "annotation_points"):
        np.testing.assert_array_equal(getattr(b, field), getattr(a, field))
    np.testing.assert_array_equal(b.ranges[2], np.arange(1, N_BEAMS + 1) + 2)
    np.testing.assert_array_equal(b.timestamps, 100.0 + np.arange(6))
    assert (b.angle_min, b.angle_increment, b.frame_id) == (-0.5, 0.25, "laser")
