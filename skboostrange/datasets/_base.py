"""Where the real recorded data lives, and how the package finds it."""

from __future__ import annotations

import os
from os import PathLike
from pathlib import Path

__all__ = ["get_data_home"]

_ENV = "SKBOOSTRANGE_DATA"


def _candidates():
    env = os.environ.get(_ENV)
    if env:
        yield Path(env)
        return
    cwd = Path.cwd().resolve()
    for base in (cwd, *cwd.parents[:2]):
        yield base / "shared" / "data"
        yield base.parent / "shared" / "data"
    # a source checkout or editable install: <project>/../shared/data
    yield Path(__file__).resolve().parents[2].parent / "shared" / "data"


def get_data_home(data_home: str | PathLike[str] | None = None, *,
                  required: bool = False) -> Path | None:
    """Return the folder that holds the real recorded data, or None.

    The folder is looked up in this order: the ``data_home`` argument, the
    ``SKBOOSTRANGE_DATA`` environment variable, then ``../shared/data`` relative to
    the current directory (or one of its two parents) and to the source checkout.
    A folder counts when it contains a ``README.md`` or one of ``people``, ``places``,
    ``tracks``.

    Parameters
    ----------
    data_home : str or path-like, default=None
        An explicit folder; it is returned as is when it exists.
    required : bool, default=False
        Raise ``FileNotFoundError`` instead of returning None when nothing is found.

    Returns
    -------
    path : pathlib.Path or None
        The data folder.

    Examples
    --------
    >>> from skboostrange.datasets import get_data_home
    >>> home = get_data_home()  # None where the recorded data is not present
    """
    if data_home is not None:
        path = Path(data_home).expanduser()
        if not path.is_dir():
            raise FileNotFoundError(f"data_home={str(data_home)!r} is not a folder.")
        return path
    for path in _candidates():
        if path.is_dir() and any(
            (path / name).exists() for name in ("README.md", "people", "places", "tracks")
        ):
            return path
    if required:
        raise FileNotFoundError(
            "The recorded data was not found: set the SKBOOSTRANGE_DATA environment "
            "variable to the folder that holds people/, places/ and tracks/."
        )
    return None
