"""GentleTreeBoost against scikit-learn's boosted trees: fit and prediction time.

Run ``python benchmarks/bench_gentle_trees.py [--rounds 150] [--depth 3]``. Data: the
people detector's 25 segment features of simulated scans from every sensor model of
``PEOPLE_SENSORS`` (about 50,000 segments, the detector's problem), and
``make_classification`` with 20,000 x 50. Every library runs on one core (threadpoolctl
limits OpenMP and BLAS to one thread), in CPU seconds, same rounds, depth and learning
rate. The peers:

- Gentle AdaBoost with scikit-learn's ``DecisionTreeRegressor`` as the tree: the same
  algorithm and the same trees (the reference the tests check against);
- ``AdaBoostClassifier(DecisionTreeClassifier(max_depth))``: discrete AdaBoost (SAMME)
  with classification trees of the same depth;
- ``GradientBoostingClassifier(max_depth)``: exact-split boosted regression trees;
- ``HistGradientBoostingClassifier(max_depth, max_leaf_nodes=2**depth)``: histogram
  boosting, which bins every feature into 255 bins once.

Prediction is timed on the held-out quarter in one call and in calls of 30 rows (the
segments of one scan). Target: GentleTreeBoost fits faster than every exact-split
peer with the exact splitter and than the histogram peer with ``splitter="hist"``,
and predicts faster than all of them.
"""

import argparse
import time

import numpy as np
from _bench import markdown
from sklearn.datasets import make_classification
from sklearn.ensemble import (AdaBoostClassifier, GradientBoostingClassifier,
                              HistGradientBoostingClassifier)
from sklearn.metrics import average_precision_score
from sklearn.model_selection import train_test_split
from sklearn.tree import DecisionTreeClassifier, DecisionTreeRegressor
from threadpoolctl import threadpool_limits

from skboostrange import GentleTreeBoost


class SklearnGentle:
    """Gentle AdaBoost with scikit-learn's regression trees (the reference loop)."""

    def __init__(self, n_estimators, max_depth, learning_rate, min_samples_leaf):
        self.n_estimators, self.max_depth = n_estimators, max_depth
        self.learning_rate, self.min_samples_leaf = learning_rate, min_samples_leaf

    def fit(self, X, y):
        yy = 2.0 * y - 1
        w = np.full(len(y), 1.0 / len(y))
        self.trees_ = []
        for _ in range(self.n_estimators):
            tree = DecisionTreeRegressor(max_depth=self.max_depth,
                                         min_samples_leaf=self.min_samples_leaf,
                                         random_state=0).fit(X, yy, sample_weight=w)
            w = w * np.exp(-yy * self.learning_rate * tree.predict(X))
            w /= w.sum()
            self.trees_.append(tree)
        return self

    def decision_function(self, X):
        return self.learning_rate * sum(t.predict(X) for t in self.trees_)


def people_data():
    from skboostrange.datasets import make_people_scans
    from skboostrange.datasets._people import PEOPLE_SENSORS
    from skboostrange.pretrained._train_people import make_people_model
    from skboostrange.scans import Segments, label_segments, segment_scans

    parts, labels = [], []
    for k, sensor in enumerate(sorted(PEOPLE_SENSORS)):
        scans = make_people_scans(n_scans=300, n_sequences=12, sensor=sensor,
                                  randomize=True, max_people=5, random_state=100 + k)
        segs = segment_scans(scans)
        parts.append(segs)
        labels.append(label_segments(segs, beam_labels=scans.beam_labels))
    segs = Segments.concatenate(parts)
    X = make_people_model(learner="trees")[0].fit(segs).transform(segs)
    return X, np.concatenate(labels), "people features, simulated sensors"


def synthetic_data():
    X, y = make_classification(n_samples=25_000, n_features=50, n_informative=20,
                               n_redundant=10, flip_y=0.02, random_state=0)
    return X, y, "make_classification 25,000 x 50"


def cpu(fn):
    c0 = time.process_time()
    out = fn()
    return time.process_time() - c0, out


def predict_cpu(score, Xte, batch):
    """CPU microseconds per row: one call on all rows, or calls of ``batch`` rows."""
    if batch is None:
        seconds = min(cpu(lambda: score(Xte))[0] for _ in range(3))
        return 1e6 * seconds / len(Xte)
    n = min(len(Xte), 3000) // batch * batch
    blocks = [Xte[i:i + batch] for i in range(0, n, batch)]
    seconds = min(cpu(lambda: [score(b) for b in blocks])[0] for _ in range(3))
    return 1e6 * seconds / n


def table(X, y, rounds, depth, lr, leaf):
    Xtr, Xte, ytr, yte = train_test_split(X, y, test_size=0.25, random_state=0,
                                          stratify=y)
    Xtr, Xte = np.ascontiguousarray(Xtr), np.ascontiguousarray(Xte)
    learners = {
        "GentleTreeBoost": (GentleTreeBoost(rounds, max_depth=depth, learning_rate=lr,
                                            min_samples_leaf=leaf, n_jobs=1),
                            "decision_function"),
        "GentleTreeBoost, splitter='hist'": (GentleTreeBoost(
            rounds, max_depth=depth, learning_rate=lr, min_samples_leaf=leaf,
            splitter="hist", n_jobs=1), "decision_function"),
        "Gentle AdaBoost, sklearn trees": (SklearnGentle(rounds, depth, lr, leaf),
                                           "decision_function"),
        "sklearn AdaBoost (SAMME), trees": (AdaBoostClassifier(
            DecisionTreeClassifier(max_depth=depth, min_samples_leaf=leaf),
            n_estimators=rounds, learning_rate=lr), "decision_function"),
        "sklearn GradientBoosting": (GradientBoostingClassifier(
            n_estimators=rounds, max_depth=depth, learning_rate=lr,
            min_samples_leaf=leaf), "decision_function"),
        "sklearn HistGradientBoosting": (HistGradientBoostingClassifier(
            max_iter=rounds, max_depth=depth, max_leaf_nodes=2**depth, learning_rate=lr,
            min_samples_leaf=leaf, early_stopping=False), "decision_function"),
    }
    rows, ours = [], {}
    for name, (est, method) in learners.items():
        with threadpool_limits(1):
            fit_s, est = cpu(lambda: est.fit(Xtr, ytr))
            score = getattr(est, method)
            ap = average_precision_score(yte, score(Xte))
            big = predict_cpu(score, Xte, None)
            small = predict_cpu(score, Xte, 30)
        if not ours:
            ours = {"fit": fit_s, "big": big, "small": small}
        if name.endswith("'hist'"):
            ours["hist fit"] = fit_s
        ref_fit = ours.get("hist fit", ours["fit"]) if "Hist" in name else ours["fit"]
        rows.append([name, f"{fit_s:.2f}", f"{fit_s / ref_fit:.1f}x", f"{big:.2f}",
                     f"{big / ours['big']:.1f}x", f"{small:.2f}",
                     f"{small / ours['small']:.1f}x", f"{ap:.3f}"])
    return markdown(rows, ["learner", "fit CPU s", "fit: x ours", "predict us / row",
                           "predict: x ours", "in calls of 30: us / row",
                           "calls: x ours", "held-out AP"])


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--rounds", type=int, default=150)
    parser.add_argument("--depth", type=int, default=3)
    parser.add_argument("--learning-rate", type=float, default=0.3)
    parser.add_argument("--min-samples-leaf", type=int, default=20)
    args = parser.parse_args()
    for make in (people_data, synthetic_data):
        X, y, what = make()
        print(f"## {what}: {X.shape[0]:,} rows x {X.shape[1]}, {args.rounds} rounds, "
              f"depth {args.depth}, learning rate {args.learning_rate}, one core\n",
              flush=True)
        print(table(X, y, args.rounds, args.depth, args.learning_rate,
                    args.min_samples_leaf))
        print("\n'x ours': the peer's time over GentleTreeBoost's (above 1: we are "
              "faster); the fit of the histogram peer is compared with "
              "splitter='hist', the others with the exact splitter.\n", flush=True)


if __name__ == "__main__":
    main()
