"""Throughput of ``detect_people`` with the shipped model: scans per second.

Segmentation, features and classification included, one process and one thread
(``OMP_NUM_THREADS=1`` is set before importing). Uses the recorded 768-beam
leg_tracker bags when found (see ``skboostrange.datasets.get_data_home``), else
simulated 768-beam scans. Prints a markdown table with the share of each stage, the
best of ``--repeat`` runs each, and the batch size's effect (a stream read in
batches of 1, 10, 100 scans).

    python benchmarks/bench_detect.py [--repeat 5]
"""

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402

from _bench import best, markdown, people_scans  # noqa: E402

from skboostrange._detect import PeopleDetector, detect_people  # noqa: E402
from skboostrange.datasets import get_data_home  # noqa: E402
from skboostrange.pretrained import load_pretrained  # noqa: E402
from skboostrange.scans import segment_scans  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    scans, source = people_scans(get_data_home())
    S = scans.n_scans
    t_load, model = best(lambda: load_pretrained("people"), args.repeat)
    t_seg, segs = best(lambda: segment_scans(scans), args.repeat)
    t_feat, X = best(lambda: model[0].transform(segs), args.repeat)
    t_cls, _ = best(lambda: model[-1].predict_proba(X), args.repeat)
    t_all, det = best(lambda: detect_people(scans, model=model), args.repeat)
    print(f"Data: {source}; {S} scans, {len(segs)} segments, {len(det)} detections.\n")
    rows = [(name, f"{t:.4f}", f"{S / t:,.0f}", f"{t / t_all:.2f}")
            for name, t in (("segment_scans", t_seg), ("features", t_feat),
                            ("classification (predict_proba)", t_cls),
                            ("detect_people (all, one batch)", t_all))]
    for bs in (1, 10, 100):
        n = min(S, 2000 if bs == 1 else S)
        batches = [scans[i:i + bs] for i in range(0, n, bs)]

        def stream():
            det = PeopleDetector(model)
            for b in batches:
                det.update(b)

        t, _ = best(stream, max(1, args.repeat // 2))
        rows.append((f"PeopleDetector.update, batches of {bs}", f"{t:.4f}", f"{n / t:,.0f}",
                     f"{(t / n) / (t_all / S):.2f}"))
    print(markdown(rows, ["stage", "seconds", "scans/s", "share of detect_people"]))
    print(f"\nload_pretrained('people'): {1000 * t_load:.1f} ms (best of {args.repeat})")


if __name__ == "__main__":
    main()
