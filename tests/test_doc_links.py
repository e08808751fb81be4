"""The HTML diagram links every public estimator and transformer to its API page."""

import inspect
from pathlib import Path

import pytest
from sklearn.base import BaseEstimator
from sklearn.pipeline import make_pipeline
from sklearn.utils import estimator_html_repr

import skboostrange
from skboostrange._doc_link import DOCS_URL, DocLinkMixin

PYPROJECT = Path(__file__).resolve().parents[1] / "pyproject.toml"
PUBLIC = sorted(
    (getattr(skboostrange, name) for name in skboostrange.__all__
     if inspect.isclass(getattr(skboostrange, name))
     and issubclass(getattr(skboostrange, name), BaseEstimator)),
    key=lambda cls: cls.__name__,
)


def test_every_estimator_and_transformer_is_covered():
    names = {cls.__name__ for cls in PUBLIC}
    assert {"StumpAdaBoost", "ViolaJonesBoost", "SequentialDecisionList", "AdaBoostM2",
            "SegmentFeatures", "PlaceScanFeatures", "LeaderTrackFeatures"} <= names


@pytest.mark.parametrize("cls", PUBLIC, ids=lambda c: c.__name__)
def test_doc_link_is_the_class_page(cls):
    est = cls()
    assert est._doc_link_module == "skboostrange"
    expected = ("https://skboostrange.readthedocs.io/en/stable/generated/"
                f"skboostrange.{cls.__name__}.html")
    assert est._get_doc_link() == expected
    # the page autosummary writes for a top-level name in docs/api.rst
    assert est._get_doc_link().removeprefix(DOCS_URL) == \
        f"generated/skboostrange.{cls.__name__}.html"


def test_a_class_outside_the_top_level_links_to_its_subpackage_page():
    from skboostrange.ensemble._base import BaseStumpBoosting

    class Local(DocLinkMixin, BaseEstimator):
        pass

    Local.__module__ = "skboostrange.features._segment"
    assert Local()._get_doc_link() == \
        DOCS_URL + "generated/skboostrange.features.Local.html"
    assert issubclass(BaseStumpBoosting, DocLinkMixin)


def test_a_subclass_in_another_package_gets_no_link():
    class Outside(skboostrange.StumpAdaBoost):
        pass

    Outside.__module__ = "my_robot.models"
    assert Outside()._get_doc_link() == ""


def test_template_uses_the_documentation_url_of_the_project():
    tomllib = pytest.importorskip("tomllib", reason="tomllib is in Python 3.11+")
    urls = tomllib.loads(PYPROJECT.read_text())["project"]["urls"]
    assert set(urls) == {"Homepage", "Documentation", "Source", "Changelog"}
    assert urls["Documentation"] == DOCS_URL
    template = skboostrange.StumpAdaBoost._doc_link_template
    assert template.startswith(urls["Documentation"])
    assert urls["Homepage"] == "https://github.com/skboostrange/skboostrange"


def test_html_repr_of_a_pipeline_carries_the_links():
    pipe = make_pipeline(skboostrange.SegmentFeatures(), skboostrange.StumpAdaBoost())
    html = estimator_html_repr(pipe)
    for cls in (skboostrange.SegmentFeatures, skboostrange.StumpAdaBoost):
        assert f'href="{cls()._get_doc_link()}"' in html
