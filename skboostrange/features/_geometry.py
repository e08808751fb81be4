"""Reductions batched over groups of values (segments, polygons, clusters).

``offsets`` of shape ``(n_groups + 1,)`` delimit the groups in a flat array (group
``i`` is ``values[offsets[i]:offsets[i + 1]]``, no group empty).
"""

import numpy as np

__all__ = ["group_sum"]


def group_sum(values, offsets):
    """Sum of ``values`` (n_points, ...) per group, one ``np.add.reduceat`` pass."""
    if len(offsets) <= 1:
        return np.zeros((0,) + np.shape(values)[1:])
    return np.add.reduceat(values, np.asarray(offsets[:-1], dtype=np.intp), axis=0)
