"""Safe loading of model files: only skboostrange, sklearn and numpy types are trusted."""

import io
import json

import numpy as np
import pytest

skops_io = pytest.importorskip("skops.io")

from sklearn.linear_model import LogisticRegression  # noqa: E402
from sklearn.preprocessing import FunctionTransformer  # noqa: E402
from sklearn.pipeline import make_pipeline  # noqa: E402

from skboostrange import StumpAdaBoost  # noqa: E402
from skboostrange.pretrained import available_pretrained, load_model, load_pretrained  # noqa: E402


def test_round_trip_of_a_trusted_model(tmp_path):
    rng = np.random.default_rng(0)
    X = rng.normal(size=(60, 3))
    y = (X[:, 0] > 0).astype(int)
    model = make_pipeline(StumpAdaBoost(n_estimators=5)).fit(X, y)
    path = tmp_path / "m.skops"
    skops_io.dump(model, path)
    back = load_model(path)
    np.testing.assert_array_equal(back.decision_function(X), model.decision_function(X))


def test_a_foreign_type_is_refused_with_the_file_name(tmp_path):
    X = np.arange(6.0).reshape(3, 2)
    # json.dumps would run on load-and-use: a function outside the trusted packages
    model = make_pipeline(FunctionTransformer(json.dumps), LogisticRegression())
    path = tmp_path / "foreign.skops"
    skops_io.dump(model, path)
    assert "json.dumps" in skops_io.get_untrusted_types(file=path)
    with pytest.raises(ValueError, match=r"foreign\.skops.*json\.dumps"):
        load_model(path)
    # the same pipeline with a numpy function is trusted
    model = make_pipeline(FunctionTransformer(np.sqrt), LogisticRegression())
    model.fit(X, [0, 1, 1])
    skops_io.dump(model, path)
    np.testing.assert_array_equal(load_model(path).predict(X), model.predict(X))


@pytest.mark.parametrize("content", [b"", b"not a zip file", b"PK\x03\x04garbage"])
def test_damaged_files_name_the_file(tmp_path, content):
    path = tmp_path / "bad.skops"
    path.write_bytes(content)
    with pytest.raises(ValueError, match="bad.skops"):
        load_model(path)


def test_missing_file_and_unknown_name():
    with pytest.raises(ValueError, match="does not exist"):
        load_model("no/such/model.skops")
    with pytest.raises(ValueError, match="unknown pretrained model 'nope'"):
        load_pretrained("nope")
    assert isinstance(available_pretrained(), list)


def test_trainers_writer_records_the_table_and_loads_back(tmp_path):
    import pandas as pd

    from skboostrange.pretrained._common import write

    rng = np.random.default_rng(1)
    X = rng.normal(size=(40, 2))
    y = (X[:, 1] > 0).astype(int)
    model = StumpAdaBoost(n_estimators=3).fit(X, y)
    table = pd.DataFrame({"accuracy": [0.5, np.nan]}, index=["a", "mean"])
    path = write(tmp_path / "new", "m", model, table, {"n": 2}, {"config": {"k": 1}})
    assert path == tmp_path / "new" / "m.skops"
    np.testing.assert_array_equal(load_model(path).predict(X), model.predict(X))
    record = json.loads((tmp_path / "new" / "m.json").read_text())
    assert record == {"validation": {"a": {"accuracy": 0.5}, "mean": {"accuracy": None}},
                      "subset": {"n": 2}, "config": {"k": 1}}


def test_reproducible_dump_depends_on_the_model_only(tmp_path):
    import copy
    import zipfile

    from skboostrange.pretrained._common import dump_reproducible

    rng = np.random.default_rng(2)
    X = rng.normal(size=(80, 3))
    y = (X[:, 0] + X[:, 2] > 0).astype(int)
    shared = StumpAdaBoost(n_estimators=4).fit(X, y)
    # one fitted object reached twice: skops marks it by id, and it must stay shared
    model = make_pipeline(FunctionTransformer(np.tanh), StumpAdaBoost(n_estimators=6))
    model.fit(X, y)
    model.extra_ = [shared, shared]
    a, b = tmp_path / "a.skops", tmp_path / "b.skops"
    dump_reproducible(model, a)
    dump_reproducible(copy.deepcopy(model), b)   # other objects, other ids
    assert a.read_bytes() == b.read_bytes()
    plain = tmp_path / "plain.skops"
    skops_io.dump(model, plain)
    assert plain.read_bytes() != a.read_bytes()  # what the renumbering is for
    back = load_model(a)
    np.testing.assert_array_equal(back.decision_function(X), model.decision_function(X))
    assert back.extra_[0] is back.extra_[1]
    np.testing.assert_array_equal(back.extra_[0].predict(X), shared.predict(X))
    assert all(i.date_time == (1980, 1, 1, 0, 0, 0) and i.compress_type == zipfile.ZIP_DEFLATED
               for i in zipfile.ZipFile(a).infolist())
    # a changed model gives another file
    model.steps[1][1].estimator_weights_ = model.steps[1][1].estimator_weights_ * 2
    dump_reproducible(model, b)
    assert a.read_bytes() != b.read_bytes()


@pytest.mark.parametrize("name", ["people", "people_fast", "places", "places180", "leader"])
def test_shipped_files_are_deflated_and_load_as_they_dump(name):
    # the files are what dump_reproducible writes: deflated members, fixed times
    import zipfile
    from importlib import resources

    path = resources.files("skboostrange.pretrained") / f"{name}.skops"
    infos = zipfile.ZipFile(io.BytesIO(path.read_bytes())).infolist()
    assert {i.compress_type for i in infos} == {zipfile.ZIP_DEFLATED}
    assert {i.date_time for i in infos} == {(1980, 1, 1, 0, 0, 0)}
