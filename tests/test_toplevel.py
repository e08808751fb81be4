"""The package's layout: what the top level exports, what it imports, who imports what."""

import ast
import importlib
import inspect
import subprocess
import sys
from pathlib import Path

import pytest

import skboostrange

PACKAGE = Path(skboostrange.__file__).parent
SUBPACKAGES = ["datasets", "ensemble", "features", "maps", "scans", "experiments", "pretrained"]


def test_import_loads_neither_experiments_nor_plotting_nor_matplotlib():
    code = (
        "import sys, skboostrange\n"
        "bad = sorted(m for m in sys.modules if m.startswith(("
        "'skboostrange.experiments', 'skboostrange.plotting', 'matplotlib')))\n"
        "print(bad)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=PACKAGE.parent, check=True)
    assert out.stdout.strip() == "[]"


def test_lazy_submodules_load_on_first_use():
    code = (
        "import sys, skboostrange\n"
        "assert 'skboostrange.plotting' not in sys.modules\n"
        "f = skboostrange.plotting.plot_place_map\n"
        "assert 'skboostrange.plotting' in sys.modules\n"
        "assert 'matplotlib' not in sys.modules  # only a call imports it\n"
        "r = skboostrange.experiments.run_places_experiment\n"
        "print('ok')\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=PACKAGE.parent)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "ok"
    assert {"experiments", "plotting"} <= set(dir(skboostrange))


def test_all_is_explicit_and_every_name_resolves():
    names = skboostrange.__all__
    assert len(names) == len(set(names))
    for name in names:
        obj = getattr(skboostrange, name)
        # each top-level name is the subpackage's object, listed in its __all__
        home = obj.__module__.split(".")[1]
        assert name in importlib.import_module(f"skboostrange.{home}").__all__, name
    # the experiments, their helpers and the constants live in their subpackages
    for name in ("run_people_experiment", "heuristic_people_detector",
                 "IPA_CLASS_VALUES", "plot_place_map", "ExperimentReport"):
        assert name not in names


def test_all_covers_the_user_facing_classes():
    from sklearn.base import BaseEstimator

    public = set(skboostrange.__all__)
    for sub in ("ensemble", "features"):
        module = importlib.import_module(f"skboostrange.{sub}")
        for name in module.__all__:
            obj = getattr(module, name)
            if inspect.isclass(obj) and issubclass(obj, BaseEstimator):
                assert name in public, name
    assert {"LaserScans", "Segments", "LabelledMap"} <= public
    assert {n for n in dir(skboostrange.datasets) if n.startswith(("make_", "load_"))} <= public


@pytest.mark.parametrize("path", sorted(PACKAGE.rglob("__init__.py")),
                         ids=lambda p: str(p.relative_to(PACKAGE.parent)))
def test_no_star_imports(path):
    tree = ast.parse(path.read_text())
    stars = [node.module for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)
             and any(alias.name == "*" for alias in node.names)]
    assert stars == []


def test_moved_top_level_names_warn_and_resolve():
    from skboostrange.experiments import run_people_experiment
    from skboostrange.maps import IPA_CLASS_VALUES

    with pytest.warns(FutureWarning, match="skboostrange.experiments"):
        assert skboostrange.run_people_experiment is run_people_experiment
    with pytest.warns(FutureWarning, match="skboostrange.maps"):
        assert skboostrange.IPA_CLASS_VALUES is IPA_CLASS_VALUES
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        skboostrange.nope


def _imports(path):
    """(module, names, inside_a_function) of every skboostrange import in ``path``."""
    tree = ast.parse(path.read_text())
    found = []

    def visit(node, in_function):
        for child in ast.iter_child_nodes(node):
            inner = in_function or isinstance(child, (ast.FunctionDef,
                                                      ast.AsyncFunctionDef))
            if isinstance(child, ast.ImportFrom) and child.module \
                    and child.module.split(".")[0] == "skboostrange":
                found.append((child.module, [a.name for a in child.names], in_function))
            elif isinstance(child, ast.Import):
                for alias in child.names:
                    if alias.name.split(".")[0] == "skboostrange":
                        found.append((alias.name, [], in_function))
            visit(child, inner)

    visit(tree, False)
    return found


@pytest.mark.parametrize("path", sorted((PACKAGE / "experiments").glob("*.py")),
                         ids=lambda p: p.name)
def test_experiments_use_the_public_api_only(path):
    for module, names, in_function in _imports(path):
        assert not in_function, f"{path.name}: import of {module} inside a function"
        parts = module.split(".")
        if parts[:2] == ["skboostrange", "experiments"]:
            continue  # the subpackage's own modules
        assert len(parts) == 2 and parts[1] in SUBPACKAGES + ["plotting"], module
        public = importlib.import_module(module).__all__
        for name in names:
            assert name in public, f"{path.name} imports {module}.{name}"


def test_python_m_experiments_help():
    out = subprocess.run([sys.executable, "-m", "skboostrange.experiments", "--help"],
                         capture_output=True, text=True, cwd=PACKAGE.parent)
    assert out.returncode == 0 and "--quick" in out.stdout
