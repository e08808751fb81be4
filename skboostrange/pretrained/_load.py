"""Load skops model files while trusting only skboostrange, scikit-learn and numpy."""

from __future__ import annotations

from importlib import resources
from os import PathLike
from pathlib import Path

from sklearn.base import BaseEstimator

__all__ = ["available_pretrained", "load_model", "load_pretrained"]

# a type is trusted when its module is one of these packages (or below them)
TRUSTED_PACKAGES = ("skboostrange", "sklearn", "numpy")


def _trusted(type_name):
    return type_name.split(".", 1)[0] in TRUSTED_PACKAGES


def available_pretrained():
    """Names of the models shipped with the library.

    Returns
    -------
    names : list of str
        Sorted names accepted by :func:`load_pretrained`.
    """
    root = resources.files(__package__)
    return sorted(p.name[: -len(".skops")] for p in root.iterdir()
                  if p.name.endswith(".skops"))


def load_model(path: str | PathLike[str]) -> BaseEstimator:
    """Load a model saved with ``skops.io.dump``, trusting only known packages.

    Parameters
    ----------
    path : str or path-like
        The ``.skops`` file.

    Returns
    -------
    estimator : object
        The fitted model.

    Raises
    ------
    ValueError
        If the file is missing, is not a skops file, or holds a type from a package
        other than skboostrange, scikit-learn and numpy (the message names the file
        and the types).
    """
    try:
        import skops.io as sio
    except ImportError as exc:  # pragma: no cover - skops is a dependency
        raise ImportError("loading model files needs skops: pip install skops") from exc
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"model file {str(path)!r} does not exist.")
    try:
        untrusted = sio.get_untrusted_types(file=path)
    except Exception as exc:  # skops raises several types for a damaged file
        raise ValueError(
            f"model file {str(path)!r} is not a readable skops file: {exc}") from exc
    refused = sorted(t for t in untrusted if not _trusted(t))
    if refused:
        raise ValueError(
            f"model file {str(path)!r} holds types outside "
            f"{', '.join(TRUSTED_PACKAGES)}: {refused}; load it with skops.io.load "
            "after checking them if you trust its origin.")
    try:
        return sio.load(path, trusted=list(untrusted))
    except Exception as exc:
        raise ValueError(f"model file {str(path)!r} could not be loaded: {exc}") from exc


def load_pretrained(name: str) -> BaseEstimator:
    """Load one of the models shipped with the library.

    Parameters
    ----------
    name : str
        One of :func:`available_pretrained`.

    Returns
    -------
    estimator : object
        The fitted model; its model card in the user guide says what it takes.
    """
    names = available_pretrained()
    if name not in names:
        raise ValueError(f"unknown pretrained model {name!r}; available: {names}.")
    with resources.as_file(resources.files(__package__) / f"{name}.skops") as path:
        return load_model(path)


#: The shipped models loaded so far by :func:`resolve_model`: a stream is handled
#: batch by batch (or message by message), and a file's load (2-13 ms) would cost
#: more than a batch.
_loaded = {}


def resolve_model(model, names, kind, default=None, methods=("predict",)):
    """The estimator a ``model`` argument of the robot-side functions names.

    Parameters
    ----------
    model : None, str, path-like or estimator
        None (the shipped model ``default``), the name of a shipped model among
        ``names`` (loaded once per process; a file of that name takes precedence,
        a folder does not), a ``.skops`` file (:func:`load_model`, whose errors name
        the file), or a fitted estimator, returned as it is.
    names : tuple of str
        The shipped models the caller takes.
    kind : str
        What they are, for the messages ("people", "place").
    default : str, default=None
        The shipped model that ``None`` stands for.
    methods : tuple of str, default=("predict",)
        An estimator must have one of these.

    Returns
    -------
    estimator : object
    """
    use_default = model is None
    if use_default:
        model = default
    shipped = isinstance(model, str) and model in names
    # a file of a shipped model's name is that file; a folder of it (as data/people
    # beside a user's bags) is not, and None always means the shipped default
    if shipped and (use_default or not Path(model).is_file()):
        if model not in _loaded:
            _loaded[model] = load_pretrained(model)
        return _loaded[model]
    if isinstance(model, str) and not Path(model).exists() and not Path(model).suffix:
        # a misspelt name rather than a missing file
        raise ValueError(f"model {model!r} is neither a model file nor a shipped "
                         f"{kind} model ({', '.join(names)}).")
    if isinstance(model, (str, PathLike)):
        return load_model(model)
    if not any(hasattr(model, m) for m in methods):
        raise TypeError(
            f"model must be None, a shipped {kind} model's name, a model file or an "
            f"estimator with {' or '.join(methods)}; got {type(model).__name__}.")
    return model


def task_of(model):
    """``"people"``, ``"place"`` or ``"leader"``: the task whose feature transformer
    the model holds (a step of a pipeline, or the auto-context detector itself);
    None for any other model."""
    from skboostrange.ensemble import AutoContextClassifier
    from skboostrange.features import LeaderTrackFeatures, PlaceScanFeatures, SegmentFeatures

    if isinstance(model, AutoContextClassifier):
        return "people"
    for _, step in getattr(model, "steps", ()):
        for task, kind in (("people", SegmentFeatures), ("place", PlaceScanFeatures),
                           ("leader", LeaderTrackFeatures)):
            if isinstance(step, kind):
                return task
    return None


def check_task(model, task, what):
    """Raise a ValueError naming the model's task when it is another one than
    ``task`` (a shipped file of another task passed by mistake fails deep inside
    the scoring otherwise, with an error about array shapes)."""
    found = task_of(model)
    if found is not None and found != task:
        shipped = {"people": "'people'", "place": "'places'"}[task]
        trainer = {"people": "train-people", "place": "train-places"}[task]
        raise ValueError(f"model is a {found} model; {what} takes a {task} model, such "
                         f"as the shipped {shipped} or one from {trainer}.")
    return model
