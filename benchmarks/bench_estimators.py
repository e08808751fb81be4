"""Fit time and held-out accuracy of ViolaJonesBoost, AdaBoostM2 and SequentialDecisionList.

Run ``python benchmarks/bench_estimators.py [--n-samples 20000] [--n-features 300]
[--rounds 100] [--classes 4]``. Each estimator is compared with scikit-learn's
``AdaBoostClassifier(DecisionTreeClassifier(max_depth=1))`` (SAMME) on the same data:
binary data for ViolaJonesBoost, ``K`` classes for AdaBoostM2. A second table compares
the cost of one AdaBoostM2 round (one kernel pass with ``(n, K)`` weights) with a binary
round. Targets: an AdaBoostM2 round costs at most ``K`` binary rounds.

The decision-list table (``--decision-list-only`` prints only it) fits
``SequentialDecisionList`` with its defaults (``cv=3``, all ``K!`` orders, 100 rounds per
classifier, so ``K * 4`` boosted classifiers and the order search are in its time) and
scikit-learn's SAMME with 100 stumps, on one core and on two, at 10,000 x 100 and
20,000 x 300 (``--decision-list-sizes``). One core: the threads of every library are
limited to one with threadpoolctl and the binary classifier gets ``n_jobs=1``; two
cores: the defaults (scikit-learn's stump boosting runs on one core whatever the
limit). Target: >= 10x on one core and on two. Fits that take under
``--short-fit`` CPU seconds are timed three times and the fastest kept, since the
machine may be loaded by other work; CPU time is reported with the wall time.

``--sklearn-rounds R`` times scikit-learn on ``R`` rounds and scales its time to
``--rounds`` (its cost per round does not depend on the round); accuracy is then that
of the ``R``-round model, and the table says so.
"""

import argparse
import math
import time

import numpy as np
from _bench import markdown
from sklearn.datasets import make_classification
from sklearn.ensemble import AdaBoostClassifier
from sklearn.model_selection import train_test_split
from sklearn.tree import DecisionTreeClassifier
from threadpoolctl import threadpool_limits

from skboostrange import AdaBoostM2, SequentialDecisionList, StumpAdaBoost, ViolaJonesBoost
from skboostrange._stumps import StumpSearch


def timed(fn):
    """(CPU seconds of this process, wall seconds, result) of ``fn()``.

    Every single-core fit is compared in CPU time, which does not depend on what else
    runs on the machine; wall time is shown too.
    """
    c0, w0 = time.process_time(), time.perf_counter()
    out = fn()
    return time.process_time() - c0, time.perf_counter() - w0, out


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
        cpu, wall, _ = timed(lambda: est.fit(Xtr, ytr))
    scale = rounds / sk_rounds
    return cpu * scale, wall * scale, est.score(Xte, yte)


def per_round_cpu(make, X, y, rounds, repeat=3):
    """CPU seconds per round, without the one-off presort: (fit(T) - fit(1)) / (T - 1).

    Each fit is timed ``repeat`` times and the fastest kept, so that one disturbed run
    does not decide the ratio of two such differences.
    """
    c1 = min(timed(lambda: make(1).fit(X, y))[0] for _ in range(repeat))
    runs = [timed(lambda: make(rounds).fit(X, y)) for _ in range(repeat)]
    ct, est = min(r[0] for r in runs), runs[0][2]
    return (ct - c1) / max(est.n_estimators_ - 1, 1)


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--n-samples", type=int, default=20000)
    parser.add_argument("--n-features", type=int, default=300)
    parser.add_argument("--rounds", type=int, default=100)
    parser.add_argument("--classes", type=int, default=4)
    parser.add_argument("--sklearn-rounds", type=int, default=None)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--decision-list-only", action="store_true")
    parser.add_argument("--decision-list-sizes", default="10000x100,20000x300",
                        help="comma-separated n_samples x n_features")
    parser.add_argument("--short-fit", type=float, default=5.0,
                        help="fits under this many CPU seconds are timed best-of-3")
    args = parser.parse_args()
    sizes = [tuple(int(v) for v in size.split("x"))
             for size in args.decision_list_sizes.split(",")]
    if args.decision_list_only:
        print(decision_list_table(sizes, args.classes, args.rounds, args.seed,
                                  args.short_fit))
        return
    n, d, T, K = args.n_samples, args.n_features, args.rounds, args.classes
    sk_T = args.sklearn_rounds or T

    print(f"# Boosting estimators: fit on {n:,} x {d}, {T} rounds, held-out accuracy on "
          f"{n // 4:,} rows\n\nSingle-core fits (n_jobs=1, like scikit-learn's) are "
          "compared in CPU seconds; wall seconds in brackets.\n", flush=True)
    header = ["estimator", "K", "fit CPU s (wall)", "sklearn SAMME CPU s (wall)",
              "speed-up", "accuracy", "sklearn accuracy"]
    rows = []

    def row(name, k, res, sk, score, sk_acc):
        cpu, wall = res
        rows.append([name, str(k), f"{cpu:.2f} ({wall:.2f})", f"{sk[0]:.1f} ({sk[1]:.1f})",
                     f"{sk[0] / cpu:.1f}x", f"{score:.3f}", f"{sk_acc:.3f}"])

    # binary: ViolaJonesBoost (and StumpAdaBoost for reference)
    Xtr, Xte, ytr, yte = make_data(n, d, 2, args.seed)
    *sk2, sk_acc2 = sklearn_samme(Xtr, ytr, Xte, yte, T, sk_T)
    *t_vj, vj = timed(lambda: ViolaJonesBoost(n_estimators=T, n_jobs=1).fit(Xtr, ytr))
    *t_sa, sa = timed(lambda: StumpAdaBoost(n_estimators=T, n_jobs=1).fit(Xtr, ytr))
    row("ViolaJonesBoost", 2, t_vj, sk2, vj.score(Xte, yte), sk_acc2)
    row("StumpAdaBoost (reference)", 2, t_sa, sk2, sa.score(Xte, yte), sk_acc2)
    r_vj = per_round_cpu(lambda t: ViolaJonesBoost(n_estimators=t, n_jobs=1), Xtr, ytr, T)
    r_sa = per_round_cpu(lambda t: StumpAdaBoost(n_estimators=t, n_jobs=1), Xtr, ytr, T)

    # K classes: AdaBoostM2 and the decision list
    Xtr, Xte, ytr, yte = make_data(n, d, K, args.seed + 1)
    *skk, sk_acck = sklearn_samme(Xtr, ytr, Xte, yte, T, sk_T)
    *t_m2, m2 = timed(lambda: AdaBoostM2(n_estimators=T, n_jobs=1).fit(Xtr, ytr))
    row("AdaBoostM2", K, t_m2, skk, m2.score(Xte, yte), sk_acck)
    r_m2 = per_round_cpu(lambda t: AdaBoostM2(n_estimators=t, n_jobs=1), Xtr, ytr, T)
    note = "" if sk_T == T else f" (scikit-learn timed on {sk_T} rounds, scaled to {T})"
    print(markdown(rows, header))
    print(f"\nsklearn: AdaBoostClassifier(DecisionTreeClassifier(max_depth=1), "
          f"n_estimators={sk_T}){note}.\n")

    # cost of one round, presort excluded
    print(markdown(
        [["", f"{1e3 * r_vj:.1f}", f"{1e3 * r_sa:.1f}", f"{1e3 * r_m2:.1f}",
          f"{r_m2 / r_vj:.1f} / {r_m2 / r_sa:.1f}", f"<= {K}"]],
        ["CPU ms per round", "ViolaJonesBoost (binary)", "StumpAdaBoost (binary)",
         f"AdaBoostM2 (K={K})", "M2 / binary", "target"],
    ))
    # the kernel alone: one (n, K) pass against one (n,) pass, on the M2 data
    search = StumpSearch(np.ascontiguousarray(Xtr), np.ones(len(ytr)), n_threads=1)
    rng = np.random.default_rng(0)
    v1, vk = rng.normal(size=len(ytr)), rng.normal(size=(len(ytr), K))
    k1 = min(timed(lambda: search.halfline(v1))[0] for _ in range(7))
    kk = min(timed(lambda: search.halfline(vk))[0] for _ in range(7))
    kc = min(timed(lambda: [search.halfline(np.ascontiguousarray(vk[:, k]))
                            for k in range(K)])[0] for _ in range(7))
    print(f"\nKernel alone (random weights): one (n,) pass {1e3 * k1:.1f} ms, one "
          f"(n, {K}) pass {1e3 * kk:.1f} ms ({kk / k1:.1f}x), {K} single-column passes "
          f"{1e3 * kc:.1f} ms ({kc / k1:.1f}x).")

    print("\n" + small_datasets_table(T))
    print("\n" + decision_list_table(sizes, K, T, args.seed, args.short_fit))


def best_of(fn, short):
    """(CPU s, wall s, result) of ``fn``: the least CPU and the least wall time of three
    runs when one run takes under ``short`` CPU seconds, else of one run."""
    runs = [timed(fn)]
    if runs[0][0] < short:
        runs += [timed(fn) for _ in range(2)]
    cpu = min(r[0] for r in runs)
    wall = min(r[1] for r in runs)
    return cpu, wall, runs[0][2]


def decision_list_table(sizes, K, rounds, seed, short):
    """SequentialDecisionList (defaults) against scikit-learn's SAMME on 1 and 2 cores."""
    import inspect
    import warnings

    kwargs = {}
    if "algorithm" in inspect.signature(AdaBoostClassifier).parameters:
        kwargs["algorithm"] = "SAMME"
    header = ["n x d", "cores", "SequentialDecisionList CPU s (wall)",
              "sklearn SAMME CPU s (wall)", "speed-up CPU", "speed-up wall",
              "accuracy", "sklearn accuracy"]
    rows = []
    for n, d in sizes:
        Xtr, Xte, ytr, yte = make_data(n, d, K, seed + 1)
        for cores in (1, 2):
            # the defaults; on one core the binary classifiers' kernel gets one thread
            ours = SequentialDecisionList(
                StumpAdaBoost(n_estimators=rounds, n_jobs=1 if cores == 1 else None))
            sk = AdaBoostClassifier(DecisionTreeClassifier(max_depth=1),
                                    n_estimators=rounds, **kwargs)
            with threadpool_limits(limits=cores), warnings.catch_warnings():
                warnings.simplefilter("ignore", FutureWarning)
                sk_cpu, sk_wall, sk_fit = best_of(lambda: sk.fit(Xtr, ytr), short)
                cpu, wall, fit = best_of(lambda: ours.fit(Xtr, ytr), short)
            rows.append([f"{n:,} x {d}", str(cores), f"{cpu:.2f} ({wall:.2f})",
                         f"{sk_cpu:.1f} ({sk_wall:.1f})", f"{sk_cpu / cpu:.1f}x",
                         f"{sk_wall / wall:.1f}x", f"{fit.score(Xte, yte):.3f}",
                         f"{sk_fit.score(Xte, yte):.3f}"])
            print(f"  [{n:,} x {d}, {cores} core(s) done]", flush=True)
    return (f"# SequentialDecisionList (defaults: cv=3, all {math.factorial(K)} orders, "
            f"{rounds} rounds per classifier) vs AdaBoostClassifier(DecisionTreeClassifier("
            f"max_depth=1), n_estimators={rounds}), K = {K}\n\n"
            + markdown(rows, header)
            + "\n\nOne core: threadpoolctl limits every library to one thread and the "
            "binary classifiers run with n_jobs=1; two cores: the defaults (the stump "
            "kernel on both cores; scikit-learn's stump boosting uses one). Held-out "
            f"accuracy on {sizes[0][0] // 4:,} / {sizes[-1][0] // 4:,} rows.")


def small_datasets_table(rounds):
    """Held-out accuracy on scikit-learn's digits and wine at the same number of rounds."""
    from sklearn.datasets import load_digits, load_wine

    rows = []
    for loader in (load_digits, load_wine):
        X, y = loader(return_X_y=True)
        Xtr, Xte, ytr, yte = train_test_split(X, y, stratify=y, random_state=0)
        accs = [est.fit(Xtr, ytr).score(Xte, yte) for est in (
            AdaBoostM2(n_estimators=rounds, n_jobs=1),
            StumpAdaBoost(n_estimators=rounds, n_jobs=1),
            SequentialDecisionList(StumpAdaBoost(n_estimators=rounds, n_jobs=1)),
        )]
        rows.append([loader.__name__[5:], str(np.unique(y).size)]
                    + [f"{a:.3f}" for a in accs])
    return markdown(rows, ["data", "K", f"AdaBoostM2 ({rounds})", f"SAMME ({rounds})",
                           f"SequentialDecisionList ({rounds} per class)"])


if __name__ == "__main__":
    main()
