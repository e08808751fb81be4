import numpy as np
import pytest

from skboostrange.datasets import make_floor_plan
from skboostrange.maps import (
    IPA_CLASS_VALUES,
    LabelledMap,
    load_labelled_map,
    read_image,
)
from skboostrange.scans import LaserScans


def write_pgm(path, image, ascii=False):
    h, w = image.shape
    if ascii:
        body = " ".join(str(int(v)) for v in image.ravel())
        path.write_text(f"P2\n# a comment\n{w} {h}\n255\n{body}\n")
    else:
        header = f"P5\n# c\n{w} {h}\n255\n".encode()
        path.write_bytes(header + image.astype(np.uint8).tobytes())


@pytest.mark.parametrize("ascii", [False, True])
def test_pgm_reader_matches_pillow(tmp_path, ascii):
    Image = pytest.importorskip("PIL.Image")
    img = np.random.RandomState(0).randint(0, 256, (7, 11)).astype(np.uint8)
    write_pgm(tmp_path / "a.pgm", img, ascii=ascii)
    np.testing.assert_array_equal(read_image(tmp_path / "a.pgm"), img)
    with Image.open(tmp_path / "a.pgm") as im:
        np.testing.assert_array_equal(np.array(im), img)
    Image.fromarray(img).save(tmp_path / "a.png")
    np.testing.assert_array_equal(read_image(tmp_path / "a.png"), img)


def test_yaml_thresholds_and_negate(tmp_path):
    # p = (255 - v) / 255: 0 -> 1 (occupied), 100 -> 0.61 (unknown), 205 -> 0.196
    # (unknown: not < free_thresh), 254 -> 0.004 (free)
    img = np.array([[0, 100, 205, 254]], dtype=np.uint8)
    write_pgm(tmp_path / "m.pgm", img)
    (tmp_path / "m.yaml").write_text(
        "image: m.pgm\nresolution: 0.1\norigin: [-1.0, 2.0, 0.0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n")
    m = load_labelled_map(tmp_path / "m.yaml")
    assert m.occupancy.tolist() == [[1, 2, 2, 0]]
    assert m.resolution == 0.1 and m.origin == (-1.0, 2.0, 0.0)
    neg = load_labelled_map(tmp_path / "m.yaml", negate=True)
    assert neg.occupancy.tolist() == [[0, 2, 1, 1]]
    # cell centres: column c at origin_x + (c + 0.5) * res; the only row at y = 2.05
    x, y = m.cell_to_world(0, 3)
    assert (x, y) == pytest.approx((-1 + 0.35, 2.05))
    assert m.world_to_cell(x, y) == (0, 3)
    with pytest.raises(ValueError, match="free_thresh"):
        load_labelled_map(tmp_path / "m.yaml", free_thresh=0.9)


def test_label_image_default_encoding(tmp_path):
    lab = np.array([[0, 77, 115], [179, 77, 50]], dtype=np.uint8)
    write_pgm(tmp_path / "l.pgm", lab)
    m = load_labelled_map(None, tmp_path / "l.pgm")
    assert list(m.classes) == ["room", "corridor", "doorway"]
    assert m.occupancy.tolist() == [[1, 0, 0], [0, 0, 0]]
    assert m.labels.tolist() == [[-1, 0, 1], [2, 0, -1]]  # 50 is not a class
    custom = load_labelled_map(None, tmp_path / "l.pgm", class_values={77: "a", 179: "a"})
    assert list(custom.classes) == ["a"] and custom.labels.tolist() == [[-1, 0, -1],
                                                                       [0, 0, -1]]


def test_sample_poses():
    plan = make_floor_plan(n_rooms=3, random_state=0)
    free_labelled = plan.free & (plan.labels >= 0)
    all_poses = plan.sample_poses("all")
    assert len(all_poses) == free_labelled.sum()
    stride = plan.sample_poses("stride", stride=7)
    rows, cols = plan.world_to_cell(stride[:, 0], stride[:, 1])
    assert np.all(rows % 7 == 0) and np.all(cols % 7 == 0)
    assert np.all(plan.free[rows, cols])
    assert len(stride) == free_labelled[::7, ::7].sum()
    rand = plan.sample_poses("random", n_poses=25, random_state=0)
    assert len(rand) == 25 and len(np.unique(rand, axis=0)) == 25
    np.testing.assert_array_equal(rand, plan.sample_poses("random", n_poses=25,
                                                          random_state=0))
    doors = plan.sample_poses("all", classes=["doorway"])
    assert set(plan.labels_at(doors)) == {"doorway"}
    left = np.zeros(plan.shape, dtype=bool)
    left[:, : plan.shape[1] // 2] = True
    half = plan.sample_poses("all", mask=left)
    assert np.all(plan.world_to_cell(half[:, 0], half[:, 1])[1] < plan.shape[1] // 2)
    with pytest.raises(ValueError, match="method"):
        plan.sample_poses("grid")
    with pytest.raises(ValueError, match="stride"):
        plan.sample_poses(stride=0)
    with pytest.raises(ValueError, match="classes"):
        plan.sample_poses(classes=["kitchen"])


def test_floor_plan_structure_and_roundtrip(tmp_path):
    plan = make_floor_plan(n_rooms=4, n_corridors=2, clutter=1.0, random_state=5)
    assert list(plan.classes) == ["room", "corridor", "doorway"]
    # every free cell has a class, occupied cells none; all classes occur
    assert np.all(plan.labels[plan.free] >= 0) and np.all(plan.labels[~plan.free] == -1)
    assert set(np.unique(plan.labels[plan.free])) == {0, 1, 2}
    # the free space is connected (4-neighbourhood)
    from scipy import ndimage

    _, n_parts = ndimage.label(plan.free)
    assert n_parts == 1
    yaml_path, labels_path = plan.save(tmp_path, "plan")
    back = load_labelled_map(yaml_path, labels_path)
    np.testing.assert_array_equal(back.occupancy, plan.occupancy)
    np.testing.assert_array_equal(back.labels, plan.labels)
    assert back.resolution == plan.resolution
    # same seed, same plan; scans and labels from it
    again = make_floor_plan(n_rooms=4, n_corridors=2, clutter=1.0, random_state=5)
    np.testing.assert_array_equal(again.occupancy, plan.occupancy)
    scans = plan.labelled_scans(stride=25, n_beams=90)
    assert scans.shape == (len(scans.poses), 90)
    assert set(scans.labels) <= set(IPA_CLASS_VALUES.values())


def test_simulated_scans_carry_geometry_poses_and_labels():
    plan = make_floor_plan(n_rooms=3, random_state=1)
    poses = plan.sample_poses("random", n_poses=12, random_state=0)
    poses[:, 2] = np.linspace(-3, 3, len(poses))
    scans = plan.simulate_scans(poses, n_beams=72, max_range=6.0, angle_min=0.5)
    assert isinstance(scans, LaserScans) and scans.shape == (12, 72)
    assert scans.angle_min == 0.5 and scans.range_max == 6.0
    np.testing.assert_allclose(scans.angles, 0.5 + 2 * np.pi * np.arange(72) / 72)
    assert scans.is_full_circle
    np.testing.assert_array_equal(scans.poses, poses)
    np.testing.assert_array_equal(scans.labels, plan.labels_at(poses))
    # every beam end point, turned by the pose, lies on (or next to) a blocking cell
    pts = scans.to_points()
    theta = poses[:, 2:3] + scans.angles
    r = scans.ranges
    wx = poses[:, :1] + r * np.cos(theta)
    wy = poses[:, 1:2] + r * np.sin(theta)
    hit = r < 6.0
    rows, cols = plan.world_to_cell(wx[hit] + 1e-3 * np.cos(theta[hit]),
                                    wy[hit] + 1e-3 * np.sin(theta[hit]))
    assert np.all(plan.occupancy[rows, cols] != 0)
    assert np.isfinite(pts).all()
    # the same scans as an array, and per pose
    np.testing.assert_array_equal(np.asarray(scans), scans.ranges)
    one = plan.simulate_scans(poses[3:4], n_beams=72, max_range=6.0, angle_min=0.5)
    np.testing.assert_array_equal(one.ranges, scans[3].ranges)
    # a map without labels: poses, no labels; labelled_scans: str labels, 2-D poses padded
    bare = LabelledMap(plan.occupancy, resolution=plan.resolution)
    assert bare.simulate_scans(poses[:, :2], n_beams=8).labels is None
    np.testing.assert_array_equal(bare.simulate_scans(poses[:, :2], n_beams=8).poses[:, 2], 0)
    lab = plan.labelled_scans("random", n_poses=20, random_state=0, n_beams=36)
    assert lab.labels.dtype.kind == "U" and len(lab.labels) == len(lab) == 20
    np.testing.assert_array_equal(lab.labels, plan.labels_at(lab.poses).astype(str))
    sub = lab[lab.labels == lab.labels[0]]
    assert set(sub.labels) == {lab.labels[0]} and len(sub.poses) == len(sub)


def test_crop_keeps_world_coordinates():
    plan = make_floor_plan(n_rooms=3, random_state=2)
    sub = plan.crop(rows=(10, 200), cols=(30, 250))
    poses = sub.sample_poses(stride=9)
    np.testing.assert_array_equal(sub.labels_at(poses), plan.labels_at(poses))
    # 17 beams: no ray runs exactly through cell corners (where rounding decides)
    a = sub.simulate_scans(poses, n_beams=17, max_range=3.0).ranges
    b = plan.simulate_scans(poses, n_beams=17, max_range=3.0).ranges
    # rays that hit a wall inside the crop agree; rays leaving the crop read max_range
    hit = a < 3.0
    assert hit.mean() > 0.5
    np.testing.assert_allclose(a[hit], b[hit], rtol=1e-12)
    assert np.all(a[~hit] >= b[~hit])


def test_bad_maps():
    with pytest.raises(ValueError, match="occupancy values"):
        LabelledMap(np.full((3, 3), 7))
    with pytest.raises(ValueError, match="occupancy values"):
        LabelledMap(np.full((3, 3), 0.5))
    with pytest.raises(ValueError, match="resolution"):
        LabelledMap(np.zeros((3, 3)), resolution=0)
    with pytest.raises(ValueError, match="yaw"):
        LabelledMap(np.zeros((3, 3)), origin=(0, 0, 0.5))
    with pytest.raises(ValueError, match="labels"):
        LabelledMap(np.zeros((3, 3)), labels=np.zeros((2, 2)), classes=["a"])
    with pytest.raises(ValueError, match="n_rooms"):
        make_floor_plan(n_rooms=0)


def test_plot_place_map():
    matplotlib = pytest.importorskip("matplotlib")
    matplotlib.use("Agg")
    from skboostrange.plotting import plot_place_map

    plan = make_floor_plan(n_rooms=2, random_state=0)
    poses = plan.sample_poses(stride=20)
    ax = plot_place_map(plan, poses, plan.labels_at(poses))
    assert {t.get_text() for t in ax.get_legend().get_texts()} <= set(plan.classes)
    with pytest.raises(ValueError, match="classes"):
        plot_place_map(plan, poses, ["room"], ax=ax)
    # scans stand for their poses
    scans = plan.labelled_scans(stride=20, n_beams=16)
    ax2 = plot_place_map(plan, scans, scans.labels)
    marked = np.concatenate([line.get_xydata() for line in ax2.get_lines()])
    assert sorted(map(tuple, marked)) == sorted(map(tuple, scans.poses[:, :2]))
    with pytest.raises(ValueError, match="without poses"):
        plot_place_map(plan, LaserScans(np.ones((1, 4)), 0.0, 0.1))


def test_moved_names_still_resolve_with_a_warning():
    import skboostrange.datasets
    import skboostrange.maps
    import skboostrange.plotting

    with pytest.warns(FutureWarning, match="skboostrange.datasets.make_floor_plan"):
        assert skboostrange.maps.make_floor_plan is skboostrange.datasets.make_floor_plan
    with pytest.warns(FutureWarning, match="skboostrange.plotting.plot_place_map"):
        assert skboostrange.maps.plot_place_map is skboostrange.plotting.plot_place_map
    with pytest.raises(AttributeError, match="no attribute"):
        skboostrange.maps.not_a_name


def test_ipa_maps(shared_data):
    from skboostrange.datasets import IPA_MAPS, load_ipa_map

    for name in IPA_MAPS:
        grid = load_ipa_map(name, shared_data)
        assert grid.resolution == 0.05
        # every free pixel is labelled
        assert np.all(grid.labels[grid.free] >= 0)
    grid = load_ipa_map("Fr52", shared_data)
    scans = grid.labelled_scans("random", n_poses=30, random_state=0)
    X = scans.ranges
    assert X.shape == (30, 360) and np.all(X > 0) and np.all(X <= 30)
    assert set(scans.labels) <= set(grid.classes)
    with pytest.raises(ValueError, match="name"):
        load_ipa_map("Fr79", shared_data)
