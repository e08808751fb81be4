"""The message handling of the ROS 2 people detector node, without rclpy.

Everything here works on message *objects* through a small namespace of message
classes (:class:`MessageTypes`): the classes a sourced ROS 2 environment generates
(``geometry_msgs.msg.PoseArray`` ...) or the dataclasses of a ``rosbags`` typestore.
The two differ in how they are built: the ROS classes default every field left out
and check the Python type of each value (``float``, ``int``, sequences, no numpy
scalars), the rosbags dataclasses need every field as a keyword. The builders below
therefore pass plain Python values as keywords, leave out the fields a class does not
have, and fill the remaining fields of a dataclass with their empty values.
"""

import dataclasses
import math
import numbers
import re

import numpy as np

from skboostrange._detect import PeopleDetector
from skboostrange.labelling import (_check_min_returns, _check_smooth, _PlaceStream,
                                    _resolve_place_model)
from skboostrange.scans._scan import LaserScans, span_problem

__all__ = [
    "MessageTypes",
    "laserscan_to_scans",
    "detections_to_pose_array",
    "detections_to_marker_array",
    "PeopleNodeCore",
    "PlaceNodeCore",
]

# short name -> ROS 2 interface name
_INTERFACES = {
    "Time": "builtin_interfaces/msg/Time",
    "Duration": "builtin_interfaces/msg/Duration",
    "Header": "std_msgs/msg/Header",
    "ColorRGBA": "std_msgs/msg/ColorRGBA",
    "Point": "geometry_msgs/msg/Point",
    "Quaternion": "geometry_msgs/msg/Quaternion",
    "Pose": "geometry_msgs/msg/Pose",
    "PoseArray": "geometry_msgs/msg/PoseArray",
    "Vector3": "geometry_msgs/msg/Vector3",
    "Marker": "visualization_msgs/msg/Marker",
    "MarkerArray": "visualization_msgs/msg/MarkerArray",
    "String": "std_msgs/msg/String",
}

# Marker constants (visualization_msgs/msg/Marker), the same in every ROS 2 release
_CYLINDER, _TEXT_VIEW_FACING = 3, 9
_ADD, _DELETEALL = 0, 3

_PRIMITIVE_DEFAULTS = {"str": "", "bool": False, "int": 0, "float": 0.0}
_NDARRAY_DTYPE = re.compile(r"np\.dtype\[np\.(\w+)\]")


class MessageTypes:
    """The message classes the converters build, from ROS 2 or from rosbags.

    Parameters
    ----------
    classes : dict of str to type
        Short name (``"Header"``, ``"Time"``, ``"Duration"``, ``"Pose"``,
        ``"PoseArray"``, ``"Point"``, ``"Quaternion"``, ``"Vector3"``,
        ``"ColorRGBA"``, ``"Marker"``, ``"MarkerArray"``, ``"String"``) to message
        class.
    lookup : callable, default=None
        ``lookup("pkg/msg/Name")`` gives the class of any interface; used to fill
        the nested fields of dataclass messages that the builders leave out (e.g.
        ``Marker.texture``). :meth:`from_typestore` sets it.

    Attributes
    ----------
    classes : dict of str to type
        The classes, also reachable as attributes (``types.Marker``).

    See Also
    --------
    detections_to_pose_array, detections_to_marker_array, PeopleNodeCore

    Examples
    --------
    >>> from rosbags.typesys import Stores, get_typestore
    >>> from skboostrange.ros import MessageTypes
    >>> types = MessageTypes.from_typestore(get_typestore(Stores.ROS2_HUMBLE))
    >>> types.new("Point", x=1.0).y
    0.0
    """

    def __init__(self, classes, lookup=None):
        missing = sorted(set(_INTERFACES) - set(classes))
        if missing:
            raise ValueError(f"classes lacks the message classes {missing}.")
        self.classes = dict(classes)
        self._lookup = lookup

    def __getattr__(self, name):
        classes = self.__dict__.get("classes", {})
        if name in classes:
            return classes[name]
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    @classmethod
    def from_typestore(cls, typestore):
        """The dataclasses of a rosbags typestore (e.g. ``Stores.ROS2_HUMBLE``).

        Parameters
        ----------
        typestore : rosbags.typesys.store.Typestore
            From ``rosbags.typesys.get_typestore``.

        Returns
        -------
        types : MessageTypes
        """
        found = getattr(typestore, "types", None)
        if not isinstance(found, dict):
            raise TypeError(
                f"typestore must be a rosbags typestore (with a .types dict); got "
                f"{type(typestore).__name__}.")
        missing = sorted(v for v in _INTERFACES.values() if v not in found)
        if missing:
            raise ValueError(f"the typestore has no definition of {missing}.")
        return cls({k: found[v] for k, v in _INTERFACES.items()}, lookup=found.get)

    @classmethod
    def from_ros(cls):
        """The classes of the sourced ROS 2 environment (``geometry_msgs.msg`` ...).

        Returns
        -------
        types : MessageTypes

        Raises
        ------
        ImportError
            Outside a sourced ROS 2 environment (the message names the package).
        """
        import importlib

        classes = {}
        for short, name in _INTERFACES.items():
            pkg, _, msg = name.split("/")
            classes[short] = getattr(importlib.import_module(f"{pkg}.msg"), msg)
        return cls(classes)

    def new(self, name, **fields):
        """Build message ``name`` from keyword fields (see the module notes).

        Fields the class does not have are left out (older ROS releases lack some
        Marker fields); for a dataclass, every field not given gets its empty value
        (0, 0.0, False, "", an empty list or array, or a nested empty message).
        """
        return _build(self.classes[name], fields, self._lookup)


def _field_names(cls):
    if dataclasses.is_dataclass(cls):
        return {f.name for f in dataclasses.fields(cls)}
    getter = getattr(cls, "get_fields_and_field_types", None)  # ROS 2 (rosidl) classes
    if getter is not None:
        return set(getter())
    slots = getattr(cls, "__slots__", None)
    if slots:
        return {s.lstrip("_") for s in slots}
    return None  # unknown: pass everything


def _build(cls, fields, lookup):
    names = _field_names(cls)
    if names is not None:
        fields = {k: v for k, v in fields.items() if k in names}
    if dataclasses.is_dataclass(cls):
        for f in dataclasses.fields(cls):
            if (f.name not in fields and f.default is dataclasses.MISSING
                    and f.default_factory is dataclasses.MISSING):
                fields[f.name] = _empty_value(cls, f, lookup)
    return cls(**fields)


def _empty_value(cls, field, lookup):
    """The empty value of a rosbags dataclass field, from its type annotation."""
    t = field.type if isinstance(field.type, str) else getattr(field.type, "__name__", "")
    if t in _PRIMITIVE_DEFAULTS:
        return _PRIMITIVE_DEFAULTS[t]
    if t.startswith("list["):
        return []
    if t.startswith("np.ndarray"):
        m = _NDARRAY_DTYPE.search(t)
        return np.empty(0, dtype=m.group(1) if m else np.float64)
    nested = lookup(t.replace("__", "/")) if lookup is not None else None
    if nested is None:
        raise TypeError(
            f"cannot fill field {field.name!r} ({t}) of {cls.__name__}: build the "
            f"MessageTypes with a lookup (MessageTypes.from_typestore).")
    return _build(nested, {}, lookup)


def _as_types(types):
    if isinstance(types, MessageTypes):
        return types
    if types is None:
        return MessageTypes.from_ros()
    if isinstance(getattr(types, "types", None), dict):
        return MessageTypes.from_typestore(types)
    raise TypeError(
        f"types must be a MessageTypes, a rosbags typestore or None (the sourced ROS 2 "
        f"classes); got {type(types).__name__}.")


# -- LaserScan -> LaserScans ----------------------------------------------------------


def _real(msg, name):
    value = getattr(msg, name, None)
    if value is None:
        raise ValueError(f"LaserScan.{name} is missing.")
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise ValueError(f"LaserScan.{name} must be a number; got {value!r}.")
    return float(value)


def _stamp_seconds(stamp):
    sec, nanosec = int(stamp.sec), int(stamp.nanosec)
    if sec == 0 and nanosec == 0:
        return math.nan  # an unset stamp
    return sec + 1e-9 * nanosec


def laserscan_to_scans(msg):
    """Convert one ``sensor_msgs/msg/LaserScan`` message to a one-scan LaserScans.

    Works with the message objects of rclpy and of rosbags (any object with the
    LaserScan fields).

    Parameters
    ----------
    msg : sensor_msgs/msg/LaserScan
        The message.

    Returns
    -------
    scans : LaserScans
        One scan: ``ranges`` (float64), ``angle_min``, ``angle_increment``,
        ``range_min``, ``range_max``, ``frame_id`` (``header.frame_id``) and
        ``timestamps`` (``header.stamp.sec + 1e-9 * header.stamp.nanosec``, the
        same formula as :func:`~skboostrange.read_rosbag`; NaN for an unset, zero
        stamp). Intensities are checked but not kept: :class:`~skboostrange.LaserScans`
        holds no intensities.

    Raises
    ------
    ValueError
        For a message the detector cannot use, naming the field: no beams
        (``ranges``), a zero or non-finite ``angle_increment``, a non-finite
        ``angle_min``, a NaN ``range_min`` or ``range_max``, ``range_max <=
        range_min``, or ``intensities`` neither empty nor one per beam.
        ``angle_max`` is not checked (drivers disagree by one beam), and ranges may
        hold NaN or inf (no-returns).

    Examples
    --------
    >>> import numpy as np
    >>> from rosbags.typesys import Stores, get_typestore
    >>> from skboostrange.ros import laserscan_to_scans
    >>> T = get_typestore(Stores.ROS2_HUMBLE).types
    >>> header = T["std_msgs/msg/Header"](
    ...     stamp=T["builtin_interfaces/msg/Time"](sec=10, nanosec=500_000_000),
    ...     frame_id="laser")
    >>> msg = T["sensor_msgs/msg/LaserScan"](
    ...     header=header, angle_min=-0.5, angle_max=0.5, angle_increment=0.5,
    ...     time_increment=0.0, scan_time=0.1, range_min=0.05, range_max=10.0,
    ...     ranges=np.array([1.0, 2.0, np.inf], np.float32),
    ...     intensities=np.array([], np.float32))
    >>> scans = laserscan_to_scans(msg)
    >>> scans.shape, scans.frame_id, scans.timestamps.tolist()
    ((1, 3), 'laser', [10.5])
    """
    try:
        ranges = np.asarray(msg.ranges, dtype=np.float64).ravel()
    except (AttributeError, TypeError, ValueError) as exc:
        raise ValueError(f"LaserScan.ranges is not an array of numbers: {exc}") from exc
    if ranges.size == 0:
        raise ValueError("LaserScan.ranges is empty: a scan needs at least one beam.")
    angle_min = _real(msg, "angle_min")
    increment = _real(msg, "angle_increment")
    range_min = _real(msg, "range_min")
    range_max = _real(msg, "range_max")
    if not math.isfinite(angle_min):
        raise ValueError(f"LaserScan.angle_min must be finite; got {angle_min!r}.")
    if not math.isfinite(increment) or increment == 0:
        raise ValueError(
            f"LaserScan.angle_increment must be finite and non-zero; got {increment!r}.")
    if (problem := span_problem(ranges.size, increment)) is not None:
        raise ValueError(f"LaserScan.angle_increment: {problem}.")
    if math.isnan(range_min):
        raise ValueError("LaserScan.range_min is NaN.")
    if math.isnan(range_max):
        raise ValueError("LaserScan.range_max is NaN.")
    if range_max <= range_min:
        raise ValueError(
            f"LaserScan.range_max={range_max!r} must be larger than "
            f"LaserScan.range_min={range_min!r}.")
    intensities = getattr(msg, "intensities", None)
    n_int = 0 if intensities is None else len(intensities)
    if n_int not in (0, ranges.size):
        raise ValueError(
            f"LaserScan.intensities must be empty or hold one value per beam; got "
            f"{n_int} values for {ranges.size} beams.")
    header = msg.header
    return LaserScans(ranges[None, :], angle_min=angle_min, angle_increment=increment,
                      range_min=range_min, range_max=range_max,
                      timestamps=[_stamp_seconds(header.stamp)],
                      frame_id=str(header.frame_id))


# -- detections -> PoseArray / MarkerArray --------------------------------------------


def _header(types, header):
    stamp = header.stamp
    return types.new(
        "Header",
        stamp=types.new("Time", sec=int(stamp.sec), nanosec=int(stamp.nanosec)),
        frame_id=str(header.frame_id))


def _xy_score(detections):
    try:
        x = np.asarray(detections["x"], dtype=np.float64)
        y = np.asarray(detections["y"], dtype=np.float64)
    except (KeyError, TypeError, IndexError) as exc:
        raise ValueError(
            f"detections must have columns 'x' and 'y' (as PeopleDetector.update "
            f"gives them): {exc!r}") from exc
    if "score" in detections:
        score = np.asarray(detections["score"], dtype=np.float64)
    else:
        score = np.full(len(x), np.nan)
    return x, y, score


def _pose(types, x, y, z=0.0):
    return types.new(
        "Pose",
        position=types.new("Point", x=float(x), y=float(y), z=float(z)),
        orientation=types.new("Quaternion", x=0.0, y=0.0, z=0.0, w=1.0))


def detections_to_pose_array(detections, header, types=None):
    """One pose per detection, in the frame and at the stamp of ``header``.

    Parameters
    ----------
    detections : DataFrame
        With columns ``x`` and ``y`` (metres, in the scan's frame), as
        :meth:`~skboostrange._detect.PeopleDetector.update` gives them.
    header : std_msgs/msg/Header
        The scan's header (any object with ``stamp.sec``, ``stamp.nanosec`` and
        ``frame_id``); copied into the message.
    types : MessageTypes, rosbags typestore or None, default=None
        The message classes (see :class:`MessageTypes`); None: the sourced ROS 2
        classes.

    Returns
    -------
    poses : geometry_msgs/msg/PoseArray
        Positions ``(x, y, 0)`` with the identity orientation, in the order of
        ``detections``.

    Examples
    --------
    >>> import pandas as pd
    >>> from rosbags.typesys import Stores, get_typestore
    >>> from skboostrange.ros import MessageTypes, detections_to_pose_array
    >>> types = MessageTypes.from_typestore(get_typestore(Stores.ROS2_HUMBLE))
    >>> header = types.new("Header", stamp=types.new("Time", sec=3, nanosec=0),
    ...                    frame_id="laser")
    >>> msg = detections_to_pose_array(pd.DataFrame({"x": [1.0], "y": [-2.0]}),
    ...                                header, types)
    >>> msg.header.frame_id, msg.poses[0].position.y
    ('laser', -2.0)
    """
    types = _as_types(types)
    x, y, _ = _xy_score(detections)
    return types.new("PoseArray", header=_header(types, header),
                     poses=[_pose(types, a, b) for a, b in zip(x.tolist(), y.tolist())])


def _check_positive(name, value):
    if isinstance(value, bool) or not isinstance(value, numbers.Real) \
            or not (math.isfinite(value) and value > 0):
        raise ValueError(f"{name} must be a positive finite number; got {value!r}.")
    return float(value)


def detections_to_marker_array(detections, header, types=None, *, ns="people",
                               diameter=0.2, height=0.5, color=(0.1, 0.8, 0.2),
                               text=True, min_alpha=0.2):
    """RViz markers of the detections, after a DELETEALL that clears the last ones.

    Parameters
    ----------
    detections : DataFrame
        With columns ``x``, ``y`` (metres, scan frame) and, optionally, ``score``.
    header : std_msgs/msg/Header
        The scan's header; every marker gets its frame and stamp.
    types : MessageTypes, rosbags typestore or None, default=None
        The message classes; None: the sourced ROS 2 classes.
    ns : str, default="people"
        Namespace of the cylinders; the score texts use ``ns + "/score"``.
    diameter, height : float, default=0.2, 0.5
        Size of each cylinder (metres); it stands on the scan plane (``z = 0``).
    color : tuple of 3 floats, default=(0.1, 0.8, 0.2)
        RGB of the cylinders, in [0, 1].
    text : bool, default=True
        Also a view-facing text with the score (two decimals) above each cylinder.
    min_alpha : float, default=0.2
        The cylinder's alpha is the score clipped to ``[min_alpha, 1]`` (a score of
        a ``predict_proba`` model is a probability; a missing or NaN score gives 1).

    Returns
    -------
    markers : visualization_msgs/msg/MarkerArray
        ``markers[0]`` is a DELETEALL marker (id 0) so that no stale marker stays;
        then one CYLINDER per detection with ids ``0 .. n - 1`` in ``ns`` and, with
        ``text``, one TEXT_VIEW_FACING per detection with the same ids in
        ``ns + "/score"``. Lifetime 0 (until the next DELETEALL).

    Examples
    --------
    >>> import pandas as pd
    >>> from rosbags.typesys import Stores, get_typestore
    >>> from skboostrange.ros import MessageTypes, detections_to_marker_array
    >>> types = MessageTypes.from_typestore(get_typestore(Stores.ROS2_HUMBLE))
    >>> header = types.new("Header", stamp=types.new("Time", sec=3, nanosec=0),
    ...                    frame_id="laser")
    >>> det = pd.DataFrame({"x": [1.0, 2.0], "y": [0.0, 1.0], "score": [0.9, 0.6]})
    >>> msg = detections_to_marker_array(det, header, types)
    >>> [(m.ns, m.id, m.action, m.type) for m in msg.markers][:3]
    [('', 0, 3, 0), ('people', 0, 0, 3), ('people', 1, 0, 3)]
    >>> msg.markers[3].text
    '0.90'
    """
    types = _as_types(types)
    diameter = _check_positive("diameter", diameter)
    height = _check_positive("height", height)
    if not 0 <= min_alpha <= 1:
        raise ValueError(f"min_alpha must be in [0, 1]; got {min_alpha!r}.")
    rgb = [float(c) for c in color]
    if len(rgb) != 3 or not all(0 <= c <= 1 for c in rgb):
        raise ValueError(f"color must be 3 numbers in [0, 1]; got {color!r}.")
    x, y, score = _xy_score(detections)

    def marker(mns, mid, mtype, action, pose, scale, rgba, label=""):
        return types.new(
            "Marker", header=_header(types, header), ns=mns, id=int(mid),
            type=int(mtype), action=int(action), pose=pose,
            scale=types.new("Vector3", x=scale[0], y=scale[1], z=scale[2]),
            color=types.new("ColorRGBA", r=rgba[0], g=rgba[1], b=rgba[2], a=rgba[3]),
            lifetime=types.new("Duration", sec=0, nanosec=0), frame_locked=False,
            points=[], colors=[], text=label, mesh_resource="",
            mesh_use_embedded_materials=False, texture_resource="", uv_coordinates=[])

    out = [marker("", 0, 0, _DELETEALL, _pose(types, 0.0, 0.0), (1.0, 1.0, 1.0),
                  (0.0, 0.0, 0.0, 0.0))]
    alpha = np.where(np.isfinite(score), np.clip(score, min_alpha, 1.0), 1.0)
    for i, (a, b, al) in enumerate(zip(x.tolist(), y.tolist(), alpha.tolist())):
        out.append(marker(ns, i, _CYLINDER, _ADD, _pose(types, a, b, height / 2),
                          (diameter, diameter, height), (*rgb, float(al))))
    if text:
        size = max(0.1, diameter)
        for i, (a, b, s) in enumerate(zip(x.tolist(), y.tolist(), score.tolist())):
            label = f"{s:.2f}" if math.isfinite(s) else ""
            out.append(marker(f"{ns}/score", i, _TEXT_VIEW_FACING, _ADD,
                              _pose(types, a, b, height + size), (size, size, size),
                              (1.0, 1.0, 1.0, 1.0), label))
    return types.new("MarkerArray", markers=out)


# -- the node's core --------------------------------------------------------------------


class _StreamCore:
    """What both node cores keep of the message stream: the frame and stamp of the
    last message, to start the history anew when the stream does (a new
    ``frame_id``, or a stamp going backwards: a bag played again), and the count."""

    def _on_message(self, msg, handle):
        scans = laserscan_to_scans(msg)
        stamp = (int(msg.header.stamp.sec), int(msg.header.stamp.nanosec))
        if self._last_frame is not None and (
                scans.frame_id != self._last_frame or stamp < self._last_stamp):
            self.reset()
        out = handle(scans)
        self._last_frame, self._last_stamp = scans.frame_id, stamp
        self.n_messages_ += 1
        return out


class PeopleNodeCore(_StreamCore):
    """Turn LaserScan messages into PoseArray and MarkerArray messages.

    The ROS 2 node (``python -m skboostrange.ros``) is this class plus the rclpy
    plumbing: one :class:`~skboostrange._detect.PeopleDetector` sees the scans one
    message at a time, carrying the earlier scans (the previous one for the motion
    feature, and those the model's temporal context reads), so the detections of a
    stream of messages are those of ``PeopleDetector.update`` (or
    ``detect_people``) over the same scans in one batch.

    Parameters
    ----------
    types : MessageTypes, rosbags typestore or None, default=None
        The output message classes; None: the sourced ROS 2 classes.
    model : estimator, str or path-like, default=None
        The classifier or a ``.skops`` file; None or ``""``: the shipped
        ``load_pretrained("people")``.
    threshold : float, default=None
        Smallest score of a detection; None or NaN: the model's (see
        :class:`~skboostrange._detect.PeopleDetector`).
    beam_step : "auto" or int, default="auto"
        Every ``beam_step``-th beam (see :class:`~skboostrange._detect.PeopleDetector`);
        0, the node's parameter default, means ``"auto"``.
    **marker_options
        Passed to :func:`detections_to_marker_array` (``ns``, ``diameter``,
        ``height``, ``color``, ``text``, ``min_alpha``).

    Attributes
    ----------
    detector_ : PeopleDetector
        The detector (``detector_.model_``, ``detector_.threshold_``).
    types_ : MessageTypes
        The message classes.
    n_messages_ : int
        Messages turned into detections so far (a rejected message does not count).
    last_detections_ : DataFrame or None
        The detections of the last message (columns of ``PeopleDetector.update``).

    Notes
    -----
    The history (the earlier scans) is dropped, as if the stream started
    anew, when the ``frame_id`` changes or the stamp goes backwards (a bag played
    again from its start, ``ros2 bag play --loop``). A message that
    :func:`laserscan_to_scans` rejects raises its ``ValueError`` and leaves the
    history as it was: the next scan is compared with the last good one, as after a
    message lost on a best-effort topic.

    Examples
    --------
    >>> import numpy as np
    >>> from rosbags.typesys import Stores, get_typestore
    >>> from skboostrange.ros import PeopleNodeCore
    >>> store = get_typestore(Stores.ROS2_HUMBLE)
    >>> T = store.types
    >>> msg = T["sensor_msgs/msg/LaserScan"](
    ...     header=T["std_msgs/msg/Header"](
    ...         stamp=T["builtin_interfaces/msg/Time"](sec=1, nanosec=0), frame_id="laser"),
    ...     angle_min=-1.0, angle_max=1.0, angle_increment=0.01, time_increment=0.0,
    ...     scan_time=0.1, range_min=0.05, range_max=10.0,
    ...     ranges=np.full(201, 5.0, np.float32), intensities=np.array([], np.float32))
    >>> core = PeopleNodeCore(store)
    >>> poses, markers = core.process(msg)
    >>> poses.header.frame_id, len(markers.markers) >= 1, markers.markers[0].action
    ('laser', True, 3)
    """

    def __init__(self, types=None, model=None, threshold=None, beam_step="auto",
                 **marker_options):
        if isinstance(model, str) and model == "":
            model = None
        if (isinstance(beam_step, numbers.Integral) and not isinstance(beam_step, bool)
                and beam_step == 0):
            beam_step = "auto"  # the node's integer parameter: 0 for "auto"
        if threshold is not None and isinstance(threshold, numbers.Real) \
                and math.isnan(threshold):
            threshold = None
        self.types_ = _as_types(types)
        self.detector_ = PeopleDetector(model, threshold, beam_step=beam_step)
        allowed = {"ns", "diameter", "height", "color", "text", "min_alpha"}
        unknown = sorted(set(marker_options) - allowed)
        if unknown:
            raise TypeError(
                f"unknown marker options {unknown}; allowed: {sorted(allowed)}.")
        self.marker_options = marker_options
        self.n_messages_ = 0
        self.last_detections_ = None
        self._last_frame = None
        self._last_stamp = None

    def reset(self):
        """Forget the earlier scans (the motion and temporal history)."""
        self.detector_.reset()
        self._last_frame = None
        self._last_stamp = None
        return self

    def detect(self, msg):
        """The detections of one LaserScan message, as a DataFrame.

        Parameters
        ----------
        msg : sensor_msgs/msg/LaserScan

        Returns
        -------
        detections : DataFrame
            As :meth:`PeopleDetector.update` (``scan`` counts the messages since
            the last reset).

        Raises
        ------
        ValueError
            For a message :func:`laserscan_to_scans` rejects (naming the field).
        """
        self.last_detections_ = self._on_message(msg, self.detector_.update)
        return self.last_detections_

    def process(self, msg):
        """Detect people in one LaserScan message and build the two output messages.

        Parameters
        ----------
        msg : sensor_msgs/msg/LaserScan

        Returns
        -------
        poses : geometry_msgs/msg/PoseArray
            One pose per detection (:func:`detections_to_pose_array`).
        markers : visualization_msgs/msg/MarkerArray
            DELETEALL then the detections' markers (:func:`detections_to_marker_array`).

        Raises
        ------
        ValueError
            For a message :func:`laserscan_to_scans` rejects (naming the field).
        """
        detections = self.detect(msg)
        return (detections_to_pose_array(detections, msg.header, self.types_),
                detections_to_marker_array(detections, msg.header, self.types_,
                                           **self.marker_options))


class PlaceNodeCore(_StreamCore):
    """Turn LaserScan messages into the place (room, corridor, doorway) they show.

    The node publishes the label of every scan as a ``std_msgs/msg/String`` when its
    ``place_topic`` parameter is set; this class is that part without rclpy. Each
    message is classified by :func:`~skboostrange.classify_places`, on its own or,
    with ``smooth``, with the messages before it; that window restarts when the
    ``frame_id`` changes or the stamp goes backwards (a bag played again).

    Parameters
    ----------
    types : MessageTypes, rosbags typestore or None, default=None
        The output message classes; None: the sourced ROS 2 classes.
    model : estimator, str or path-like, default=None
        A place pipeline, a ``.skops`` file or a shipped model's name (``places``,
        ``places180``); None or ``""``: chosen by the first message's field of
        view (``places`` for a full circle, ``places180`` for any other lidar).
    min_returns : float, default=0.1
        Scans with a smaller share of the model's beams returning are ``unknown``
        (see :func:`~skboostrange.classify_places`).
    smooth : int, default=1
        Average the probabilities over each message and the ``smooth - 1`` before
        it (see :func:`~skboostrange.classify_places`).

    Attributes
    ----------
    model_ : estimator or None
        The place model, once resolved (at the first message when chosen by the
        field of view).
    n_messages_ : int
        Messages classified so far.
    last_place_ : DataFrame or None
        The row of :func:`~skboostrange.classify_places` of the last message.

    Examples
    --------
    >>> import numpy as np
    >>> from rosbags.typesys import Stores, get_typestore
    >>> from skboostrange.ros import PlaceNodeCore
    >>> store = get_typestore(Stores.ROS2_HUMBLE)
    >>> T = store.types
    >>> angles = np.linspace(-np.pi, np.pi, 720, endpoint=False)
    >>> ranges = np.minimum(1.0 / np.maximum(np.abs(np.sin(angles)), 1e-9), 20.0)
    >>> msg = T["sensor_msgs/msg/LaserScan"](
    ...     header=T["std_msgs/msg/Header"](
    ...         stamp=T["builtin_interfaces/msg/Time"](sec=1, nanosec=0), frame_id="laser"),
    ...     angle_min=-np.pi, angle_max=np.pi - np.pi / 360, angle_increment=np.pi / 360,
    ...     time_increment=0.0, scan_time=0.1, range_min=0.05, range_max=20.0,
    ...     ranges=ranges.astype(np.float32), intensities=np.array([], np.float32))
    >>> PlaceNodeCore(store).process(msg).data    # walls 1 m either side
    'corridor'
    """

    def __init__(self, types=None, model=None, min_returns=0.1, smooth=1):
        if isinstance(model, str) and model == "":
            model = None
        self.types_ = _as_types(types)
        # a named model loads now, so that a bad file stops the node at its start
        self.model_ = None if model is None else _resolve_place_model(model, None)
        self.min_returns = _check_min_returns(min_returns)
        self.smooth = _check_smooth(smooth)
        self._stream = (None if self.model_ is None else
                        _PlaceStream(self.model_, self.min_returns, self.smooth))
        self.n_messages_ = 0
        self.last_place_ = None
        self._last_frame = self._last_stamp = None

    def reset(self):
        """Forget the messages before (the window of ``smooth``)."""
        self._stream = None  # a new one, of the same model, at the next message
        self._last_frame = self._last_stamp = None
        return self

    def classify(self, msg):
        """The place of one LaserScan message.

        Parameters
        ----------
        msg : sensor_msgs/msg/LaserScan

        Returns
        -------
        place : DataFrame
            The one row of :func:`~skboostrange.classify_places` (``scan`` counts
            the messages).

        Raises
        ------
        ValueError
            For a message :func:`laserscan_to_scans` rejects, or whose field of
            view the model cannot see.
        """
        def classify(scans):
            if self._stream is None:
                if self.model_ is None:  # by the first message's field of view
                    self.model_ = _resolve_place_model(None, scans)
                self._stream = _PlaceStream(self.model_, self.min_returns, self.smooth)
            return self._stream.classify(scans, self.n_messages_)

        self.last_place_ = self._on_message(msg, classify)
        return self.last_place_

    def process(self, msg):
        """The place of one LaserScan message as a ``std_msgs/msg/String``.

        Parameters
        ----------
        msg : sensor_msgs/msg/LaserScan

        Returns
        -------
        label : std_msgs/msg/String
            ``room``, ``corridor``, ``doorway`` (the shipped models' classes) or
            ``unknown``.
        """
        return self.types_.new("String", data=str(self.classify(msg)["label"].iloc[0]))
