"""What the trainers of the shipped models share.

A trainer is a module ``_train_NAME`` of this package with a function
``train(out_dir, *, data_home=None, verbose=0, config=None)`` that returns its
validation table (a DataFrame). Its parameters:

out_dir : path-like
    Folder for ``NAME.skops`` and ``NAME.json``.
data_home : path-like, default=None
    Folder of the recorded data.
verbose : int, default=0
    Log progress.
config : dict, default=None
    Overrides of the module's ``CONFIG``.
"""

import json
import logging
from pathlib import Path

import pandas as pd

log = logging.getLogger("skboostrange.pretrained")


def write(out_dir, name, model, table, subset, extra, verbose=0):
    """Write ``NAME.skops`` (the model) and ``NAME.json`` (its record).

    The record holds ``validation`` (each row of ``table`` as a dict, NaN as null),
    ``subset`` (the figures on the check subset) and the items of ``extra``.

    Returns
    -------
    path : Path
        The skops file.
    """
    import skops.io as sio

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / f"{name}.skops"
    sio.dump(model, path)
    record = dict(
        validation={d: {k: (None if pd.isna(v) else float(v)) for k, v in row.items()}
                    for d, row in table.iterrows()},
        subset=subset, **extra)
    (out_dir / f"{name}.json").write_text(json.dumps(record, indent=1) + "\n")
    if verbose:
        log.info("wrote %s (%d bytes)", path, path.stat().st_size)
    return path
