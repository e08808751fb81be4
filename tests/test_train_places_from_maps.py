"""train_from_maps and ``skboostrange train-places``: the shipped place configuration
trained with a user's own labelled maps, each held out in turn first."""

import numpy as np
import pandas as pd
import pytest

from skboostrange import LaserScans, classify_places, make_floor_plan
from skboostrange.cli import main
from skboostrange.pretrained import _places_common as common
from skboostrange.pretrained import load_model
from skboostrange.pretrained._train_places import CONFIG, train_from_maps

SMALL = dict(n_plans=1, n_estimators=4)


@pytest.fixture(scope="module")
def two_maps():
    return {"east": make_floor_plan(n_rooms=3, random_state=1),
            "west": make_floor_plan(n_rooms=4, random_state=2)}


@pytest.fixture(scope="module")
def trained(two_maps, tmp_path_factory):
    out = tmp_path_factory.mktemp("tfm") / "mine.skops"
    table, model = train_from_maps(two_maps, out=out, **SMALL)
    return table, model, out


def _n_scans(grid):
    return len(grid.sample_poses("stride", stride=common.real_stride(CONFIG, grid)))


def test_every_map_is_held_out_once(two_maps, trained):
    table, _, _ = trained
    assert table.index.tolist() == ["east", "west", "mean", "worst"]
    n = {k: _n_scans(g) for k, g in two_maps.items()}
    # a map's scans every 0.3 m are its test set, and out of its fold's training set
    assert table.loc["east", "n_test"] == n["east"] and table.loc["west", "n_test"] == n["west"]
    assert table.loc["east", "n_train"] - table.loc["west", "n_train"] == n["west"] - n["east"]
    for col in ("accuracy", "balanced_accuracy_perturbed", "accuracy_people"):
        per_map = table.loc[["east", "west"], col]
        assert table.loc["mean", col] == pytest.approx(per_map.mean())
        assert table.loc["worst", col] == per_map.min()
        assert ((per_map > 0) & (per_map <= 1)).all()


def test_the_stride_is_in_metres(two_maps):
    grid = two_maps["east"]
    assert common.real_stride(CONFIG, grid) == round(0.3 / grid.resolution)
    fine = type(grid)(np.repeat(np.repeat(grid.occupancy, 2, 0), 2, 1),
                      resolution=grid.resolution / 2)
    assert common.real_stride(CONFIG, fine) == 2 * common.real_stride(CONFIG, grid)


def test_the_file_is_the_model_and_reproducible(two_maps, trained, tmp_path):
    _, model, out = trained
    scans = two_maps["east"].labelled_scans(stride=15)
    loaded = load_model(out)
    np.testing.assert_array_equal(loaded.predict(scans), model.predict(scans))
    # fitted on the map too: it knows the map better than the fold that did not see it
    fitted_acc = np.mean(model.predict(scans) == scans.labels)
    assert fitted_acc >= 0.9
    again = tmp_path / "again.skops"
    train_from_maps(two_maps, out=again, **SMALL)
    assert again.read_bytes() == out.read_bytes()
    # classify_places takes the file as the model
    got = classify_places(scans[:5], out)
    np.testing.assert_array_equal(got["label"], model.predict(scans[:5]))


def test_a_front_laser_model(two_maps):
    _, model = train_from_maps({"east": two_maps["east"]}, field_of_view="front", **SMALL)
    features = model.steps[0][1]
    assert features.field_of_view == pytest.approx(np.pi)
    assert features.angle_min == pytest.approx(-np.pi / 2)
    assert features.fill_dropouts == CONFIG["fill_dropouts"]
    # a 270-degree lidar goes through classify_places to its front half
    scans = two_maps["east"].labelled_scans(stride=25, n_beams=720)
    part = LaserScans(scans.ranges[:, 90:630], angle_min=-0.75 * np.pi,
                      angle_increment=np.pi / 360, range_max=30.0)
    got = classify_places(part, model)
    np.testing.assert_array_equal(got["label"], model.predict(part.ranges[:, 90:450]))


def test_ipa_maps_join_training_but_are_not_held_out(two_maps, monkeypatch):
    extra = make_floor_plan(n_rooms=2, random_state=7)
    monkeypatch.setattr(common, "ipa_maps", lambda home: {"Fr52": extra})
    table, _ = train_from_maps({"east": two_maps["east"]}, data_home="somewhere", **SMALL)
    assert table.index.tolist() == ["east", "mean", "worst"]
    alone, _ = train_from_maps({"east": two_maps["east"]}, **SMALL)
    assert table.loc["east", "n_train"] - alone.loc["east", "n_train"] == _n_scans(extra)
    with pytest.raises(ValueError, match="taken by the ipa maps"):
        train_from_maps({"Fr52": two_maps["east"]}, data_home="somewhere", **SMALL)


@pytest.mark.parametrize("kwargs, match", [
    (dict(maps={}), "at least one labelled map"),
    (dict(maps={"a": "map.yaml"}), "must be a LabelledMap"),
    (dict(maps={"generated01": None}), "taken by the generated"),
    (dict(field_of_view="half"), "field_of_view"),
    (dict(n_plans=-1), "n_plans"),
    (dict(n_estimators=0), "n_estimators"),
    (dict(n_estimators=2.5), "n_estimators"),
    (dict(n_plans=0), "leaves no building to train on"),
])
def test_bad_arguments_are_named(two_maps, kwargs, match):
    kwargs = {"maps": {"east": two_maps["east"]}, **kwargs}
    if kwargs["maps"] == {"generated01": None}:
        kwargs["maps"] = {"generated01": two_maps["east"]}
    with pytest.raises((ValueError, TypeError), match=match):
        train_from_maps(**kwargs)


def test_a_map_without_labels(two_maps):
    bare = type(two_maps["east"])(two_maps["east"].occupancy, resolution=0.05)
    with pytest.raises(ValueError, match=r"maps\['bare'\] has no labelled free cell"):
        train_from_maps({"bare": bare}, **SMALL)


def test_the_command_line(two_maps, tmp_path, capsys):
    for name, grid in two_maps.items():
        grid.save(tmp_path, name)
    out = tmp_path / "mine.skops"
    # a YAML written by LabelledMap.save names its labels; the other one is explicit
    code = main(["train-places", "--map", str(tmp_path / "east.yaml"),
                 "--map", str(tmp_path / "west.yaml"), str(tmp_path / "west_labels.pgm"),
                 "--n-plans", "1", "--n-estimators", "4", "--out", str(out)])
    stdout, stderr = capsys.readouterr()
    assert code == 0, stderr
    ref, _ = train_from_maps(two_maps, **SMALL)
    assert "| east " in stdout and "| west " in stdout
    assert f"{ref.loc['mean', 'accuracy']:.3f}" in stdout
    assert "train-places: features of" in stderr      # progress unless -q
    assert load_model(out).predict(two_maps["east"].labelled_scans(stride=30)).size
    for argv, match in (
            (["--map", str(tmp_path / "east.yaml"), "a", "b"], "takes a map and its label"),
            (["--map", str(tmp_path / "nope.yaml")], "nope.yaml"),
            (["--map", str(tmp_path / "east.yaml"), "--n-plans", "0"], "no building"),
    ):
        code = main(["train-places", *argv, "--out", str(tmp_path / "x.skops"), "-q"])
        err = capsys.readouterr().err.strip().splitlines()
        assert code == 2 and len(err) == 1 and match in err[0], err
    pd.testing.assert_frame_equal(ref, train_from_maps(two_maps, **SMALL)[0])


# balanced accuracy of the rooms-only map: sklearn warns that it predicts other classes
@pytest.mark.filterwarnings("ignore:y_pred contains classes not in y_true")
def test_every_fold_needs_two_classes(two_maps):
    grid = two_maps["east"]
    rooms = type(grid)(grid.occupancy, resolution=grid.resolution,
                       labels=np.where(grid.labels >= 0, list(grid.classes).index("room"),
                                       -1), classes=grid.classes)
    with pytest.raises(ValueError, match=r"with 'west' held out the other maps hold only "
                                         r"the classes \['room'\]"):
        train_from_maps({"rooms": rooms, "west": two_maps["west"]}, n_plans=0,
                        n_estimators=2)
    # with generated buildings every fold sees all three classes
    table, _ = train_from_maps({"rooms": rooms, "west": two_maps["west"]}, **SMALL)
    assert table.loc["rooms", "accuracy"] <= 1
