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
from joblib import parallel_backend
from sklearn.datasets import make_classification
from sklearn.ensemble import AdaBoostClassifier
from sklearn.model_selection import train_test_split
from sklearn.tree import DecisionTreeClassifier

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
    args = parser.parse_args()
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
    *t_sdl, sdl = timed(lambda: SequentialDecisionList(
        StumpAdaBoost(n_estimators=T, n_jobs=1), cv=3, n_jobs=1).fit(Xtr, ytr))
    name = f"SequentialDecisionList (cv=3, {len(sdl.order_scores_)} orders)"
    row(name, K, t_sdl, skk, sdl.score(Xte, yte), sk_acck)
    # the 16 binary fits in parallel: joblib processes (loky, the default) and threads
    # (the stump kernel releases the GIL)
    _, w_def, _ = timed(lambda: SequentialDecisionList(
        StumpAdaBoost(n_estimators=T), cv=3).fit(Xtr, ytr))
    rows.append([name.replace("orders)", "orders), defaults: kernel threads"), str(K),
                 f"(wall {w_def:.2f})", f"({skk[1]:.1f})", f"{skk[1] / w_def:.1f}x wall",
                 "same", f"{sk_acck:.3f}"])
    for label, backend in (("loky", "loky"), ("threads", "threading")):
        with parallel_backend(backend, n_jobs=-1):
            _, w_par, _ = timed(lambda: SequentialDecisionList(
                StumpAdaBoost(n_estimators=T, n_jobs=1), cv=3).fit(Xtr, ytr))
        rows.append([name.replace("orders)", f"orders), n_jobs=-1 {label}"), str(K),
                     f"(wall {w_par:.2f})", f"({skk[1]:.1f})",
                     f"{skk[1] / w_par:.1f}x wall", "same", f"{sk_acck:.3f}"])
    r_m2 = per_round_cpu(lambda t: AdaBoostM2(n_estimators=t, n_jobs=1), Xtr, ytr, T)
    note = "" if sk_T == T else f" (scikit-learn timed on {sk_T} rounds, scaled to {T})"
    print(table(header, rows))
    print(f"\nsklearn: AdaBoostClassifier(DecisionTreeClassifier(max_depth=1), "
          f"n_estimators={sk_T}){note}.\n")

    # cost of one round, presort excluded
    print(table(
        ["CPU ms per round", "ViolaJonesBoost (binary)", "StumpAdaBoost (binary)",
         f"AdaBoostM2 (K={K})", "M2 / binary", "target"],
        [["", f"{1e3 * r_vj:.1f}", f"{1e3 * r_sa:.1f}", f"{1e3 * r_m2:.1f}",
          f"{r_m2 / r_vj:.1f} / {r_m2 / r_sa:.1f}", f"<= {K}"]],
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
    print(f"\nDecision list order: {sdl.order_.tolist()}; the best out-of-fold accuracy "
          f"{max(sdl.order_scores_.values()):.3f}, the worst "
          f"{min(sdl.order_scores_.values()):.3f}.")

    print("\n" + small_datasets_table(T))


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
    return table(["data", "K", f"AdaBoostM2 ({rounds})", f"SAMME ({rounds})",
                  f"SequentialDecisionList ({rounds} per class)"], rows)


if __name__ == "__main__":
    main()
