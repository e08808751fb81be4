"""Train the shipped place model "places" (360-degree scans -> room/corridor/doorway).

``python -m skboostrange.pretrained places`` regenerates ``places.skops`` and
``places.json`` (the leave-one-building-out table and the figures on a fixed subset
that the tests reproduce). The model card is in the user guide (model_places).
"""

import math

import numpy as np

from skboostrange.pretrained import _places_common as common
from skboostrange.pretrained._common import write

#: Training set and model, chosen by leave-one-building-out validation (model card):
#: one-vs-rest Gentle AdaBoost with depth-3 trees (GentleTreeBoost with three
#: classes), which beats AdaBoost.M2's stumps on the mean and the worst building; the
#: histogram splitter keeps its fits on 300 features to a minute. Half of the
#: training scans carry the range noise and the missing returns of a real laser
#: (perturb_scans with its defaults, measured on the CARMEN logs): ray-cast scans
#: alone teach thresholds that noise crosses, and held-out buildings scanned with
#: that noise lost 13 points. Those perturbed scans also take a maximum range drawn
#: from 5.6-30 m (the lidars in use): trained at 30 m only, the model called most
#: corridors rooms when a 5.6 m lidar read their far ends as no-returns. The
#: features fill runs of up to ``fill_dropouts`` missing returns between two returns
#: (PlaceScanFeatures(fill_dropouts=...)): the perturbed scans of the held-out
#: buildings then score nearly as well as the clean ones.
CONFIG = dict(
    n_plans=24, plan_seed=12345, ipa_stride=6, gen_stride=9, generated_weight=0.5,
    perturb=dict(share=0.5, seed=500, range_limit=(5.6, 30.0)), fill_dropouts=24,
    learner="trees", n_estimators=150,
    tree_params=dict(max_depth=3, learning_rate=0.3, min_samples_leaf=20,
                     splitter="hist", random_state=0),
    check_seed=2024,
)

#: The scans the model takes: 360 beams over the full circle from -pi.
FOV = dict(n_beams=360, n_cast=360, angle_min=-math.pi)


def make_model(cfg=CONFIG):
    return common.make_classifier(cfg)


def train(out_dir, *, data_home=None, verbose=0, config=None):
    """Fit the model on every building, after validating it one building out.

    The parameters of every trainer (:mod:`skboostrange.pretrained._common`);
    ``data_home`` must hold ``places/ipa_maps``.

    Returns
    -------
    table : DataFrame
        Accuracy and balanced accuracy per held-out ipa building, mean and worst, on
        its clean scans, on a perturbed copy of them (``*_perturbed``) and on that
        copy as a 5.6 m lidar sees it (``*_short_range``).
    """
    from skboostrange.features import PlaceScanFeatures

    cfg = {**CONFIG, **(config or {})}
    features = PlaceScanFeatures(max_range=30.0, angle_min=FOV["angle_min"],
                                 fill_dropouts=cfg["fill_dropouts"])
    table, model, subset, n_train = common.validate_and_fit(cfg, data_home, features, FOV,
                                                            make_model, verbose)
    write(out_dir, "places", model, table, subset, dict(config=cfg, n_train=n_train),
          verbose)
    return table


#: The fields of view train_from_maps takes: "full" is the geometry of ``places``,
#: "front" that of ``places180``.
FIELDS_OF_VIEW = ("full", "front")


def train_from_maps(maps, *, field_of_view="full", data_home=None, out=None,
                    n_plans=None, n_estimators=None, verbose=0):
    """Train the shipped place model's configuration with a user's own labelled maps.

    Buildings label rooms, corridors and doorways by different conventions (a lobby
    is corridor in one, a hall room in another; see the model card): a robot's own
    building, labelled as its users see it, is the best training data it can have.
    The training set is that of the shipped model with these maps as its real
    buildings: scans ray-cast every 0.3 m of every labelled free cell of each map
    (whatever its resolution) and every 0.45 m of ``n_plans`` generated buildings,
    which together weigh half as much as the maps; half of every building's scans
    carry a real laser's noise, missing returns and a range of 5.6-30 m. With
    ``data_home``, the six ipa maps join the real buildings. The model is that of
    ``places`` or ``places180`` (features filling runs of up to 24 missing returns,
    Gentle AdaBoost with depth-3 trees), deterministic.

    Before the final fit, each given map is held out in turn: the model trained on
    everything else is tested on its scans, clean, with a real laser's noise and
    missing returns, as a 5.6 m lidar sees them and with people around.

    Parameters
    ----------
    maps : dict of str to LabelledMap, or list of LabelledMap
        The labelled maps (each with labels, e.g.
        ``load_labelled_map("map.yaml", "labels.png")`` in the ipa encoding); a list
        names them ``map1``, ``map2``, ... Any class names are learned, but the
        generated buildings teach ``room``, ``corridor`` and ``doorway`` only.
    field_of_view : {"full", "front"}, default="full"
        The scans of the model: 360 beams over the full circle from -pi (as
        ``places``), or over the front half from -pi/2 (as ``places180``, each pose
        facing a random heading).
    data_home : path-like, default=None
        A folder with ``places/ipa_maps``: its six maps join the training set (they
        are not held out).
    out : path-like, default=None
        Write the fitted pipeline there (skops), which
        :func:`~skboostrange.classify_places`, ``skboostrange places --model`` and,
        for ``field_of_view="full"``, :func:`~skboostrange.label_map` take.
    n_plans : int, default=None
        Generated buildings (None: the shipped model's 24).
    n_estimators : int, default=None
        Boosting rounds (None: the shipped model's 150).
    verbose : int, default=0
        Log progress (the ``skboostrange.pretrained`` logger).

    Returns
    -------
    table : DataFrame
        Per held-out map, mean and worst: the training and test sizes, accuracy and
        balanced accuracy on the clean scans and on the ``_perturbed``,
        ``_short_range`` and ``_people`` copies.
    model : Pipeline
        Fitted on every map, the generated buildings (and the ipa maps).
    """
    import numbers

    from skboostrange.features import PlaceScanFeatures
    from skboostrange.maps import LabelledMap
    from skboostrange.pretrained import _train_places180 as front
    from skboostrange.pretrained._common import dump_reproducible

    if isinstance(maps, LabelledMap):
        maps = [maps]
    if not isinstance(maps, dict):
        maps = {f"map{i + 1}": m for i, m in enumerate(maps)}
    if not maps:
        raise ValueError("maps must hold at least one labelled map.")
    for name, grid in maps.items():
        if not isinstance(grid, LabelledMap):
            raise TypeError(f"maps[{name!r}] must be a LabelledMap; got "
                            f"{type(grid).__name__}.")
        if grid.labels is None or not (grid.labels[grid.free] >= 0).any():
            raise ValueError(f"maps[{name!r}] has no labelled free cell: its label "
                             f"image must mark the free cells with class values (the "
                             f"ipa encoding: 77 room, 115 corridor, 179 doorway), read "
                             f"by load_labelled_map(yaml, labels).")
        if str(name).startswith("generated"):
            raise ValueError(f"map name {name!r} is taken by the generated buildings.")
    if field_of_view not in FIELDS_OF_VIEW:
        raise ValueError(f"field_of_view must be one of {FIELDS_OF_VIEW}; got "
                         f"{field_of_view!r}.")
    cfg = dict(front.CONFIG if field_of_view == "front" else CONFIG)
    for key, value, least in (("n_plans", n_plans, 0), ("n_estimators", n_estimators, 1)):
        if value is None:
            continue
        if (not isinstance(value, numbers.Integral) or isinstance(value, bool)
                or value < least):
            raise ValueError(f"{key} must be an integer >= {least}; got {value!r}.")
        cfg[key] = int(value)
    real = {}
    if data_home is not None:
        real.update(common.ipa_maps(data_home))
        clash = sorted(set(real) & set(maps))
        if clash:
            raise ValueError(f"map names {clash} are taken by the ipa maps.")
    real.update(maps)
    if len(real) + cfg["n_plans"] < 2:
        raise ValueError("one map and nothing else (n_plans=0, no data_home) leaves no "
                         "building to train on while the map is held out: give more "
                         "maps, n_plans >= 1 or data_home.")
    # every fold, a map held out, must still see two classes (the generated
    # buildings hold all three)
    if cfg["n_plans"] == 0:
        classes = {name: {str(grid.classes[k]) for k in np.unique(grid.labels[grid.free])
                          if k >= 0} for name, grid in real.items()}
        for name in maps:
            rest = set().union(*(c for other, c in classes.items() if other != name))
            if len(rest) < 2:
                raise ValueError(
                    f"with {name!r} held out the other maps hold only the classes "
                    f"{sorted(rest)}: a classifier needs two; give more maps or "
                    f"n_plans >= 1.")
    fov = front.FOV if field_of_view == "front" else FOV
    features = PlaceScanFeatures(
        max_range=common.CAST_RANGE, angle_min=fov["angle_min"],
        field_of_view=math.pi if field_of_view == "front" else None,
        fill_dropouts=cfg["fill_dropouts"])
    table, model, _, _ = common.validate_and_fit(cfg, None, features, fov, make_model,
                                                 verbose, real_maps=real,
                                                 held_out=set(maps))
    if out is not None:
        dump_reproducible(model, out)
        if verbose:
            common.log.info("wrote %s", out)
    return table, model
