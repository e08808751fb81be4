"""Train the shipped single-stage people detector "people_fast".

``python -m skboostrange.pretrained people_fast`` regenerates ``people_fast.skops``
and ``people_fast_validation.json``: the data, features, trees and threshold rule of
"people" (:mod:`._train_people`) without the second, auto-context stage, for robots
that need every scan classified at the lowest cost (see the model card).
"""

from skboostrange.pretrained import _train_people

__all__ = ["train"]


def train(out_dir, *, data_home=None, n_jobs=-1, verbose=0):
    """Train ``people_fast`` and write its files into ``out_dir``.

    See :func:`skboostrange.pretrained._train_people.train`; the learner is
    ``FAST_LEARNER``.
    """
    return _train_people.train(out_dir, data_home=data_home, n_jobs=n_jobs,
                               verbose=verbose, name="people_fast",
                               learner=_train_people.FAST_LEARNER)
