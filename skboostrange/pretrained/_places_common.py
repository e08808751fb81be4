"""Shared training code of the place models ("places" and "places180").

Training data: scans ray-cast from the six labelled ipa_room_segmentation maps and from
buildings of :func:`~skboostrange.datasets.make_floor_plans`, a share of them with
the noise and missing returns of a real laser
(:func:`~skboostrange.datasets.perturb_scans`). Validation: leave one ipa building out
(the generated buildings are always in the training set), so every figure is
measured on a real building the model has not seen: on its clean ray-cast scans, on
a perturbed copy of them as a real laser would see it, on that copy as a lidar of
5.6 m range sees it, and on the clean scans with people standing around the robot
(:func:`~skboostrange.datasets.add_people_to_scans`).
"""

import logging
import time

import numpy as np
import pandas as pd

log = logging.getLogger("skboostrange.pretrained")

CLASSES = ("room", "corridor", "doorway")

#: The range of the ray-cast scans (the place models' ``max_range``), which is also
#: what ``perturb_scans`` reads a no-return as.
CAST_RANGE = 30.0


def make_classifier(cfg):
    """The classifier of a configuration: ``learner="trees"`` gives
    ``GentleTreeBoost(n_estimators, **tree_params)`` (one-vs-rest with three classes),
    ``"m2"`` (the default) ``AdaBoostM2(n_estimators)``."""
    from skboostrange.ensemble import AdaBoostM2, GentleTreeBoost

    learner = cfg.get("learner", "m2")
    if learner == "trees":
        return GentleTreeBoost(n_estimators=cfg["n_estimators"], **cfg["tree_params"])
    if learner == "m2":
        return AdaBoostM2(n_estimators=cfg["n_estimators"])
    raise ValueError(f"learner must be 'trees' or 'm2', got {learner!r}.")


def ipa_maps(data_home):
    from skboostrange.datasets import IPA_MAPS, load_ipa_map

    return {name: load_ipa_map(name, data_home) for name in IPA_MAPS}


def generated_maps(cfg):
    from skboostrange.datasets import make_floor_plans

    if cfg["n_plans"] == 0:
        return {}
    plans = make_floor_plans(cfg["n_plans"], random_state=cfg["plan_seed"],
                             **cfg.get("plan_params", {}))
    return {f"generated{i:02d}": p for i, p in enumerate(plans)}


def scans_of(grid, stride, fov, seed=0):
    """Scans of a map at every ``stride``-th labelled cell and their labels.

    ``fov["n_cast"]`` beams are cast over the full circle from ``fov["angle_min"]``
    and the first ``fov["n_beams"]`` kept. A partial field of view faces a random
    heading per pose (seeded), since such a scan depends on the robot's heading.
    """
    poses = grid.sample_poses("stride", stride=stride)
    if fov["n_beams"] < fov["n_cast"]:
        rng = np.random.RandomState(seed)
        poses[:, 2] = rng.uniform(-np.pi, np.pi, len(poses))
    X = grid.simulate_scans(poses, n_beams=fov["n_cast"], max_range=CAST_RANGE,
                            angle_min=fov["angle_min"])
    X = np.asarray(getattr(X, "ranges", X), dtype=np.float64)
    y = grid.labels_at(poses)
    return X[:, : fov["n_beams"]], np.asarray(y).astype(str)


#: Seeds of the perturbed copies of the held-out scans (perturb_scans with its
#: defaults): one per ipa map, the same whatever the training configuration.
TEST_PERTURB_SEED = 10_000

#: The maximum range of the third copy of the held-out scans: the perturbed copy as
#: a lidar of 5.6 m range (a Hokuyo URG-04LX) sees it, every beam beyond read as a
#: no-return.
SHORT_RANGE = 5.6

#: Seeds of the fourth copy of the held-out scans, the clean scans with people
#: standing around (add_people_to_scans with its defaults), one per map.
TEST_PEOPLE_SEED = 20_000


def _fov_of(fov):
    """``angle_min`` and ``field_of_view`` of the scans that :func:`scans_of` casts."""
    return dict(angle_min=fov["angle_min"],
                field_of_view=2 * np.pi * fov["n_beams"] / fov["n_cast"])


def perturbed(X, cfg, seed, fov=None):
    """The training scans of one map, a share of them with the range noise and the
    missing returns of a real laser (``cfg["perturb"]``: ``share``, ``seed`` and
    keyword arguments of :func:`~skboostrange.datasets.perturb_scans`; None or
    absent: the clean scans), and then a share of them with people standing around
    (``cfg["people"]``: ``share``, ``seed`` and keyword arguments of
    :func:`~skboostrange.datasets.add_people_to_scans`; ``fov`` as
    :func:`scans_of` takes it)."""
    from skboostrange.datasets import add_people_to_scans, perturb_scans

    if not (cfg.get("perturb") or cfg.get("people")):
        return X
    if cfg.get("people") and fov is None:
        raise ValueError("cfg['people'] needs the scans' fov to place the legs at "
                         "their beams' angles.")
    out = np.array(X, dtype=np.float64)
    # each step draws its share of the scans, then their changes, from its own seed
    for key, step in (("perturb", perturb_scans), ("people", add_people_to_scans)):
        spec = dict(cfg.get(key) or {})
        if not spec:
            continue
        geometry = _fov_of(fov) if key == "people" else {}
        share = spec.pop("share", 1.0)
        rng = np.random.RandomState(spec.pop("seed", 0) + seed)
        rows = rng.random_sample(len(X)) < share
        if rows.any():
            out[rows] = step(out[rows], random_state=rng, **geometry, **spec)
    return out


def real_stride(cfg, grid):
    """The pose stride of a real map, in its cells: ``cfg["ipa_stride"]`` cells of
    the ipa maps' 0.05 m (0.3 m) on a map of any resolution."""
    return max(1, int(round(cfg["ipa_stride"] * 0.05 / float(grid.resolution))))


def dataset(cfg, data_home, features, fov, verbose=0, test_generated=False,
            real_maps=None, held_out=None):
    """Feature rows, labels and building names of every training scan, and the test
    features of every ipa map (and of every generated building with
    ``test_generated``, so that :func:`validate` holds each of them out too; the
    shipped validation holds out the real buildings only).

    ``real_maps`` (name -> LabelledMap) replaces the ipa maps of ``data_home`` as the
    real buildings, and ``held_out`` (names) limits the ones tested (default: all).

    Returns ``F, y, domains, ipa, tests``: ``tests[name]`` holds the features of the
    map's clean scans, of a perturbed copy of them (``TEST_PERTURB_SEED`` plus the
    map's number: 0-5 for the ipa maps, 100 on for the generated ones), of that
    copy with a maximum range of ``SHORT_RANGE`` and of the clean scans with people
    around (``TEST_PEOPLE_SEED`` plus the map's number), the rows of
    ``domains == name`` in the same order.
    """
    from skboostrange.datasets import add_people_to_scans, perturb_scans
    from skboostrange.datasets._noise import cut_at_range

    parts = []
    tests = {}
    maps = dict(ipa_maps(data_home)) if real_maps is None else dict(real_maps)
    # (name, grid, pose stride, seed of its headings and noise, held out?)
    buildings = ([(name, grid, real_stride(cfg, grid), i,
                   held_out is None or name in held_out)
                  for i, (name, grid) in enumerate(maps.items())]
                 + [(name, grid, cfg["gen_stride"], 100 + i, test_generated)
                    for i, (name, grid) in enumerate(generated_maps(cfg).items())])
    t0 = time.perf_counter()
    for name, grid, stride, seed, held_out in buildings:
        X, y = scans_of(grid, stride, fov, seed=seed)
        plain = not (cfg.get("perturb") or cfg.get("people"))
        clean = features.fit_transform(X) if held_out or plain else None
        train = clean if plain else features.fit_transform(perturbed(X, cfg, seed, fov))
        parts.append((name, train, y))
        if held_out:
            # the short-range copy is the perturbed one with its far returns lost,
            # as perturb_scans(..., range_limit=(SHORT_RANGE, SHORT_RANGE)) gives it
            noisy = perturb_scans(X, random_state=TEST_PERTURB_SEED + seed)
            people = add_people_to_scans(X, random_state=TEST_PEOPLE_SEED + seed,
                                         **_fov_of(fov))
            tests[name] = (clean, features.fit_transform(noisy), features.fit_transform(
                cut_at_range(noisy, SHORT_RANGE, CAST_RANGE)),
                features.fit_transform(people))
    if verbose:
        log.info("features of %d scans in %.0f s", sum(len(p[2]) for p in parts),
                 time.perf_counter() - t0)
    F = np.vstack([p[1] for p in parts])
    y = np.concatenate([p[2] for p in parts])
    domains = np.concatenate([[p[0]] * len(p[2]) for p in parts])
    return F, y, domains, list(maps), tests


def domain_weights(domains, generated_weight):
    """Sample weights: the generated buildings together weigh ``generated_weight``
    times the ipa buildings together (None: every scan weighs 1)."""
    w = np.ones(len(domains))
    if generated_weight is None:
        return w
    gen = np.char.startswith(np.asarray(domains).astype(str), "generated")
    if gen.any() and (~gen).any():
        w[gen] = generated_weight * (~gen).sum() / gen.sum()
    return w


def validate(classifier, F, y, domains, tests, verbose=0, sample_weight=None):
    """Leave one ipa building out: accuracy and balanced accuracy on the held-out
    building's clean scans, on their perturbed copy, on that copy at a short range
    and on the clean scans with people around (``tests``, see :func:`dataset`), per
    building, mean and worst."""
    from sklearn.metrics import accuracy_score, balanced_accuracy_score

    from skboostrange.model_selection import leave_one_domain_out
    from skboostrange.model_selection._domain import _add_mean_and_worst

    t0 = time.perf_counter()
    report, models = leave_one_domain_out(
        classifier, F, y, domains, test_domains=list(tests),
        params=None if sample_weight is None else {"sample_weight": sample_weight},
        scoring="accuracy", return_estimators=True)
    # the folds are scored on the clean and on the perturbed scans of the held-out
    # building (its training rows may be perturbed ones)
    rows = {}
    for name, sets in tests.items():
        truth = y[domains == name]
        row = {"n_train": report.loc[name, "n_train"], "n_test": len(truth)}
        for suffix, Fd in zip(("", "_perturbed", "_short_range", "_people"), sets):
            pred = models[name].predict(Fd)
            row["accuracy" + suffix] = accuracy_score(truth, pred)
            row["balanced_accuracy" + suffix] = balanced_accuracy_score(truth, pred)
        rows[name] = row
    table = pd.DataFrame.from_dict(rows, orient="index")
    table.index.name = "domain"
    _add_mean_and_worst(table, list(table.columns.drop(["n_train", "n_test"])))
    if verbose:
        log.info("leave-one-building-out in %.0f s:\n%s", time.perf_counter() - t0,
                 table.round(4).to_string())
    return table


def validate_and_fit(cfg, data_home, features, fov, make_model, verbose=0,
                     real_maps=None, held_out=None):
    """What both place trainers do: validate one building out, then fit on all.

    Returns the leave-one-building-out table, the fitted pipeline (``features`` then
    ``make_model(cfg)``), its predictions on the check subset and the training size.
    ``real_maps`` and ``held_out`` as :func:`dataset` takes them.
    """
    from sklearn.pipeline import Pipeline

    F, y, domains, _, tests = dataset(cfg, data_home, features, fov, verbose,
                                      real_maps=real_maps, held_out=held_out)
    w = domain_weights(domains, cfg["generated_weight"])
    table = validate(make_model(cfg), F, y, domains, tests, verbose, sample_weight=w)
    classifier = make_model(cfg).fit(F, y, sample_weight=w)
    features.fit(np.zeros((1, fov["n_beams"])))
    model = Pipeline([("features", features), ("classifier", classifier)])
    return table, model, check_subset(model, fov, cfg), int(len(y))


def check_subset(model, fov, cfg):
    """Predictions on a fixed small set of generated scans (data-free check)."""
    from skboostrange.datasets import make_floor_plans

    plan = make_floor_plans(1, random_state=cfg["check_seed"], building_length=(20, 30))[0]
    X, y = scans_of(plan, 25, fov)
    pred = np.asarray(model.predict(X)).astype(str)
    return dict(labels=y.tolist(), predicted=pred.tolist(),
                accuracy=float(np.mean(pred == y)))

