"""The ROS 2 node: ``python -m skboostrange.ros [--ros-args -p name:=value ...]``.

rclpy and the message packages are imported inside the functions, so this module
imports anywhere; only :func:`main` and :func:`make_node` need a sourced ROS 2
environment.
"""

import math
import sys

__all__ = ["PARAMETERS", "main", "make_node"]

PROG = "python -m skboostrange.ros"

# name -> (default, description); the node declares them in this order
PARAMETERS = {
    "topic": ("scan", "sensor_msgs/msg/LaserScan input topic"),
    "model": ("", "path of a .skops model file, or people_fast (the shipped "
              "single-stage model); empty: the shipped people model"),
    "threshold": (math.nan, "smallest score of a detection, 0-1; NaN: the model's"),
    "beam_step": (0, "use every k-th beam; 0: every beam, or every k-th of a lidar "
                     "finer than 0.25 degrees (see PeopleDetector)"),
    "poses_topic": ("people/poses", "geometry_msgs/msg/PoseArray output topic"),
    "markers_topic": ("people/markers", "visualization_msgs/msg/MarkerArray output "
                                        "topic; empty: no markers"),
    "marker_diameter": (0.2, "cylinder diameter (m)"),
    "marker_height": (0.5, "cylinder height (m)"),
    "marker_text": (True, "a text with the score above each cylinder"),
    "qos_depth": (5, "queue depth of the best-effort input subscription"),
    "place_topic": ("", "std_msgs/msg/String output topic of the place (room, corridor, "
                        "doorway, unknown) of every scan; empty: no place"),
    "place_model": ("", "path of a .skops place model, or places / places180; empty: "
                        "places for a full-circle lidar, places180 for any other"),
    "place_smooth": (1, "average the place probabilities over this many scans; 1: "
                        "each scan alone"),
}

_NO_ROS = (
    "{prog}: error: cannot import {what} ({exc}); run it inside a sourced ROS 2 "
    "environment, e.g. `source /opt/ros/humble/setup.bash` first, with the Python "
    "that ROS 2 uses")


def _usage():
    width = max(len(n) for n in PARAMETERS)
    lines = [
        f"usage: {PROG} [--ros-args -p NAME:=VALUE ...]",
        "",
        "Detect people in sensor_msgs/msg/LaserScan messages and publish their",
        "positions (geometry_msgs/msg/PoseArray) and RViz markers",
        "(visualization_msgs/msg/MarkerArray) in the scan's frame and at its stamp;",
        "with place_topic set, also the place of every scan (std_msgs/msg/String).",
        "Needs a sourced ROS 2 environment.",
        "",
        "parameters (default):",
    ]
    for name, (default, text) in PARAMETERS.items():
        lines.append(f"  {name:<{width}}  {text} ({default!r})")
    lines += ["", f"example: {PROG} --ros-args -p topic:=/scan -p model:=my.skops"]
    return "\n".join(lines)


def make_node(node_name="people_detector"):
    """Build the detector node (rclpy must be initialised).

    The parameters (:data:`PARAMETERS`) come from the ROS arguments given to
    ``rclpy.init``; the numeric ones take integers or floats alike.

    Parameters
    ----------
    node_name : str, default="people_detector"
        The node's name.

    Returns
    -------
    node : rclpy.node.Node
        Subscribed to ``topic`` with the sensor-data QoS (best effort, volatile,
        depth ``qos_depth``); publishes on ``poses_topic`` and ``markers_topic``
        with reliable, depth-10 QoS (which both reliable and best-effort
        subscribers, RViz among them, accept). A message the core rejects is
        logged (throttled) and dropped.

    Raises
    ------
    ValueError
        When the model file cannot be loaded or a parameter is invalid (the
        message names it).
    """
    from rcl_interfaces.msg import ParameterDescriptor
    from rclpy.node import Node
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy, DurabilityPolicy
    from sensor_msgs.msg import LaserScan

    from skboostrange.ros._core import MessageTypes, PeopleNodeCore, PlaceNodeCore

    class PeopleDetectorNode(Node):
        """LaserScan in, PoseArray and MarkerArray out (see PeopleNodeCore)."""

        def __init__(self):
            super().__init__(node_name)
            for name, (default, text) in PARAMETERS.items():
                numeric = isinstance(default, float)  # 1 and 1.0 both accepted
                self.declare_parameter(name, default, ParameterDescriptor(
                    description=text, dynamic_typing=numeric))
            p = {name: self.get_parameter(name).value for name in PARAMETERS}
            self.core = PeopleNodeCore(
                MessageTypes.from_ros(), model=p["model"] or None,
                threshold=float(p["threshold"]), beam_step=int(p["beam_step"]),
                diameter=float(p["marker_diameter"]), height=float(p["marker_height"]),
                text=bool(p["marker_text"]))
            depth = int(p["qos_depth"])
            if depth < 1:
                raise ValueError(f"parameter qos_depth must be >= 1; got {depth}.")
            sensor_qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                                    reliability=ReliabilityPolicy.BEST_EFFORT,
                                    durability=DurabilityPolicy.VOLATILE)
            out_qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                                 reliability=ReliabilityPolicy.RELIABLE)
            types = self.core.types_
            self.poses_pub = self.create_publisher(types.PoseArray, p["poses_topic"],
                                                   out_qos)
            self.markers_pub = (self.create_publisher(types.MarkerArray,
                                                      p["markers_topic"], out_qos)
                                if p["markers_topic"] else None)
            self.places = (PlaceNodeCore(types, model=p["place_model"] or None,
                                         smooth=int(p["place_smooth"]))
                           if p["place_topic"] else None)
            self.place_pub = (self.create_publisher(types.String, p["place_topic"],
                                                    out_qos)
                              if self.places is not None else None)
            self.subscription = self.create_subscription(
                LaserScan, p["topic"], self.on_scan, sensor_qos)
            det = self.core.detector_
            self.get_logger().info(
                f"people detector: {self.subscription.topic_name} -> "
                f"{self.poses_pub.topic_name}"
                + (f", {self.markers_pub.topic_name}" if self.markers_pub else "")
                + f"; model {p['model'] or 'shipped people'}, "
                  f"threshold {det.threshold_:.3g}"
                + (f"; places -> {self.place_pub.topic_name}, model "
                   f"{p['place_model'] or 'by field of view'}" if self.place_pub else ""))

        def on_scan(self, msg):
            try:
                poses, markers = self.core.process(msg)
            except ValueError as exc:
                self.get_logger().warning(f"dropped a LaserScan: {exc}",
                                          throttle_duration_sec=5.0)
                return
            self.poses_pub.publish(poses)
            if self.markers_pub is not None:
                self.markers_pub.publish(markers)
            if self.places is not None:
                try:
                    place = self.places.process(msg)
                except ValueError as exc:  # e.g. a field of view the model cannot see
                    self.get_logger().warning(f"no place for a LaserScan: {exc}",
                                              throttle_duration_sec=5.0)
                    return
                self.place_pub.publish(place)

    return PeopleDetectorNode()


def main(argv=None):
    """Run the node until Ctrl-C; returns the exit code (2 for a usage error).

    Parameters
    ----------
    argv : list of str, default=None
        The arguments after the program name (None: ``sys.argv[1:]``); ROS
        arguments follow ``--ros-args``.
    """
    args = sys.argv[1:] if argv is None else list(argv)
    own = args[:args.index("--ros-args")] if "--ros-args" in args else args
    if "-h" in own or "--help" in own:
        print(_usage())
        return 0
    try:
        import rclpy
        import rclpy.exceptions
        import rclpy.executors
    except ImportError as exc:
        print(_NO_ROS.format(prog=PROG, what="rclpy", exc=exc), file=sys.stderr)
        return 2
    try:
        import geometry_msgs.msg  # noqa: F401
        import sensor_msgs.msg  # noqa: F401
        import std_msgs.msg  # noqa: F401
        import visualization_msgs.msg  # noqa: F401
    except ImportError as exc:
        print(_NO_ROS.format(prog=PROG, what=f"the {exc.name} messages", exc=exc),
              file=sys.stderr)
        return 2
    # names that differ across ROS 2 releases
    param_errors = tuple(getattr(rclpy.exceptions, n) for n in (
        "ParameterException", "InvalidParameterTypeException",
        "InvalidParameterValueException") if hasattr(rclpy.exceptions, n))
    shutdown = tuple(getattr(rclpy.executors, n) for n in ("ExternalShutdownException",)
                     if hasattr(rclpy.executors, n))
    rclpy.init(args=[PROG, *args])
    node = None
    try:
        try:
            node = make_node()
        except (ValueError, TypeError, *param_errors) as exc:
            print(f"{PROG}: error: {exc}", file=sys.stderr)
            return 2
        rclpy.spin(node)
    except (KeyboardInterrupt, *shutdown):
        pass
    finally:
        if node is not None:
            node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    return 0
