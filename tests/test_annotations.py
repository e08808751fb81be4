"""The public API is annotated: every function of ``skboostrange.__all__`` and the
constructors and fit / predict / transform methods of its classes."""

import inspect
import typing

import pytest

import skboostrange

METHODS = ("__init__", "fit", "predict", "predict_proba", "predict_log_proba",
           "decision_function", "transform", "update")


def _public_callables():
    out = []
    for name in sorted(skboostrange.__all__):
        obj = getattr(skboostrange, name)
        if not inspect.isclass(obj):
            out.append((name, obj))
            continue
        for method in METHODS:
            for base in obj.__mro__:  # the first definition, if it is the library's
                if method in base.__dict__:
                    if base.__module__.startswith("skboostrange"):
                        out.append((f"{name}.{method}", base.__dict__[method]))
                    break
    return out


CALLABLES = _public_callables()


def test_the_api_is_found():
    names = {n for n, _ in CALLABLES}
    assert {"read_rosbag", "StumpAdaBoost.__init__", "StumpAdaBoost.fit",
            "SegmentFeatures.transform", "SequentialDecisionList.predict"} <= names
    assert len(CALLABLES) > 50


@pytest.mark.parametrize("func", [f for _, f in CALLABLES],
                         ids=[n for n, _ in CALLABLES])
def test_every_parameter_and_the_return_are_annotated(func):
    sig = inspect.signature(func)
    missing = [n for n, p in sig.parameters.items()
               if n != "self" and p.annotation is inspect.Parameter.empty]
    assert missing == []
    assert sig.return_annotation is not inspect.Signature.empty
    # the annotations name things the module can resolve
    hints = typing.get_type_hints(func)
    assert set(hints) == {n for n in sig.parameters if n != "self"} | {"return"}


def test_array_inputs_take_array_likes():
    from numpy.typing import ArrayLike

    hints = typing.get_type_hints(skboostrange.StumpAdaBoost.fit)
    assert hints["X"] == ArrayLike and hints["y"] == ArrayLike
    init = typing.get_type_hints(skboostrange.StumpAdaBoost.__init__)
    assert init["return"] is type(None)
