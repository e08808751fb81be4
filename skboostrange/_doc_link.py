"""Links from the HTML representation of the estimators to their documentation pages."""

import sys

__all__ = ["DOCS_URL", "DocLinkMixin"]

#: The published documentation, also ``[project.urls] Documentation`` in pyproject.toml.
DOCS_URL = "https://skboostrange.readthedocs.io/en/stable/"


class DocLinkMixin:
    """Make scikit-learn's HTML diagram link a class to its page of the API reference.

    The API reference (``docs/conf.py``) gives every public class one page under
    ``generated/``, named by the path it is documented at: ``skboostrange.<Name>`` for
    the names of the top-level package, ``skboostrange.<subpackage>.<Name>`` for the
    others.
    """

    _doc_link_module = "skboostrange"
    _doc_link_template = DOCS_URL + "generated/{page}.html"

    def _doc_link_url_param_generator(self):
        cls = type(self)
        top = sys.modules["skboostrange"]
        if getattr(top, cls.__name__, None) is cls and cls.__name__ in top.__all__:
            return {"page": f"skboostrange.{cls.__name__}"}
        public = []
        for part in cls.__module__.split("."):
            if part.startswith("_"):
                break
            public.append(part)
        return {"page": ".".join(public + [cls.__name__])}
