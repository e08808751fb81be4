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

import io
import json
import logging
import re
import zipfile
from pathlib import Path

import pandas as pd

log = logging.getLogger("skboostrange.pretrained")


def dump_reproducible(model, path):
    """Write ``model`` as a skops file whose bytes depend on the model only.

    skops names the arrays of a file and marks shared objects by the ``id()`` of the
    objects in the writing process, and stamps every zip member with the time of
    writing, so two dumps of the same model differ byte for byte. Here the ids are
    renumbered in the order they first appear in the schema (equal ids stay equal,
    which is all the loader asks of them) and the time stamps are fixed, so that a
    training command run twice gives the same file and a changed model shows in a
    changed checksum. The members are deflated.
    """
    import skops.io as sio

    src = zipfile.ZipFile(io.BytesIO(sio.dumps(model)))
    schema = src.read("schema.json").decode("utf-8")
    ids = {}

    def renumber(match):
        return match.group(1) + str(ids.setdefault(match.group(2), len(ids) + 1))

    schema = re.sub(r'("__id__": |"file": ")(\d+)', renumber, schema)
    members = {"schema.json": schema.encode("utf-8")}
    for info in src.infolist():
        if info.filename != "schema.json":
            stem, dot, ext = info.filename.partition(".")
            if stem not in ids:
                raise RuntimeError(f"skops wrote a member {info.filename!r} that its "
                                   f"schema does not name.")
            members[f"{ids[stem]}{dot}{ext}"] = src.read(info)
    # deflated: the shipped files shrink to 9-60 % of their size (skops reads
    # any zip compression); zlib at a fixed level gives the same bytes each run
    with zipfile.ZipFile(path, "w") as out:
        for name in sorted(members):
            out.writestr(zipfile.ZipInfo(name, date_time=(1980, 1, 1, 0, 0, 0)),
                         members[name], compress_type=zipfile.ZIP_DEFLATED,
                         compresslevel=9)


def write(out_dir, name, model, table, subset, extra, verbose=0):
    """Write ``NAME.skops`` (the model) and ``NAME.json`` (its record).

    The record holds ``validation`` (each row of ``table`` as a dict, NaN as null),
    ``subset`` (the figures on the check subset) and the items of ``extra``.

    Returns
    -------
    path : Path
        The skops file.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / f"{name}.skops"
    dump_reproducible(model, path)
    record = dict(
        validation={d: {k: (None if pd.isna(v) else float(v)) for k, v in row.items()}
                    for d, row in table.iterrows()},
        subset=subset, **extra)
    (out_dir / f"{name}.json").write_text(json.dumps(record, indent=1) + "\n")
    if verbose:
        log.info("wrote %s (%d bytes)", path, path.stat().st_size)
    return path
