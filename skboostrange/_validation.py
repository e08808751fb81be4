"""Input checks shared across the subpackages."""

import numpy as np


def check_finite(message, *arrays):
    """Raise ``ValueError(message(count, first))`` unless every value is finite.

    Parameters
    ----------
    message : callable
        ``message(count, first)``: the error text, from the number of positions where
        any of ``arrays`` holds a NaN or an infinity and the first such position.
    *arrays : ndarray
        1-D arrays of one length.
    """
    bad = ~np.isfinite(arrays[0])
    for a in arrays[1:]:
        bad |= ~np.isfinite(a)
    if bad.any():
        raise ValueError(message(int(bad.sum()), int(np.flatnonzero(bad)[0])))
