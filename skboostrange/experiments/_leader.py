"""Sec. IV of Stein et al. (IROS 2014): good/bad leader classification with AdaBoost."""

import json
import time
from importlib import resources

import numpy as np
import pandas as pd
from sklearn.base import clone
from sklearn.feature_selection import RFE
from sklearn.model_selection import GroupKFold

from skboostrange.datasets import (
    LEADER_SITUATION_NAMES,
    LEADER_SITUATIONS,
    get_data_home,
    load_pedestrian_tracks,
    make_leader_tracks,
)
from skboostrange.ensemble import StumpAdaBoost, contribution_ratio
from skboostrange.experiments._report import ExperimentReport, progress_logger
from skboostrange.features import LeaderTrackFeatures
from skboostrange.pretrained import available_pretrained, load_pretrained

__all__ = ["run_leader_experiment", "PAPER_TOP8"]

#: Table I of the paper: the eight kept features and their contribution ratios,
#: under this library's feature names.
PAPER_TOP8 = pd.Series(
    {
        "std_distance": 0.181,
        "lateral_displacement": 0.169,
        "distance": 0.122,
        "bearing": 0.119,
        "sagittal_displacement": 0.118,
        "relative_heading": 0.113,
        "speed": 0.093,
        "std_rel_vy": 0.085,
    },
    name="paper",
)
#: The paper's errors with the eight features (fractions of all samples).
PAPER_ERRORS_8 = {"false good leader": 0.026, "false bad leader": 0.015}
_SIZES = (24, 16, 12, 8)
_SPATIAL = ("bearing", "distance", "lateral_displacement", "sagittal_displacement")


def _base_of(name):
    for prefix in ("d_", "std_"):
        if name.startswith(prefix):
            return name[len(prefix):]
    return name


def _errors(y_true, y_pred, situation):
    """False good / false bad leader rates (fractions of the rows) per situation."""
    frame = pd.DataFrame({
        "situation": situation,
        "false_good": (y_pred == "good") & (y_true == "bad"),
        "false_bad": (y_pred == "bad") & (y_true == "good"),
        "bad": y_true == "bad",
    })
    per = frame.groupby("situation").agg(
        rows=("bad", "size"), bad_share=("bad", "mean"),
        false_good=("false_good", "mean"), false_bad=("false_bad", "mean"),
    )
    per = per.reindex([s for s in LEADER_SITUATIONS if s in per.index])
    per.loc["total"] = [
        len(frame), frame["bad"].mean(), frame["false_good"].mean(), frame["false_bad"].mean()
    ]
    per["error"] = per["false_good"] + per["false_bad"]
    per["rows"] = per["rows"].astype(int)
    per.insert(0, "name", [LEADER_SITUATION_NAMES.get(s, "all situations") for s in per.index])
    per.index.name = "situation"
    return per


def _eliminate(estimator, X, y, sizes=_SIZES):
    """24 -> 16 -> 12 -> 8: each stage is an RFE that drops the least contributing
    features (contribution ratio) of the previous stage's set; returns the kept
    feature names per size."""
    kept = {sizes[0]: list(X.columns)}
    current = list(X.columns)
    for prev, size in zip(sizes[:-1], sizes[1:]):
        rfe = RFE(clone(estimator), n_features_to_select=size, step=prev - size)
        rfe.fit(X[current], y)
        current = [c for c, keep in zip(current, rfe.support_) if keep]
        kept[size] = current
    return kept


def _describe(values):
    q = np.percentile(values, [25, 50, 75])
    return f"{q[1]:.2f} [{q[0]:.2f}, {q[2]:.2f}]"


def _scene_figures(real, proba_good, called_good):
    """ROC AUC of the followed pedestrian against the others, and the shares called
    good, per scene; then the mean and the worst (lowest AUC and share of the
    followed called good, highest share of the others)."""
    from sklearn.metrics import roc_auc_score

    lead = real["is_leader"].to_numpy()
    scenes = real["scene"].to_numpy()
    rows = {}
    for scene in pd.unique(scenes):
        sel = scenes == scene
        rows[scene] = {"roc auc": roc_auc_score(lead[sel], proba_good[sel]),
                       "followed called good": called_good[sel & lead].mean(),
                       "others called good": called_good[sel & ~lead].mean()}
    table = pd.DataFrame(rows).T
    per = table.copy()
    table.loc["mean"] = per.mean()
    table.loc["worst"] = [per["roc auc"].min(), per["followed called good"].min(),
                          per["others called good"].max()]
    return table


def _with_and_without_crowds(real, Xr, model04):
    """Real-scene figures of the experiment's crowd-free model, of the shipped model
    (trained with crowds) and, as recorded, of both shipped variants."""
    def figures(model, X):
        good = list(model.classes_).index("good")
        return _scene_figures(real, model.predict_proba(X)[:, good],
                              np.asarray(model.predict(X)) == "good")

    parts = {"without crowds (here, scripted runs at 0.4 s)": figures(model04, Xr)}
    if "leader" in available_pretrained():
        parts["with crowds (shipped model)"] = figures(load_pretrained("leader"), real)
        record = json.loads((resources.files("skboostrange.pretrained")
                             / "leader.json").read_text())["validation"]
        recorded = pd.DataFrame(record).T
        for key in ("with crowds", "without crowds"):
            cols = [c for c in recorded.columns if c.startswith(f"{key}: ")]
            parts[f"{key} (recorded)"] = recorded[cols].rename(
                columns=lambda c: c.split(": ", 1)[1].replace("_", " "))
    table = pd.concat(parts, names=["model", "scene"])
    return table.reset_index(level="scene")


def run_leader_experiment(data_home=None, *, simulated=None, quick=False, random_state=0,
                          verbose=0):
    """Good/bad leader classification of Stein et al. (IROS 2014), Sec. IV.

    The paper's data (47 runs of a robot following people) is not public, so the
    classifier is trained and evaluated on runs of
    :func:`~skboostrange.datasets.make_leader_tracks` (48 runs, 8 per situation; 18 with
    ``quick=True``). Features: :class:`~skboostrange.features.LeaderTrackFeatures`
    (Kalman smoother, robot-frame displacements, 2 s window). Classifier:
    :class:`~skboostrange.ensemble.StumpAdaBoost` (100 rounds; 30 with ``quick``).
    Evaluation: :class:`~sklearn.model_selection.GroupKFold` by run (5 folds; 3 with
    ``quick``), so no run is in both a training and a test fold.

    The report gives (1) the false good leader and false bad leader rates per
    situation and in total, as fractions of each situation's rows (Table II); (2) the
    contribution ratios of the 24 features, averaged over the folds' models
    (Fig. 8); (3) the elimination 24 -> 16 -> 12 -> 8 with
    ``RFE(StumpAdaBoost(), n_features_to_select=k, step=...)``, each stage dropping
    the least contributing features of the previous one, with the held-out errors at
    every size (the elimination is redone inside every training fold, so the errors
    are not biased by the selection) and the features kept on all runs; (4) the kept
    eight with their contribution ratios next to the paper's Table I; (5) a
    comparison with the paper's findings. When the real trajectories are used, (6)
    the classifier, trained on simulated runs sampled like the annotations (every
    0.4 s), is applied to the ETH/UCY pedestrians seen by a virtual follower
    (:func:`~skboostrange.datasets.load_pedestrian_tracks`), with the share of rows
    predicted good per kind of candidate and the feature distributions next to the
    simulated ones, and (7) the real-scene ROC AUC and shares called good of the
    experiment's crowd-free model next to the shipped ``leader`` model (trained with
    the crowd runs), with the figures recorded for both variants when the shipped
    model was trained.

    Parameters
    ----------
    data_home : str or path-like, default=None
        Folder of the recorded data (see
        :func:`~skboostrange.datasets.get_data_home`), for part (6).
    simulated : bool or None, default=None
        None: part (6) runs when the real trajectories are found. True: simulated
        data only. False: part (6) is required (``FileNotFoundError`` without the
        data). Parts (1)-(5) always use the simulator: no labelled leader data is
        public.
    quick : bool, default=False
        A small version for tests (a few seconds).
    random_state : int, default=0
        Seed of the simulation and of the boosting.
    verbose : int, default=0
        Progress goes to the ``skboostrange.experiments`` logger at level INFO when
        > 0 (DEBUG otherwise); without logging configured, INFO progress is printed
        to stderr.

    Returns
    -------
    report : ExperimentReport
        The printed sections; ``report.results`` holds ``"table2"``
        (DataFrame), ``"contributions"`` (24 features, per fold and mean),
        ``"elimination"`` (DataFrame per size), ``"selected"`` (dict size -> names),
        ``"top8"`` (DataFrame vs the paper), ``"comparison"`` (dict of shares),
        ``"real"`` (DataFrame or None), ``"real_features"`` (DataFrame or None),
        ``"crowds"`` (DataFrame or None),
        ``"data"`` (the simulated table with its features and out-of-fold
        predictions), ``"scores"`` (the out-of-fold decision function with 24
        features, higher meaning ``"positive_class"``) and ``"model"`` (the
        8-feature model fitted on all runs).

    References
    ----------
    .. [1] P. Stein, A. Spalanzani, V. Santos and C. Laugier, "On leader following
       and classification", IEEE/RSJ IROS, 2014.

    Examples
    --------
    >>> from skboostrange.experiments import run_leader_experiment
    >>> report = run_leader_experiment(simulated=True, quick=True)  # doctest: +SKIP
    >>> report.results["table2"].loc["total", "error"] < 0.1  # doctest: +SKIP
    True
    """
    start = time.perf_counter()
    log = progress_logger("leader", verbose)
    home = None
    if simulated is not True:
        home = get_data_home(data_home)
        if home is not None and not (home / "tracks").is_dir():
            home = None
        if simulated is False and home is None:
            raise FileNotFoundError(
                "simulated=False but the pedestrian trajectories (tracks/) were not found; "
                "set data_home or SKBOOSTRANGE_DATA."
            )
    n_runs = 18 if quick else 48
    n_estimators = 30 if quick else 100
    n_splits = 3 if quick else 5
    booster = StumpAdaBoost(n_estimators=n_estimators, random_state=random_state)
    features = LeaderTrackFeatures().set_output(transform="pandas")

    report = ExperimentReport("Leader classification (Stein et al., IROS 2014, Sec. IV)")
    sim = make_leader_tracks(n_runs=n_runs, random_state=random_state)
    X = features.fit_transform(sim)
    y = sim["label"].to_numpy()
    groups = sim["run"].to_numpy()
    situation = sim["situation"].to_numpy()
    names = list(X.columns)
    report.add(
        "Data",
        f"Simulated corridor runs (make_leader_tracks, random_state={random_state}): "
        f"{n_runs} runs, {len(sim):,} samples, {np.mean(y == 'bad'):.0%} bad "
        f"(paper: 47 runs, 12,911 samples, 37 % bad). Features: LeaderTrackFeatures "
        f"(smoother='kalman', window=2 s). Classifier: StumpAdaBoost({n_estimators} "
        f"rounds). Held-out evaluation: GroupKFold({n_splits}) by run.",
    )

    # ---- (1)-(3): cross-validation with the elimination redone in every fold
    log("cross-validating")
    cv = GroupKFold(n_splits=n_splits)
    pred = {size: np.empty(len(y), dtype=object) for size in _SIZES}
    score = np.zeros(len(y))  # out-of-fold decision function, 24 features
    fold_contrib = []
    for train, test in cv.split(X, y, groups):
        kept = _eliminate(booster, X.iloc[train], y[train])
        for size in _SIZES:
            model = clone(booster).fit(X.iloc[train][kept[size]], y[train])
            pred[size][test] = model.predict(X.iloc[test][kept[size]])
            if size == 24:
                score[test] = model.decision_function(X.iloc[test][kept[size]])
                positive = model.classes_[1]
                fold_contrib.append(contribution_ratio(model).reindex(names).fillna(0.0))
    table2 = _errors(y, pred[24], situation)
    report.add(
        "Table II: held-out errors per situation, 24 features (fractions of the rows)",
        table2.round(4),
    )

    contrib = pd.concat(fold_contrib, axis=1)
    contrib.columns = [f"fold {i}" for i in range(len(fold_contrib))]
    contrib["mean"] = contrib.mean(axis=1)
    contrib = contrib.sort_values("mean", ascending=False)
    report.add("Fig. 8: contribution ratios of the 24 features (mean over the folds)",
               contrib[["mean"]].round(4))

    log("eliminating on all runs")
    selected = _eliminate(booster, X, y)
    rows = []
    for size in _SIZES:
        e = _errors(y, pred[size], situation).loc["total"]
        rows.append({"n_features": size, "false_good": e["false_good"],
                     "false_bad": e["false_bad"], "error": e["error"],
                     "kept (all runs)": ", ".join(selected[size]) if size < 24 else "all"})
    elimination = pd.DataFrame(rows).set_index("n_features")
    report.add("Feature elimination 24 -> 16 -> 12 -> 8 (RFE by contribution ratio; "
               "held-out errors, the selection redone in each training fold)",
               elimination.round(4))

    model8 = clone(booster).fit(X[selected[8]], y)
    c8 = contribution_ratio(model8).reindex(selected[8]).fillna(0.0)
    top8 = pd.DataFrame({"ours": c8.sort_values(ascending=False)})
    top8 = top8.join(PAPER_TOP8, how="outer").sort_values(["ours", "paper"], ascending=False)
    top8.index.name = "feature"
    report.add("Table I: the eight kept features and their contribution ratios "
               "(8-feature model on all runs; paper's values alongside)",
               top8.round(3).astype(object).where(top8.notna(), "-"))

    # ---- (5) comparison with the paper
    mean = contrib["mean"]
    spatial = float(mean[[n for n in names if _base_of(n) in _SPATIAL]].sum())
    derivs = mean[[n for n in names if n.startswith("d_")]]
    stds = float(mean[[n for n in names if n.startswith("std_")]].sum())
    spatial8 = float(c8[[n for n in c8.index if _base_of(n) in _SPATIAL]].sum())
    paper_spatial8 = float(PAPER_TOP8[[n for n in PAPER_TOP8.index
                                       if _base_of(n) in _SPATIAL]].sum())
    common = sorted(set(selected[8]) & set(PAPER_TOP8.index))
    # where the errors are: near the scripted transition of as/fr/st runs?
    first_bad = sim["t"].where(sim["label"] == "bad").groupby(sim["run"]).transform("min")
    since = (sim["t"] - first_bad).to_numpy()
    scripted = np.isin(situation, ("as", "fr", "st"))
    wrong = pred[24] != y
    near = scripted & (since >= -1.0) & (since <= 2.0)
    near_share = float(wrong[near].sum() / max(wrong.sum(), 1))
    e8 = elimination.loc[8]
    comparison = {
        "spatial_share_24": spatial,
        "spatial_share_8": spatial8,
        "paper_spatial_share_8": paper_spatial8,
        "derivative_share_24": float(derivs.sum()),
        "max_derivative": float(derivs.max()),
        "std_share_24": stds,
        "common_top8": common,
        "error_24": float(elimination.loc[24, "error"]),
        "error_8": float(e8["error"]),
        "errors_near_transition": near_share,
    }
    lines = [
        f"- Spatial features (bearing, distance, lateral/sagittal displacement with their "
        f"derivatives and stds) take {spatial:.0%} of the contribution with 24 features "
        f"and {spatial8:.0%} among the kept eight (paper's eight: {paper_spatial8:.0%}): "
        + ("they dominate, as in the paper." if spatial8 >= 0.5 else
           "less than in the paper."),
        f"- Derivatives take {derivs.sum():.1%} in total, at most {derivs.max():.1%} "
        f"for one ({derivs.idxmax()}); paper: < 1 % each. "
        + ("They contribute little, as in the paper." if derivs.max() < 0.03 else
           "Some derivative carries weight here, unlike in the paper."),
        f"- Window stds take {stds:.0%} of the contribution.",
        f"- Kept eight in common with the paper's: {len(common)} of 8 ({', '.join(common)}).",
        f"- Held-out error {elimination.loc[24, 'error']:.1%} with 24 features and "
        f"{e8['error']:.1%} with 8 (false good {e8['false_good']:.1%}, false bad "
        f"{e8['false_bad']:.1%}); paper: about 3 % total, 2.6 % false good and 1.5 % "
        "false bad with 8.",
        f"- {near_share:.0%} of the held-out errors fall between 1 s before and 2 s "
        "after a scripted good -> bad transition (rows that are "
        f"{near.mean():.0%} of all), where the label has changed but the motion has "
        "not, or not yet for long enough to fill the 2 s window.",
        "- Why the contributions differ: in the simulator three of the six situations "
        "(stopped, not moving, too fast) are told apart by the candidate's own speed, "
        "so speed and the relative-velocity features take weight that the paper gives "
        "to the spatial ones; its candidates are scripted with no occlusions, identity "
        "switches or crowds, and the robot keeps to a straight corridor, so the "
        "window stds of motion (relative velocity, heading) are clean cues here. The "
        "simulated gait sway (3 cm at 0.9 Hz) is present only while a person walks, "
        "which makes the derivatives of the velocity (d_speed, d_rel_vy) a "
        "walking-or-standing cue that a smoother tracker would remove.",
    ]
    report.add("Comparison with the paper", "\n".join(lines))

    # ---- (6) real trajectories with a virtual follower
    real_table = real_features = crowds = None
    if home is not None:
        log("real trajectories")
        sim04 = make_leader_tracks(n_runs=n_runs, dt=0.4, position_noise=0.02,
                                   dropout=0.0, random_state=random_state + 1)
        X04 = features.fit_transform(sim04)
        model04 = clone(booster).fit(X04, sim04["label"])
        real = load_pedestrian_tracks(home)
        Xr = features.fit_transform(real)
        good = model04.predict(Xr) == "good"
        speed_ann = np.hypot(real["vx"], real["vy"]).to_numpy()
        rel = np.angle(np.exp(1j * (np.arctan2(real["vy"], real["vx"]) - real["robot_theta"])))
        kind = np.select(
            [real["is_leader"], real["same_group"], speed_ann < 0.3,
             np.abs(rel) < np.pi / 4, np.abs(rel) > 3 * np.pi / 4],
            ["followed pedestrian", "leader's group", "others: standing",
             "others: same direction", "others: opposite direction"],
            default="others: crossing",
        )
        per = pd.DataFrame({"scene": real["scene"], "kind": kind, "good": good})
        real_table = per.pivot_table(index="kind", columns="scene", values="good",
                                     aggfunc="mean")
        real_table["all scenes"] = per.groupby("kind")["good"].mean()
        real_table["rows"] = per.groupby("kind").size()
        order = ["followed pedestrian", "leader's group", "others: same direction",
                 "others: crossing", "others: opposite direction", "others: standing"]
        real_table = real_table.reindex([k for k in order if k in real_table.index])
        report.add(
            "Real trajectories: share of rows predicted good leader",
            "Data: UCY zara01/zara02 (Lerner, Chrysanthou & Lischinski, Eurographics "
            "2007) and ETH hotel (Pellegrini et al., ICCV 2009), via OpenTraj; a "
            "virtual follower walks in the footsteps of each pedestrian with a 1.2 s "
            f"delay ({real['run'].nunique()} runs, {len(real):,} candidate rows). "
            "Classifier: StumpAdaBoost trained on simulated runs sampled every 0.4 s. "
            "Kinds of candidates use the annotated velocities.",
        )
        report.add("Predicted-good share by kind of candidate and scene", real_table.round(3))
        top = list(c8.sort_values(ascending=False).index)
        lab = sim04["label"].to_numpy()
        lead = real["is_leader"].to_numpy()
        real_features = pd.DataFrame({
            "sim good": [_describe(X04.loc[lab == "good", f]) for f in top],
            "sim bad": [_describe(X04.loc[lab == "bad", f]) for f in top],
            "real followed": [_describe(Xr.loc[lead, f]) for f in top],
            "real others": [_describe(Xr.loc[~lead, f]) for f in top],
        }, index=pd.Index(top, name="feature"))
        report.add("Feature distributions, median [quartiles] (simulated at 0.4 s vs "
                   "real)", real_features)
        crowds = _with_and_without_crowds(real, Xr, model04)
        report.add(
            "Real trajectories with and without crowds in training: ROC AUC of the "
            "followed pedestrian against the others per scene, and the shares of rows "
            "called good (threshold 0.5). The experiment's own 0.4 s model (scripted "
            "runs only) and the shipped model (trained with the social-force crowd "
            "runs) are run here; the recorded columns were written when the shipped "
            "model and its crowd-free twin were trained (python -m "
            "skboostrange.pretrained leader)", crowds.round(4))
    else:
        report.add("Real trajectories", "Not used (simulated=True or tracks/ not found).")

    report.add("Run time", f"{time.perf_counter() - start:.1f} s")
    data = sim.join(X.add_prefix("f_")).assign(**{f"pred_{k}": v for k, v in pred.items()})
    report.results.update({
        "table2": table2,
        "contributions": contrib,
        "elimination": elimination,
        "selected": selected,
        "top8": top8,
        "comparison": comparison,
        "real": real_table,
        "real_features": real_features,
        "crowds": crowds,
        "data": data,
        "scores": score,
        "positive_class": positive,
        "model": model8,
        "data_source": "real+simulated" if home is not None else "simulated",
    })
    return report
