"""skboostrange: AdaBoost for 2D laser range data, compatible with scikit-learn."""

from skboostrange import datasets, ensemble, experiments, features, maps, scans
from skboostrange.datasets import *  # noqa: F403
from skboostrange.ensemble import *  # noqa: F403
from skboostrange.experiments import *  # noqa: F403
from skboostrange.features import *  # noqa: F403
from skboostrange.maps import *  # noqa: F403
from skboostrange.scans import *  # noqa: F403

__version__ = "0.1.0"

__all__ = [
    *ensemble.__all__,
    *features.__all__,
    *scans.__all__,
    *maps.__all__,
    *datasets.__all__,
    *experiments.__all__,
]
