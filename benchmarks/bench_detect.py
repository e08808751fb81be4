"""Throughput of ``detect_people`` with the shipped models: scans per second.

Segmentation, features and classification included, one process and one thread
(``OMP_NUM_THREADS=1`` is set before importing). Uses the recorded 768-beam
leg_tracker bags when found (see ``skboostrange.datasets.get_data_home``), else
simulated 768-beam scans. Prints, for ``people`` and ``people_fast``, a markdown
table with the share of each stage, the best of ``--repeat`` runs each, and the
batch size's effect (a stream read in batches of 1, 10, 100 scans); then the ratio
of the two models' one-batch throughput, measured in the same run.

    python benchmarks/bench_detect.py [--repeat 5]
"""

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402

from _bench import best, markdown, people_scans  # noqa: E402

from skboostrange._detect import PeopleDetector, detect_people  # noqa: E402
from skboostrange.ensemble import AutoContextClassifier  # noqa: E402
from skboostrange.datasets import get_data_home  # noqa: E402
from skboostrange.pretrained import load_pretrained  # noqa: E402
from skboostrange.scans import segment_scans  # noqa: E402


def stages(model, segs):
    """The feature step and the classification of the features of ``segs``."""
    if isinstance(model, AutoContextClassifier):
        def classify(X):  # predict_proba from the features on
            return model.estimator_.predict_proba(model._second_stage_input(segs, X))
        return model.features_, classify
    return model[0], model[-1].predict_proba


def measure(name, scans, repeat):
    """Print the stage table of the shipped model ``name``; its one-batch time."""
    S = scans.n_scans
    t_load, model = best(lambda: load_pretrained(name), repeat)
    t_seg, segs = best(lambda: segment_scans(scans), repeat)
    features, classify = stages(model, segs)
    t_feat, X = best(lambda: features.transform(segs), repeat)
    t_cls, _ = best(lambda: classify(X), repeat)
    t_all, det = best(lambda: detect_people(scans, model=model), repeat)
    print(f"\n### {name}: {len(segs)} segments, {len(det)} detections\n")
    rows = [(stage, f"{t:.4f}", f"{S / t:,.0f}", f"{t / t_all:.2f}")
            for stage, t in (("segment_scans", t_seg), ("features", t_feat),
                             ("classification (all stages)", t_cls),
                             ("detect_people (all, one batch)", t_all))]
    for bs in (1, 10, 100):
        n = min(S, 2000 if bs == 1 else S)
        batches = [scans[i:i + bs] for i in range(0, n, bs)]

        def stream():
            det = PeopleDetector(model)
            for b in batches:
                det.update(b)

        t, _ = best(stream, max(1, repeat // 2))
        rows.append((f"PeopleDetector.update, batches of {bs}", f"{t:.4f}", f"{n / t:,.0f}",
                     f"{(t / n) / (t_all / S):.2f}"))
    print(markdown(rows, ["stage", "seconds", "scans/s", "share of detect_people"]))
    print(f"\nload_pretrained({name!r}): {1000 * t_load:.1f} ms (best of {repeat})")
    return t_all


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    scans, source = people_scans(get_data_home())
    print(f"Data: {source}; {scans.n_scans} scans.")
    t = {name: measure(name, scans, args.repeat) for name in ("people", "people_fast")}
    print(f"\npeople_fast / people, scans per second in one batch: "
          f"{t['people'] / t['people_fast']:.2f}")


if __name__ == "__main__":
    main()
