"""Train the shipped front-laser place model "places180" (180-degree scans).

``python -m skboostrange.pretrained places180`` regenerates ``places180.skops`` and
``places180.json``. The model takes 360 beams over 180 degrees (beam 0 at -pi/2,
counter-clockwise, 0.5 degree apart: the front SICK laser of the CARMEN logs,
Martinez Mozos et al. 2005, Sec. V-B). Training scans are ray-cast from the same
buildings as "places", each pose facing a random heading. The json file also holds
the share of each predicted class along the logged trajectories of the shipped
CARMEN logs (no place labels exist for them).
"""

import logging
import math
import numbers

from skboostrange.pretrained import _places_common as common
from skboostrange.pretrained._common import write
from skboostrange.pretrained._train_places import CONFIG as _PLACES_CONFIG

log = logging.getLogger("skboostrange.pretrained")

#: The 360-degree model's training set and classifier (see the model card).
CONFIG = dict(_PLACES_CONFIG)

#: 720 beams cast over the circle from -pi/2; the first 360 are the front half.
FOV = dict(n_beams=360, n_cast=720, angle_min=-math.pi / 2)

CARMEN_LOGS = ("freiburg-079-corrected", "freiburg-101-corrected", "intel-corrected")


def make_model(cfg=CONFIG):
    return common.make_classifier(cfg)


def classify_carmen(model, data_home=None, *, step=1, logs=CARMEN_LOGS):
    """Predicted class of every scan of the CARMEN logs, with the logged poses.

    :func:`~skboostrange.labelling.classify_places` on every log: logs of another
    beam geometry (intel: 180 beams over 180 degrees) are brought to the model's 360
    beams by :meth:`~skboostrange.LaserScans.resample` (for intel: every beam
    repeated, as its 0.5-degree neighbours); ranges beyond the 30 m of the model
    read 30 m.

    Parameters
    ----------
    model : estimator
        A fitted ``places180`` pipeline.
    data_home : path-like, default=None
        Folder of the recorded data (``places/carmen``).
    step : int, default=1
        Classify every ``step``-th scan of each log (1: all).
    logs : sequence of str, default=CARMEN_LOGS
        The logs to read (names without ``.log.gz``).

    Returns
    -------
    frame : DataFrame
        ``log``, ``x``, ``y``, ``theta`` and ``label`` per scan.
    """
    import pandas as pd

    from skboostrange.datasets import get_data_home
    from skboostrange.labelling import classify_places
    from skboostrange.scans import read_carmen_log

    if not isinstance(step, numbers.Integral) or isinstance(step, bool) or step < 1:
        raise ValueError(f"step must be a positive integer, got {step!r}.")
    home = get_data_home(data_home, required=True)
    out = []
    for name in logs:
        path = home / "places" / "carmen" / f"{name}.log.gz"
        frame = classify_places(read_carmen_log(path)[::step], model)
        frame.insert(0, "log", name)
        out.append(frame[["log", "x", "y", "theta", "label"]])
    return pd.concat(out, ignore_index=True)


def train(out_dir, *, data_home=None, verbose=0, config=None):
    """Validate one building out, fit on all, classify the CARMEN logs.

    The parameters of every trainer (:mod:`skboostrange.pretrained._common`);
    ``data_home`` must hold ``places/ipa_maps`` and ``places/carmen``.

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
                                 field_of_view=math.pi, fill_dropouts=cfg["fill_dropouts"])
    table, model, subset, n_train = common.validate_and_fit(cfg, data_home, features, FOV,
                                                            make_model, verbose)
    carmen = classify_carmen(model, data_home)
    shares = carmen.groupby("log")["label"].value_counts(normalize=True).unstack(
        fill_value=0.0)
    if verbose:
        log.info("CARMEN class shares:\n%s", shares.round(3).to_string())
    write(out_dir, "places180", model, table, subset, dict(
        config=cfg, n_train=n_train,
        carmen_shares={k: {c: float(v) for c, v in row.items()}
                       for k, row in shares.iterrows()}), verbose)
    return table
