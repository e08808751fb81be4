"""What the three readers share: argument checks, batch collection, the skip report."""

import numbers
import warnings

from skboostrange.scans._scan import LaserScans

__all__ = []


def check_errors(errors):
    if errors not in ("raise", "skip"):
        raise ValueError(f"errors must be 'raise' or 'skip'; got {errors!r}.")


def check_batch_size(batch_size):
    if isinstance(batch_size, bool) or not isinstance(batch_size, numbers.Integral) \
            or batch_size < 1:
        raise ValueError(f"batch_size must be a positive int; got {batch_size!r}.")
    return int(batch_size)


def check_max_scans(max_scans):
    """None (read everything) or an int >= 0."""
    if max_scans is None:
        return None
    if isinstance(max_scans, bool) or not isinstance(max_scans, numbers.Integral) \
            or max_scans < 0:
        raise ValueError(
            f"max_scans must be None (all scans) or an int >= 0; got {max_scans!r}.")
    return int(max_scans)


class Report:
    """What a reader could not return: skipped records and damage that ended the read.

    ``lost`` is the number of records known to be lost after the damage (None when the
    file does not say how many it held).
    """

    def __init__(self, path, what):
        self.path, self.what = path, what
        self.n_skipped = 0
        self.damage = None
        self.lost = None
        self.subject = None  # e.g. the bag topic, for the empty-result error

    def warn(self, stacklevel=3):
        if not self.n_skipped and self.damage is None:
            return
        parts = []
        if self.n_skipped:
            parts.append(f"skipped {self.n_skipped} malformed {self.what}")
        if self.damage is not None:
            lost = "" if self.lost is None else f", {self.lost} {self.what} lost"
            parts.append(f"the file is cut or damaged {self.damage}; nothing after "
                         f"that is read{lost}")
        warnings.warn(f"{self.path}: " + "; ".join(parts) + ".", UserWarning,
                      stacklevel=stacklevel)


def collect(batches, max_scans, path, empty_message):
    """Run a batch generator (which returns a Report) up to ``max_scans`` scans.

    Returns one LaserScans with ``n_skipped`` (records skipped) and ``truncated``
    (whether damage ended the read early), and warns once when something was lost.
    """
    out, total, report = [], 0, None
    gen = iter(batches)
    try:
        while True:  # at least one batch, so that max_scans=0 knows the geometry
            batch = next(gen)
            if max_scans is not None and total + batch.n_scans > max_scans:
                skipped = batch.n_skipped
                batch = batch[: max_scans - total]
                batch.n_skipped = skipped
            out.append(batch)
            total += batch.n_scans
            if max_scans is not None and total >= max_scans:
                break
    except StopIteration as stop:
        report = stop.value
    finally:
        gen.close()
    skipped = sum(b.n_skipped for b in out)
    if report is not None:
        skipped = report.n_skipped
    if not out:
        if report is not None and report.subject:
            empty_message = f"{empty_message} {report.subject}"
        detail = ""
        if report is not None and (report.n_skipped or report.damage is not None):
            detail = " (" + "; ".join(
                ([f"{report.n_skipped} malformed {report.what} skipped"]
                 if report.n_skipped else [])
                + ([f"damaged: {report.damage}"] if report.damage is not None else [])
            ) + ")"
        raise ValueError(f"{path}: {empty_message}{detail}.")
    scans = LaserScans.concatenate(out) if len(out) > 1 else out[0]
    scans.n_skipped = skipped
    scans.truncated = report is not None and report.damage is not None
    if report is not None:
        report.warn(stacklevel=4)
    return scans
