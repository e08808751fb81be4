"""plot_trajectory_classes: a trajectory drawn with the class of every pose."""

import numpy as np
import pytest

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg")

from matplotlib.colors import to_hex  # noqa: E402

from skboostrange.plotting import _PLACE_COLOURS, plot_trajectory_classes  # noqa: E402
from skboostrange.scans import LaserScans  # noqa: E402


def _trajectory(n=60, seed=0):
    rng = np.random.default_rng(seed)
    xy = np.cumsum(rng.normal(size=(n, 2)), axis=0)
    poses = np.c_[xy, rng.uniform(-np.pi, np.pi, n)]
    classes = rng.choice(["room", "corridor", "doorway"], size=n, p=[0.5, 0.4, 0.1])
    return poses, classes


def test_one_marker_line_per_class_with_its_poses_and_colour():
    poses, classes = _trajectory()
    ax = plot_trajectory_classes(poses, classes)
    path, *marks = ax.get_lines()
    # the path joins every pose in order
    np.testing.assert_allclose(path.get_xydata(), poses[:, :2])
    assert len(marks) == len(set(classes))
    seen = 0
    for line in marks:
        name = line.get_label().split(" (")[0]
        sel = classes == name
        np.testing.assert_allclose(line.get_xydata(), poses[sel, :2])
        assert to_hex(line.get_color()) == to_hex(_PLACE_COLOURS[name])
        share = round(100 * sel.mean())
        assert line.get_label() == f"{name} ({share} %)"
        seen += sel.sum()
    assert seen == len(poses)  # every pose is drawn exactly once
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert legend == [line.get_label() for line in marks]


def test_scans_stand_for_their_poses_and_custom_colours():
    poses, classes = _trajectory(20, seed=1)
    scans = LaserScans(np.ones((20, 4)), 0.0, 0.1, poses=poses)
    ax = plot_trajectory_classes(scans, classes, show_path=False,
                                 colours={"room": "#000000"}, title="log")
    assert ax.get_title() == "log"
    marks = ax.get_lines()
    assert sum(len(line.get_xydata()) for line in marks) == 20
    room = [line for line in marks if line.get_label().startswith("room")]
    assert to_hex(room[0].get_color()) == "#000000"
    # a class the palette does not know gets a colour of its own
    ax2 = plot_trajectory_classes(poses[:3], ["lab", "lab", "room"])
    colours = {line.get_label(): to_hex(line.get_color()) for line in ax2.get_lines()[1:]}
    assert len(set(colours.values())) == 2


def test_bad_input_is_named():
    poses, classes = _trajectory(10)
    with pytest.raises(ValueError, match="classes has 9 entries, poses has 10"):
        plot_trajectory_classes(poses, classes[:9])
    with pytest.raises(ValueError, match="shape"):
        plot_trajectory_classes(poses[:, 0], classes)
    with pytest.raises(ValueError, match="without poses"):
        plot_trajectory_classes(LaserScans(np.ones((1, 4)), 0.0, 0.1), ["room"])
