"""Real and Gentle AdaBoost against OpenCV's REAL and GENTLE boosting, in one run.

``StumpAdaBoost(algorithm="real" | "gentle")`` against ``cv2.ml.Boost`` with the same
boost type, depth-1 trees, the same number of rounds and no weight trimming, on the
data of ``bench_stump_adaboost.py`` (make_classification 20,000 x 300, or 5,000 x 100
with ``--quick``, and breast cancer). Each row gives the fit time (best of three for
fits under 5 s), the held-out accuracy (25 % stratified split) and the ratio
``OpenCV time / our time`` for the same algorithm, and the time per boosting round
(fit time over the rounds fitted), with StumpAdaBoost's discrete algorithm as the
yardstick of a round. Run
``python benchmarks/bench_real_gentle.py``; OpenCV comes with
``pip install -e ".[benchmarks]"``.
"""

import numpy as np
from _bench import markdown
from bench_stump_adaboost import opencv_boost, problems, split, timed_fit
from sklearn.datasets import load_breast_cancer

from skboostrange import StumpAdaBoost


def ours(algorithm, splitter):
    def fit(X, y, T):
        model = StumpAdaBoost(n_estimators=T, algorithm=algorithm, splitter=splitter,
                              n_jobs=-1)
        return model.fit(X, y)

    return fit, lambda m, X: m.predict(X)


def table(X, y, T, title, n_train=None):
    Xtr, Xte, ytr, yte = split(X, y, n_train)
    rows = []
    for splitter in ("exact", "hist"):
        fit, predict = ours("discrete", splitter)
        seconds, model = timed_fit(lambda: fit(Xtr, ytr, T))
        acc = float(np.mean(predict(model, Xte) == yte))
        per_round = 1e3 * seconds / model.n_estimators_
        print(f"  StumpAdaBoost discrete {splitter}: {seconds:.3f} s, accuracy {acc:.4f}",
              flush=True)
        rows.append((f"StumpAdaBoost discrete {splitter}", f"{seconds:.3f}",
                     f"{per_round:.2f}", f"{acc:.4f}", "", ""))
    for algorithm in ("real", "gentle"):
        runs = {f"StumpAdaBoost {algorithm} exact": ours(algorithm, "exact"),
                f"StumpAdaBoost {algorithm} hist": ours(algorithm, "hist"),
                f"OpenCV Boost {algorithm.upper()} (depth 1)": opencv_boost(algorithm.upper())}
        results = {}
        for name, peer in runs.items():
            if peer is None:
                continue
            fit, predict = peer
            seconds, model = timed_fit(lambda: fit(Xtr, ytr, T))
            acc = float(np.mean(predict(model, Xte) == yte))
            rounds = getattr(model, "n_estimators_", T)
            results[name] = (seconds, acc, 1e3 * seconds / rounds)
            print(f"  {name}: {seconds:.3f} s, accuracy {acc:.4f}", flush=True)
        ref_exact = results[f"StumpAdaBoost {algorithm} exact"][0]
        ref_hist = results[f"StumpAdaBoost {algorithm} hist"][0]
        rows += [(name, f"{s:.3f}", f"{r:.2f}", f"{acc:.4f}", f"{s / ref_exact:.2f}x",
                  f"{s / ref_hist:.2f}x") for name, (s, acc, r) in results.items()]
    print(f"\n### {title}\n")
    print(markdown(rows, ["estimator", "fit (s)", "per round (ms)", "held-out accuracy",
                          "time / ours exact", "time / ours hist"]))


def main():
    (n, d, T), (X, y) = problems(__doc__.splitlines()[0])
    table(X, y, T, f"Real and Gentle AdaBoost, make_classification {n:,} x {d}, {T} rounds",
          n_train=n)
    Xb, yb = load_breast_cancer(return_X_y=True)
    table(Xb, yb, T, f"Real and Gentle AdaBoost, breast cancer (569 x 30), {T} rounds")

if __name__ == "__main__":
    main()
