"""The ``skboostrange`` command: output equal to the library calls, one-line errors."""

import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from skboostrange import (
    LaserScans,
    PeopleDetector,
    detect_people,
    make_floor_plan,
    make_people_scans,
    read_rosbag,
    write_scan_csv,
)
from skboostrange.cli import main
from skboostrange.cli._main import iter_input_scans

pytest.importorskip("rosbags")


def _run(argv, capsys):
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture(scope="module")
def demo_bag(shared_data):
    return shared_data / "people" / "leg_tracker" / "demo_stationary_simple_environment.bag"


@pytest.mark.parametrize("cmd", [[], ["experiments"], ["detect"], ["places"], ["train-places"],
                                 ["train-people"], ["label-map"]])
def test_help_of_every_subcommand(cmd, capsys):
    with pytest.raises(SystemExit) as exc:
        main([*cmd, "--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert out.startswith("usage: skboostrange")


def test_detect_on_a_bag_equals_detect_people(demo_bag, tmp_path, capsys):
    out = tmp_path / "det.csv"
    code, _, err = _run(["detect", str(demo_bag), "--out", str(out), "--batch-size",
                         "300"], capsys)
    assert code == 0, err
    assert "scans/s" in err and str(out) in err
    got = pd.read_csv(out)
    assert list(got.columns) == ["scan", "time", "x", "y", "score"]
    scans = read_rosbag(demo_bag, annotation_topic=None)
    ref = detect_people(scans)  # one batch: the previous scan is carried the same way
    assert len(got) == len(ref) > 0
    np.testing.assert_array_equal(got["scan"], ref["scan"])
    for c in ("time", "x", "y", "score"):
        np.testing.assert_array_equal(got[c].to_numpy(), ref[c].to_numpy())
    assert got["scan"].max() < scans.n_scans
    # exact in the fewest digits that are (0.1 stays 0.1, not 0.10000000000000001)
    rows = [line.split(",") for line in out.read_text().splitlines()[1:]]
    assert all(repr(float(v)) == v for row in rows for v in row[1:])


def test_detect_parquet_and_csv_agree(demo_bag, tmp_path, capsys):
    pytest.importorskip("pyarrow")
    a, b = tmp_path / "d.csv", tmp_path / "d.parquet"
    assert _run(["detect", str(demo_bag), "--out", str(a), "-q"], capsys)[0] == 0
    code, _, err = _run(["detect", str(demo_bag), "--out", str(b), "-q"], capsys)
    assert code == 0 and err == ""  # -q: no progress, no summary
    pd.testing.assert_frame_equal(pd.read_csv(a), pd.read_parquet(b), check_exact=True)


def _scan_csv(tmp_path):
    """Twelve simulated scans and the scan CSV file that holds them."""
    scans = make_people_scans(n_scans=12, n_sequences=1, random_state=3)
    path = tmp_path / "scans.csv"
    with pytest.warns(UserWarning, match="annotations are not written"):
        write_scan_csv(scans, path)
    return scans, path


def test_detect_with_the_fast_model_by_name(tmp_path, capsys):
    scans, path = _scan_csv(tmp_path)
    out = tmp_path / "det.csv"
    assert _run(["detect", str(path), "--out", str(out), "--model", "people_fast", "-q"],
                capsys)[0] == 0
    got = pd.read_csv(out)
    ref = PeopleDetector("people_fast").update(scans)
    assert len(got) == len(ref) > 0
    np.testing.assert_allclose(got[["x", "y", "score"]], ref[["x", "y", "score"]])


def test_detect_on_csv_and_empty_input(tmp_path, capsys):
    scans, path = _scan_csv(tmp_path)
    out = tmp_path / "det.csv"
    assert _run(["detect", str(path), "--out", str(out), "--threshold", "0.5"],
                capsys)[0] == 0
    got = pd.read_csv(out)
    ref = PeopleDetector(threshold=0.5).update(scans)
    np.testing.assert_allclose(got[["x", "y", "score"]], ref[["x", "y", "score"]])
    # the highest threshold there is: only scores of 1 (often none), header first
    assert _run(["detect", str(path), "--out", str(out), "--threshold", "1"],
                capsys)[0] == 0
    assert out.read_text().startswith("scan,time,x,y,score\n")
    assert (pd.read_csv(out)["score"] == 1).all()
    # a threshold no probability reaches is refused, not an empty file
    out.unlink()
    code, _, err = _run(["detect", str(path), "--out", str(out), "--threshold", "2"],
                        capsys)
    assert code == 2 and "threshold must be in [0, 1]" in err and not out.exists()


def test_detect_thins_a_fine_lidar_as_the_detector_does(tmp_path, capsys):
    # 2160 beams over 270 degrees (0.125 degrees): auto takes every 2nd beam
    scans = make_people_scans(n_scans=6, n_sequences=1, n_beams=2160,
                              fov=np.radians(270.0), range_max=12.0, random_state=3)
    path = tmp_path / "fine.csv"
    with pytest.warns(UserWarning, match="annotations are not written"):
        write_scan_csv(scans, path)
    read = next(iter_input_scans(path))
    for extra, step in (([], "auto"), (["--beam-step", "1"], 1), (["--beam-step", "3"], 3)):
        out = tmp_path / "det.csv"
        assert _run(["detect", str(path), "--out", str(out), "-q", "--threshold", "0.3"]
                    + extra, capsys)[0] == 0
        got = pd.read_csv(out)
        ref = PeopleDetector(threshold=0.3, beam_step=step).update(read)
        assert len(got) == len(ref) > 0
        np.testing.assert_allclose(got[["x", "y", "score"]], ref[["x", "y", "score"]])
    assert len(pd.read_csv(tmp_path / "det.csv")) != len(
        PeopleDetector(threshold=0.3, beam_step=1).update(read))


@pytest.mark.parametrize("args, match", [
    (["detect", "{tmp}/missing.bag", "--out", "{tmp}/o.csv"], "missing.bag"),
    (["detect", "{tmp}/garbage.bag", "--out", "{tmp}/o.csv"], "garbage.bag"),
    (["detect", "{tmp}/notes.txt", "--out", "{tmp}/o.csv"], "cannot tell the format"),
    (["detect", "{tmp}/scans.csv", "--topic", "/scan", "--out", "{tmp}/o.csv"],
     "--topic applies to ROS bags only"),
    (["detect", "{tmp}/scans.csv", "--model", "{tmp}/bad.skops", "--out",
      "{tmp}/o.csv"], "bad.skops"),
    (["detect", "{tmp}/scans.csv", "--out", "{tmp}/no/such/dir/o.csv"], "--out"),
    (["label-map", "{tmp}/missing.yaml", "--out", "{tmp}/l.png"], "missing.yaml"),
    (["places", "{tmp}/garbage.bag", "--out", "{tmp}/o.csv"], "garbage.bag"),
    (["places", "{tmp}/scans.csv", "--model", "{tmp}/bad.skops", "--out", "{tmp}/o.csv"],
     "bad.skops"),
    (["places", "{tmp}/scans.csv", "--model", "place", "--out", "{tmp}/o.csv"],
     "neither a model file nor a shipped place model"),
    # the simulated lidar sees 270 degrees: not the full circle places needs
    (["places", "{tmp}/scans.csv", "--model", "places", "--out", "{tmp}/o.csv"],
     "unseen"),
    (["places", "{tmp}/scans.csv", "--plot", "{tmp}/p.png", "--out", "{tmp}/o.csv"],
     "has none"),
    (["places", "{tmp}/scans.csv", "--plot", "{tmp}/no/dir/p.png", "--out",
      "{tmp}/o.csv"], "--plot"),
])
def test_bad_input_is_one_line_with_exit_code_2(args, match, tmp_path, capsys):
    (tmp_path / "garbage.bag").write_bytes(b"#ROSBAG V2.0\n" + bytes(range(256)) * 4)
    (tmp_path / "notes.txt").write_text("hello")
    (tmp_path / "bad.skops").write_bytes(b"not a model")
    sim = make_people_scans(n_scans=2, n_sequences=1, random_state=0)
    write_scan_csv(LaserScans(sim.ranges, sim.angle_min, sim.angle_increment,
                              range_max=sim.range_max),
                   tmp_path / "scans.csv")
    argv = [a.format(tmp=tmp_path) for a in args]
    code, out, err = _run(argv, capsys)
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and match in lines[0], err
    assert lines[0].startswith(f"skboostrange {argv[0]}: error: ")
    assert not (tmp_path / "o.csv").exists()  # nothing partial left behind
    assert not list(tmp_path.glob(".*.partial"))


def test_bad_argument_values_exit_2(capsys):
    for argv in (["detect", "x.bag", "--out", "o.csv", "--threshold", "nan"],
                 ["detect", "x.bag", "--out", "o.csv", "--batch-size", "0"],
                 ["detect", "x.bag", "--out", "o.csv", "--beam-step", "0"],
                 ["detect", "x.bag", "--out", "o.csv", "--beam-step", "every"],
                 ["train-people", "x.bag", "--out", "m.skops", "--beam-step", "0"],
                 ["label-map", "m.yaml", "--out", "o.png", "--stride", "-1"],
                 ["places", "x.bag", "--out", "o.csv", "--min-returns", "1.5"],
                 ["places", "x.bag", "--out", "o.csv", "--min-returns", "some"],
                 ["places", "x.bag", "--out", "o.csv", "--smooth", "0"],
                 ["train-places", "--map", "m.yaml", "--out", "o.skops", "--n-plans", "-1"],
                 ["train-places", "--out", "o.skops"],
                 ["no-such-command"]):
        with pytest.raises(SystemExit) as exc:
            main(argv)
        assert exc.value.code == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "error:" in err[0]


def test_label_map_writes_the_ipa_encoding(tmp_path, capsys):
    from PIL import Image

    plan = make_floor_plan(random_state=0)
    plan.save(tmp_path, "plan")
    out = tmp_path / "labels.png"
    code, _, err = _run(["label-map", str(tmp_path / "plan.yaml"), "--out", str(out),
                         "--stride", "8"], capsys)
    assert code == 0, err
    image = np.asarray(Image.open(out))
    assert image.shape == plan.shape
    assert set(np.unique(image)) <= {0, 77, 115, 179}
    np.testing.assert_array_equal(image == 0, ~plan.free)
    # the shipped model by name is the default; a front-half one is refused
    code, _, err = _run(["label-map", str(tmp_path / "plan.yaml"), "--out",
                         str(tmp_path / "named.png"), "--stride", "8", "--model",
                         "places"], capsys)
    assert code == 0, err
    np.testing.assert_array_equal(np.asarray(Image.open(tmp_path / "named.png")), image)
    code, _, err = _run(["label-map", str(tmp_path / "plan.yaml"), "--out",
                         str(tmp_path / "front.png"), "--model", "places180"], capsys)
    assert code == 2 and "model sees 180 degrees" in err
    assert not (tmp_path / "front.png").exists()


def test_label_map_of_an_image_takes_its_resolution(tmp_path, capsys):
    from PIL import Image

    from skboostrange import label_map

    plan = make_floor_plan(resolution=0.1, random_state=0)
    plan.save(tmp_path, "plan")
    png = tmp_path / "plan.pgm"   # the map image without its YAML
    for given, resolution in (([], 0.05), (["--resolution", str(plan.resolution)],
                                           plan.resolution)):
        out = tmp_path / f"labels{resolution}.png"
        code, _, err = _run(["label-map", str(png), "--out", str(out), "--stride", "8",
                             *given], capsys)
        assert code == 0, err
        assert f"cells of {resolution:g} m" in err   # the scale used is said
        ref = label_map(type(plan)(~plan.free, resolution=resolution), stride=8)
        np.testing.assert_array_equal(np.asarray(Image.open(out)), ref)
    # the scale matters: the same image read at 0.05 m per pixel is labelled otherwise
    assert (np.asarray(Image.open(tmp_path / "labels0.05.png"))
            != np.asarray(Image.open(tmp_path / "labels0.1.png"))).any()
    # the YAML's resolution is overridden by --resolution
    out = tmp_path / "yaml.png"
    code, _, err = _run(["label-map", str(tmp_path / "plan.yaml"), "--out", str(out),
                         "--stride", "8", "--resolution", "0.05"], capsys)
    assert code == 0 and "cells of 0.05 m" in err
    np.testing.assert_array_equal(np.asarray(Image.open(out)),
                                  np.asarray(Image.open(tmp_path / "labels0.05.png")))
    for bad in ("0", "-0.1", "nan"):
        with pytest.raises(SystemExit) as exc:
            main(["label-map", str(png), "--out", str(out), "--resolution", bad])
        assert exc.value.code == 2 and "--resolution" in capsys.readouterr().err


def test_label_map_refuses_a_map_without_free_cells(tmp_path, capsys):
    from PIL import Image

    Image.fromarray(np.zeros((40, 50), dtype=np.uint8)).save(tmp_path / "black.png")
    out = tmp_path / "labels.png"
    code, _, err = _run(["label-map", str(tmp_path / "black.png"), "--out", str(out)],
                        capsys)
    assert code == 2 and "no free cell" in err and not out.exists()


def test_places_on_a_carmen_log_equals_classify_places(shared_data, tmp_path, capsys):
    from skboostrange import classify_places, read_carmen_log

    log = shared_data / "places" / "carmen" / "intel-corrected.log.gz"
    out, png = tmp_path / "places.csv", tmp_path / "places.png"
    code, _, err = _run(["places", str(log), "--out", str(out), "--plot", str(png),
                         "--batch-size", "300"], capsys)
    assert code == 0, err
    got = pd.read_csv(out)
    ref = classify_places(read_carmen_log(log))
    assert list(got.columns) == list(ref.columns)
    assert "x" in got.columns and len(got) == len(ref) > 900
    np.testing.assert_array_equal(got["scan"], np.arange(len(ref)))
    np.testing.assert_array_equal(got["label"], ref["label"])
    num = ref.columns.drop("label")
    np.testing.assert_allclose(got[num], ref[num])
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    share = (ref["label"] == "corridor").mean() * 100
    assert f"corridor {share:.1f} %" in err


def test_places_smooth_carries_across_batches(shared_data, tmp_path, capsys):
    from skboostrange import classify_places, read_carmen_log

    log = shared_data / "places" / "carmen" / "intel-corrected.log.gz"
    out = tmp_path / "smooth.csv"
    assert _run(["places", str(log), "--out", str(out), "--smooth", "3", "-q",
                 "--batch-size", "250"], capsys)[0] == 0
    got = pd.read_csv(out)
    ref = classify_places(read_carmen_log(log), smooth=3)
    np.testing.assert_array_equal(got["label"], ref["label"])
    np.testing.assert_allclose(got.filter(like="proba_"), ref.filter(like="proba_"))
    assert (got["label"] != classify_places(read_carmen_log(log))["label"]).any()


def test_places_on_a_bag_to_parquet(demo_bag, tmp_path, capsys):
    pytest.importorskip("pyarrow")
    from skboostrange import classify_places

    out = tmp_path / "places.parquet"
    assert _run(["places", str(demo_bag), "--out", str(out), "-q"], capsys)[0] == 0
    got = pd.read_parquet(out)
    ref = classify_places(read_rosbag(demo_bag), "places180")
    np.testing.assert_array_equal(got["label"], ref["label"])
    np.testing.assert_allclose(got.filter(like="proba_"), ref.filter(like="proba_"))
    assert "x" not in got.columns   # a bag has no poses


@pytest.mark.parametrize("cmd", ["detect", "places"])
def test_a_bag_of_several_scan_topics_names_the_flag(shared_data, tmp_path, cmd, capsys):
    bag = shared_data / "people" / "leg_tracker" / "negative_2.bag"
    out = tmp_path / "out.csv"
    code, _, err = _run([cmd, str(bag), "--out", str(out)], capsys)
    assert code == 2 and not out.exists()
    assert "/left_scan, /rear_scan, /right_scan" in err and "--topic" in err
    code, _, err = _run([cmd, str(bag), "--topic", "/rear_scan", "--out", str(out), "-q"],
                        capsys)
    assert code == 0, err
    got = pd.read_csv(out)
    assert "scan" in got.columns
    if cmd == "places":   # one row per scan of the chosen topic
        assert len(got) == 435


def test_train_people_writes_a_model_detect_takes(shared_data, tmp_path, capsys):
    bags = shared_data / "people" / "leg_tracker"
    model = tmp_path / "mine.skops"
    code, out, err = _run(["train-people", str(bags / "positive_1_extracted.bag"),
                           "--negatives", str(bags / "negative_2.bag"), "--n-estimators",
                           "20", "--cv", "3", "--out", str(model), "-q"], capsys)
    assert code == 0, err
    assert "average_precision" in out and "positive_1_extracted.bag" in out
    det = tmp_path / "det.csv"
    assert _run(["detect", str(bags / "positive_2_extracted.bag"), "--model", str(model),
                 "--out", str(det), "-q"], capsys)[0] == 0
    assert len(pd.read_csv(det)) > 0


def test_train_people_passes_beam_step(shared_data, tmp_path, capsys, monkeypatch):
    import skboostrange.pretrained._train_people as trainer

    seen = []

    def record(bags, **kwargs):
        seen.append(kwargs["beam_step"])
        return pd.DataFrame({"average_precision": [1.0]}, index=["all"])

    monkeypatch.setattr(trainer, "train_from_bags", record)
    bag = str(shared_data / "people" / "leg_tracker" / "positive_1_extracted.bag")
    for extra in ([], ["--beam-step", "3"], ["--beam-step", "auto"]):
        code, _, err = _run(["train-people", bag, "--out", str(tmp_path / "m.skops"),
                             "-q", *extra], capsys)
        assert code == 0, err
    assert seen == ["auto", 3, "auto"]


def test_module_entry_point_has_no_traceback(tmp_path):
    res = subprocess.run([sys.executable, "-m", "skboostrange.cli", "detect",
                          str(tmp_path / "nope.bag"), "--out", str(tmp_path / "o.csv")],
                         capture_output=True, text=True)
    assert res.returncode == 2
    assert "Traceback" not in res.stderr and "nope.bag" in res.stderr


def test_a_warning_is_one_line_naming_the_command(demo_bag, tmp_path):
    # a cut bag read with --errors skip warns of the damage: on the command line as
    # one line, not as the library's source file and line
    cut = tmp_path / "cut.bag"
    cut.write_bytes(demo_bag.read_bytes()[:100_000])
    res = subprocess.run([sys.executable, "-m", "skboostrange.cli", "detect", str(cut),
                          "--errors", "skip", "-q", "--out", str(tmp_path / "o.csv")],
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    lines = res.stderr.splitlines()
    assert len(lines) == 1, res.stderr
    assert lines[0].startswith("skboostrange detect: warning: ")
    assert "cut.bag" in lines[0] and ".py:" not in lines[0]
