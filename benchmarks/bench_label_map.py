"""label_map on the largest ipa map, and the size and load time of the shipped models.

Run from the project root: ``python benchmarks/bench_label_map.py [--quick]``. Needs
the recorded data (``../shared/data`` or ``SKBOOSTRANGE_DATA``) for the ipa map; with
``--quick`` (or without the data) a generated building stands in.

Prints, for several strides, the time to label every free cell, the number of scans
cast, and the time relative to classifying one scan per free cell (stride 1, ipa_room_
segmentation's AdaBoost method), measured on the whole map in the same run (with
``--quick``: extrapolated from a band of the map). Targets: stride 1 on the largest
ipa map under 30 s on 2 cores; model files <= 200 KB; load_pretrained <= 50 ms.
"""

import argparse
import os
from importlib import resources

from _bench import best, markdown


def main(argv=None):
    parser = argparse.ArgumentParser()
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args(argv)

    from skboostrange.datasets import IPA_MAPS, get_data_home, load_ipa_map, \
        make_floor_plans
    from skboostrange.labelling import label_map
    from skboostrange.pretrained import available_pretrained, load_pretrained

    home = get_data_home()
    if home is not None and not args.quick:
        maps = {name: load_ipa_map(name, home) for name in IPA_MAPS}
        name = max(maps, key=lambda n: int(maps[n].free.sum()))
        grid = maps[name]
    else:
        grid = make_floor_plans(1, random_state=0)[0]
        name = "generated building"
    model = load_pretrained("places")
    n_free = int(grid.free.sum())
    print(f"map: {name}, {grid.shape[0]} x {grid.shape[1]} cells at {grid.resolution} m, "
          f"{n_free:,} free cells; threads: {os.cpu_count()}\n")

    if args.quick:
        # the per-cell rate: one scan per free cell on a band of the map
        band = grid.crop(rows=slice(0, max(1, grid.shape[0] // 8)))
        n_band = int(band.free.sum())
        t_band, _ = best(lambda: label_map(band, model, stride=1), 1)
        every_cell = t_band / max(n_band, 1) * n_free
        first = f"1 (extrapolated from {n_band:,} cells)"
    else:
        every_cell, _ = best(lambda: label_map(grid, model, stride=1), 1)
        first = "1 (every free cell)"
    rows = [(first, f"{n_free:,}", f"{every_cell:.1f}", "1.000")]
    for stride in ((5, 3) if not args.quick else (8, 5)):
        t, (image, cast) = best(lambda: label_map(grid, model, stride=stride,
                                                  return_classes=True),
                                1 if not args.quick else 2)
        assert (image[grid.free] > 0).all()
        rows.append((stride, f"{len(cast):,}", f"{t:.1f}", f"{t / every_cell:.3f}"))
    print(markdown(rows, ["stride", "scans cast", "time (s)", "time / one scan per cell"]))

    root = resources.files("skboostrange.pretrained")
    rows = []
    for m in available_pretrained():
        size = (root / f"{m}.skops").stat().st_size / 1024
        t, _ = best(lambda: load_pretrained(m), 5)
        rows.append((m, f"{size:.0f}", f"{1000 * t:.1f}"))
    print()
    print(markdown(rows, ["model", "file size (KB)", "load_pretrained (ms, best of 5)"]))

if __name__ == "__main__":
    main()
