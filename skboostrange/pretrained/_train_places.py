"""Train the shipped place model "places" (360-degree scans -> room/corridor/doorway).

``python -m skboostrange.pretrained places`` regenerates ``places.skops`` and
``places.json`` (the leave-one-building-out table and the figures on a fixed subset
that the tests reproduce). The model card is in the user guide (model_places).
"""

import math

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
