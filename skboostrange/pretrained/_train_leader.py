"""Train the shipped leader model "leader" (a track table -> good/bad leader).

``python -m skboostrange.pretrained leader`` regenerates ``leader.skops`` and
``leader.json``. Training data: scripted runs of
:func:`~skboostrange.datasets.make_leader_tracks` and its social-force crowd runs
(``crowd=True``), each at the 10 Hz of a laser tracker and at the 0.4 s of the
annotated scenes. Validation: the three real ETH/UCY scenes with a virtual follower
(:func:`~skboostrange.datasets.load_pedestrian_tracks`), ROC AUC of the followed
pedestrian against every other pedestrian, per scene; the same figures of the model
trained without crowds are recorded alongside.
"""

import logging
import time

import numpy as np
import pandas as pd

log = logging.getLogger("skboostrange.pretrained")

CONFIG = dict(n_runs=48, n_crowd_runs=48, n_estimators=200, seed=7, check_seed=99)


def _simulated(cfg, crowd):
    from skboostrange.datasets import make_leader_tracks

    parts = []
    seed = cfg["seed"]
    for dt, noise in ((0.1, 0.04), (0.4, 0.02)):
        parts.append(make_leader_tracks(n_runs=cfg["n_runs"], dt=dt, position_noise=noise,
                                        random_state=seed))
        seed += 1
        if crowd:
            c = make_leader_tracks(n_runs=cfg["n_crowd_runs"], dt=dt,
                                   position_noise=noise, crowd=True,
                                   corridor_width=(2.5, 6.0), random_state=seed)
            c = c.assign(track_id=c["track_id"] + 10**7)  # apart from the scripted ids
            parts.append(c)
        seed += 1
    # distinct track ids across the parts (each part numbers its own tracks)
    for i, p in enumerate(parts):
        p["track_id"] = p["track_id"].astype(np.int64) + i * 10**8
        p["run"] = p["run"].astype(np.int64) + i * 10**4
    cols = ["run", "track_id", "t", "x", "y", "robot_x", "robot_y", "robot_theta",
            "robot_vx", "robot_vy", "label"]
    return pd.concat([p[cols] for p in parts], ignore_index=True)


def make_model(cfg=CONFIG):
    """The leader pipeline: features, then boosted stumps.

    LeaderTrackFeatures reads its nine columns by name and ignores any others, with
    an error naming the missing ones; no column-selecting step comes before it (a
    ColumnTransformer there answered a frame without string column names with a
    TypeError from inside scikit-learn, and an array with a count of columns).
    """
    from sklearn.pipeline import Pipeline

    from skboostrange.ensemble import StumpAdaBoost
    from skboostrange.features import LeaderTrackFeatures

    return Pipeline([("features", LeaderTrackFeatures()),
                     ("classifier", StumpAdaBoost(n_estimators=cfg["n_estimators"],
                                                  random_state=0))])


def real_auc(model, real):
    """ROC AUC of the followed pedestrian vs the others, per scene, mean and worst."""
    from sklearn.metrics import roc_auc_score

    good = list(model.classes_).index("good")
    score = model.predict_proba(real)[:, good]
    out = {}
    for scene, idx in real.groupby("scene").indices.items():
        out[scene] = roc_auc_score(real["is_leader"].to_numpy()[idx], score[idx])
    lead = real["is_leader"].to_numpy()
    called = model.predict(real) == "good"
    scenes = real["scene"].to_numpy()
    table = pd.DataFrame({
        "roc_auc": out,
        "followed_called_good": pd.Series(called[lead]).groupby(scenes[lead]).mean(),
        "others_called_good": pd.Series(called[~lead]).groupby(scenes[~lead]).mean(),
    })
    per_scene = table.copy()
    table.loc["mean"] = per_scene.mean()
    table.loc["worst"] = [per_scene["roc_auc"].min(),
                          per_scene["followed_called_good"].min(),
                          per_scene["others_called_good"].max()]
    return table


def check_subset(model, cfg):
    """Figures of ``model`` on two seeded crowd runs (``cfg["check_seed"]``).

    The crowd simulator is chaotic: the runs of a seed follow the last bits of the
    floating-point functions, which differ between machines, so these figures hold
    on the machine that trained the model; the real-scene figures
    (:func:`real_auc`) hold everywhere.
    """
    from skboostrange.datasets import make_leader_tracks

    sim = make_leader_tracks(n_runs=2, crowd=True, random_state=cfg["check_seed"])
    proba = model.predict_proba(sim)[:, list(model.classes_).index("good")]
    return dict(n_rows=int(len(sim)), mean_proba_good=float(proba.mean()),
                predicted_good=int((model.predict(sim) == "good").sum()),
                accuracy=float(np.mean(model.predict(sim) == sim["label"].to_numpy())))


def train(out_dir, *, data_home=None, verbose=0, config=None):
    """Fit the leader model with and without crowds and validate both on real scenes.

    The parameters of every trainer (:mod:`skboostrange.pretrained._common`);
    ``data_home`` must hold ``tracks/``.

    Returns
    -------
    table : DataFrame
        ROC AUC and the share of others predicted good per real scene, for the model
        trained with crowds (shipped) and without.
    """
    from skboostrange.datasets import load_pedestrian_tracks
    from skboostrange.pretrained._common import write

    cfg = {**CONFIG, **(config or {})}
    real = load_pedestrian_tracks(data_home)
    tables, models = {}, {}
    for crowd in (False, True):
        t0 = time.perf_counter()
        sim = _simulated(cfg, crowd)
        model = make_model(cfg).fit(sim, sim["label"].to_numpy())
        key = "with crowds" if crowd else "without crowds"
        tables[key] = real_auc(model, real)
        models[key] = model
        if verbose:
            log.info("%s: %d rows, %.0f s\n%s", key, len(sim), time.perf_counter() - t0,
                     tables[key].round(4).to_string())
    table = pd.concat(tables, axis=1)
    model = models["with crowds"]
    subset = check_subset(model, cfg)
    flat = table.copy()
    flat.columns = [f"{a}: {b}" for a, b in flat.columns]
    write(out_dir, "leader", model, flat, subset, dict(config=cfg), verbose)
    return table
