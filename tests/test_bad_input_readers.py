"""Damaged and hostile files given to the readers: a clear error, or what can be read.

Each test rebuilds a broken file (from the recorded logs and bags when present, else
synthetic) in tmp_path and checks both modes: errors="raise" gives a ValueError naming
the file, errors="skip" returns exactly the scans that can be read and reports the rest.
"""

import gzip
import shutil
import warnings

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
    write_scan_csv,
)

needs_rosbags = pytest.mark.needs_rosbags  # skipped without rosbags (conftest.py)


def _flaser(ranges, ts=1.0):
    vals = " ".join(f"{v:g}" for v in ranges)
    return f"FLASER {len(ranges)} {vals} 1 2 0.5 1 2 0.5 {ts} host {ts}\n"


def _quiet(fn, *args, **kwargs):
    """Call a reader and return (result, the messages of the warnings it gave)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        out = fn(*args, **kwargs)
    return out, [str(w.message) for w in caught]


# ------------------------------------------------------------------------------ CARMEN
def test_carmen_single_reading_is_one_beam_along_the_heading(tmp_path):
    path = tmp_path / "one.log"
    path.write_text(_flaser([1.5]) + _flaser([2.5], ts=2.0))
    for errors in ("raise", "skip"):
        scans = read_carmen_log(path, errors=errors)  # was ZeroDivisionError
        assert scans.ranges.tolist() == [[1.5], [2.5]]
        assert scans.angle_min == 0.0 and scans.angle_increment == pytest.approx(np.pi)


def _real_log(shared_data, name="intel-corrected.log.gz"):
    return shared_data / "places" / "carmen" / name


def test_carmen_cut_gzip_names_the_file_and_skip_keeps_the_scans_before(
        tmp_path, shared_data):
    src = _real_log(shared_data)
    full = read_carmen_log(src)
    data = src.read_bytes()
    path = tmp_path / "cut.log.gz"
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(ValueError, match=r"cut\.log\.gz: the compressed log is cut"):
        read_carmen_log(path)
    scans, msgs = _quiet(read_carmen_log, path, errors="skip")
    # every scan before the cut, exactly as in the whole log
    assert 0.3 * full.n_scans < scans.n_scans < 0.7 * full.n_scans
    np.testing.assert_array_equal(scans.ranges, full.ranges[: scans.n_scans])
    np.testing.assert_array_equal(scans.timestamps, full.timestamps[: scans.n_scans])
    assert scans.truncated and scans.n_skipped == 0
    assert len(msgs) == 1 and "cut.log.gz" in msgs[0] and "cut or damaged" in msgs[0]
    # streaming: the same scans, one warning at the end
    batches, msgs = _quiet(lambda: list(iter_carmen_log(path, batch_size=100,
                                                        errors="skip")))
    assert sum(b.n_scans for b in batches) == scans.n_scans and len(msgs) == 1
    assert not full.truncated


def test_carmen_cut_gzip_synthetic(tmp_path):
    path = tmp_path / "s.log.gz"
    with gzip.open(path, "wt") as fh:
        for k in range(4000):
            fh.write(_flaser(np.arange(1, 181) * 0.01 + k, ts=float(k)))
    data = path.read_bytes()
    path.write_bytes(data[: len(data) - 100])
    scans, _ = _quiet(read_carmen_log, path, errors="skip")
    assert 3000 < scans.n_scans < 4000 and scans.truncated
    np.testing.assert_array_equal(scans.timestamps, np.arange(scans.n_scans))


def test_carmen_first_line_with_a_wrong_count_is_the_one_blamed(tmp_path, shared_data):
    src = _real_log(shared_data)
    full = read_carmen_log(src)
    lines = gzip.open(src, "rt").read().splitlines(keepends=True)
    first = next(k for k, line in enumerate(lines) if line.startswith("FLASER"))
    tok = lines[first].split()
    tok[1] = str(int(tok[1]) + 2)  # two readings too many, the tail read as readings
    lines[first] = " ".join(tok) + "\n"
    path = tmp_path / "plus2.log"
    path.write_text("".join(lines))
    with pytest.raises(ValueError, match=rf"plus2\.log: line {first + 1}: malformed"):
        read_carmen_log(path)
    scans, msgs = _quiet(read_carmen_log, path, errors="skip")
    assert scans.n_scans == full.n_scans - 1 and scans.n_skipped == 1
    assert scans.n_beams == 180
    np.testing.assert_array_equal(scans.ranges, full.ranges[1:])
    assert "skipped 1 malformed line" in msgs[0]


def test_carmen_geometry_is_the_most_common_one(tmp_path):
    # the first line has a consistent but rare count (4 readings): the log's is 3
    path = tmp_path / "rare.log"
    path.write_text(_flaser([1, 2, 3, 4]) + "".join(_flaser([1, 2, 3], ts=k)
                                                      for k in range(5)))
    with pytest.raises(ValueError, match="line 1: .*most common"):
        read_carmen_log(path)
    scans, _ = _quiet(read_carmen_log, path, errors="skip")
    assert scans.ranges.shape == (5, 3) and scans.n_skipped == 1


@pytest.mark.parametrize("line", [
    "FLASER 3 1 2 3 1 2 nan 1 2 0.5 1.0 host 1.0\n",     # non-finite pose
    "FLASER 3 1 2 3 1 2 0.5 1 2 0.5 1.0 host oops\n",    # tail not a number
    "FLASER x 1 2 3 1 2 0.5 1 2 0.5 1.0 host 1.0\n",     # no count
    "FLASER -3 1 2 3 1 2 0.5 1 2 0.5 1.0 host 1.0\n",
    "FLASER 99999999999 1 2 3\n",
    "RAWLASER1 0 -0.5 nan 0.5 20 0.01 0 3 1 2 3 0 8.5 host 8.6\n",
    "RAWLASER1 0 -0.5 1.0 4.0 20 0.01 0 3 1 2 3 0 8.5 host 8.6\n",  # beams 8 rad apart
])
def test_carmen_malformed_lines(tmp_path, line):
    path = tmp_path / "m.log"
    head = line.split()[0]
    good = _flaser([1, 2, 3]) if head == "FLASER" else \
        "RAWLASER1 0 -0.5 1.0 0.5 20 0.01 0 3 1 2 3 0 8.5 host 8.6\n"
    path.write_text(good + line + good)
    with pytest.raises(ValueError, match=r"m\.log: line 2"):
        read_carmen_log(path)
    scans, _ = _quiet(read_carmen_log, path, errors="skip")
    assert scans.n_scans == 2 and scans.n_skipped == 1
    assert np.all(np.isfinite(scans.poses)) or head != "FLASER"


@pytest.mark.parametrize("reader", ["carmen", "rosbag", "csv"])
@pytest.mark.parametrize("bad", [-1, -5, 1.5, True, "3"])
def test_max_scans_must_be_none_or_non_negative_int(tmp_path, reader, bad):
    fn = {"carmen": read_carmen_log, "rosbag": read_rosbag, "csv": read_scan_csv}[reader]
    with pytest.raises(ValueError, match="max_scans"):
        fn(tmp_path / "never_opened", max_scans=bad)


def test_max_scans_zero_and_none(tmp_path):
    path = tmp_path / "z.log"
    path.write_text("".join(_flaser([1, 2, 3], ts=k) for k in range(5)))
    empty = read_carmen_log(path, max_scans=0)
    assert empty.ranges.shape == (0, 3)
    assert read_carmen_log(path, max_scans=None).n_scans == 5
    assert read_carmen_log(path, max_scans=2).n_scans == 2
    csv = tmp_path / "z.csv"
    write_scan_csv(LaserScans(np.ones((4, 3)), 0.0, 0.1), csv)
    assert read_scan_csv(csv, max_scans=3).n_scans == 3
    assert read_scan_csv([csv, csv], max_scans=6).n_scans == 6
    assert read_scan_csv(csv, max_scans=0).n_scans == 0


# --------------------------------------------------------------------------------- CSV
def test_csv_huge_label_names_column_and_line(tmp_path):
    path = tmp_path / "lab.csv"
    path.write_text("theta,range,label\n0.0,1.0,0\n0.1,1.0,1e30\n0.2,1.0,1\n")
    with pytest.raises(ValueError, match=r"lab\.csv: line 3: label 1e30 .*int64"):
        read_scan_csv(path)  # was INT64_MIN
    for bad in ("9223372036854775808", "inf", "nan", "1.5", "-1e19"):
        path.write_text(f"theta,range,label\n0.0,1.0,0\n0.1,1.0,{bad}\n0.2,1.0,1\n")
        with pytest.raises(ValueError, match=r"line 3: label"):
            read_scan_csv(path)
    path.write_text("theta,range,label\n0.0,1.0,-9223372036854775808\n"
                    "0.1,1.0,9223372036854775807\n0.2,1.0,2.0\n")
    assert read_scan_csv(path).beam_labels.tolist() == [
        [-2**63, 2**63 - 1, 2]]


def test_csv_tiny_increment_round_trips(tmp_path):
    scans = LaserScans(np.linspace(1, 2, 50)[None], angle_min=1.0, angle_increment=1e-9,
                       timestamps=[1.7e9 + 0.123456789])
    path = tmp_path / "tiny.csv"
    write_scan_csv(scans, path)  # theta was written with %.12g: unreadable
    back = read_scan_csv(path)
    assert back.angle_increment == 1e-9 and back.angle_min == 1.0
    np.testing.assert_array_equal(back.angles, scans.angles)
    np.testing.assert_array_equal(back.timestamps, scans.timestamps)
    # without the geometry comment, the angles alone still read back
    text = path.read_text().split("\n", 1)[1]
    path.write_text(text)
    back = read_scan_csv(path)
    assert back.angle_increment == pytest.approx(1e-9, rel=1e-6)


def test_csv_garbage_names_the_file(tmp_path):
    path = tmp_path / "garbage.csv"
    path.write_bytes(bytes(range(256)) * 4)
    for errors in ("raise", "skip"):
        with pytest.raises(ValueError, match=r"garbage\.csv"):
            read_scan_csv(path, errors=errors)  # was UnicodeDecodeError
    path.write_bytes(b"theta,range\n0.0,1.0\n0.1,\xff\xfe\n")
    with pytest.raises(ValueError, match=r"garbage\.csv: line 3: not UTF-8"):
        read_scan_csv(path)
    path.write_bytes(b"")
    with pytest.raises(ValueError, match=r"garbage\.csv: no header"):
        read_scan_csv(path)
    path.write_bytes(b"theta,range\n")
    with pytest.raises(ValueError, match=r"garbage\.csv: no beam rows"):
        read_scan_csv(path)


@pytest.mark.parametrize("row, why", [
    ("0.1,1.0,0,7", "fields"),          # a field too many
    ("0.1,1.0", "missing"),             # a field too few
    ("0.1,,0", "missing"),
    ("nan,1.0,0", "theta"),
    ("0.1,1.0.0,0", "not a number"),
])
def test_csv_malformed_rows(tmp_path, row, why):
    path = tmp_path / "rows.csv"
    path.write_text(f"theta,range,label\n0.0,1.0,0\n0.1,1.0,0\n{row}\n0.2,1.0,1\n")
    with pytest.raises(ValueError, match=rf"rows\.csv.*line 4.*{why}|rows\.csv.*{why}.*4"):
        read_scan_csv(path)
    scans, msgs = _quiet(read_scan_csv, path, errors="skip")
    assert scans.n_skipped == 1 and scans.n_beams == 3
    assert "rows.csv: skipped 1 malformed row" in msgs[0]


def test_csv_first_row_with_extra_fields_is_not_cut(tmp_path):
    path = tmp_path / "first.csv"
    path.write_text("theta,range\n0.0,1.0,5,5,5,5,5,5,5\n0.1,1.0\n0.2,1.0\n")
    with pytest.raises(ValueError, match=r"first\.csv"):
        read_scan_csv(path)


def test_csv_beams_over_more_than_a_turn_are_refused(tmp_path):
    path = tmp_path / "turns.csv"
    path.write_text("scan,theta,range\n0,0.0,1\n0,5.0,1\n0,10.0,1\n")
    with pytest.raises(ValueError, match=r"turns\.csv: scan 0\b.*more than a full turn"):
        read_scan_csv(path)
    # the same geometry stated by the writer's comment line
    meta = ('# skboostrange-scans {"angle_min": 0.0, "angle_increment": 5.0, "range_min": 0.0, '
            '"range_max": 30.0}\n')
    path.write_text(meta + "theta,range\n0.0,1\n5.0,1\n10.0,1\n")
    with pytest.raises(ValueError, match=r"turns\.csv: scan 0\b.*more than a full turn"):
        read_scan_csv(path)


def test_csv_scans_must_share_the_increment(tmp_path):
    path = tmp_path / "inc.csv"
    path.write_text("scan,theta,range\n0,0.0,1\n0,0.1,1\n0,0.2,1\n1,0.0,1\n1,0.2,1\n"
                    "1,0.4,1\n")
    with pytest.raises(ValueError, match=r"inc\.csv: scan 1"):
        read_scan_csv(path)


# ---------------------------------------------------------------------------- ROS bags
def _write(path, scans, ros2, version=8):
    """Write LaserScan messages given as dicts (field overrides) with rosbags."""
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_HUMBLE if ros2 else Stores.ROS1_NOETIC)
    Scan = store.types["sensor_msgs/msg/LaserScan"]
    Header = store.types["std_msgs/msg/Header"]
    Time = store.types["builtin_interfaces/msg/Time"]
    if ros2:
        from rosbags.rosbag2 import Writer
        writer, ser = Writer(path, version=version), store.serialize_cdr
    else:
        from rosbags.rosbag1 import Writer
        writer, ser = Writer(path), store.serialize_ros1
    with writer:
        conn = writer.add_connection("/scan", Scan.__msgtype__, typestore=store)
        for k, over in enumerate(scans):
            kw = dict(angle_min=-0.5, angle_max=0.5, angle_increment=0.25,
                      time_increment=0.0, scan_time=0.1, range_min=0.1, range_max=30.0,
                      ranges=np.arange(1, 6, dtype=np.float32) + k,
                      intensities=np.zeros(0, np.float32))
            kw.update(over)
            hkw = dict(stamp=Time(sec=100 + k, nanosec=0), frame_id="laser")
            if not ros2:
                hkw["seq"] = k
            writer.write(conn, (1000 + k) * 10**9,
                         ser(Scan(header=Header(**hkw), **kw), Scan.__msgtype__))


@needs_rosbags
@pytest.mark.parametrize("ros2", [False, True])
@pytest.mark.parametrize("bad, why", [
    (dict(ranges=np.zeros(0, np.float32)), "0 beams"),
    (dict(angle_increment=0.0), "angle_increment"),
    (dict(range_max=float("nan")), "range_max"),
    (dict(range_min=5.0, range_max=1.0), "range_max"),
    (dict(angle_min=float("inf")), "angle_min"),
    (dict(angle_increment=2.0), "more than a full turn"),
])
def test_rosbag_unusable_geometry(tmp_path, ros2, bad, why):
    path = tmp_path / ("bag2" if ros2 else "g.bag")
    _write(path, [{}, {}, bad, {}], ros2)
    name = "bag2" if ros2 else r"g\.bag"
    with pytest.raises(ValueError, match=rf"{name}: /scan message 2 .*{why}"):
        read_rosbag(path)
    scans, msgs = _quiet(read_rosbag, path, errors="skip")
    assert scans.n_scans == 3 and scans.n_skipped == 1
    np.testing.assert_array_equal(scans.ranges[2], np.arange(1, 6) + 3)
    assert "skipped 1 malformed message" in msgs[0]
    # a topic whose every scan is unusable: an error naming file and topic
    _write(tmp_path / ("all2" if ros2 else "all.bag"), [bad, bad], ros2)
    with pytest.raises(ValueError, match="/scan"):
        _quiet(read_rosbag, tmp_path / ("all2" if ros2 else "all.bag"), errors="skip")


@needs_rosbags
def test_rosbag_first_message_with_other_geometry_is_the_one_blamed(tmp_path):
    path = tmp_path / "first.bag"
    _write(path, [dict(ranges=np.ones(7, np.float32))] + [{}] * 6, False)
    with pytest.raises(ValueError, match="message 0 .*most common"):
        read_rosbag(path)
    scans, _ = _quiet(read_rosbag, path, errors="skip")
    assert scans.ranges.shape == (6, 5) and scans.n_skipped == 1


def _real_bag(shared_data, name="positive_2_extracted.bag"):
    return shared_data / "people" / "leg_tracker" / name


@needs_rosbags
@pytest.mark.parametrize("frac", [0.3, 0.75, 0.999])
def test_rosbag_cut_ros1_bag(tmp_path, shared_data, frac):
    src = _real_bag(shared_data)
    full = read_rosbag(src)
    data = src.read_bytes()
    path = tmp_path / "cut.bag"
    path.write_bytes(data[: int(len(data) * frac)])
    with pytest.raises(ValueError, match=r"cut\.bag: not a readable ROS bag.*"
                                         r"errors='skip'"):
        read_rosbag(path)  # was rosbags' AnyReaderError; the message says what to do
    scans, msgs = _quiet(read_rosbag, path, errors="skip")
    # the scans in front of the cut: the same ranges, stamps and positions as the
    # intact bag (messages are read in file order, which is time order here)
    k = scans.n_scans
    assert 0.8 * frac * full.n_scans - 3 < k <= full.n_scans and scans.truncated
    np.testing.assert_array_equal(scans.ranges, full.ranges[:k])
    np.testing.assert_array_equal(scans.timestamps, full.timestamps[:k])
    for a, b in zip(scans.annotations, full.annotations[:k]):
        if len(a):
            np.testing.assert_array_equal(a, b)
    assert len(msgs) == 1 and "cut.bag" in msgs[0] and "cut or damaged" in msgs[0]
    batches, msgs = _quiet(lambda: list(iter_rosbag(path, batch_size=10, errors="skip")))
    assert sum(b.n_scans for b in batches) == k and len(msgs) == 1


@needs_rosbags
def test_rosbag_cut_negative_bag_other_topics(tmp_path, shared_data):
    src = _real_bag(shared_data, "negative_2.bag")
    data = src.read_bytes()
    path = tmp_path / "neg.bag"
    path.write_bytes(data[: len(data) // 2])
    full = read_rosbag(src, "/rear_scan", max_scans=300)
    scans, _ = _quiet(read_rosbag, path, "/rear_scan", errors="skip")
    assert 100 < scans.n_scans < 300
    np.testing.assert_array_equal(scans.ranges, full.ranges[: scans.n_scans])


@needs_rosbags
def test_rosbag_bit_flips_never_escape_as_other_errors(tmp_path, shared_data):
    data = _real_bag(shared_data).read_bytes()
    full = read_rosbag(_real_bag(shared_data))
    rng = np.random.default_rng(7)
    path = tmp_path / "flip.bag"
    for _ in range(8):
        b = bytearray(data)
        for i in rng.integers(0, len(b), 30):
            b[i] ^= 1 << int(rng.integers(0, 8))
        path.write_bytes(bytes(b))
        for errors in ("raise", "skip"):
            try:
                scans, _ = _quiet(read_rosbag, path, errors=errors)
            except ValueError as exc:
                assert "flip.bag" in str(exc)
                continue
            assert scans.n_beams == full.n_beams and scans.n_scans <= full.n_scans


def _recover_traced(path, ros2):
    """The recovery reader of ``path`` and the peak of Python's allocations for it."""
    import tracemalloc

    from rosbags.typesys import Stores, get_typestore

    from skboostrange.scans._io_rosbag_recover import recover

    get_typestore(Stores.ROS2_HUMBLE if ros2 else Stores.ROS1_NOETIC)  # one-off cost
    tracemalloc.start()
    try:
        reader = recover(path)
        return reader, tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


@needs_rosbags
def test_rosbag_recovery_maps_the_bag_instead_of_copying_it(tmp_path, shared_data):
    # a cut bag is recovered from a memory map, its messages views of it: the
    # process holds neither the file nor a copy of every message (both would take
    # twice the file's size)
    data = _real_bag(shared_data, "demo_stationary_simple_environment.bag").read_bytes()
    path = tmp_path / "cut.bag"
    path.write_bytes(data[: 3 * len(data) // 4])
    reader, peak = _recover_traced(path, ros2=False)
    assert len(reader._messages) > 100
    assert peak < 0.25 * path.stat().st_size, peak
    # the messages read are the bag's own bytes, and closing frees the mapping
    full = read_rosbag(_real_bag(shared_data, "demo_stationary_simple_environment.bag"),
                       annotation_topic=None)
    reader.close()
    scans, _ = _quiet(read_rosbag, path, errors="skip", annotation_topic=None)
    np.testing.assert_array_equal(scans.ranges, full.ranges[: scans.n_scans])


@needs_rosbags
@pytest.mark.parametrize("content", [b"", b"#ROSBAG V2.0\n", b"\xff\xfe" * 500,
                                     b"#ROSBAG V2.0\n" + b"\x00" * 4096])
def test_rosbag_garbage_files(tmp_path, content):
    path = tmp_path / "junk.bag"
    path.write_bytes(content)
    for errors in ("raise", "skip"):
        with pytest.raises(ValueError, match=r"junk\.bag"):
            _quiet(read_rosbag, path, errors=errors)  # was UnicodeDecodeError


@needs_rosbags
@pytest.mark.parametrize("content, message", [
    (b"", r"run\.bag: the file is empty"),
    (b"\xff\xfe" * 500, r"run\.bag: not a ROS bag .*starts with '#ROSBAG V2\.0'"),
    (b"FLASER 3 1 2 3 0 0 0 0 0 0 1.0 host 1.0\n", r"run\.bag: not a ROS bag .*folder"),
    (b"\x89MCAP0\r\n" + b"\x00" * 64, r"run\.bag: an MCAP file that cannot be read")])
def test_rosbag_file_that_is_no_bag_says_so_without_the_skip_hint(tmp_path, content,
                                                                   message):
    # nothing can be recovered from a file without a ROS 1 bag's first line, so the
    # error does not send the user to errors='skip'
    path = tmp_path / "run.bag"
    path.write_bytes(content)
    for errors in ("raise", "skip"):
        with pytest.raises(ValueError, match=message) as info:
            _quiet(read_rosbag, path, errors=errors)
        assert "errors='skip'" not in str(info.value)


@needs_rosbags
def test_rosbag_cut_ros2_database_given_alone_points_to_its_folder(tmp_path):
    # a cut .db3 is recovered from its bag folder, not from the file itself: the
    # error says so instead of calling it "not a ROS bag"
    bag = tmp_path / "run"
    _write(bag, [dict(ranges=np.full(500, 1.0 + k, np.float32), angle_min=-0.5,
                      angle_increment=1.0 / 499, angle_max=0.5) for k in range(200)], True)
    db = next(bag.glob("*.db3"))
    db.write_bytes(db.read_bytes()[: db.stat().st_size // 2])
    for errors in ("raise", "skip"):
        with pytest.raises(ValueError, match=r"run\.db3: a ROS 2 database that cannot "
                                             r"be read .*folder '.*run' with errors='skip'"):
            _quiet(read_rosbag, db, errors=errors)
    scans, _ = _quiet(read_rosbag, bag, errors="skip")
    assert 0 < scans.n_scans < 200
    np.testing.assert_array_equal(scans.ranges[:, 0], 1.0 + np.arange(scans.n_scans))


@needs_rosbags
def test_rosbag_cut_ros2_recovery_fetches_data_when_read(tmp_path, monkeypatch):
    # the recovery reader of a cut ROS 2 bag holds where its messages are, not
    # their data (a bag of camera images would sit in memory), and its padded copy
    # of the database is gone once the reader is closed
    import tempfile

    whole = tmp_path / "whole"
    _write(whole, [dict(ranges=np.full(2000, 1.0 + k, np.float32), angle_min=-0.5,
                        angle_increment=1.0 / 1999, angle_max=0.5) for k in range(300)],
           True)
    cut = tmp_path / "cut2"
    shutil.copytree(whole, cut)
    db = next(cut.glob("*.db3"))
    data = db.read_bytes()
    db.write_bytes(data[: int(len(data) * 0.8)])
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path / "tmp"))
    (tmp_path / "tmp").mkdir()
    reader, peak = _recover_traced(cut, ros2=True)
    n = len(reader._messages)
    assert 100 < n < 300
    assert peak < 0.25 * db.stat().st_size, peak
    assert any((tmp_path / "tmp").iterdir())  # the padded copy, while open
    got = [np.frombuffer(reader.deserialize(raw, c.msgtype).ranges, np.float32)[0]
           for c, _, raw in reader.messages()]
    np.testing.assert_array_equal(got, 1.0 + np.arange(n))
    reader.close()
    assert not any((tmp_path / "tmp").iterdir())
    scans, _ = _quiet(read_rosbag, cut, errors="skip")
    assert scans.n_scans == n and not any((tmp_path / "tmp").iterdir())


@needs_rosbags
@pytest.mark.parametrize("frac", [0.6, 0.9])
def test_rosbag_cut_ros2_sqlite(tmp_path, frac):
    whole = tmp_path / "whole"
    _write(whole, [{}] * 300, True)
    full = read_rosbag(whole)
    cut = tmp_path / "cut2"
    shutil.copytree(whole, cut)
    db = next(cut.glob("*.db3"))
    data = db.read_bytes()
    db.write_bytes(data[: int(len(data) * frac)])
    with pytest.raises(ValueError, match=r"cut2: not a readable ROS bag"):
        read_rosbag(cut)
    scans, msgs = _quiet(read_rosbag, cut, errors="skip")
    k = scans.n_scans
    # the first pages hold the tables, the last ones the index: k is not frac * 300
    assert 0.15 * 300 < k < 300 and scans.truncated
    np.testing.assert_array_equal(scans.ranges, full.ranges[:k])
    assert "cut2" in msgs[0]
    # the metadata file lost as well: the database alone is read
    (cut / "metadata.yaml").write_text("rosbag2_bagfile_information: {version: [")
    scans2, _ = _quiet(read_rosbag, cut, errors="skip")
    assert scans2.n_scans == k
    with pytest.raises(ValueError, match="cut2"):
        read_rosbag(cut)


@needs_rosbags
def test_rosbag_damaged_chunk_reports_the_lost_count(tmp_path):
    from rosbags.rosbag1 import Reader

    path = tmp_path / "chunks.bag"
    _write(path, [{}] * 40, False)
    with Reader(path) as r:  # one chunk per message is not guaranteed: find one
        positions = sorted(r.chunks)
        datapos = r.chunks[positions[-1]].datapos
    data = bytearray(path.read_bytes())
    data[datapos + 4] ^= 0xFF  # the header length of a record inside the last chunk
    path.write_bytes(bytes(data))
    try:
        scans, msgs = _quiet(read_rosbag, path, errors="skip")
    except ValueError as exc:  # pragma: no cover - depends on the chunking
        assert "chunks.bag" in str(exc)
        return
    assert scans.n_scans <= 40
    np.testing.assert_array_equal(scans.ranges[0], np.arange(1, 6))


@pytest.mark.parametrize("chunk", [3, 7, 45, 1 << 18])
def test_csv_bad_rows_across_parse_chunks(tmp_path, monkeypatch, chunk):
    import skboostrange.scans._io_csv as csv_module

    monkeypatch.setattr(csv_module, "_CHUNK", chunk)
    rng = np.random.default_rng(0)
    scans = LaserScans(rng.uniform(1, 2, (9, 5)), 0.0, 0.1,
                       beam_labels=rng.integers(0, 3, (9, 5)))
    path = tmp_path / "chunks.csv"
    write_scan_csv(scans, path)
    lines = path.read_text().splitlines(keepends=True)
    lines.insert(2 + 5 * 6, "junk,junk\n")        # a value error after the first chunks
    lines.insert(2 + 5 * 3, "0,0,0.1,1,1,9,9\n")  # and a row with too many fields
    path.write_text("".join(lines))
    with pytest.raises(ValueError, match=r"chunks\.csv.*line 18"):
        read_scan_csv(path)
    back, _ = _quiet(read_scan_csv, path, errors="skip")
    assert back.n_skipped == 2
    np.testing.assert_array_equal(back.ranges, scans.ranges)
    np.testing.assert_array_equal(back.beam_labels, scans.beam_labels)
    batches, _ = _quiet(lambda: list(iter_scan_csv(path, batch_size=4, errors="skip")))
    assert [b.n_scans for b in batches] == [4, 4, 1]
    assert sum(b.n_skipped for b in batches) == 2


def test_digit_separators_are_not_numbers(tmp_path):
    # Python's float() reads "1_0" as 10.0; no CSV or CARMEN writer means that
    path = tmp_path / "sep.csv"
    path.write_text("theta,range,label\n0.0,1_0,0\n0.1,1.0,0\n0.2,1.0,1_1\n")
    with pytest.raises(ValueError, match=r"sep\.csv: line 2: range 1_0"):
        read_scan_csv(path)
    log = tmp_path / "sep.log"
    log.write_text(_flaser([1, 2, 3]) + _flaser([1, 2, 3]).replace(" 2 3 ", " 2_0 3 ", 1)
                   + _flaser([1, 2, 3]).replace("host", "my_host"))
    with pytest.raises(ValueError, match=r"sep\.log: line 2"):
        read_carmen_log(log)
    scans, _ = _quiet(read_carmen_log, log, errors="skip")
    assert scans.n_scans == 2 and scans.n_skipped == 1
