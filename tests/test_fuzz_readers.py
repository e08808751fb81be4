"""Property-based tests of the three readers on random and hostile files.

Properties: the only exceptions are ValueError (or TypeError) whose message names the
file; what is returned is a valid LaserScans (finite angles, poses finite where the
reader documents it, int64 labels); "skip" never raises where "raise" would return;
and write_scan_csv then read_scan_csv gives everything back bit for bit.

The number of examples per test comes from the hypothesis profile (tests/conftest.py:
"ci" by default, HYPOTHESIS_PROFILE=long for a deeper run).
"""

import gzip
import shutil
import tempfile
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from skboostrange.scans import (
    LaserScans,
    read_carmen_log,
    read_rosbag,
    read_scan_csv,
    write_scan_csv,
)
from skboostrange.scans._scan import span_problem

needs_rosbags = pytest.mark.needs_rosbags  # skipped without rosbags (conftest.py)


@pytest.fixture(scope="module")
def workdir():
    with tempfile.TemporaryDirectory(prefix="skbr_fuzz_") as tmp:
        yield Path(tmp)


def _read(fn, path, *args, **kwargs):
    """Run a reader; its result, or None when it raised an allowed, well-worded error."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        try:
            return fn(path, *args, **kwargs)
        except (ValueError, TypeError) as exc:
            assert Path(path).name in str(exc), f"the error does not name the file: {exc}"
            return None


def _valid(scans, poses_finite=False):
    assert isinstance(scans, LaserScans)
    assert np.isfinite(scans.angle_min) and np.isfinite(scans.angle_increment)
    assert scans.angle_increment != 0 and scans.range_max > scans.range_min
    assert scans.ranges.dtype == np.float64 and scans.ranges.ndim == 2
    assert scans.n_skipped >= 0 and scans.truncated in (True, False)
    if scans.beam_labels is not None:
        assert scans.beam_labels.dtype == np.int64
    if poses_finite and scans.poses is not None:
        assert np.all(np.isfinite(scans.poses))


# damage done to a valid file's bytes
@st.composite
def damaged(draw, data):
    kind = draw(st.sampled_from(["cut", "flip", "splice", "drop", "empty", "garbage"]))
    n = len(data)
    if kind == "cut":
        return data[: draw(st.integers(0, max(n - 1, 0)))]
    if kind == "flip":
        b = bytearray(data)
        for _ in range(draw(st.integers(1, 8))):
            i = draw(st.integers(0, n - 1))
            b[i] ^= 1 << draw(st.integers(0, 7))
        return bytes(b)
    if kind == "splice":
        i = draw(st.integers(0, n))
        return data[:i] + draw(st.binary(min_size=1, max_size=40)) + data[i:]
    if kind == "drop":
        i = draw(st.integers(0, n - 1))
        return data[:i] + data[i + draw(st.integers(1, 64)):]
    if kind == "empty":
        return b""
    return draw(st.binary(min_size=1, max_size=400))


# ------------------------------------------------------------------------ CSV round trip
_floats = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -0.0, 5e-324, -5e-324, 2.2250738585072014e-308,
                     1.7976931348623157e308, -1.7976931348623157e308, 1e-9, 0.1]))


@st.composite
def laser_scans(draw):
    n_scans = draw(st.integers(0, 4))
    n_beams = draw(st.integers(1, 6))
    ranges = draw(hnp.arrays(np.float64, (n_scans, n_beams), elements=_floats))
    amin = draw(st.floats(-1e6, 1e6, allow_nan=False))
    # any increment with which the beams cover at most a full turn
    turn = 2 * np.pi / max(n_beams - 1, 1)
    inc = draw(st.one_of(st.sampled_from([1e-9, -1e-9, 1e-300, 0.0061359, np.pi / 180]),
                         st.floats(-turn, turn, allow_nan=False).filter(lambda v: v != 0)))
    rmin = draw(st.floats(-1e300, 1e300, allow_nan=False))
    rmax = draw(st.one_of(st.just(np.inf), st.floats(allow_nan=False)).filter(
        lambda v: v > rmin))
    stamps = draw(hnp.arrays(np.float64, (n_scans,), elements=_floats))
    labels = None
    if draw(st.booleans()):
        labels = draw(hnp.arrays(np.int64, (n_scans, n_beams), elements=st.one_of(
            st.integers(-2**63, 2**63 - 1), st.sampled_from([-2**63, 2**63 - 1, 0]))))
    frame = draw(st.text(max_size=8))
    return LaserScans(ranges, amin, inc, range_min=rmin, range_max=rmax,
                      timestamps=stamps, beam_labels=labels, frame_id=frame)


def _same_floats(a, b):
    a, b = np.asarray(a), np.asarray(b)
    nan = np.isnan(a)
    return a.shape == b.shape and np.array_equal(nan, np.isnan(b)) and np.array_equal(
        a[~nan].view(np.int64), b[~nan].view(np.int64))  # -0.0 stays -0.0


@given(scans=laser_scans())
def test_csv_write_read_round_trip_is_exact(workdir, scans):
    path = workdir / "round_trip.csv"
    write_scan_csv(scans, path)
    if scans.n_scans == 0:
        with pytest.raises(ValueError, match="round_trip.csv: no beam rows"):
            read_scan_csv(path)
        return
    back = read_scan_csv(path)
    assert _same_floats(back.ranges, scans.ranges)
    assert _same_floats(back.timestamps, scans.timestamps)
    assert back.angle_min == scans.angle_min
    assert back.angle_increment == scans.angle_increment
    assert _same_floats(back.angles, scans.angles)
    assert (back.range_min, back.range_max) == (scans.range_min, scans.range_max)
    assert back.frame_id == scans.frame_id
    if scans.beam_labels is None:
        assert back.beam_labels is None
    else:
        np.testing.assert_array_equal(back.beam_labels, scans.beam_labels)
    assert back.n_skipped == 0 and not back.truncated


# ------------------------------------------------------------------------ CSV, hostile
def _csv_bytes():
    rng = np.random.default_rng(3)
    scans = LaserScans(rng.uniform(0.1, 5, (3, 6)), -0.3, 0.1, range_max=8.0,
                       timestamps=[0.0, 0.1, 0.2],
                       beam_labels=rng.integers(0, 3, (3, 6)))
    buf = Path(tempfile.mkdtemp(prefix="skbr_csv_")) / "base.csv"
    write_scan_csv(scans, buf)
    data = buf.read_bytes()
    shutil.rmtree(buf.parent)
    return data


_CSV = _csv_bytes()
_HAND = b"# a scan\ntheta,range,label\n-0.1,2.0,0\n0.0,2.1,1\n0.1,2.2,1\n0.2,nan,0\n"


@given(data=st.one_of(damaged(_CSV), damaged(_HAND)),
       errors=st.sampled_from(["raise", "skip"]), chunk=st.sampled_from([2, 5, 1 << 18]))
def test_csv_reader_on_damaged_files(workdir, data, errors, chunk):
    import skboostrange.scans._io_csv as csv_module

    path = workdir / "hostile.csv"
    path.write_bytes(data)
    saved, csv_module._CHUNK = csv_module._CHUNK, chunk  # damage across parse chunks
    try:
        scans = _read(read_scan_csv, path, errors=errors)
    finally:
        csv_module._CHUNK = saved
    if scans is not None:
        _valid(scans)
        if errors == "raise":
            assert scans.n_skipped == 0


@given(text=st.text(alphabet=st.sampled_from(list("0123456789.,-+eE#\n naif")),
                    max_size=300),
       header=st.sampled_from(["theta,range\n", "theta,range,label\n",
                               "scan,theta,range,label,timestamp\n", ""]))
def test_csv_reader_on_random_text(workdir, text, header):
    path = workdir / "random.csv"
    path.write_text(header + text)
    for errors in ("raise", "skip"):
        scans = _read(read_scan_csv, path, errors=errors)
        if scans is not None:
            _valid(scans)


@given(data=damaged(_CSV))
def test_csv_skip_keeps_what_raise_keeps(workdir, data):
    path = workdir / "both.csv"
    path.write_bytes(data)
    strict = _read(read_scan_csv, path)
    if strict is not None:  # nothing malformed: skip returns the same
        lenient = _read(read_scan_csv, path, errors="skip")
        assert lenient is not None and lenient.n_skipped == 0
        assert _same_floats(lenient.ranges, strict.ranges)


# ------------------------------------------------------------------------------ CARMEN
def _flaser(rng, k):
    n = 8
    vals = " ".join(repr(float(v)) for v in rng.uniform(0.1, 80, n))
    return f"FLASER {n} {vals} 1.5 2.5 0.1 1.5 2.5 0.1 {k}.25 host {k}.5\n"


_RNG = np.random.default_rng(5)
_LOG = ("# CARMEN\nPARAM robot_frontlaser_offset 0.0 nohost 0\n"
        + "".join("ODOM 0 0 0 0 0 0 1.0 h 1.0\n" + _flaser(_RNG, k) for k in range(12))
        + "RAWLASER1 0 -0.5 1.0 0.5 20 0.01 0 3 1 2 3 0 8.5 host 8.6\n").encode()


@given(data=damaged(_LOG), gz=st.booleans(), errors=st.sampled_from(["raise", "skip"]))
def test_carmen_reader_on_damaged_logs(workdir, data, gz, errors):
    path = workdir / ("hostile.log.gz" if gz else "hostile.log")
    if gz:  # damaged text, compressed (damaged compressed bytes: the next test)
        data = gzip.compress(data)
    path.write_bytes(data)
    scans = _read(read_carmen_log, path, errors=errors)
    if scans is not None:
        _valid(scans, poses_finite=scans.frame_id in ("FLASER", "RLASER", "ROBOTLASER1"))


@given(data=damaged(gzip.compress(_LOG)), errors=st.sampled_from(["raise", "skip"]))
def test_carmen_reader_on_damaged_gzip(workdir, data, errors):
    path = workdir / "hostile_z.log.gz"
    path.write_bytes(data)
    scans = _read(read_carmen_log, path, errors=errors)
    if scans is not None:
        _valid(scans, poses_finite=True)


@given(ranges=st.lists(st.lists(_floats, min_size=4, max_size=4), min_size=1,
                       max_size=5),
       pose=st.lists(st.floats(-1e300, 1e300, allow_nan=False), min_size=3, max_size=3))
def test_carmen_reads_back_what_a_line_holds(workdir, ranges, pose):
    path = workdir / "exact.log"
    lines = "".join(
        f"FLASER 4 {' '.join(repr(v) for v in r)} {' '.join(map(repr, pose))} "
        f"{' '.join(map(repr, pose))} {k}.5 host {k}.5\n" for k, r in enumerate(ranges))
    path.write_text(lines)
    scans = read_carmen_log(path)
    assert _same_floats(scans.ranges, np.array(ranges))
    assert _same_floats(scans.poses, np.tile(pose, (len(ranges), 1)))
    assert scans.n_skipped == 0


# ---------------------------------------------------------------------------- ROS bags
def _bag_bytes(ros2):
    from test_bad_input_readers import _write

    tmp = Path(tempfile.mkdtemp(prefix="skbr_bag_"))
    try:
        path = tmp / ("b2" if ros2 else "b.bag")
        _write(path, [{}] * 12, ros2)
        if ros2:
            return {p.name: p.read_bytes() for p in path.iterdir()}
        return path.read_bytes()
    finally:
        shutil.rmtree(tmp)


@pytest.fixture(scope="module")
def ros1_bag():
    return _bag_bytes(False)


@pytest.fixture(scope="module")
def ros2_bag():
    return _bag_bytes(True)


@needs_rosbags
@given(data=st.data(), errors=st.sampled_from(["raise", "skip"]))
def test_rosbag_reader_on_damaged_ros1_bags(workdir, ros1_bag, data, errors):
    path = workdir / "hostile.bag"
    path.write_bytes(data.draw(damaged(ros1_bag)))
    scans = _read(read_rosbag, path, errors=errors)
    if scans is not None:
        _valid(scans)
        assert scans.n_scans <= 12


@needs_rosbags
@given(data=st.data(), errors=st.sampled_from(["raise", "skip"]),
       target=st.sampled_from(["db3", "metadata.yaml"]))
def test_rosbag_reader_on_damaged_ros2_bags(workdir, ros2_bag, data, errors, target):
    path = workdir / "hostile_ros2"
    shutil.rmtree(path, ignore_errors=True)
    path.mkdir()
    for name, content in ros2_bag.items():
        if name.endswith(target):
            content = data.draw(damaged(content))
        (path / name).write_bytes(content)
    scans = _read(read_rosbag, path, errors=errors)
    if scans is not None:
        _valid(scans)
        assert scans.n_scans <= 12


@needs_rosbags
@given(ranges=hnp.arrays(np.float32, st.integers(1, 6), elements=st.floats(
           width=32, allow_nan=True, allow_infinity=True)),
       inc=st.floats(width=32), rmax=st.floats(width=32), ros2=st.booleans())
def test_rosbag_scans_with_any_values(workdir, ranges, inc, rmax, ros2):
    from test_bad_input_readers import _write

    path = workdir / ("values2" if ros2 else "values.bag")
    shutil.rmtree(path, ignore_errors=True)
    path.unlink(missing_ok=True)
    _write(path, [dict(ranges=ranges, angle_increment=inc, range_max=rmax)] * 2, ros2)
    scans = _read(read_rosbag, path)
    usable = np.isfinite(inc) and inc != 0 and rmax > 0.1 and (
        span_problem(len(ranges), inc) is None)   # beams within a full turn
    assert (scans is not None) == bool(usable)
    if scans is not None:
        _valid(scans)
        assert _same_floats(scans.ranges, np.tile(ranges.astype(np.float64), (2, 1)))
    skipped = _read(read_rosbag, path, errors="skip")
    assert (skipped is None) == (scans is None)
