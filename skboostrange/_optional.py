"""Import an optional dependency with an error that says how to install it."""

import importlib

__all__ = []


def import_optional(module, *, extra, purpose):
    """Import ``module``, or raise an ImportError naming the pip extra that brings it.

    Parameters
    ----------
    module : str
        Dotted module name, e.g. ``"matplotlib.pyplot"``.
    extra : str
        The skboostrange extra that installs it, e.g. ``"plots"``.
    purpose : str
        What needs it, starting with a verb phrase, e.g. ``"plotting"``.
    """
    try:
        return importlib.import_module(module)
    except ImportError as exc:  # pragma: no cover - depends on the environment
        package = module.split(".", 1)[0]
        raise ImportError(
            f"{purpose} needs the optional package {package!r}: install it with "
            f"`pip install 'skboostrange[{extra}]'` (or `pip install {package}`)."
        ) from exc
