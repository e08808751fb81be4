"""Sphinx configuration. The API page is generated from the package's ``__all__``."""

import inspect
from pathlib import Path

import skboostrange

project = "skboostrange"
author = "skboostrange developers"
copyright = "2026, skboostrange developers"
release = skboostrange.__version__
version = release

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.intersphinx",
    "sphinx.ext.mathjax",
    "numpydoc",
]
autosummary_generate = True
autodoc_default_options = {"inherited-members": False}
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
templates_path = ["_templates"]
exclude_patterns = ["_build"]
html_theme = "pydata_sphinx_theme"
html_title = "skboostrange"
intersphinx_mapping = {}  # offline builds: no inventories are fetched
nitpicky = False

# Public names grouped by subpackage, in the order a reader meets them.
SECTIONS = [
    ("ensemble", "Estimators", "The boosting estimators and the contribution ratio."),
    ("features", "Feature transformers", "Range data to the features of the three papers."),
    ("scans", "Scans, readers and segmentation", "The scan data model and its I/O."),
    ("maps", "Maps and simulated scans", "Labelled occupancy grids and ray casting."),
    ("datasets", "Datasets and simulators", "Loaders for recorded data and simulators."),
    ("experiments", "Experiments", "The papers' experiments as functions."),
]


def _write_api_page():
    lines = [
        ".. _api:", "", "API reference", "=============", "",
        "Every public name is importable from the top-level package, e.g.",
        "``from skboostrange import StumpAdaBoost``.", "",
    ]
    for sub, title, blurb in SECTIONS:
        module = getattr(skboostrange, sub)
        names = sorted(module.__all__)
        if not names:
            continue
        lines += [title, "-" * len(title), "", blurb, "",
                  f".. currentmodule:: skboostrange", "",
                  ".. autosummary::", "   :toctree: generated/", ""]
        lines += [f"   {name}" for name in names
                  if inspect.isclass(getattr(module, name))
                  or inspect.isfunction(getattr(module, name))]
        lines.append("")
        data = [n for n in names if not (inspect.isclass(getattr(module, n))
                                         or inspect.isfunction(getattr(module, n)))]
        if data:
            lines += ["Constants: " + ", ".join(f"``{n}``" for n in data), ""]
    plotting = [n for n in dir(__import__("skboostrange.plotting").plotting)
                if n.startswith("plot_")]
    if plotting:
        lines += ["Plotting", "--------", "", "Optional helpers (need matplotlib).", "",
                  ".. currentmodule:: skboostrange.plotting", "",
                  ".. autosummary::", "   :toctree: generated/", ""]
        lines += [f"   {name}" for name in sorted(plotting)]
        lines.append("")
    (Path(__file__).parent / "api.rst").write_text("\n".join(lines))


_write_api_page()


def _skip_routing_methods(app, what, name, obj, skip, options):
    # scikit-learn generates set_<method>_request on every estimator; they are
    # documented upstream (metadata routing) and add nothing here.
    if name.startswith("set_") and name.endswith("_request"):
        return True
    return skip


def setup(app):
    app.connect("autodoc-skip-member", _skip_routing_methods)
