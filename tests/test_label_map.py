"""label_map: every free cell labelled, from the nearest cast cell."""

import numpy as np
import pytest
from sklearn.base import BaseEstimator, ClassifierMixin

from skboostrange.labelling import IPA_LABEL_VALUES, label_map
from skboostrange.maps import LabelledMap


class MeanRangeClassifier(ClassifierMixin, BaseEstimator):
    """Corridor when the mean range is above a threshold, else room (a test double)."""

    def __init__(self, threshold=1.0):
        self.threshold = threshold

    def fit(self, X, y=None):
        X = np.asarray(getattr(X, "ranges", X))
        self.n_features_in_ = X.shape[1]
        self.classes_ = np.array(["corridor", "room"], dtype=object)
        return self

    def predict(self, X):
        X = np.asarray(getattr(X, "ranges", X), dtype=float)  # an array or LaserScans
        return np.where(X.mean(axis=1) > self.threshold, "corridor", "room")


@pytest.fixture
def grid():
    occ = np.ones((41, 63), dtype=np.uint8)
    occ[1:-1, 1:30] = 0          # a room
    occ[1:-1, 32:-1] = 0         # a second room behind a wall
    occ[20:23, 30:32] = 0        # joined through a gap
    occ[5:9, 5:9] = 1            # furniture
    return LabelledMap(occ, resolution=0.1)


def _scan_classes(grid, model, rows, cols):
    x, y = grid.cell_to_world(rows, cols)
    scans = grid.simulate_scans(np.column_stack([x, y]), n_beams=model.n_features_in_)
    return model.predict(np.asarray(getattr(scans, "ranges", scans)))


def test_stride_one_is_a_scan_per_cell(grid):
    model = MeanRangeClassifier(1.2).fit(np.zeros((1, 24)))
    image = label_map(grid, model, stride=1)
    rows, cols = np.nonzero(grid.free)
    expected = np.vectorize(IPA_LABEL_VALUES.get)(_scan_classes(grid, model, rows, cols))
    np.testing.assert_array_equal(image[rows, cols], expected)
    assert (image[~grid.free] == 0).all()
    assert set(np.unique(image[grid.free])) == {77, 115}  # the threshold splits the map


def test_fill_from_the_nearest_cast_cell(grid):
    model = MeanRangeClassifier(1.2).fit(np.zeros((1, 24)))
    image, cast = label_map(grid, model, stride=4, return_classes=True)
    assert (image[grid.free] > 0).all() and (image[~grid.free] == 0).all()
    cr, cc = cast["row"].to_numpy(), cast["col"].to_numpy()
    assert grid.free[cr, cc].all()
    # the cast cells carry their own scan's class
    np.testing.assert_array_equal(cast["label"].to_numpy(),
                                  _scan_classes(grid, model, cr, cc))
    codes = np.vectorize(IPA_LABEL_VALUES.get)(cast["label"].to_numpy())
    # brute force nearest cast cell, where it is unique
    rows, cols = np.nonzero(grid.free)
    d2 = (rows[:, None] - cr[None]) ** 2 + (cols[:, None] - cc[None]) ** 2
    order = np.sort(d2, axis=1)
    unique = order[:, 0] < order[:, 1]
    nearest = np.argmin(d2, axis=1)
    np.testing.assert_array_equal(image[rows, cols][unique], codes[nearest][unique])


def test_piece_without_stride_cell_is_cast():
    occ = np.ones((30, 30), dtype=np.uint8)
    occ[1:9, 1:29] = 0           # holds stride cells (row 4, 8; col 4, 8, ...)
    occ[13:15, 13:15] = 0        # a closet between the stride lines (rows/cols 12, 16)
    grid = LabelledMap(occ, resolution=0.1)
    model = MeanRangeClassifier(0.15).fit(np.zeros((1, 12)))
    image, cast = label_map(grid, model, stride=4, return_classes=True)
    assert ((cast["row"] >= 13) & (cast["row"] < 15)).any()
    # the closet's own scans are short: room, while the big room's are corridor
    assert (image[13:15, 13:15] == 77).all()
    assert (image[1:9, 1:29] == 115).all()


def test_class_values_and_errors(grid):
    model = MeanRangeClassifier(1.2).fit(np.zeros((1, 24)))
    image = label_map(grid, model, stride=3, class_values={"room": 1, "corridor": 2})
    assert set(np.unique(image)) <= {0, 1, 2}
    with pytest.raises(ValueError, match="class_values"):
        label_map(grid, model, stride=3, class_values={"room": 1})
    with pytest.raises(ValueError, match="stride"):
        label_map(grid, model, stride=0)
    with pytest.raises(ValueError, match="class_values"):
        label_map(grid, model, class_values={"room": 300, "corridor": 2})


def test_batches_do_not_change_the_result(grid):
    model = MeanRangeClassifier(1.2).fit(np.zeros((1, 24)))
    a = label_map(grid, model, stride=2)
    b = label_map(grid, model, stride=2, batch_size=7)
    np.testing.assert_array_equal(a, b)


def test_threads_do_not_change_the_result(grid):
    # with n_jobs the batches are classified in parts side by side
    from skboostrange import labelling

    model = MeanRangeClassifier(1.2).fit(np.zeros((1, 24)))
    calls = []
    original = model.predict
    model.predict = lambda X: calls.append(len(X)) or original(X)
    one = label_map(grid, model, stride=1, n_jobs=1)
    assert len(calls) == 1
    calls.clear()
    two = label_map(grid, model, stride=1, n_jobs=2)
    np.testing.assert_array_equal(one, two)
    assert len(calls) == 2 and sum(calls) == int(grid.free.sum())
    scans = grid.simulate_scans(np.zeros((2500, 2)) + 1.0, n_beams=24)
    np.testing.assert_array_equal(labelling._predict_in_threads(model, scans, 3),
                                  original(scans))


def test_verbose_reports_every_batch(grid, caplog):
    import logging

    model = MeanRangeClassifier(1.2).fit(np.zeros((1, 24)))
    with caplog.at_level(logging.INFO, logger="skboostrange.labelling"):
        label_map(grid, model, stride=1, batch_size=1000, verbose=1)
    lines = [r.getMessage() for r in caplog.records if r.name == "skboostrange.labelling"]
    n = int(grid.free.sum())
    assert len(lines) == -(-n // 1000)
    assert lines[-1].startswith("[label_map") and f"{n:,} of {n:,} scans" in lines[-1]
    caplog.clear()
    with caplog.at_level(logging.INFO, logger="skboostrange.labelling"):
        label_map(grid, model, stride=1, batch_size=1000)
    assert not [r for r in caplog.records if r.name == "skboostrange.labelling"]


def test_a_people_or_leader_model_is_named(grid):
    from skboostrange.pretrained import load_pretrained
    from skboostrange.pretrained._load import task_of

    for name, task in (("people", "people"), ("people_fast", "people"),
                       ("leader", "leader")):
        model = load_pretrained(name)
        assert task_of(model) == task
        with pytest.raises(ValueError, match=f"model is a {task} model; label_map takes "
                                             "a place model"):
            label_map(grid, model)
    assert task_of(load_pretrained("places180")) == "place"
    assert task_of(MeanRangeClassifier()) is None   # any other model is taken as it is


def test_a_front_half_model_is_refused(grid):
    # the cells have no heading: a model of the front half would read the
    # full-circle scans as half scans
    from skboostrange.pretrained import load_pretrained

    for model in ("places180", load_pretrained("places180")):
        with pytest.raises(ValueError, match="model sees 180 degrees.*full-circle place "
                                             "model such as the shipped 'places'"):
            label_map(grid, model)


def test_model_by_name_or_file_equals_the_estimator(grid, tmp_path, monkeypatch):
    from skboostrange.pretrained import _load, load_pretrained

    model = load_pretrained("places")
    expected = label_map(grid, model, stride=4)
    path = tmp_path / "mine.skops"
    path.write_bytes((_load.resources.files("skboostrange.pretrained")
                      / "places.skops").read_bytes())
    np.testing.assert_array_equal(label_map(grid, str(path), stride=4), expected)
    # the shipped name and None are loaded once per process, then reused
    monkeypatch.setattr(_load, "_loaded", {})
    np.testing.assert_array_equal(label_map(grid, "places", stride=4), expected)
    cached = _load._loaded["places"]
    np.testing.assert_array_equal(label_map(grid, stride=4), expected)
    assert _load._loaded == {"places": cached}
    with pytest.raises(ValueError, match="neither a model file nor a shipped place model"):
        label_map(grid, "plaices")
