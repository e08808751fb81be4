"""Place classification from simulated 360-degree scans (Martinez Mozos et al., ICRA 2005).

``python -m skboostrange.experiments`` (or :func:`run_places_experiment`) reproduces
Sec. V of the paper on labelled floor plans: the order search of the sequential
decision list (Table IV), the binary training errors (Table V), the decision list
against AdaBoost.M2 (Table VI), the transfer to a building never seen (Sec. V-C,
Fig. 8), the most useful features (Table VII), leave one building out, and the
front-laser model along the logged CARMEN trajectories (Sec. V-B, Fig. 7).
"""

import itertools
import json
import time
from importlib import resources

import numpy as np
import pandas as pd

from skboostrange.datasets import IPA_MAPS, get_data_home, load_ipa_map, make_floor_plan
from skboostrange.ensemble import (
    AdaBoostM2,
    SequentialDecisionList,
    StumpAdaBoost,
    contribution_ratio,
)
from skboostrange.experiments._report import ExperimentReport, progress_logger
from skboostrange.features import PlaceScanFeatures
from skboostrange.pretrained import (CARMEN_LOGS, available_pretrained, classify_carmen,
                                     load_pretrained)

__all__ = ["run_places_experiment"]

# The paper's printed numbers (building 79 and the Intel lab; 3 classes unless noted).
PAPER = {
    "table_iv": {
        ("room", "doorway", "corridor"): 93.94,
        ("room", "corridor", "doorway"): 93.31,
        ("corridor", "room", "doorway"): 93.16,
        ("doorway", "corridor", "room"): 80.68,
        ("doorway", "room", "corridor"): 80.49,
        ("corridor", "doorway", "room"): 80.10,
    },
    # Table VI rows as printed: (decision list, AdaBoost.M2); the second is the
    # three-class building-79 result of Table IV, the third the four-class one.
    "table_vi": [("first row", 92.10, 91.83), ("3 classes, building 79", 93.94, 83.89),
                 ("4 classes, corridor-hallway-doorway", 89.52, 82.33)],
    "intel": 82.23,
}

SOURCE = (
    "Labelled floor plans of Fraunhofer IPA's ipa_room_segmentation (Bormann et al., "
    "'Room segmentation: survey, implementation, and analysis', ICRA 2016; 0.05 m per "
    "pixel); scans ray-cast from their free cells as in Martinez Mozos, Stachniss & "
    "Burgard, ICRA 2005."
)

_REAL_CROSS_TEST = "Fr52"


def _config(quick, simulated):
    if quick:
        return dict(stride=16, cross_stride=20, maps_vi=2, cross_train=2, n_sim=3,
                    sim_rooms=5, lobo_step=2, carmen_step=50)
    return dict(stride=6, cross_stride=10, maps_vi=None, cross_train=None, n_sim=4,
                sim_rooms=8, lobo_step=8, carmen_step=10)


def _load_maps(home, simulated, cfg, random_state, wanted):
    if simulated:
        rng = np.random.RandomState(random_state)
        maps = {}
        for i in range(cfg["n_sim"]):
            maps[f"sim{i}"] = make_floor_plan(
                n_rooms=cfg["sim_rooms"], n_corridors=1 + i % 2, clutter=1.0,
                random_state=rng.randint(2**31 - 1))
        _check_wanted(wanted, maps)
        return maps, "sim0", "sim0"
    _check_wanted(wanted, IPA_MAPS)
    names = list(IPA_MAPS)
    if cfg["maps_vi"] is not None:  # quick: Fr52 and one or two more (small) maps
        names = ["Fr52", "lab_ipa", "lab_c_furnitures"][: max(cfg["maps_vi"],
                                                               cfg["cross_train"] + 1)]
        names += [n for n in wanted if n is not None and n not in names]
    return {n: load_ipa_map(n, home) for n in names}, "Fr52", _REAL_CROSS_TEST


def _check_wanted(wanted, available):
    for name in wanted:
        if name is not None and name not in available:
            raise ValueError(
                f"map {name!r} is not available; choose one of {sorted(available)}."
            )


def _scans(grid, stride, n_beams, max_range, transformer):
    scans = grid.labelled_scans(stride=stride, n_beams=n_beams, max_range=max_range)
    F = transformer.fit_transform(scans)
    x_mid = grid.origin[0] + grid.shape[1] * grid.resolution / 2
    return dict(F=F, y=scans.labels, poses=scans.poses, left=scans.poses[:, 0] < x_mid)


def _order_accuracy(sdl, F, y, order):
    """Accuracy of the decision list in ``order`` using its fitted binary classifiers."""
    F = np.asarray(F)  # the binary classifiers were fitted on arrays
    decisions = {c: np.asarray(sdl.estimators_[c].predict(F)) == 1 for c in order[:-1]}
    pred = np.full(len(y), order[-1], dtype=object)
    for c in reversed(order[:-1]):
        pred[decisions[c]] = c
    return float(np.mean(pred == y)), pred


def _name(order):
    return "-".join(order[:-1]) + f" (default {order[-1]})"


def _recorded(name):
    """The leave-one-building-out table recorded with a shipped place model."""
    record = json.loads((resources.files("skboostrange.pretrained")
                         / f"{name}.json").read_text())
    table = pd.DataFrame(record["validation"]).T
    cols = [c for c in ("accuracy", "balanced_accuracy", "accuracy_perturbed",
                        "balanced_accuracy_perturbed", "accuracy_short_range",
                        "balanced_accuracy_short_range", "accuracy_people",
                        "balanced_accuracy_people") if c in table]
    return table[cols].astype(float), record


def _lobo_section(report, data, simulated, n_estimators, cfg, log):
    """Leave one building out: the shipped models' recorded tables and a quick rerun."""
    from sklearn.metrics import balanced_accuracy_score

    if not simulated:
        recorded = {}
        for name in ("places", "places180"):
            try:
                recorded[name] = _recorded(name)[0]
            except (FileNotFoundError, KeyError):  # a copy without the model files
                continue
        if recorded:
            table = pd.concat(recorded, axis=1)
            table.columns = [f"{model}: {score.replace('_', ' ')}"
                             for model, score in table.columns]
            table.index.name = "held-out building"
            report.add("Leave one building out: the shipped models (recorded when "
                       "trained; python -m skboostrange.pretrained)", table.round(4))
            report.results["lobo_recorded"] = table
    names = list(data)
    if len(names) < 2:
        return
    rows = {}
    for held in names:
        train = [n for n in names if n != held]
        F = np.vstack([np.asarray(data[n]["F"])[:: cfg["lobo_step"]] for n in train])
        y = np.concatenate([np.asarray(data[n]["y"])[:: cfg["lobo_step"]] for n in train])
        if len(np.unique(y)) < 2:
            continue
        model = AdaBoostM2(n_estimators=n_estimators, splitter="hist").fit(F, y)
        Ft, yt = np.asarray(data[held]["F"]), np.asarray(data[held]["y"])
        pred = model.predict(Ft)
        rows[held] = {"train scans": len(y), "test scans": len(yt),
                      "accuracy": float(np.mean(pred == yt)),
                      "balanced accuracy": float(balanced_accuracy_score(yt, pred))}
        log(f"leave one building out, {held}: {rows[held]['accuracy']:.4f}")
    table = pd.DataFrame(rows).T
    scores = table[["accuracy", "balanced accuracy"]]
    table.loc["mean"] = [np.nan, np.nan, *scores.mean()]
    table.loc["worst"] = [np.nan, np.nan, *scores.min()]
    table.index.name = "held-out building"
    report.add(f"Leave one building out here: AdaBoost.M2 ({n_estimators} rounds) "
               f"trained on one scan in {cfg['lobo_step']} of the other "
               + ("plans" if simulated else "ipa maps (no generated plans)")
               + ", tested on every scan of the held-out one",
               table.round(4))
    report.results["lobo"] = table


def _carmen_section(report, home, cfg, log):
    """Sec. V-B, Fig. 7: the front-laser model along the logged CARMEN trajectories."""
    logs = [n for n in CARMEN_LOGS
            if (home / "places" / "carmen" / f"{n}.log.gz").is_file()]
    if not logs or "places180" not in available_pretrained():
        return
    model = load_pretrained("places180")
    frame = classify_carmen(model, home, step=cfg["carmen_step"], logs=logs)
    shares = frame.groupby("log")["label"].value_counts(normalize=True).unstack(
        fill_value=0.0).reindex(columns=["room", "corridor", "doorway"], fill_value=0.0)
    shares.insert(0, "scans classified", frame.groupby("log").size())
    try:
        recorded = pd.DataFrame(_recorded("places180")[1]["carmen_shares"]).T
        recorded = recorded.reindex(columns=["room", "corridor", "doorway"])
        shares = shares.join(recorded.add_prefix("all scans (recorded): "))
    except (FileNotFoundError, KeyError):
        pass
    shares.index.name = "log"
    log(f"CARMEN logs: {len(frame)} scans classified")
    report.add(f"Sec. V-B: the shipped front-laser model (places180) along the logged "
               f"CARMEN trajectories, one scan in {cfg['carmen_step']}: share of each "
               "predicted class (the logs have no place labels; "
               "skboostrange.plotting.plot_trajectory_classes draws Fig. 7)",
               shares.round(3))
    report.results["carmen"] = frame
    report.results["carmen_shares"] = shares


def run_places_experiment(data_home=None, *, simulated=None, quick=False, random_state=0,
                          verbose=0, n_estimators=100, n_beams=360, max_range=30.0,
                          within_map=None, test_map=None, n_jobs=None):
    """Reproduce the place-classification experiments of Martinez Mozos et al. (2005).

    Scans of ``n_beams`` beams are ray-cast from the free cells of labelled floor plans
    (every ``stride`` cells: 6 cells = 0.3 m, 16 with ``quick``) and turned into the
    302 :class:`~skboostrange.PlaceScanFeatures`. Then:

    1. within one building (Fr52, a Freiburg building like the paper's building 79),
       train on the scans of the left half and test on the right half with a
       :class:`~skboostrange.SequentialDecisionList` of
       :class:`~skboostrange.StumpAdaBoost` (``n_estimators`` stumps per binary
       classifier) and order search: every order with its cross-validated training
       accuracy and its test accuracy (Table IV), and the binary training errors
       (Table V);
    2. the same split on every map, decision list against
       :class:`~skboostrange.AdaBoostM2` (Table VI);
    3. train on the other buildings and test on one never seen (Sec. V-C): accuracy,
       confusion matrix, and the predictions per pose for a Fig. 8 style map
       (``results["cross_building"]``, drawn by
       :func:`skboostrange.plotting.plot_place_map`);
    4. the five features with the largest contribution ratio per binary classifier
       (Table VII);
    5. leave one building out: the tables recorded with the shipped ``places`` and
       ``places180`` models, and an :class:`~skboostrange.AdaBoostM2` trained on one
       scan in 8 (2 with ``quick``) of the other maps and tested on every scan of
       the held-out one, per map, mean and worst (``results["lobo"]``);
    6. with the recorded data, the shipped front-laser model ``places180`` on one
       scan in 10 (50 with ``quick``) of each CARMEN log (Sec. V-B): the share of
       each predicted class per log, and the classes with the logged poses
       (``results["carmen"]``, drawn by
       :func:`skboostrange.plotting.plot_trajectory_classes` as in Fig. 7);

    and compares the numbers with the paper's.

    Parameters
    ----------
    data_home : str or path-like, default=None
        The recorded data folder (``places/ipa_maps``); see
        :func:`~skboostrange.get_data_home`.
    simulated : bool or None, default=None
        None: the ipa maps when the data folder is found, else generated floor plans
        (:func:`~skboostrange.datasets.make_floor_plan`); True/False forces.
    quick : bool, default=False
        Fewer maps and a coarser pose grid (well under a minute).
    random_state : int, default=0
        Seed of the generated floor plans and the boosting.
    verbose : int, default=0
        Progress goes to the ``skboostrange.experiments`` logger at level INFO when
        > 0 (DEBUG otherwise); without logging configured, INFO progress is printed
        to stderr.
    n_estimators : int, default=100
        Weak classifiers per binary classifier (and rounds of AdaBoost.M2), as in the
        paper.
    n_beams : int, default=360
        Beams per simulated scan (1 degree, as in the paper).
    max_range : float, default=30.0
        Maximum range of the simulated scans, metres.
    within_map : str, default=None
        The building of Tables IV, V and VII; None means ``"Fr52"`` (``"sim0"`` for
        generated plans).
    test_map : str, default=None
        The building never seen of Sec. V-C; None means ``"Fr52"`` (``"sim0"``).
    n_jobs : int, default=None
        Parallel jobs of the decision list's binary fits.

    Returns
    -------
    report : ExperimentReport
        Printed tables; ``report.results`` holds the raw numbers (``"table_iv"``,
        ``"table_v"``, ``"table_vi"``, ``"cross_building"``, ``"table_vii"``,
        ``"data"``, ``"lobo"``; with the recorded data also ``"lobo_recorded"``,
        ``"carmen"`` and ``"carmen_shares"``).

    See Also
    --------
    skboostrange.PlaceScanFeatures : The 302 features.
    skboostrange.SequentialDecisionList : The decision list with order search.

    References
    ----------
    .. [1] O. Martinez Mozos, C. Stachniss and W. Burgard, "Supervised learning of
       places from range data using AdaBoost", ICRA 2005.

    Examples
    --------
    >>> from skboostrange.experiments import run_places_experiment
    >>> report = run_places_experiment(simulated=True, quick=True)  # doctest: +SKIP
    >>> print(report)  # doctest: +SKIP
    """
    t_start = time.perf_counter()
    home = None
    if simulated is not True:
        home = get_data_home(data_home)
        if home is not None and not (home / "places" / "ipa_maps").is_dir():
            home = None
        if home is None and simulated is False:
            raise FileNotFoundError(
                "simulated=False but the ipa maps (places/ipa_maps) were not found; set "
                "data_home or SKBOOSTRANGE_DATA."
            )
    simulated = home is None
    cfg = _config(quick, simulated)

    log = progress_logger("places", verbose)

    maps, within, cross_test = _load_maps(home, simulated, cfg, random_state,
                                          [within_map, test_map])
    within = within if within_map is None else within_map
    cross_test = cross_test if test_map is None else test_map
    transformer = PlaceScanFeatures(max_range=max_range).set_output(transform="pandas")
    data = {}
    for name, grid in maps.items():
        data[name] = _scans(grid, cfg["stride"], n_beams, max_range, transformer)
        log(f"{name}: {len(data[name]['y'])} scans")

    report = ExperimentReport("Place classification from range data "
                              "(Martinez Mozos, Stachniss & Burgard, ICRA 2005)")
    counts = pd.DataFrame({n: pd.Series(d["y"]).value_counts() for n, d in data.items()}).T
    counts = counts.fillna(0).astype(int)
    counts["left half (train)"] = [int(d["left"].sum()) for d in data.values()]
    counts.index.name = "map"
    stride_m = cfg["stride"] * next(iter(maps.values())).resolution
    if simulated:
        report.add("Data", "Generated floor plans (skboostrange.datasets.make_floor_plan, "
                   f"seed {random_state}); the recorded ipa maps were not used. Scans of "
                   f"{n_beams} beams, max range {max_range:g} m, every {stride_m:g} m.")
    else:
        report.add("Data", SOURCE + f" Scans of {n_beams} beams, max range "
                   f"{max_range:g} m, one every {stride_m:g} m.")
    report.add("Scans per map and class", counts)
    report.results["data"] = {"simulated": simulated, "counts": counts,
                              "stride_m": stride_m}

    def make_sdl():
        return SequentialDecisionList(
            StumpAdaBoost(n_estimators=n_estimators, random_state=random_state),
            order="auto", cv=3, n_jobs=n_jobs)

    # ---- Table IV / V: one building, left half -> right half
    d = data[within]
    tr, te = d["left"], ~d["left"]
    sdl = make_sdl().fit(d["F"][tr], d["y"][tr])
    log(f"decision list on {within}: order {[str(c) for c in sdl.order_]}")
    rows = []
    for order in itertools.permutations(sdl.classes_):
        acc, _ = _order_accuracy(sdl, d["F"][te], d["y"][te], list(order))
        rows.append({"order": _name(order),
                     "cv accuracy, left half [%]": 100 * sdl.order_scores_[tuple(order)],
                     "test accuracy, right half [%]": 100 * acc,
                     "paper [%]": PAPER["table_iv"].get(tuple(order), np.nan)
                     if not simulated else np.nan})
    table_iv = pd.DataFrame(rows).sort_values("test accuracy, right half [%]",
                                              ascending=False).set_index("order")
    chosen = float(np.mean(sdl.predict(d["F"][te]) == d["y"][te]))
    report.add(f"Table IV: every order of the decision list ({within}, train left half, "
               "test right half)", table_iv)
    report.add("Order chosen by cross-validation on the training half",
               f"{_name(list(sdl.order_))}: {100 * chosen:.2f} % on the right half.")
    table_v = pd.DataFrame({
        "binary training error [%]": {c: 100 * e
                                      for c, e in sdl.binary_training_errors_.items()},
        "positives in training": pd.Series(d["y"][tr]).value_counts(),
    })
    table_v.index.name = "binary classifier (class vs rest)"
    report.add("Table V: training error of each binary classifier", table_v)
    report.results.update(table_iv=table_iv, table_v=table_v, within_map=within,
                          within_accuracy=chosen, within_model=sdl)

    # ---- Table VI: decision list vs AdaBoost.M2 on every map
    rows = []
    orders_by_map = {}
    names_vi = list(data)
    if cfg["maps_vi"] is not None:  # quick: the building of Table IV and one more
        names_vi = [within] + [n for n in names_vi if n != within][: cfg["maps_vi"] - 1]
    for name in names_vi:
        dd = data[name]
        tr_, te_ = dd["left"], ~dd["left"]
        if len(np.unique(dd["y"][tr_])) < 2 or te_.sum() == 0:
            continue
        s = sdl if name == within else make_sdl().fit(dd["F"][tr_], dd["y"][tr_])
        m2 = AdaBoostM2(n_estimators=n_estimators).fit(dd["F"][tr_], dd["y"][tr_])
        rows.append({"map": name, "train scans": int(tr_.sum()),
                     "test scans": int(te_.sum()),
                     "decision list [%]": 100 * s.score(dd["F"][te_], dd["y"][te_]),
                     "AdaBoost.M2 [%]": 100 * m2.score(dd["F"][te_], dd["y"][te_]),
                     "order": "-".join(s.order_)})
        orders_by_map[name] = pd.Series({
            _name(o): 100 * _order_accuracy(s, dd["F"][te_], dd["y"][te_], list(o))[0]
            for o in itertools.permutations(s.classes_)})
        log(f"Table VI {name}: {rows[-1]['decision list [%]']:.2f} vs "
            f"{rows[-1]['AdaBoost.M2 [%]']:.2f}")
    table_vi = pd.DataFrame(rows).set_index("map")
    report.add("Table VI: sequential decision list vs AdaBoost.M2 (train left half, "
               "test right half)", table_vi)
    paper_vi = pd.DataFrame(PAPER["table_vi"], columns=[
        "paper's Table VI", "decision list [%]", "AdaBoost.M2 [%]"])
    report.add("The paper's Table VI, for comparison",
               paper_vi.set_index("paper's Table VI"))
    report.results["table_vi"] = table_vi
    orders_all = pd.DataFrame(orders_by_map)
    orders_all.index.name = "order (test accuracy, right half [%])"
    orders_all["paper [%]"] = [
        PAPER["table_iv"].get(next((o for o in itertools.permutations(
            ("room", "corridor", "doorway")) if _name(o) == idx), None), np.nan)
        if not simulated else np.nan for idx in orders_all.index]
    report.add("Table IV on every map: test accuracy of each order", orders_all)
    report.results["table_iv_all_maps"] = orders_all

    # ---- Sec. V-C: a building never seen
    train_names = [n for n in maps if n != cross_test]
    if cfg["cross_train"] is not None:
        train_names = train_names[: cfg["cross_train"]]
    cross = {n: _scans(maps[n], cfg["cross_stride"], n_beams, max_range, transformer)
             for n in train_names}
    Ftr = pd.concat([cross[n]["F"] for n in train_names], ignore_index=True)
    ytr = np.concatenate([cross[n]["y"] for n in train_names])
    dt = data[cross_test]
    sdl_x = make_sdl().fit(Ftr, ytr)
    pred = sdl_x.predict(dt["F"])
    acc_x = float(np.mean(pred == dt["y"]))
    m2_x = AdaBoostM2(n_estimators=n_estimators).fit(Ftr, ytr)
    acc_m2x = float(m2_x.score(dt["F"], dt["y"]))
    labels = list(sdl_x.classes_)
    conf = pd.crosstab(pd.Series(dt["y"], name="true"), pd.Series(pred, name="predicted"))
    conf = conf.reindex(index=labels, columns=labels, fill_value=0)
    conf_pct = 100 * conf.div(conf.sum(axis=1).replace(0, 1), axis=0)
    conf_pct.index.name = "true \\ predicted [%]"
    report.add(f"Sec. V-C: trained on {', '.join(train_names)} ({len(ytr)} scans), tested "
               f"on {cross_test} (never seen, {len(pred)} scans)",
               f"decision list ({'-'.join(sdl_x.order_)}): {100 * acc_x:.2f} % correct; "
               f"AdaBoost.M2: {100 * acc_m2x:.2f} %.")
    report.add(f"Confusion matrix on {cross_test} (rows: true class, % of the row)",
               conf_pct)
    report.results["cross_building"] = {
        "train_maps": train_names, "test_map": cross_test, "accuracy": acc_x,
        "accuracy_m2": acc_m2x, "confusion": conf, "grid": maps[cross_test],
        "poses": dt["poses"], "y_true": dt["y"], "y_pred": pred, "model": sdl_x,
    }
    log(f"cross-building: {100 * acc_x:.2f} %")

    # ---- Table VII: best features per binary classifier
    ratio = contribution_ratio(sdl)
    top = {}
    for col in ratio.columns:
        best = ratio[col].sort_values(ascending=False).head(5)
        # features that carry no vote weight are not "best" features: left blank
        top[col] = [f"{f} ({100 * v:.1f} %)" if v > 0 else "" for f, v in best.items()]
    table_vii = pd.DataFrame(top, index=pd.RangeIndex(1, 6, name="rank"))
    report.add(f"Table VII: five features with the largest contribution ratio per binary "
               f"classifier ({within})", table_vii)
    report.results["table_vii"] = table_vii
    report.results["contribution_ratio"] = ratio

    # ---- comparison with the paper
    best_order = table_iv.index[0]
    door_first = table_iv.loc[[i for i in table_iv.index if i.startswith("doorway")],
                              "test accuracy, right half [%]"]
    comp = pd.DataFrame([
        {"result": "Table IV: best order", "paper [%]": 93.94,
         "here [%]": table_iv.iloc[0, 1], "note": best_order},
        {"result": "Table IV: orders starting with doorway",
         "paper [%]": float(np.mean([v for k, v in PAPER["table_iv"].items()
                                     if k[0] == "doorway"])),
         "here [%]": float(door_first.mean()), "note": "mean of the two orders"},
        {"result": "Table VI: decision list, 3 classes", "paper [%]": 93.94,
         "here [%]": float(table_vi["decision list [%]"].mean()), "note": "mean over maps"},
        {"result": "Table VI: AdaBoost.M2, 3 classes", "paper [%]": 83.89,
         "here [%]": float(table_vi["AdaBoost.M2 [%]"].mean()), "note": "mean over maps"},
        {"result": "Sec. V-C: unseen building", "paper [%]": PAPER["intel"],
         "here [%]": 100 * acc_x, "note": f"test on {cross_test}"},
    ]).set_index("result")
    report.add("Comparison with the paper's printed numbers", comp)
    report.add("Why the numbers differ", _discussion(simulated, within, cross_test,
                                                     table_iv, table_vi, acc_x, acc_m2x,
                                                     n_estimators))
    report.results["comparison"] = comp

    # ---- leave one building out; the front laser along the CARMEN trajectories
    _lobo_section(report, data, simulated, n_estimators, cfg, log)
    if not simulated:
        _carmen_section(report, home, cfg, log)
    report.results["seconds"] = time.perf_counter() - t_start
    return report


def _discussion(simulated, within, cross_test, table_iv, table_vi, acc_x, acc_m2x,
                n_estimators):
    test_col = "test accuracy, right half [%]"
    best = float(table_iv[test_col].max())
    door = table_iv.loc[[i for i in table_iv.index if i.startswith("doorway")], test_col]
    others = table_iv.loc[[i for i in table_iv.index if not i.startswith("doorway")],
                          test_col]
    sdl_mean = float(table_vi["decision list [%]"].mean())
    m2_mean = float(table_vi["AdaBoost.M2 [%]"].mean())
    src = "generated floor plans" if simulated else "the ipa maps"
    low_sdl = table_vi["decision list [%]"].idxmin()
    low_m2 = table_vi["AdaBoost.M2 [%]"].idxmin()
    parts = [
        "The paper's scans were simulated on the authors' own hand-labelled maps of "
        f"building 79 and the Intel lab; these are simulated on {src}, with different "
        "labels: "
        + ("the generator marks the door opening and 0.4 m on both sides as 'doorway'"
           if simulated else
           "the ipa maps mark a square of about 1 m around each door as 'doorway'")
        + ", while the paper labels the door passage, and doorways are a small class "
        "(a few % of the free cells), so a few doorway errors move the numbers little.",
        f"Within {within} the best order reaches {best:.2f} % on the right half (paper: "
        f"93.94 %). "
        + (f"As in Table IV, the orders starting with the doorway classifier are worse "
           f"({door.mean():.2f} % against {others.mean():.2f} %)"
           if door.mean() < others.mean() - 0.5 else
           f"Unlike Table IV, the orders starting with the doorway classifier are not "
           f"clearly worse ({door.mean():.2f} % against {others.mean():.2f} %)")
        + ": the paper's gap of 13 points comes from a doorway classifier that fires on "
        "many non-doorway scans; here the doorway classifier's false positives are "
        + ("as rare as the others'." if abs(door.mean() - others.mean()) < 2 else
           "frequent too."),
        f"Table VI: the decision list averages {sdl_mean:.2f} % and AdaBoost.M2 "
        f"{m2_mean:.2f} % over the maps (paper, 3 classes: 93.94 vs 83.89 %). "
        + ("The list is clearly ahead, as in the paper. " if sdl_mean > m2_mean + 2 else
           "The paper's 10-point advantage of the list is not reproduced: the two are "
           f"within {abs(sdl_mean - m2_mean):.1f} points. ")
        + "The paper does not describe the weak learner of its AdaBoost.M2; ours chooses "
        "per round one feature with a separately thresholded stump for every class "
        f"({n_estimators} rounds), a strong multi-class weak learner, while the list uses "
        f"{n_estimators} stumps per binary classifier. "
        + (f"Both methods are lowest on the same map ({low_sdl})." if low_sdl == low_m2
           else f"The decision list is lowest on {low_sdl}, AdaBoost.M2 on {low_m2}."),
        f"On the unseen building ({cross_test}) the decision list gets "
        f"{100 * acc_x:.2f} % and AdaBoost.M2 {100 * acc_m2x:.2f} % (paper 82.23 % on the "
        "Intel lab, trained on building 79 only), trained here on "
        + ("the other generated plans" if simulated else "the five other ipa maps")
        + ".",
        "The paper's four-class experiment (corridor, hallway, room, doorway) needs a "
        "hallway label that none of these maps has, so it is not reproduced.",
    ]
    return "\n\n".join(parts)
