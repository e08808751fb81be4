"""StumpAdaBoost against its peers: fit time, accuracy, scaling, latency, model size.

Every peer is measured in the same run on the same data; the tables give wall times
(best of three for fits under 5 s, one run for slower ones) and ratios (peer time /
our time). Run ``python benchmarks/bench_stump_adaboost.py``
(``--quick`` for a smaller problem). Peers that are not installed are skipped:
``pip install -e ".[benchmarks]"`` brings OpenCV and LightGBM.
"""

import argparse
import pickle

import numpy as np
from _bench import best, markdown
from joblib import cpu_count
from sklearn.datasets import load_breast_cancer, make_classification
from sklearn.ensemble import AdaBoostClassifier
from sklearn.model_selection import train_test_split
from sklearn.tree import DecisionTreeClassifier

from skboostrange import StumpAdaBoost

N_THREADS = cpu_count()  # the cores the process may use (affinity, cgroup quotas)


def timed_fit(fn):
    """Best of three runs for fits under 5 s, one run for slower ones."""
    seconds, out = best(fn)
    if seconds < 5.0:
        again, out = best(fn, repeat=2)
        seconds = min(seconds, again)
    return seconds, out


def ours(splitter):
    def fit(X, y, T):
        return StumpAdaBoost(n_estimators=T, splitter=splitter, n_jobs=-1).fit(X, y)

    return fit, lambda m, X: m.predict(X)


def sklearn_stumps():
    def fit(X, y, T):
        return AdaBoostClassifier(DecisionTreeClassifier(max_depth=1), n_estimators=T,
                                  random_state=0).fit(X, y)

    return fit, lambda m, X: m.predict(X)


def opencv_boost(boost_type="DISCRETE"):
    """OpenCV's ``cv2.ml.Boost`` of ``boost_type`` ("DISCRETE", "REAL", "GENTLE") with
    depth-1 trees and no weight trimming; None without OpenCV's ml module."""
    try:
        import cv2

        cv2.ml  # noqa: B018 - the ml module left OpenCV 5
    except (ImportError, AttributeError):
        return None

    def fit(X, y, T):
        model = cv2.ml.Boost_create()
        model.setBoostType(getattr(cv2.ml, f"BOOST_{boost_type}"))
        model.setWeakCount(T)
        model.setMaxDepth(1)
        model.setWeightTrimRate(0.0)
        model.setUseSurrogates(False)
        model.train(X.astype(np.float32), cv2.ml.ROW_SAMPLE, y.astype(np.int32))
        return model

    def predict(model, X):
        return model.predict(X.astype(np.float32))[1].ravel().astype(int)

    return fit, predict


def lightgbm_stumps():
    try:
        import lightgbm
    except ImportError:
        return None

    def fit(X, y, T):
        return lightgbm.LGBMClassifier(n_estimators=T, max_depth=1, num_leaves=2,
                                       n_jobs=N_THREADS, verbose=-1).fit(X, y)

    return fit, lambda m, X: m.predict(X)


def peers():
    table = {
        "StumpAdaBoost exact": ours("exact"),
        "StumpAdaBoost hist": ours("hist"),
        "sklearn AdaBoost (stumps)": sklearn_stumps(),
        "OpenCV Boost (DISCRETE, depth 1)": opencv_boost(),
        "LightGBM (max_depth=1)": lightgbm_stumps(),
    }
    return {k: v for k, v in table.items() if v is not None}


def split(X, y, n_train=None):
    """Training and held-out rows: ``n_train`` rows to fit on (the size the table
    names) and the rest held out; a quarter held out without it."""
    if n_train is None:
        return train_test_split(X, y, test_size=0.25, random_state=0, stratify=y)
    return train_test_split(X, y, train_size=n_train, random_state=0, stratify=y)


def fit_table(X, y, T, title, n_train=None):
    Xtr, Xte, ytr, yte = split(X, y, n_train)
    results = {}
    for name, (fit, predict) in peers().items():
        seconds, model = timed_fit(lambda: fit(Xtr, ytr, T))
        acc = np.mean(predict(model, Xte) == yte)
        results[name] = (seconds, acc)
        print(f"  {name}: {seconds:.3f} s, accuracy {acc:.4f}", flush=True)
    ref_exact = results["StumpAdaBoost exact"][0]
    ref_hist = results["StumpAdaBoost hist"][0]
    rows = [
        (name, f"{s:.3f}", f"{acc:.4f}", f"{s / ref_exact:.1f}x", f"{s / ref_hist:.1f}x")
        for name, (s, acc) in results.items()
    ]
    print(f"\n### {title}\n")
    print(markdown(rows, ["estimator", "fit (s)", "held-out accuracy",
                          "time / ours exact", "time / ours hist"]))
    return results


def scaling_table(n, d, T):
    rng = np.random.default_rng(0)
    rows = []
    base = dict(n=n // 4, d=d, T=T)
    grid = ([dict(base, n=m) for m in (n // 4, n // 2, n)]
            + [dict(base, d=k) for k in (d // 4, d // 2)]
            + [dict(base, T=r) for r in (T // 2, 2 * T)])
    for cfg in grid:
        X = rng.normal(size=(cfg["n"], cfg["d"]))
        y = (X[:, :5].sum(axis=1) + rng.normal(size=cfg["n"]) > 0).astype(int)
        for splitter in ("exact", "hist"):
            s, _ = best(lambda: StumpAdaBoost(cfg["T"], splitter=splitter,
                                              n_jobs=-1).fit(X, y), repeat=2)
            per = s / (cfg["n"] * cfg["d"] * cfg["T"]) * 1e9
            rows.append((splitter, cfg["n"], cfg["d"], cfg["T"], f"{s:.3f}", f"{per:.2f}"))
    print("\n### How fit time grows (it should be linear: constant ns per entry-round)\n")
    print(markdown(rows, ["splitter", "n", "d", "rounds", "fit (s)",
                          "ns per sample x feature x round"]))


def latency_table(X, y, T):
    model = StumpAdaBoost(n_estimators=T, n_jobs=-1).fit(X, y)
    sk = AdaBoostClassifier(DecisionTreeClassifier(max_depth=1), n_estimators=T,
                            random_state=0).fit(X, y)
    one = X[:1].copy()
    many = np.ascontiguousarray(np.resize(X, (10_000, X.shape[1])))
    rows = []
    for name, m in (("StumpAdaBoost", model), ("sklearn AdaBoost (stumps)", sk)):
        t1, _ = best(lambda: [m.predict(one) for _ in range(200)], repeat=3)
        tm, _ = best(lambda: m.predict(many), repeat=3)
        rows.append((name, f"{t1 / 200 * 1e6:.1f}", f"{tm * 1e3:.2f}",
                     f"{len(pickle.dumps(m)) / 1024:.1f}"))
    print(f"\n### Prediction with {T} stumps, {X.shape[1]} features\n")
    print(markdown(rows, ["estimator", "one sample (us)", "10,000 samples (ms)",
                          "pickled size (KiB)"]))


def problems(description):
    """The data of this benchmark and of ``bench_real_gentle.py``, after parsing the
    command line (``--quick``): ``(n, d, T)`` and the make_classification problem,
    with ``n // 3`` rows more than the ``n`` that are fitted on, to hold out."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--quick", action="store_true", help="5,000 x 100 instead")
    args = parser.parse_args()
    n, d, T = (5_000, 100, 100) if args.quick else (20_000, 300, 100)
    print(f"threads: {N_THREADS}")
    X, y = make_classification(n_samples=n + n // 3, n_features=d, n_informative=30,
                               n_redundant=20, flip_y=0.05, random_state=0)
    return (n, d, T), (X, y)


def main():
    (n, d, T), (X, y) = problems(__doc__.splitlines()[0])
    fit_table(X, y, T, f"Fit, make_classification {n:,} x {d}, {T} rounds", n_train=n)
    Xb, yb = load_breast_cancer(return_X_y=True)
    fit_table(Xb, yb, T, f"Fit, breast cancer (569 x 30, real), {T} rounds")
    scaling_table(n, d, T)
    latency_table(X, y, T)

if __name__ == "__main__":
    main()
