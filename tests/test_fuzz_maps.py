"""Property-based tests of the map files: save/load round trip, hostile YAML and images.

The number of examples comes from the active hypothesis profile.
"""

import io
import tempfile
from pathlib import Path

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402
from hypothesis.extra.numpy import arrays  # noqa: E402
from PIL import Image  # noqa: E402

from skboostrange.maps import LabelledMap, load_labelled_map, read_image  # noqa: E402

SETTINGS = settings(deadline=None, suppress_health_check=[HealthCheck.too_slow])
FIELDS = ["image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh",
          "mode", "labels"]

finite = st.floats(allow_nan=False, allow_infinity=False)


@st.composite
def labelled_maps(draw):
    h, w = draw(st.integers(1, 9)), draw(st.integers(1, 9))
    occ = draw(arrays(np.uint8, (h, w), elements=st.integers(0, 2)))
    res = draw(st.floats(min_value=5e-324, allow_infinity=False, exclude_min=False))
    origin = draw(st.tuples(finite, finite))
    if not draw(st.booleans()):
        return LabelledMap(occ, resolution=res, origin=origin), None
    classes = draw(st.lists(st.text(min_size=1, max_size=8), min_size=1, max_size=4,
                            unique=True))
    values = draw(st.lists(st.integers(0, draw(st.sampled_from([255, 65535]))),
                           min_size=len(classes), max_size=len(classes), unique=True))
    labels = draw(arrays(np.int64, (h, w), elements=st.integers(-1, len(classes) - 1)))
    m = LabelledMap(occ, resolution=res, origin=origin, labels=labels, classes=classes)
    return m, dict(zip(values, classes))


@SETTINGS
@given(pair=labelled_maps())
def test_save_then_load_gives_the_same_map(pair):
    m, class_values = pair
    with tempfile.TemporaryDirectory() as d:
        yaml_path, labels_path = m.save(d, "map", class_values=class_values)
        back = load_labelled_map(yaml_path)
    np.testing.assert_array_equal(back.occupancy, m.occupancy)
    assert repr(back.resolution) == repr(m.resolution)  # also keeps the sign of zeros
    assert [repr(v) for v in back.origin] == [repr(v) for v in m.origin]
    if m.labels is None:
        assert back.labels is None
    else:
        np.testing.assert_array_equal(back.labels, m.labels)
        assert list(back.classes) == list(m.classes)


yaml_scalars = st.one_of(
    st.sampled_from([".inf", "-.inf", ".nan", "~", "null", "true", "false", "yes", "0",
                     "1", "-1", "1e-3", "'0.5'", "\"abc\"", "[]", "{}", "[1, 2]",
                     "[0, 0, 0]", "[.nan, 0, 0]", "[1, 2, 3, 4]", "m.pgm", "raw",
                     "trinary", "scale", "{image: l.pgm, class_values: {1: a}}",
                     "{image: m.pgm, class_values: {300: a, 2: b}}", "!!binary aGk=",
                     "&a [*a]", "1" + "0" * 400, "0x10", "1_000", "2001-12-14"]),
    st.floats().map(repr),
    st.text(alphabet=st.characters(blacklist_categories=("Cs",)), max_size=6).map(repr),
)


@SETTINGS
@given(fields=st.dictionaries(st.sampled_from(FIELDS), yaml_scalars, max_size=8),
       garbage=st.binary(max_size=20))
def test_hostile_yaml_gives_errors_naming_file_and_field(fields, garbage):
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        Image.fromarray(np.array([[0, 254], [205, 77]], dtype=np.uint8)).save(d / "m.pgm")
        Image.fromarray(np.array([[0, 1], [2, 77]], dtype=np.uint8)).save(d / "l.pgm")
        text = "".join(f"{k}: {v}\n" for k, v in fields.items()).encode() + garbage
        (d / "map.yaml").write_bytes(text)
        try:
            m = load_labelled_map(d / "map.yaml")
        except FileNotFoundError as exc:
            assert "map.yaml" in str(exc) and "image" in str(exc)
        except ValueError as exc:
            message = str(exc)
            assert "map.yaml" in message or ".pgm" in message, message
            assert ("map.yaml" not in message or "YAML" in message
                    or any(f in message for f in FIELDS)), message
        else:
            assert m.occupancy.shape == (2, 2)
            assert np.isfinite(m.resolution) and m.resolution > 0
            assert np.isfinite(m.origin).all()


def _image_bytes(fmt, image):
    buf = io.BytesIO()
    Image.fromarray(image).save(buf, format=fmt)
    return buf.getvalue()


@SETTINGS
@given(image=arrays(np.uint8, st.tuples(st.integers(1, 6), st.integers(1, 6))),
       fmt=st.sampled_from(["PPM", "PNG"]), data=st.data())
def test_damaged_images_give_errors_naming_the_file(image, fmt, data):
    content = bytearray(_image_bytes(fmt, image))
    damage = data.draw(st.sampled_from(["truncate", "flip", "garbage", "none"]))
    if damage == "truncate":
        content = content[: data.draw(st.integers(0, len(content) - 1))]
    elif damage == "flip":
        for _ in range(data.draw(st.integers(1, 4))):
            i = data.draw(st.integers(0, len(content) - 1))
            content[i] ^= 1 << data.draw(st.integers(0, 7))
    elif damage == "garbage":
        content = bytearray(data.draw(st.binary(max_size=64)))
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / f"img.{fmt.lower()}"
        path.write_bytes(bytes(content))
        try:
            out = read_image(path)
        except ValueError as exc:
            assert "img." in str(exc)
            return
    assert out.ndim == 2 and out.dtype in (np.uint8, np.uint16) and out.size > 0
    if damage == "none":
        np.testing.assert_array_equal(out, image)


@SETTINGS
@given(image=arrays(np.uint8, (3, 5)), occ_t=st.floats(0, 1), free_t=st.floats(0, 1),
       negate=st.booleans())
def test_thresholds_follow_map_server(image, occ_t, free_t, negate):
    free_t, occ_t = sorted((free_t, occ_t))
    with tempfile.TemporaryDirectory() as d:
        Image.fromarray(image).save(Path(d) / "m.pgm")
        (Path(d) / "m.yaml").write_text(
            f"image: m.pgm\nnegate: {int(negate)}\noccupied_thresh: {occ_t!r}\n"
            f"free_thresh: {free_t!r}\n")
        m = load_labelled_map(Path(d) / "m.yaml")
    p = image / 255.0 if negate else (255.0 - image) / 255.0
    expected = np.where(p > occ_t, 1, np.where(p < free_t, 0, 2))
    np.testing.assert_array_equal(m.occupancy, expected)
