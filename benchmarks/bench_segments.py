"""Throughput of scan reading, segmentation and the 14 segment features.

Prints a markdown table. Uses the recorded leg_tracker bags (768 beams) when they are
found (see ``skboostrange.datasets.get_data_home``), else simulated 768-beam scans.
Single process, single thread; each timing is the best of ``--repeat`` runs.

    python benchmarks/bench_segments.py [--repeat 7]
"""

import argparse
import sys
from pathlib import Path

from _bench import best, markdown, people_scans

from skboostrange.datasets import get_data_home
from skboostrange.features import segment_features
from skboostrange.features import SEGMENT_FEATURE_NAMES
from skboostrange.scans import iter_rosbag, segment_scans

# the numpy reference implementations the tests compare the kernels with
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from reference.segment_features import features_numpy  # noqa: E402
from reference.segmentation import segment_scans_numpy  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args()
    home = get_data_home()
    rows = []
    scans, source = people_scans(home)
    if home is not None and (home / "people" / "leg_tracker").is_dir():
        folder = home / "people" / "leg_tracker"
        bags = sorted(folder.glob("positive_*_extracted.bag"))

        def read_all():
            n = 0
            for path in bags:
                for batch in iter_rosbag(path, batch_size=500):
                    n += batch.n_scans
            for topic in ("/left_scan", "/right_scan", "/rear_scan"):
                for batch in iter_rosbag(folder / "negative_2.bag", topic, batch_size=500):
                    n += batch.n_scans
            return n

        t, n = best(read_all, max(1, args.repeat // 3))
        rows.append(("read ROS1 bags (rosbags AnyReader)", n, t))
    S = scans.n_scans

    t_seg, segs = best(lambda: segment_scans(scans), args.repeat)
    rows.append(("segment_scans (compiled walk)", S, t_seg))
    t_feat, _ = best(lambda: segment_features(segs), args.repeat)
    rows.append(("segment_features, 14 features (compiled)", S, t_feat))
    t_both, _ = best(lambda: segment_features(segment_scans(scans)), args.repeat)
    rows.append(("segmentation + 14 features (compiled)", S, t_both))

    t_seg_np, segs_np = best(lambda: segment_scans_numpy(scans), max(1, args.repeat // 2))
    rows.append(("segment_scans (numpy reference, vectorised)", S, t_seg_np))
    names = list(SEGMENT_FEATURE_NAMES)
    t_feat_np, _ = best(lambda: features_numpy(segs_np, names, 100.0),
                        max(1, args.repeat // 2))
    rows.append(("segment_features (numpy reference, vectorised)", S, t_feat_np))
    rows.append(("segmentation + 14 features (numpy reference)", S,
                 t_seg_np + t_feat_np))

    print(f"Data: {source}; {S} scans, {len(segs)} segments "
          f"({len(segs) / S:.1f} per scan), {len(segs.points) / S:.0f} points per scan.\n")
    print(markdown([(name, n, f"{t:.4f}", f"{n / t:,.0f}") for name, n, t in rows],
                   ["step", "scans", "seconds", "scans/s"]))
    print("\nTarget (DESIGN.md): segmentation + 14 features >= 10,000 scans/s on one core.")


if __name__ == "__main__":
    main()
