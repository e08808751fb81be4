"""A ROS 2 people detector node and its message handling.

``python -m skboostrange.ros`` (inside a sourced ROS 2 environment) subscribes to a
``sensor_msgs/msg/LaserScan`` topic and publishes the detected people as a
``geometry_msgs/msg/PoseArray`` and RViz markers (``visualization_msgs/msg/MarkerArray``),
and, when asked, the place of every scan (``std_msgs/msg/String``); see the user
guide's ROS 2 page for its topics and parameters.

This package imports without ROS: the message handling (:func:`laserscan_to_scans`,
:func:`detections_to_pose_array`, :func:`detections_to_marker_array`,
:class:`PeopleNodeCore`, :class:`PlaceNodeCore`) builds messages through
:class:`MessageTypes`, from the classes of a sourced ROS 2 environment or from the
dataclasses of a ``rosbags`` typestore (the ``ros`` extra). rclpy is imported only by :func:`main`.
"""

from skboostrange.ros._core import (
    MessageTypes,
    PeopleNodeCore,
    PlaceNodeCore,
    detections_to_marker_array,
    detections_to_pose_array,
    laserscan_to_scans,
)
from skboostrange.ros._node import main

__all__ = [
    "laserscan_to_scans",
    "detections_to_pose_array",
    "detections_to_marker_array",
    "MessageTypes",
    "PeopleNodeCore",
    "PlaceNodeCore",
    "main",
]
