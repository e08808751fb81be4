"""The ROS 2 node's message handling, without ROS: rosbags' ROS 2 message types.

The LaserScan messages are the recorded scans of a leg_tracker bag, rebuilt as ROS 2
(Humble) messages and passed through CDR, as a ROS 2 node would receive them. The
expected detections come from the batch API (``detect_people`` / ``PeopleDetector``)
over the same scans read with ``read_rosbag``.
"""

import array
import collections.abc
import dataclasses
import math

import numpy as np
import pandas as pd
import pytest

rosbags = pytest.importorskip("rosbags")
from rosbags.highlevel import AnyReader  # noqa: E402
from rosbags.typesys import Stores, get_typestore  # noqa: E402

from skboostrange import read_rosbag  # noqa: E402
from skboostrange._detect import PeopleDetector, detect_people  # noqa: E402
from skboostrange.ros import (  # noqa: E402
    MessageTypes,
    PeopleNodeCore,
    detections_to_marker_array,
    detections_to_pose_array,
    laserscan_to_scans,
)

BAG = "people/leg_tracker/positive_1_extracted.bag"
TOPIC = "/training_scan"
STORE = get_typestore(Stores.ROS2_HUMBLE)
T = STORE.types
SCAN_TYPE = "sensor_msgs/msg/LaserScan"


def _ros2_scan(ros1, **changes):
    """A ROS 2 (Humble) LaserScan with the fields of a ROS 1 one, through CDR."""
    h = ros1.header
    fields = dict(
        header=T["std_msgs/msg/Header"](
            stamp=T["builtin_interfaces/msg/Time"](sec=h.stamp.sec,
                                                   nanosec=h.stamp.nanosec),
            frame_id=h.frame_id),
        angle_min=ros1.angle_min, angle_max=ros1.angle_max,
        angle_increment=ros1.angle_increment, time_increment=ros1.time_increment,
        scan_time=ros1.scan_time, range_min=ros1.range_min, range_max=ros1.range_max,
        ranges=np.asarray(ros1.ranges, dtype=np.float32),
        intensities=np.asarray(ros1.intensities, dtype=np.float32))
    fields.update(changes)
    msg = T[SCAN_TYPE](**fields)
    return STORE.deserialize_cdr(STORE.serialize_cdr(msg, SCAN_TYPE), SCAN_TYPE)


@pytest.fixture(scope="module")
def bag_path(shared_data):
    path = shared_data / BAG
    if not path.exists():
        pytest.skip(f"{BAG} is not in the recorded data")
    return path


@pytest.fixture(scope="module")
def messages(bag_path):
    with AnyReader([bag_path], default_typestore=get_typestore(Stores.ROS1_NOETIC)) as r:
        conns = [c for c in r.connections if c.topic == TOPIC]
        return [_ros2_scan(r.deserialize(raw, c.msgtype))
                for c, _, raw in r.messages(connections=conns)]


@pytest.fixture(scope="module")
def scans(bag_path):
    return read_rosbag(bag_path, TOPIC, annotation_topic=None)


@pytest.fixture(scope="module")
def types():
    return MessageTypes.from_typestore(STORE)


def _with(msg, **changes):
    """A copy of a (frozen or not) rosbags message with some fields replaced."""
    return dataclasses.replace(msg, **changes)


# -- LaserScan -> LaserScans --------------------------------------------------------------


def test_laserscan_to_scans_matches_the_bag_reader(messages, scans):
    assert len(messages) == scans.n_scans > 100
    one = [laserscan_to_scans(m) for m in messages]
    np.testing.assert_array_equal(np.vstack([s.ranges for s in one]), scans.ranges)
    np.testing.assert_array_equal([s.timestamps[0] for s in one], scans.timestamps)
    for s in one[:3]:
        assert s.shape == (1, scans.n_beams)
        assert (s.angle_min, s.angle_increment, s.range_min, s.range_max, s.frame_id) == (
            scans.angle_min, scans.angle_increment, scans.range_min, scans.range_max,
            scans.frame_id)
    h = messages[0].header
    assert one[0].timestamps[0] == h.stamp.sec + 1e-9 * h.stamp.nanosec


def test_unset_stamp_is_nan(messages):
    zero = T["builtin_interfaces/msg/Time"](sec=0, nanosec=0)
    msg = _with(messages[0], header=_with(messages[0].header, stamp=zero))
    assert math.isnan(laserscan_to_scans(msg).timestamps[0])


def test_intensities_of_one_value_per_beam_are_accepted(messages):
    msg = messages[0]
    ok = _with(msg, intensities=np.ones(len(msg.ranges), np.float32))
    np.testing.assert_array_equal(laserscan_to_scans(ok).ranges,
                                  laserscan_to_scans(msg).ranges)


BAD_FIELDS = [
    ("ranges", dict(ranges=np.array([], np.float32)), "LaserScan.ranges"),
    ("zero increment", dict(angle_increment=0.0), "LaserScan.angle_increment"),
    ("inf increment", dict(angle_increment=math.inf), "LaserScan.angle_increment"),
    ("nan increment", dict(angle_increment=math.nan), "LaserScan.angle_increment"),
    ("beams over more than a turn", dict(angle_increment=0.5), "LaserScan.angle_increment"),
    ("inf angle_min", dict(angle_min=-math.inf), "LaserScan.angle_min"),
    ("nan range_max", dict(range_max=math.nan), "LaserScan.range_max"),
    ("nan range_min", dict(range_min=math.nan), "LaserScan.range_min"),
    ("range_max below range_min", dict(range_min=5.0, range_max=1.0),
     "LaserScan.range_max"),
    ("intensities", dict(intensities=np.ones(3, np.float32)), "LaserScan.intensities"),
]


@pytest.mark.parametrize("changes, field", [b[1:] for b in BAD_FIELDS],
                         ids=[b[0] for b in BAD_FIELDS])
def test_bad_message_raises_naming_the_field(messages, changes, field):
    msg = _with(messages[0], **changes)
    with pytest.raises(ValueError, match=field.replace(".", r"\.")):
        laserscan_to_scans(msg)


# -- the core against the batch API -----------------------------------------------------


def test_poses_equal_detect_people(messages, scans, types):
    expected = detect_people(scans)
    assert len(expected) > 20 and expected["scan"].nunique() > 10
    core = PeopleNodeCore(types)
    for k, msg in enumerate(messages):
        poses, markers = core.process(msg)
        want = expected[expected["scan"] == k]
        got = np.array([(p.position.x, p.position.y, p.position.z) for p in poses.poses]
                       ).reshape(-1, 3)
        assert got.shape == (len(want), 3)
        if len(want):
            np.testing.assert_array_equal(got[:, 0], want["x"])
            np.testing.assert_array_equal(got[:, 1], want["y"])
            np.testing.assert_array_equal(got[:, 2], 0.0)
            np.testing.assert_array_equal(core.last_detections_["time"], want["time"])
        for p in poses.poses:
            q = p.orientation
            assert (q.x, q.y, q.z, q.w) == (0.0, 0.0, 0.0, 1.0)
        for m in (poses, *markers.markers):
            assert m.header.frame_id == msg.header.frame_id == scans.frame_id
            assert (m.header.stamp.sec, m.header.stamp.nanosec) == (
                msg.header.stamp.sec, msg.header.stamp.nanosec)
    assert core.n_messages_ == len(messages)


def _all_scores(core_or_det, batches):
    return np.concatenate([core_or_det(b)["score"].to_numpy() for b in batches])


def test_core_carries_the_previous_scan_like_a_batch(messages, scans, types):
    # threshold 0: every segment is a detection, so every score is compared
    batch = PeopleDetector(threshold=0.0).update(scans)
    core = PeopleNodeCore(types, threshold=0.0)
    streamed = pd.concat([core.detect(m) for m in messages], ignore_index=True)
    assert len(batch) > 1000
    np.testing.assert_array_equal(streamed["scan"], batch["scan"])
    np.testing.assert_allclose(streamed["score"], batch["score"], rtol=0, atol=1e-12)
    np.testing.assert_array_equal(streamed[["x", "y"]], batch[["x", "y"]])
    # without the history (a fresh core per message) the motion feature differs,
    # so the comparison above can fail
    fresh = pd.concat([PeopleNodeCore(types, threshold=0.0).detect(m) for m in messages],
                      ignore_index=True)
    assert len(fresh) == len(batch)
    assert not np.allclose(fresh["score"], batch["score"], rtol=0, atol=1e-6)


def test_rejected_message_keeps_the_history(messages, scans, types):
    core = PeopleNodeCore(types, threshold=0.0)
    core.detect(messages[0])
    core.detect(messages[1])
    with pytest.raises(ValueError, match="LaserScan.range_max"):
        core.process(_with(messages[2], range_max=math.nan))
    assert core.n_messages_ == 2
    got = core.detect(messages[3])
    # as if scans 0, 1, 3 had arrived in one batch
    want = PeopleDetector(threshold=0.0).update(scans[[0, 1, 3]])
    want = want[want["scan"] == 2]
    np.testing.assert_allclose(got["score"], want["score"], rtol=0, atol=1e-12)


def test_stamp_going_backwards_or_new_frame_restarts_the_history(messages, types):
    core = PeopleNodeCore(types, threshold=0.0)
    for m in messages[:5]:
        core.detect(m)
    fresh = PeopleNodeCore(types, threshold=0.0).detect(messages[0])
    again = core.detect(messages[0])  # a bag played again from the start
    np.testing.assert_array_equal(again["score"], fresh["score"])
    assert again["scan"].eq(0).all()
    core.detect(messages[1])
    other = _with(messages[2], header=_with(messages[2].header, frame_id="other_laser"))
    moved = core.detect(other)
    np.testing.assert_array_equal(
        moved["score"], PeopleNodeCore(types, threshold=0.0).detect(other)["score"])


def test_model_and_threshold_parameters(tmp_path, messages, types):
    skops_io = pytest.importorskip("skops.io")
    shipped = PeopleDetector()
    unset = PeopleNodeCore(types, model="", threshold=math.nan).detector_
    assert unset.threshold_ == shipped.threshold_
    assert unset.model_ is shipped.model_
    path = tmp_path / "people.skops"
    skops_io.dump(shipped.model_, path)
    from_file = PeopleNodeCore(types, model=str(path), threshold=0.9)
    assert from_file.detector_.threshold_ == 0.9
    a = from_file.detect(messages[0])
    b = PeopleDetector(threshold=0.9).update(laserscan_to_scans(messages[0]))
    np.testing.assert_array_equal(a["score"], b["score"])
    with pytest.raises(ValueError, match="missing.skops"):
        PeopleNodeCore(types, model=str(tmp_path / "missing.skops"))
    with pytest.raises(TypeError, match="unknown marker options"):
        PeopleNodeCore(types, colour=(1, 0, 0))


def test_beam_step_parameter(types):
    # the node's integer parameter: 0 is "auto"; the detector thins as it is told
    assert PeopleNodeCore(types).detector_.beam_step == "auto"
    assert PeopleNodeCore(types, beam_step=0).detector_.beam_step == "auto"
    assert PeopleNodeCore(types, beam_step=2).detector_.beam_step == 2
    with pytest.raises(ValueError, match="beam_step"):
        PeopleNodeCore(types, beam_step=-1)


# -- markers ----------------------------------------------------------------------------


def test_marker_count_ids_and_alpha(messages, types):
    import dataclasses
    core = PeopleNodeCore(types)
    seen_empty = seen_many = False
    # the recording ends with a scan of no returns: nothing to detect (every scan of
    # the bag has a person in it)
    blank = dataclasses.replace(messages[-1], ranges=np.full(len(messages[-1].ranges),
                                                             np.inf, dtype=np.float32))
    for msg in [*messages, blank]:
        _, markers = core.process(msg)
        det = core.last_detections_
        n = len(det)
        ms = markers.markers
        assert len(ms) == 1 + 2 * n
        assert ms[0].action == T["visualization_msgs/msg/Marker"].DELETEALL
        cyl, txt = ms[1:1 + n], ms[1 + n:]
        assert [m.id for m in cyl] == [m.id for m in txt] == list(range(n))
        assert {m.ns for m in cyl} <= {"people"} and {m.ns for m in txt} <= {"people/score"}
        assert all(m.type == T["visualization_msgs/msg/Marker"].CYLINDER for m in cyl)
        assert all(m.type == T["visualization_msgs/msg/Marker"].TEXT_VIEW_FACING
                   for m in txt)
        assert all(m.action == 0 for m in ms[1:])
        score = det["score"].to_numpy()
        np.testing.assert_allclose([m.color.a for m in cyl], np.clip(score, 0.2, 1.0),
                                   atol=1e-7)  # float32 in the message
        assert [m.text for m in txt] == [f"{s:.2f}" for s in score]
        np.testing.assert_array_equal([m.pose.position.x for m in cyl], det["x"])
        np.testing.assert_array_equal([m.pose.position.y for m in txt], det["y"])
        assert all(m.pose.position.z == 0.25 and m.scale.z == 0.5 and m.scale.x == 0.2
                   for m in cyl)
        seen_empty |= n == 0
        seen_many |= n >= 2
    assert seen_empty and seen_many


def test_marker_options(types):
    header = types.new("Header", stamp=types.new("Time", sec=1, nanosec=2), frame_id="f")
    det = pd.DataFrame({"x": [1.0, 2.0], "y": [3.0, 4.0]})
    ms = detections_to_marker_array(det, header, types, ns="legs", diameter=0.3,
                                    height=1.0, color=(1, 0, 0), text=False).markers
    assert len(ms) == 3 and [m.ns for m in ms] == ["", "legs", "legs"]
    assert [(m.color.r, m.color.g, m.color.b, m.color.a) for m in ms[1:]] == [
        (1.0, 0.0, 0.0, 1.0)] * 2  # no score: opaque
    assert (ms[1].scale.x, ms[1].scale.y, ms[1].scale.z, ms[1].pose.position.z) == (
        0.3, 0.3, 1.0, 0.5)
    assert len(detections_to_marker_array(det.iloc[:0], header, types).markers) == 1
    for bad in (dict(diameter=0.0), dict(height=math.nan), dict(color=(2, 0, 0)),
                dict(min_alpha=1.5)):
        with pytest.raises(ValueError, match=next(iter(bad))):
            detections_to_marker_array(det, header, types, **bad)
    with pytest.raises(ValueError, match="'x' and 'y'"):
        detections_to_pose_array(pd.DataFrame({"u": [1.0]}), header, types)


def test_output_messages_serialize_with_the_typestore(messages, types):
    core = PeopleNodeCore(STORE)  # a typestore is accepted as the types
    n_checked = 0
    for msg in messages[:60]:
        poses, markers = core.process(msg)
        for out, name in ((poses, "geometry_msgs/msg/PoseArray"),
                          (markers, "visualization_msgs/msg/MarkerArray")):
            raw = STORE.serialize_cdr(out, name)
            back = STORE.deserialize_cdr(raw, name)
            assert STORE.serialize_cdr(back, name) == raw
            STORE.serialize_ros1(out, name)  # ROS 1 serialization also works
        assert [(p.position.x, p.position.y) for p in
                STORE.deserialize_cdr(STORE.serialize_cdr(
                    poses, "geometry_msgs/msg/PoseArray"),
                    "geometry_msgs/msg/PoseArray").poses] == [
            (p.position.x, p.position.y) for p in poses.poses]
        n_checked += len(poses.poses)
    assert n_checked > 0


# -- the same code with rclpy-style message classes --------------------------------------


def _rosidl_like(store, drop=()):
    """Classes that behave as rosidl's generated Python messages (rclpy).

    They default every field left out, reject unknown keywords and check each
    value's Python type as rosidl does (``float`` fields take no numpy float32,
    ``int`` fields no numpy integers, arrays are sequences or ``array.array``,
    never ndarrays). ``drop`` removes fields (older releases lack some).
    """
    made = {}

    def make(name):
        if name in made:
            return made[name]
        dc = store.types[name]
        fields = [f for f in dataclasses.fields(dc)
                  if f.default is dataclasses.MISSING and f.name not in drop]
        spec = {f.name: f.type for f in fields}

        def check(fname, ftype, value):
            if ftype == "float":
                ok = isinstance(value, float)
            elif ftype == "int":
                ok = isinstance(value, int)
            elif ftype == "bool":
                ok = isinstance(value, bool)
            elif ftype == "str":
                ok = isinstance(value, str)
            elif ftype.startswith("np.ndarray"):
                ok = isinstance(value, (array.array, collections.abc.Sequence)) \
                    and not isinstance(value, (str, np.ndarray))
            elif ftype.startswith("list["):
                inner = make(ftype[5:-1].replace("__", "/"))
                ok = isinstance(value, collections.abc.Sequence) and all(
                    isinstance(v, inner) for v in value)
            else:
                ok = isinstance(value, make(ftype.replace("__", "/")))
            assert ok, f"{name}.{fname}: {type(value).__name__} for {ftype}"

        def default(ftype):
            if ftype in ("float", "int", "bool", "str"):
                return {"float": 0.0, "int": 0, "bool": False, "str": ""}[ftype]
            if ftype.startswith(("np.ndarray", "list[")):
                return []
            return make(ftype.replace("__", "/"))()

        def __init__(self, **kwargs):
            unknown = set(kwargs) - set(spec)
            assert not unknown, f"unknown fields {unknown}"
            for fname, ftype in spec.items():
                value = kwargs[fname] if fname in kwargs else default(ftype)
                check(fname, ftype, value)
                setattr(self, "_" + fname, value)

        cls = type(name.split("/")[-1], (), {
            "__slots__": tuple("_" + n for n in spec),
            "__init__": __init__,
            "get_fields_and_field_types": classmethod(lambda c: dict(spec)),
            **{n: property(lambda self, n=n: getattr(self, "_" + n)) for n in spec},
        })
        made[name] = cls
        return cls

    from skboostrange.ros._core import _INTERFACES
    return MessageTypes({k: make(v) for k, v in _INTERFACES.items()}), make


@pytest.mark.parametrize("drop", [(), ("texture_resource", "texture", "uv_coordinates",
                                       "mesh_file")], ids=["humble", "older marker"])
def test_same_messages_with_rclpy_style_classes(messages, types, drop):
    strict, make = _rosidl_like(STORE, drop)
    Scan = make(SCAN_TYPE)
    ref_core = PeopleNodeCore(types)
    core = PeopleNodeCore(strict)
    n_poses = 0
    for msg in messages[:40]:
        h = msg.header
        header = make("std_msgs/msg/Header")(
            stamp=make("builtin_interfaces/msg/Time")(sec=int(h.stamp.sec),
                                                      nanosec=int(h.stamp.nanosec)),
            frame_id=h.frame_id)
        rmsg = Scan(header=header, angle_min=msg.angle_min, angle_max=msg.angle_max,
                    angle_increment=msg.angle_increment,
                    time_increment=msg.time_increment, scan_time=msg.scan_time,
                    range_min=msg.range_min, range_max=msg.range_max,
                    ranges=array.array("f", msg.ranges.tobytes()),
                    intensities=array.array("f"))
        poses, markers = core.process(rmsg)
        ref_poses, ref_markers = ref_core.process(msg)
        assert [(p.position.x, p.position.y) for p in poses.poses] == [
            (p.position.x, p.position.y) for p in ref_poses.poses]
        assert [(m.ns, m.id, m.type, m.action, m.text, m.color.a) for m in markers.markers
                ] == [(m.ns, m.id, m.type, m.action, m.text, m.color.a)
                      for m in ref_markers.markers]
        assert poses.header.frame_id == h.frame_id
        n_poses += len(poses.poses)
    assert n_poses > 0


def test_types_argument_is_checked():
    with pytest.raises(TypeError, match="types must be"):
        detections_to_pose_array(pd.DataFrame({"x": [], "y": []}), None, types=42)
    with pytest.raises(ValueError, match="lacks the message classes"):
        MessageTypes({"Header": object})


# -- the place of every scan --------------------------------------------------------------


def test_place_core_equals_classify_places(messages, scans, types):
    from skboostrange import classify_places
    from skboostrange.labelling import _resolve_place_model
    from skboostrange.ros import PlaceNodeCore

    core = PlaceNodeCore(types)
    labels = [core.process(msg).data for msg in messages[:80]]
    # the bag's 270-degree lidar is not a full circle: places180, as in one batch
    ref = classify_places(scans[:80], "places180")
    assert labels == ref["label"].tolist()
    assert core.model_ is _resolve_place_model("places180", None)   # loaded once
    assert core.n_messages_ == 80 and core.last_place_["scan"].item() == 79
    np.testing.assert_allclose(core.last_place_.filter(like="proba_").to_numpy(),
                               ref.filter(like="proba_").to_numpy()[-1:])
    assert set(labels) <= {"room", "corridor", "doorway"}
    raw = STORE.serialize_cdr(core.process(messages[0]), "std_msgs/msg/String")
    assert STORE.deserialize_cdr(raw, "std_msgs/msg/String").data == labels[0]


def test_place_core_parameters_and_bad_messages(messages, types):
    from skboostrange.ros import PlaceNodeCore

    assert PlaceNodeCore(types, model="").model_ is None        # the node's default
    assert PlaceNodeCore(types, model="places180").model_ is not None
    with pytest.raises(ValueError, match="neither a model file nor a shipped place"):
        PlaceNodeCore(types, model="place")
    with pytest.raises(ValueError, match="min_returns"):
        PlaceNodeCore(types, min_returns=2)
    msg = messages[0]
    # the first 100 beams alone (35 degrees): the front half is not in view
    narrow = _with(msg, angle_max=msg.angle_min + 99 * msg.angle_increment,
                   ranges=msg.ranges[:100])
    core = PlaceNodeCore(types)
    with pytest.raises(ValueError, match="unseen"):
        core.process(narrow)
    assert core.n_messages_ == 0
    blind = _with(msg, ranges=np.full_like(msg.ranges, np.inf))
    assert core.process(blind).data == "unknown"


def test_place_core_smooths_like_a_batch_and_restarts(messages, scans, types):
    from skboostrange import classify_places
    from skboostrange.ros import PlaceNodeCore

    core = PlaceNodeCore(types, smooth=3)
    got = pd.concat([core.classify(m) for m in messages[:30]], ignore_index=True)
    ref = classify_places(scans[:30], "places180", smooth=3)
    np.testing.assert_allclose(got.filter(like="proba_"), ref.filter(like="proba_"))
    # the bag played again: the window restarts, as for a new batch
    again = core.classify(messages[0])
    first = classify_places(scans[:1], "places180")
    np.testing.assert_allclose(again.filter(like="proba_"), first.filter(like="proba_"))
    with pytest.raises(ValueError, match="smooth"):
        PlaceNodeCore(types, smooth=0)
