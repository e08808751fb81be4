"""Reading and writing maps: map_server YAML fields, images, and the save round trip."""

import numpy as np
import pytest
from PIL import Image

from skboostrange.maps import LabelledMap, load_labelled_map, read_image

try:  # the generators' home
    from skboostrange.datasets import make_floor_plan
except ImportError:  # pragma: no cover - older layout
    from skboostrange.maps import make_floor_plan

GREY = np.array([[0, 100, 205, 254]], dtype=np.uint8)  # occupied, unknown, unknown, free
YAML = ("image: m.pgm\nresolution: 0.1\norigin: [-1.0, 2.0, 0.0]\nnegate: {negate}\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n")


def write_map(tmp_path, yaml_text, image=GREY):
    Image.fromarray(image).save(tmp_path / "m.pgm")
    (tmp_path / "m.yaml").write_text(yaml_text)
    return tmp_path / "m.yaml"


# ------------------------------------------------------------------ YAML fields
@pytest.mark.parametrize("text, inverted", [
    ("false", False), ("0", False), ("'false'", False), ("False", False),
    ("true", True), ("1", True), ("'1'", True), ("yes", True),  # YAML 1.1 booleans
])
def test_negate_is_read_as_a_flag(tmp_path, text, inverted):
    m = load_labelled_map(write_map(tmp_path, YAML.format(negate=text)))
    expected = [[0, 2, 1, 1]] if inverted else [[1, 2, 2, 0]]
    assert m.occupancy.tolist() == expected


@pytest.mark.parametrize("field, value", [
    ("resolution", ".inf"), ("resolution", ".nan"), ("resolution", "-0.05"),
    ("resolution", "0"), ("resolution", "abc"), ("resolution", "true"),
    ("resolution", "[0.05]"), ("resolution", "1" + "0" * 400),
    ("origin", "[.nan, 0.0, 0.0]"), ("origin", "[0.0, -.inf]"), ("origin", "[1.0]"),
    ("origin", "[0.0, 0.0, 0.5]"), ("origin", "zero"), ("origin", "{x: 1}"),
    ("negate", "2"), ("negate", "maybe"), ("negate", "0.5"),
    ("occupied_thresh", "'abc'"), ("occupied_thresh", "1.5"), ("occupied_thresh", ".nan"),
    ("free_thresh", "-0.1"), ("free_thresh", "[]"), ("mode", "raw"), ("mode", "3"),
    ("image", "42"), ("image", "''"), ("image", "[m.pgm]"),
])
def test_bad_yaml_fields_name_the_file_and_field(tmp_path, field, value):
    lines = {"image": "m.pgm", "resolution": "0.1", "origin": "[0.0, 0.0, 0.0]",
             "negate": "0", "occupied_thresh": "0.65", "free_thresh": "0.196"}
    lines[field] = value
    path = write_map(tmp_path, "".join(f"{k}: {v}\n" for k, v in lines.items()))
    with pytest.raises(ValueError, match=rf"m\.yaml.*{field}"):
        load_labelled_map(path)


def test_thresholds_in_the_wrong_order(tmp_path):
    path = write_map(tmp_path, "image: m.pgm\noccupied_thresh: 0.2\nfree_thresh: 0.5\n")
    with pytest.raises(ValueError, match=r"free_thresh.*m\.yaml"):
        load_labelled_map(path)
    with pytest.raises(ValueError, match="free_thresh"):
        load_labelled_map(write_map(tmp_path, YAML.format(negate=0)), free_thresh=0.9)


def test_numbers_given_as_strings_are_the_numbers_they_spell(tmp_path):
    ref = load_labelled_map(write_map(tmp_path, YAML.format(negate=0)))
    quoted = ("image: m.pgm\nresolution: '0.1'\norigin: ['-1.0', 2, 0]\nnegate: '0'\n"
              "occupied_thresh: \"0.65\"\nfree_thresh: ' 0.196 '\n")
    m = load_labelled_map(write_map(tmp_path, quoted))
    assert m.occupancy.tolist() == ref.occupancy.tolist()
    assert (m.resolution, m.origin) == (0.1, (-1.0, 2.0, 0.0))
    # PyYAML reads exponents without a dot as strings: still numbers here
    m = load_labelled_map(write_map(tmp_path, "image: m.pgm\nresolution: 5e-2\n"))
    assert m.resolution == 0.05


def test_defaults_mode_and_unknown_keys(tmp_path):
    m = load_labelled_map(write_map(tmp_path, "image: m.pgm\nfoo: [1, 2]\n"))
    assert (m.resolution, m.origin) == (0.05, (0.0, 0.0, 0.0))
    assert m.occupancy.tolist() == [[1, 2, 2, 0]]
    for mode in ("trinary", "scale"):
        m = load_labelled_map(write_map(tmp_path, YAML.format(negate=0) + f"mode: {mode}\n"))
        assert m.occupancy.tolist() == [[1, 2, 2, 0]]


@pytest.mark.parametrize("text", [
    "image: [unclosed\n", "- just\n- a list\n", "resolution: 0.1\n", "", "\xff\xfe\x00",
    "image: m.pgm\nlabels: 3\n", "image: m.pgm\nlabels: {image: l.pgm}\n",
    "image: m.pgm\nlabels: {image: l.pgm, class_values: {-3: a}}\n",
    "image: m.pgm\nlabels: {image: l.pgm, class_values: {7: [a]}}\n",
    "image: !!python/object:os.system {}\n",
])
def test_garbage_yaml_names_the_file(tmp_path, text):
    (tmp_path / "m.yaml").write_bytes(text.encode("latin-1"))
    Image.fromarray(GREY).save(tmp_path / "m.pgm")
    with pytest.raises(ValueError, match=r"m\.yaml"):
        load_labelled_map(tmp_path / "m.yaml")


def test_missing_image_names_the_yaml_and_field(tmp_path):
    (tmp_path / "m.yaml").write_text("image: nowhere.pgm\n")
    with pytest.raises(FileNotFoundError, match=r"m\.yaml.*'image'.*nowhere\.pgm"):
        load_labelled_map(tmp_path / "m.yaml")


@pytest.mark.parametrize("name, value, match", [
    ("resolution", np.inf, "resolution"), ("resolution", "0.05", "resolution"),
    ("origin", (np.nan, 0.0), "origin"), ("origin", (0.0, 0.0, 1.0), "yaw"),
    ("occupied_thresh", "0.65", "occupied_thresh"), ("free_thresh", -1.0, "free_thresh"),
    ("negate", "perhaps", "negate"), ("obstacle_value", -1, "obstacle_value"),
    ("obstacle_value", 2**70, "obstacle_value"),
])
def test_bad_parameters_are_named(tmp_path, name, value, match):
    path = write_map(tmp_path, YAML.format(negate=0))
    with pytest.raises(ValueError, match=match):
        load_labelled_map(path, **{name: value})


def test_labelled_map_checks_resolution_and_origin():
    for res in (np.inf, np.nan, -1.0, 0.0, True, "0.05"):
        with pytest.raises(ValueError, match="resolution"):
            LabelledMap(np.zeros((2, 2)), resolution=res)
    for origin in ((np.nan, 0.0), (0.0, np.inf, 0.0), (1.0,), "12", ("1", "2"), 3.0):
        with pytest.raises(ValueError, match="origin"):
            LabelledMap(np.zeros((2, 2)), origin=origin)
    m = LabelledMap(np.zeros((2, 2)), resolution=np.float32(0.5), origin=np.array([1, 2]))
    assert (m.resolution, m.origin) == (0.5, (1.0, 2.0, 0.0))


# ------------------------------------------------------------------ images
def test_truncated_pgm_names_the_file(tmp_path):
    path = tmp_path / "t.pgm"
    path.write_bytes(b"P5 4 3 255\n" + bytes(7))
    with pytest.raises(ValueError, match=r"t\.pgm"):
        read_image(path)
    (tmp_path / "m.yaml").write_text("image: t.pgm\n")
    with pytest.raises(ValueError, match=r"t\.pgm"):
        load_labelled_map(tmp_path / "m.yaml")
    path.write_bytes(b"P5 4 3")  # the header itself cut
    with pytest.raises(ValueError, match=r"t\.pgm"):
        read_image(path)


@pytest.mark.parametrize("content", [b"", b"not an image", b"P5 0 0 255\n",
                                     b"\x89PNG\r\n\x1a\n" + bytes(40)])
def test_garbage_images_name_the_file(tmp_path, content):
    (tmp_path / "g.png").write_bytes(content)
    with pytest.raises(ValueError, match=r"g\.png"):
        read_image(tmp_path / "g.png")


def test_32_bit_and_float_label_images(tmp_path):
    Image.fromarray(GREY).save(tmp_path / "m.pgm")
    wide = np.array([[0, 77, 70000, 115]], dtype=np.int32)
    Image.fromarray(wide).save(tmp_path / "l32.tif")
    with pytest.raises(ValueError, match=r"l32\.tif.*pixel values"):
        load_labelled_map(tmp_path / "m.pgm", tmp_path / "l32.tif")
    Image.fromarray(wide.astype(np.float32)).save(tmp_path / "lf.tif")
    with pytest.raises(ValueError, match=r"lf\.tif.*floating-point"):
        load_labelled_map(tmp_path / "m.pgm", tmp_path / "lf.tif")
    # 32-bit storage of 16-bit values is fine: the values are what counts
    narrow = np.array([[0, 77, 60000, 115]], dtype=np.int32)
    Image.fromarray(narrow).save(tmp_path / "ok.tif")
    m = load_labelled_map(tmp_path / "m.pgm", tmp_path / "ok.tif",
                          class_values={77: "room", 115: "corridor", 60000: "hall"})
    assert m.labels.tolist() == [[-1, -1, -1, 1]]  # only the free cell keeps its class


def test_colour_label_images(tmp_path):
    Image.fromarray(GREY).save(tmp_path / "m.pgm")
    grey_rgb = np.repeat(np.array([[0, 77, 115, 115]], dtype=np.uint8)[..., None], 3, 2)
    Image.fromarray(grey_rgb).save(tmp_path / "rgb.png")
    m = load_labelled_map(tmp_path / "m.pgm", tmp_path / "rgb.png")
    assert m.labels.tolist() == [[-1, -1, -1, 1]]
    grey_rgb[0, 3] = [115, 0, 0]
    Image.fromarray(grey_rgb).save(tmp_path / "colour.png")
    with pytest.raises(ValueError, match=r"colour\.png.*colour"):
        load_labelled_map(tmp_path / "m.pgm", tmp_path / "colour.png")


def test_label_image_of_another_size(tmp_path):
    Image.fromarray(GREY).save(tmp_path / "m.pgm")
    Image.fromarray(np.zeros((2, 2), np.uint8)).save(tmp_path / "l.pgm")
    with pytest.raises(ValueError, match=r"l\.pgm.*m\.pgm"):
        load_labelled_map(tmp_path / "m.pgm", tmp_path / "l.pgm")


def test_sixteen_bit_and_maxval(tmp_path):
    values = np.array([[0, 30000, 65535]], dtype=np.uint16)
    (tmp_path / "w.pgm").write_bytes(b"P5 3 1 65535\n" + values.astype(">u2").tobytes())
    img = read_image(tmp_path / "w.pgm")
    assert img.dtype == np.uint16 and img.tolist() == values.tolist()
    m = load_labelled_map(tmp_path / "w.pgm")
    assert m.occupancy.tolist() == [[1, 2, 0]]  # p = 1, 0.54, 0
    # maxval 15: scaled to the 8-bit range, so 15 is white (free)
    (tmp_path / "s.pgm").write_bytes(b"P5 3 1 15\n" + bytes([0, 7, 15]))
    assert read_image(tmp_path / "s.pgm").tolist() == [[0, 119, 255]]
    assert load_labelled_map(tmp_path / "s.pgm").occupancy.tolist() == [[1, 2, 0]]


def test_colour_occupancy_uses_the_unrounded_channel_mean(tmp_path):
    # mean 205.33: p = 0.1948 < 0.196 -> free (rounding to 205 would give unknown)
    rgb = np.array([[[205, 205, 206], [0, 0, 0], [255, 255, 255]]], dtype=np.uint8)
    Image.fromarray(rgb).save(tmp_path / "c.png")
    assert read_image(tmp_path / "c.png").tolist() == [[205, 0, 255]]
    assert load_labelled_map(tmp_path / "c.png").occupancy.tolist() == [[0, 1, 0]]


def test_writer_output_is_a_standard_pgm(tmp_path):
    plan = make_floor_plan(n_rooms=2, random_state=0)
    yaml_path, labels_path = plan.save(tmp_path, "plan")
    with Image.open(tmp_path / "plan.pgm") as im:
        assert im.format == "PPM" and im.mode == "L"
        np.testing.assert_array_equal(
            np.array(im), np.choose(plan.occupancy, [254, 0, 205]))
    assert (tmp_path / "plan.pgm").read_bytes().startswith(b"P5")


# ------------------------------------------------------------------ round trip
def assert_same_map(a, b):
    np.testing.assert_array_equal(a.occupancy, b.occupancy)
    assert a.occupancy.dtype == b.occupancy.dtype
    assert repr(a.resolution) == repr(b.resolution)
    assert [repr(v) for v in a.origin] == [repr(v) for v in b.origin]
    if a.labels is None:
        assert b.labels is None
    else:
        np.testing.assert_array_equal(a.labels, b.labels)
        assert list(a.classes) == list(b.classes)


def test_save_round_trip_with_labels_everywhere(tmp_path):
    rng = np.random.default_rng(0)
    occ = rng.integers(0, 3, (13, 17))
    labels = rng.integers(-1, 3, (13, 17))
    m = LabelledMap(occ, resolution=1e-300, origin=(-1.7976931348623157e308, 5e-324),
                    labels=labels, classes=["doorway", "room", "corridor"])
    yaml_path, labels_path = m.save(tmp_path, "r")
    back = load_labelled_map(yaml_path)
    assert_same_map(m, back)
    # the classic reading of the same files: no class off the free cells
    classic = load_labelled_map(yaml_path, labels_path)
    np.testing.assert_array_equal(classic.occupancy, m.occupancy)
    np.testing.assert_array_equal(classic.labels, np.where(m.free, m.labels, -1))


def test_save_round_trip_without_labels_and_with_wide_values(tmp_path):
    m = LabelledMap(np.array([[0, 1], [2, 0]]), resolution=0.1 + 0.2, origin=(-0.0, 1e20))
    assert load_labelled_map(m.save(tmp_path, "a")[0]).labels is None
    assert_same_map(m, load_labelled_map(m.save(tmp_path, "a")[0]))
    lab = LabelledMap(np.zeros((2, 3)), labels=[[0, 1, -1], [1, 1, 0]], classes=["x", "y"])
    yaml_path, labels_path = lab.save(tmp_path, "w", class_values={60000: "x", 3: "y"})
    assert read_image(labels_path).dtype == np.uint16
    assert_same_map(lab, load_labelled_map(yaml_path))
    with pytest.raises(ValueError, match="class_values"):
        lab.save(tmp_path, "w", class_values={-1: "x", 3: "y"})
    with pytest.raises(ValueError, match="no pixel value"):
        lab.save(tmp_path, "w", class_values={3: "y"})
    with pytest.raises(ValueError, match="name"):
        lab.save(tmp_path, "../w")


def test_class_names_with_unusual_characters_survive(tmp_path):
    # found by fuzzing: U+0085 (next line) was written raw and read back as a space
    names = ["\x85", "caf\u00e9", " lead", "null", "1", "a: b", "\u2028", "\U0001f600"]
    m = LabelledMap(np.zeros((1, len(names))), labels=[list(range(len(names)))],
                    classes=names)
    back = load_labelled_map(m.save(tmp_path, "u", class_values={
        v + 1: c for v, c in enumerate(names)})[0])
    assert list(back.classes) == names
    np.testing.assert_array_equal(back.labels, m.labels)


def test_free_unlabelled_cells_stay_free_after_a_classic_load(tmp_path):
    # cells without a class were written as 0 (the obstacle value) and came back occupied
    m = LabelledMap(np.zeros((2, 2)), labels=[[0, -1], [-1, 0]], classes=["room"])
    yaml_path, labels_path = m.save(tmp_path, "f")
    classic = load_labelled_map(yaml_path, labels_path)
    assert classic.occupancy.tolist() == [[0, 0], [0, 0]]
    assert classic.labels.tolist() == [[0, -1], [-1, 0]]
