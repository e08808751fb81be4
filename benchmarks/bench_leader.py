"""Throughput of LeaderTrackFeatures: rows per second on a large table.

Run ``python benchmarks/bench_leader.py [--rows N] [--tracks M] [--repeat R]``; it prints
a markdown table (best of R runs). Targets: >= 1,000,000 rows/s with ``smoother="diff"``
and >= 200,000 rows/s with the Kalman smoother, on 1,000,000 rows of 10,000 tracks.
"""

import argparse
import time

import numpy as np
import pandas as pd
from _bench import markdown

from skboostrange.features import LeaderTrackFeatures


def make_table(n_rows, n_tracks, seed=0):
    """Random-walk candidates and robots, rows shuffled (the transformer sorts them)."""
    rng = np.random.default_rng(seed)
    per = n_rows // n_tracks
    track = np.repeat(np.arange(n_tracks), per)
    step = rng.uniform(0.05, 0.15, (n_tracks, per))
    t = np.cumsum(step, axis=1).ravel()
    walk = lambda: np.cumsum(rng.normal(0, 0.1, (n_tracks, per)), axis=1).ravel()  # noqa: E731
    frame = pd.DataFrame({
        "track_id": track, "t": t, "x": walk(), "y": walk(),
        "robot_x": walk(), "robot_y": walk(),
        "robot_theta": rng.uniform(-np.pi, np.pi, n_tracks * per),
        "vx": rng.normal(size=n_tracks * per), "vy": rng.normal(size=n_tracks * per),
    })
    return frame


def ordered(frame, how, seed=0):
    """The same rows sorted by (track, t), by time (a tracker's output), or shuffled."""
    if how == "track":
        return frame
    if how == "time":
        return frame.sort_values("t", kind="stable").reset_index(drop=True)
    return frame.sample(frac=1.0, random_state=seed).reset_index(drop=True)


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--rows", type=int, default=1_000_000)
    parser.add_argument("--tracks", type=int, default=10_000)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    base = make_table(args.rows, args.tracks)
    rows = []
    configs = [
        ("diff", "robot", "track", 1_000_000),
        ("diff", "robot", "time", 1_000_000),
        ("diff", "robot", "shuffled", 1_000_000),
        ("diff", "track", "track", 1_000_000),
        ("given", "robot", "track", 1_000_000),
        ("kalman", "robot", "track", 200_000),
        ("kalman", "robot", "time", 200_000),
        ("kalman", "robot", "shuffled", 200_000),
        ("kalman", "track", "shuffled", 200_000),
    ]
    for smoother, frame, how, target in configs:
        X = ordered(base, how)
        feats = LeaderTrackFeatures(smoother=smoother, displacement_frame=frame).fit(X)
        best = best_cpu = np.inf
        for _ in range(args.repeat):
            t0, c0 = time.perf_counter(), time.process_time()
            feats.transform(X)
            best = min(best, time.perf_counter() - t0)
            best_cpu = min(best_cpu, time.process_time() - c0)
        rate = len(X) / best
        rate_cpu = len(X) / best_cpu
        rows.append((smoother, frame, how, f"{best:.3f}", f"{rate:,.0f}", f"{best_cpu:.3f}",
                     f"{rate_cpu:,.0f}", f"{target:,}", "yes" if rate >= target else "no"))
    print(f"LeaderTrackFeatures on {len(base):,} rows, {args.tracks:,} tracks, "
          f"best of {args.repeat} (single-threaded: CPU time is robust on a busy machine; "
          "'met' judges the wall-clock rate)\n")
    print(markdown(rows, ["smoother", "displacement_frame", "input row order", "wall s",
                          "rows/s", "CPU s", "rows/CPU-s", "target rows/s", "met"]))

if __name__ == "__main__":
    main()
