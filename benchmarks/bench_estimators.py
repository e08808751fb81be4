"""Fit time and held-out accuracy of ViolaJonesBoost, AdaBoostM2 and SequentialDecisionList.

Run ``python benchmarks/bench_estimators.py [--n-samples 20000] [--n-features 300]
[--rounds 100] [--classes 4]``. Each estimator is compared with scikit-learn's
``AdaBoostClassifier(DecisionTreeClassifier(max_depth=1))`` (SAMME) on the same data:
binary data for ViolaJonesBoost, ``K`` classes for AdaBoostM2 and the decision list
(whose time includes the ``K * 3`` out-of-fold fits and the search over all ``K!``
orders). A second table compares the cost of one AdaBoostM2 round (one kernel pass
with ``(n, K)`` weights) with a binary round. Targets: an AdaBoostM2 round costs at
most ``K`` binary rounds; the decision list with its order search fits >= 10x faster
than scikit-learn's SAMME.

``--sklearn-rounds R`` times scikit-learn on ``R`` rounds and scales its time to
``--rounds`` (its cost per round does not depend on the round); accuracy is then that
of the ``R``-round model, and the table says so.
"""

import argparse
import time

import numpy as np
from sklearn.datasets import make_classification
from sklearn.ensemble import AdaBoostClassifier
from sklearn.model_selection import train_test_split
from sklearn.tree import DecisionTreeClassifier

from skboostrange import AdaBoostM2, SequentialDecisionList, StumpAdaBoost, ViolaJonesBoost
from skboostrange._stumps import StumpSearch


def timed(fn):
    t0 = time.perf_counter()
    out = fn()
    return time.perf_counter() - t0, out


def table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(out)


def make_data(n_train, n_features, n_classes, seed):
    X, y = make_classification(
        n_samples=n_train + n_train // 4, n_features=n_features, n_informative=30,
        n_redundant=10, n_classes=n_classes, n_clusters_per_class=2, flip_y=0.02,
        class_sep=1.0, random_state=seed,
    )
    return train_test_split(X, y, train_size=n_train, random_state=seed, stratify=y)


def sklearn_samme(Xtr, ytr, Xte, yte, rounds, sk_rounds):
    """scikit-learn's SAMME with stumps (``algorithm="SAMME"`` where it still exists)."""
    import inspect
    import warnings

    kwargs = {}
    if "algorithm" in inspect.signature(AdaBoostClassifier).parameters:
        kwargs["algorithm"] = "SAMME"
    est = AdaBoostClassifier(DecisionTreeClassifier(max_depth=1), n_estimators=sk_rounds,
                             **kwargs)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FutureWarning)
        t, _ = timed(lambda: est.fit(Xtr, ytr))
    return t * rounds / sk_rounds, est.score(Xte, yte)


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--n-samples", type=int, default=20000)
    parser.add_argument("--n-features", type=int, default=300)
    parser.add_argument("--rounds", type=int, default=100)
    parser.add_argument("--classes", type=int, default=4)
    parser.add_argument("--sklearn-rounds", type=int, default=None)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    n, d, T, K = args.n_samples, args.n_features, args.rounds, args.classes
    sk_T = args.sklearn_rounds or T

    print(f"# Boosting estimators: fit on {n:,} x {d}, {T} rounds, held-out accuracy on "
          f"{n // 4:,} rows; every fit on one core (n_jobs=1), as scikit-learn's\n")
    rows = []
    # binary: ViolaJonesBoost (and StumpAdaBoost for reference)
    Xtr, Xte, ytr, yte = make_data(n, d, 2, args.seed)
    sk_t2, sk_acc2 = sklearn_samme(Xtr, ytr, Xte, yte, T, sk_T)
    vj_t, vj = timed(lambda: ViolaJonesBoost(n_estimators=T, n_jobs=1).fit(Xtr, ytr))
    sa_t, sa = timed(lambda: StumpAdaBoost(n_estimators=T, n_jobs=1).fit(Xtr, ytr))
    rows.append(["ViolaJonesBoost", "2", f"{vj_t:.2f}", f"{sk_t2:.1f}",
                 f"{sk_t2 / vj_t:.0f}x", f"{vj.score(Xte, yte):.3f}", f"{sk_acc2:.3f}"])
    rows.append(["StumpAdaBoost (reference)", "2", f"{sa_t:.2f}", f"{sk_t2:.1f}",
                 f"{sk_t2 / sa_t:.0f}x", f"{sa.score(Xte, yte):.3f}", f"{sk_acc2:.3f}"])
    binary_round = vj_t / vj.n_estimators_

    # K classes: AdaBoostM2 and the decision list
    Xtr, Xte, ytr, yte = make_data(n, d, K, args.seed + 1)
    sk_tk, sk_acck = sklearn_samme(Xtr, ytr, Xte, yte, T, sk_T)
    m2_t, m2 = timed(lambda: AdaBoostM2(n_estimators=T, n_jobs=1).fit(Xtr, ytr))
    sdl_t, sdl = timed(lambda: SequentialDecisionList(
        StumpAdaBoost(n_estimators=T, n_jobs=1), cv=3, n_jobs=1).fit(Xtr, ytr))
    rows.append(["AdaBoostM2", str(K), f"{m2_t:.2f}", f"{sk_tk:.1f}",
                 f"{sk_tk / m2_t:.0f}x", f"{m2.score(Xte, yte):.3f}", f"{sk_acck:.3f}"])
    rows.append([f"SequentialDecisionList (cv=3, {len(sdl.order_scores_)} orders)", str(K),
                 f"{sdl_t:.2f}", f"{sk_tk:.1f}", f"{sk_tk / sdl_t:.1f}x",
                 f"{sdl.score(Xte, yte):.3f}", f"{sk_acck:.3f}"])
    note = "" if sk_T == T else f" (scikit-learn timed on {sk_T} rounds, scaled to {T})"
    print(table(["estimator", "K", "fit s", "sklearn SAMME fit s", "speed-up",
                 "accuracy", "sklearn accuracy"], rows))
    print(f"\nsklearn: AdaBoostClassifier(DecisionTreeClassifier(max_depth=1), "
          f"n_estimators={sk_T}){note}.\n")

    # cost of one round: kernel pass with (n, K) weights against (n, 1)
    search = StumpSearch(np.ascontiguousarray(Xtr), np.ones(len(ytr)), n_threads=1)
    rng = np.random.default_rng(0)
    v1, vk = rng.normal(size=(len(ytr), 1)), rng.normal(size=(len(ytr), K))
    reps = 10
    k1 = np.median([timed(lambda: search.halfline(v1))[0] for _ in range(reps)])
    kk = np.median([timed(lambda: search.halfline(vk))[0] for _ in range(reps)])
    m2_round = m2_t / m2.n_estimators_
    print(table(
        ["per round", "binary (K=1)", f"AdaBoostM2 (K={K})", "ratio", "target"],
        [["kernel pass (ms)", f"{1e3 * k1:.1f}", f"{1e3 * kk:.1f}", f"{kk / k1:.2f}",
          f"<= {K}"],
         ["whole round incl. presort share (ms)", f"{1e3 * binary_round:.1f}",
          f"{1e3 * m2_round:.1f}", f"{m2_round / binary_round:.2f}", f"<= {K}"]],
    ))
    print(f"\nDecision list order: {sdl.order_.tolist()}; the best out-of-fold accuracy "
          f"{max(sdl.order_scores_.values()):.3f}, the worst "
          f"{min(sdl.order_scores_.values()):.3f}.")


if __name__ == "__main__":
    main()
