"""Throughput of PlaceScanFeatures and of the ray casting of simulated scans.

Run ``python benchmarks/bench_places.py [--scans N] [--repeat R]``; it prints markdown
tables (best of R runs). Targets: PlaceScanFeatures >= 5,000 scans/s of 360 beams on one
core; ray casting >= 2,000 scans/s of 360 beams on the ipa maps (generated floor plans
when the recorded data is absent). Both are shown against the number of beams and the
number of scans (the cost should grow linearly).
"""

import argparse
import os

import numpy as np
from _bench import best, markdown

from skboostrange.datasets import get_data_home, make_floor_plan
from skboostrange.features import PlaceScanFeatures


def load_maps():
    home = get_data_home()
    if home is not None and (home / "places" / "ipa_maps").is_dir():
        from skboostrange.datasets import IPA_MAPS, load_ipa_map

        return {n: load_ipa_map(n) for n in IPA_MAPS}, "ipa maps"
    return {f"plan{i}": make_floor_plan(n_rooms=10, n_corridors=2, clutter=1.0,
                                        random_state=i) for i in range(3)}, "generated"


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--scans", type=int, default=5000)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    try:  # one core for the feature benchmark, as the target says
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover
        threadpool_limits = None

    maps, source = load_maps()
    rng = np.random.RandomState(0)
    # real scans: ray-cast from random free cells of every map
    pool = {}
    for n_beams in (90, 180, 360, 720, 1440):
        parts = []
        for grid in maps.values():
            poses = grid.sample_poses("random", n_poses=args.scans // len(maps) + 1,
                                      random_state=rng)
            poses[:, 2] = rng.uniform(-np.pi, np.pi, len(poses))
            parts.append(grid.simulate_scans(poses, n_beams=n_beams))
        pool[n_beams] = np.concatenate(parts)[: args.scans]

    print(f"## PlaceScanFeatures, one core ({args.scans} scans from the {source})\n")
    rows = []
    for n_beams, X in pool.items():
        t = PlaceScanFeatures().fit(X)
        if threadpool_limits is not None:
            with threadpool_limits(1):
                sec, _ = best(lambda: t.transform(X), args.repeat)
        else:
            sec, _ = best(lambda: t.transform(X), args.repeat)
        rows.append([n_beams, f"{len(X) / sec:,.0f}", f"{1e6 * sec / len(X):.1f}"])
    print(markdown(rows, ["beams", "scans/s", "us/scan"]))
    print()
    X = pool[360]
    rows = []
    for n in (1000, 5000, 20000):
        Xn = np.tile(X, (int(np.ceil(n / len(X))), 1))[:n]
        t = PlaceScanFeatures().fit(Xn)
        sec, _ = best(lambda: t.transform(Xn), args.repeat)
        rows.append([n, f"{sec:.3f}", f"{n / sec:,.0f}"])
    print("### Against the number of scans (360 beams)\n")
    print(markdown(rows, ["scans", "seconds", "scans/s"]))
    print()

    print(f"## Ray casting ({source}, random free cells)\n")
    threads = os.cpu_count()
    rows = []
    for n_beams in (90, 180, 360, 720, 1440):
        cells = []
        for n_jobs in (1, None):
            total, sec = 0, 0.0
            for grid in maps.values():
                poses = grid.sample_poses("random", n_poses=max(args.scans // len(maps), 1),
                                          random_state=0)
                sec += best(lambda: grid.simulate_scans(poses, n_beams=n_beams,
                                                        n_jobs=n_jobs), args.repeat)[0]
                total += len(poses)
            cells.append(f"{total / sec:,.0f}")
        rows.append([n_beams, *cells])
    print(markdown(rows, ["beams", "scans/s, 1 thread", f"scans/s, {threads} threads"]))
    print()
    rows = []
    for name, grid in maps.items():
        poses = grid.sample_poses("random", n_poses=2000, random_state=0)
        sec, _ = best(lambda: grid.simulate_scans(poses, n_beams=360, n_jobs=1),
                      args.repeat)
        rows.append([name, f"{grid.shape[0]}x{grid.shape[1]}", f"{2000 / sec:,.0f}"])
    print("### Per map (360 beams, max range 30 m, 1 thread)\n")
    print(markdown(rows, ["map", "cells", "scans/s"]))


if __name__ == "__main__":
    main()
