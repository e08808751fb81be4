"""``skboostrange detect`` end to end: scans per second and peak memory.

The whole command on a recorded bag: read the LaserScan messages, segment, compute the
14 segment features, classify with the shipped people model, write the detections
(CSV, and Parquet when pyarrow is installed). Every measurement runs in a fresh Python
process, so its peak resident set size (``ru_maxrss``) is its own; the same process
also reports the peak of Python's traced allocations (``tracemalloc``, which numpy
reports to) in a second, untimed run. The bag is the leg_tracker demo
(``demo_stationary_simple_environment.bag``, 1,265 scans of 512 beams) and the same
messages written 4 and 16 times in a row into a longer ROS 1 bag: streaming keeps the
memory flat in the bag's length (``--batch-size`` scans at a time).

Stages, to see where the time goes: ``read`` only iterates the reader,
``read + detect`` also segments, computes the features and classifies, ``detect (CLI)``
is the command itself with its output file. Each process first imports the library and
loads the model (``startup``, timed apart and reported once: a robot pays it once);
the seconds and scans/s are those of the work on the bag. The startup row's memory is
a process that reads nothing: the floor.

    python benchmarks/bench_detect_cli.py [--repeat 3] [--copies 1 4 16]

One process, the kernels on one thread (the estimators' default ``n_jobs``). Prints a
Markdown table (``pandas.DataFrame.to_markdown``).
"""

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

DEMO = "people/leg_tracker/demo_stationary_simple_environment.bag"
TARGET = 5000  # scans per second


def _child(mode, bag, out, batch_size, traced):
    """One measurement in this (fresh) process; prints a JSON line.

    The imports and the model load come first and are timed apart (``startup``); the
    timed part is the work on the bag.
    """
    t0 = time.perf_counter()
    import rosbags.highlevel  # noqa: F401

    from skboostrange import PeopleDetector
    from skboostrange._detect import _resolve_model
    from skboostrange.cli import main as cli
    from skboostrange.cli._main import iter_input_scans

    _resolve_model(None)  # the shipped model, cached for the detector and the command
    startup = time.perf_counter() - t0
    if traced:
        tracemalloc.start()
    t0 = time.perf_counter()
    n = 0
    if mode == "read":
        for batch in iter_input_scans(bag, batch_size=batch_size):
            n += batch.n_scans
    elif mode == "detect":
        detector = PeopleDetector()
        for batch in iter_input_scans(bag, batch_size=batch_size):
            detector.update(batch)
        n = detector.n_scans_seen_
    elif mode == "cli":
        code = cli(["detect", str(bag), "--out", str(out), "--quiet",
                    "--batch-size", str(batch_size)])
        if code != 0:
            raise SystemExit(f"detect exited with {code}")
        n = None
    seconds = time.perf_counter() - t0
    peak_traced = tracemalloc.get_traced_memory()[1] if traced else None
    maxrss_kib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    print(json.dumps({"seconds": seconds, "startup": startup, "n": n,
                      "peak_traced": peak_traced, "maxrss_kib": maxrss_kib}))


def _run(mode, bag, out, batch_size, traced=False):
    cmd = [sys.executable, __file__, "--child", mode, str(bag), str(out),
           str(batch_size)] + (["--traced"] if traced else [])
    res = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if res.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed:\n{res.stderr}")
    return json.loads(res.stdout.strip().splitlines()[-1])


def _repeat_bag(src, dst, copies):
    """Write the messages of ``src`` ``copies`` times in a row into a ROS 1 bag."""
    from rosbags.rosbag1 import Reader, Writer

    with Reader(src) as reader, Writer(dst) as writer:
        conns = {}
        for c in reader.connections:
            conns[c.id] = writer.add_connection(
                c.topic, c.msgtype, msgdef=getattr(c.msgdef, "data", c.msgdef),
                md5sum=c.digest,
                callerid=getattr(c.ext, "callerid", None), latching=getattr(
                    c.ext, "latching", None))
        span = reader.end_time - reader.start_time + 10**8
        n = 0
        for k in range(copies):
            for c, ts, raw in reader.messages():
                writer.write(conns[c.id], ts + k * span, raw)
                n += c.topic == "/scan"
    return n


def main():
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeat", type=int, default=3, help="timed runs (best kept)")
    parser.add_argument("--copies", type=int, nargs="+", default=[1, 4, 16])
    parser.add_argument("--batch-size", type=int, default=1000)
    parser.add_argument("--data", help="the data folder (default: get_data_home())")
    args = parser.parse_args()

    import pandas as pd

    from skboostrange.datasets import get_data_home

    home = Path(args.data) if args.data else get_data_home()
    demo = None if home is None else home / DEMO
    if demo is None or not demo.exists():
        raise SystemExit(f"the leg_tracker demo bag is not under {home}: pass --data")
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        idle = _run("idle", demo, tmp / "none", args.batch_size)
        rows.append({"bag": "-", "scans": 0, "stage": "imports + model (startup)",
                     "seconds": idle["startup"], "scans/s": None,
                     "peak RSS (MiB)": idle["maxrss_kib"] / 1024,
                     "peak traced (MiB)": None})
        for copies in args.copies:
            if copies == 1:
                bag, name = demo, "demo"
                from skboostrange.scans import rosbag_topics

                n_scans = rosbag_topics(demo)["/scan"][1]
            else:
                bag, name = tmp / f"demo_x{copies}.bag", f"demo x {copies}"
                n_scans = _repeat_bag(demo, bag, copies)
            stages = [("read", "read", ".csv"), ("read + detect", "detect", ".csv"),
                      ("detect (CLI) -> CSV", "cli", ".csv")]
            try:
                import pyarrow  # noqa: F401

                stages.append(("detect (CLI) -> Parquet", "cli", ".parquet"))
            except ImportError:
                pass
            for label, mode, suffix in stages:
                out = tmp / f"out{suffix}"
                runs = [_run(mode, bag, out, args.batch_size)
                        for _ in range(args.repeat)]
                best = min(runs, key=lambda r: r["seconds"])
                traced = _run(mode, bag, out, args.batch_size, traced=True)
                if mode != "cli":
                    assert best["n"] == n_scans, (best["n"], n_scans)
                rows.append({
                    "bag": name, "scans": n_scans, "stage": label,
                    "seconds": best["seconds"], "scans/s": n_scans / best["seconds"],
                    "peak RSS (MiB)": max(r["maxrss_kib"] for r in runs) / 1024,
                    "peak traced (MiB)": traced["peak_traced"] / 2**20,
                })
    table = pd.DataFrame(rows)
    print(f"# skboostrange detect, end to end (best of {args.repeat} runs; batch size "
          f"{args.batch_size}; target >= {TARGET:,} scans/s)\n")
    print(table.to_markdown(index=False, floatfmt=",.2f", intfmt=","))
    cli = table[table["stage"] == "detect (CLI) -> CSV"]
    print(f"\nCLI to CSV: {cli['scans/s'].min():,.0f} to {cli['scans/s'].max():,.0f} "
          f"scans/s; peak RSS {cli['peak RSS (MiB)'].min():.1f} to "
          f"{cli['peak RSS (MiB)'].max():.1f} MiB from {cli['scans'].min():,} to "
          f"{cli['scans'].max():,} scans (floor: {idle['maxrss_kib'] / 1024:.1f} MiB).")


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "--child":
        _child(sys.argv[2], sys.argv[3], sys.argv[4], int(sys.argv[5]),
               "--traced" in sys.argv)
    else:
        main()
