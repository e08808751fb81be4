"""The ROS 2 node module: importable and runnable-with-a-clear-error without rclpy.

The node itself runs only where rclpy exists (a sourced ROS 2 environment); its test
is skipped elsewhere.
"""

import importlib.util
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
HAS_RCLPY = importlib.util.find_spec("rclpy") is not None


def _run(args, block_rclpy=False):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(ROOT), *filter(None, [os.environ.get("PYTHONPATH")])]))
    if block_rclpy:  # as if rclpy were not installed, even inside a ROS 2 environment
        code = ("import runpy, sys; sys.modules['rclpy'] = None; "
                "sys.argv = ['skboostrange.ros', *sys.argv[1:]]; "
                "runpy.run_module('skboostrange.ros', run_name='__main__', alter_sys=True)")
        cmd = [sys.executable, "-c", code, *args]
    else:
        cmd = [sys.executable, "-m", "skboostrange.ros", *args]
    return subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True,
                          timeout=120)


def test_package_imports_without_rclpy():
    res = subprocess.run(
        [sys.executable, "-c",
         "import sys; sys.modules['rclpy'] = None; import skboostrange.ros as r, "
         "skboostrange.ros._node as n; print(callable(r.main), sorted(n.PARAMETERS))"],
        cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    assert "True" in res.stdout and "'topic'" in res.stdout and "'threshold'" in res.stdout


def _check_no_rclpy_error(res):
    assert res.returncode == 2
    assert res.stdout == ""
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1, res.stderr
    assert "Traceback" not in res.stderr
    assert "rclpy" in lines[0] and "source /opt/ros/" in lines[0]
    assert lines[0].startswith("python -m skboostrange.ros: error:")


def test_without_rclpy_exits_2_with_one_line():
    _check_no_rclpy_error(_run(["--ros-args", "-p", "topic:=/scan"], block_rclpy=True))


@pytest.mark.skipif(HAS_RCLPY, reason="rclpy is installed here")
def test_python_m_without_rclpy_exits_2_with_one_line():
    _check_no_rclpy_error(_run([]))


def test_help_lists_the_parameters_without_ros():
    res = _run(["--help"], block_rclpy=True)
    assert res.returncode == 0, res.stderr
    from skboostrange.ros._node import PARAMETERS

    for name in PARAMETERS:
        assert f"  {name} " in res.stdout
    assert "--ros-args" in res.stdout


# -- with rclpy (a sourced ROS 2 environment) -------------------------------------------


def _rclpy_with(*params):
    rclpy = pytest.importorskip("rclpy")
    for pkg in ("sensor_msgs.msg", "std_msgs.msg", "visualization_msgs.msg"):
        pytest.importorskip(pkg)
    rclpy.init(args=["test", "--ros-args", "-p", "topic:=test_scan",
                     *[a for p in params for a in ("-p", p)]])
    return rclpy


@pytest.fixture
def rclpy_context():
    rclpy = _rclpy_with("threshold:=0", "marker_text:=false")
    yield rclpy
    rclpy.shutdown()


@pytest.fixture
def rclpy_places_context():
    rclpy = _rclpy_with("place_topic:=place")
    yield rclpy
    rclpy.shutdown()


def _laserscan(scans, k, stamp):
    """Scan ``k`` of ``scans`` as a sensor_msgs/msg/LaserScan of rclpy."""
    from sensor_msgs.msg import LaserScan

    msg = LaserScan()
    msg.header.frame_id = "laser"
    msg.header.stamp.sec = stamp
    msg.angle_min = float(scans.angle_min)
    msg.angle_increment = float(scans.angle_increment)
    msg.angle_max = float(scans.angles[-1])
    msg.range_min = float(scans.range_min)
    msg.range_max = float(min(scans.range_max, 1e30))
    msg.ranges = [float(r) if math.isfinite(r) else math.inf for r in scans.ranges[k]]
    return msg


def test_node_publishes_and_drops_bad_messages(rclpy_context):
    import numpy as np

    from skboostrange.datasets import make_people_scans
    from skboostrange.ros._node import make_node

    node = make_node()
    try:
        assert node.subscription.topic_name.endswith("/test_scan")
        assert node.core.detector_.threshold_ == 0.0
        sent = []
        node.poses_pub.publish = lambda m: sent.append(("poses", m))
        node.markers_pub.publish = lambda m: sent.append(("markers", m))
        scans = make_people_scans(n_scans=2, n_sequences=1, random_state=0)
        msg = _laserscan(scans, 0, stamp=5)
        node.on_scan(msg)
        assert [k for k, _ in sent] == ["poses", "markers"]
        poses, markers = sent[0][1], sent[1][1]
        assert len(poses.poses) == len(node.core.last_detections_) > 0
        assert len(markers.markers) == 1 + len(poses.poses)  # marker_text:=false
        assert poses.header.frame_id == "laser" and poses.header.stamp.sec == 5
        msg.angle_increment = 0.0
        node.on_scan(msg)  # logged and dropped, no exception
        assert len(sent) == 2
        np.testing.assert_array_equal(
            [p.position.x for p in poses.poses], node.core.last_detections_["x"])
    finally:
        node.destroy_node()


def test_node_publishes_the_place_of_every_scan(rclpy_places_context):
    from skboostrange import classify_places
    from skboostrange.datasets import make_floor_plan
    from skboostrange.ros._node import make_node

    node = make_node()
    try:
        assert node.place_pub.topic_name.endswith("/place")
        sent = []
        node.poses_pub.publish = lambda m: None
        node.markers_pub.publish = lambda m: None
        node.place_pub.publish = lambda m: sent.append(m.data)
        scans = make_floor_plan(n_rooms=3, random_state=0).labelled_scans(stride=40)
        for k in range(3):
            node.on_scan(_laserscan(scans, k, stamp=5 + k))
        assert sent == classify_places(scans[:3])["label"].tolist()
    finally:
        node.destroy_node()
