"""Sphinx configuration. The API page is generated from the package's ``__all__``."""

import importlib
import inspect
import warnings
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
    "sphinx_gallery.gen_gallery",
    "sphinx.ext.doctest",
]
autosummary_generate = True
autodoc_default_options = {"inherited-members": False}
# the numpydoc sections give every parameter's type in words; the annotations (for
# editors and type checkers) would only repeat them, ArrayLike expanded to its union
autodoc_typehints = "none"
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
templates_path = ["_templates"]
exclude_patterns = ["_build", "gallery"]

# The user guide's code blocks are ``testcode`` blocks run by the doctest builder
# (``python -m sphinx -b doctest -D plot_gallery=0 docs OUT``, tests/test_docs.py);
# the docstrings' examples run under pytest, so plain ``>>>`` blocks are not rerun.
doctest_test_doctest_blocks = ""
doctest_global_setup = "import matplotlib\nmatplotlib.use('Agg')"
doctest_global_cleanup = "import matplotlib.pyplot\nmatplotlib.pyplot.close('all')"

# The gallery: docs/gallery/plot_*.py run at every build (the experiments' quick
# versions, about half a minute in all) and become docs/auto_gallery/.
sphinx_gallery_conf = {
    "examples_dirs": "gallery",
    "gallery_dirs": "auto_gallery",
    "filename_pattern": r"/plot_",
    "within_subsection_order": "FileNameSortKey",
    "download_all_examples": False,
    "write_computation_times": False,
    "show_signature": False,
    "abort_on_example_error": True,
    "image_scrapers": ("matplotlib",),
    "matplotlib_animations": False,
}
# sphinx-gallery looks every name of the examples up under each parent module, which
# touches the deprecated top-level aliases of skboostrange; that lookup is not a use
warnings.filterwarnings("ignore", message=".*no longer exported by the top level",
                        category=FutureWarning, module="sphinx_gallery")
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
    ("datasets", "Datasets and generators", "Loaders for recorded data and generators."),
    ("labelling", "Place labelling",
     "Place labels for every free cell of a map and for every scan of a recording."),
    ("ros", "ROS 2 node", "The people detector as a ROS 2 node; its message core runs "
     "without ROS."),
    ("model_selection", "Validation across domains",
     "Hold out whole recordings, sensors or buildings."),
    ("pretrained", "Shipped models", "Pretrained models and safe loading of model files."),
    ("experiments", "Experiments", "The papers' experiments as functions "
     "(``python -m skboostrange.experiments``); imported on first use."),
    ("plotting", "Plotting", "Optional matplotlib helpers; imported on first use."),
]


def _is_documented(obj):
    return inspect.isclass(obj) or inspect.isfunction(obj)


def _autosummary(module, names):
    lines = [f".. currentmodule:: {module}", "", ".. autosummary::",
             "   :toctree: generated/", ""]
    return lines + [f"   {name}" for name in names] + [""]


def _write_api_page():
    top = set(skboostrange.__all__)
    lines = [
        ".. _api:", "", "API reference", "=============", "",
        "The names a model is built from (estimators, transformers, the data model, "
        "readers, loaders and generators) are importable from the top-level package, "
        "e.g. ``from skboostrange import StumpAdaBoost``; the others from their "
        "subpackage, e.g. ``from skboostrange.experiments import "
        "run_places_experiment``. :doc:`architecture` tells which module owns what.", "",
    ]
    for sub, title, blurb in SECTIONS:
        module = importlib.import_module(f"skboostrange.{sub}")
        names = sorted(module.__all__)
        if not names:
            continue
        lines += [title, "-" * len(title), "", blurb, ""]
        shared = [n for n in names if n in top and _is_documented(getattr(module, n))]
        own = [n for n in names if n not in top and _is_documented(getattr(module, n))]
        if shared:
            lines += _autosummary("skboostrange", shared)
        if own:
            if shared:
                lines += [f"In ``skboostrange.{sub}`` only:", ""]
            lines += _autosummary(f"skboostrange.{sub}", own)
        data = [n for n in names if not _is_documented(getattr(module, n))]
        if data:
            lines += [f"Constants (``skboostrange.{sub}``): "
                      + ", ".join(f"``{n}``" for n in data), ""]
    covered = set()
    for sub, _, _ in SECTIONS:
        covered |= set(importlib.import_module(f"skboostrange.{sub}").__all__)
    rest = sorted(n for n in top - covered if _is_documented(getattr(skboostrange, n)))
    if rest:
        title = "Detections and place labels"
        lines += [title, "-" * len(title), "",
                  "From trained models to robot output.", ""]
        lines += _autosummary("skboostrange", rest)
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
