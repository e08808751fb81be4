"""Laser scans: the data model, readers and segmentation."""

from skboostrange.scans._io_carmen import iter_carmen_log, read_carmen_log
from skboostrange.scans._io_csv import iter_scan_csv, read_scan_csv, write_scan_csv
from skboostrange.scans._io_rosbag import iter_rosbag, read_rosbag, rosbag_topics
from skboostrange.scans._scan import LaserScans
from skboostrange.scans._segments import Segments, label_segments, segment_scans

__all__ = [
    "LaserScans",
    "Segments",
    "segment_scans",
    "label_segments",
    "iter_rosbag",
    "read_rosbag",
    "rosbag_topics",
    "iter_carmen_log",
    "read_carmen_log",
    "iter_scan_csv",
    "read_scan_csv",
    "write_scan_csv",
]
