"""make_floor_plans: label semantics, sizes, determinism and connectivity."""

import numpy as np
import pytest
from scipy import ndimage as ndi

from skboostrange.datasets import make_floor_plans

ROOM, CORRIDOR, DOORWAY = 0, 1, 2


@pytest.fixture(scope="module")
def plans():
    return make_floor_plans(8, building_length=(18, 35), random_state=3, return_info=True,
                            rotation_prob=0.0)


@pytest.fixture(scope="module")
def turned():
    return make_floor_plans(4, building_length=(18, 30), random_state=5, rotation_prob=1.0,
                            return_info=True)


@pytest.fixture(scope="module")
def junctions():
    return make_floor_plans(6, building_length=(18, 35), random_state=11, rotation_prob=0.0,
                            crossing_prob=1.0, lobby_prob=0.5, lobby_size=(4.0, 8.0),
                            return_info=True)


@pytest.mark.parametrize("which", ["plans", "turned", "junctions"])
def test_classes_and_every_free_cell_labelled(which, request):
    for plan, _ in zip(*request.getfixturevalue(which)):
        assert list(plan.classes) == ["room", "corridor", "doorway"]
        assert (plan.labels[plan.free] >= 0).all()
        assert (plan.labels[~plan.free] == -1).all()
        present = set(np.unique(plan.labels[plan.free]))
        assert present == {ROOM, CORRIDOR, DOORWAY}


@pytest.mark.parametrize("which", ["plans", "turned", "junctions"])
def test_free_space_is_one_connected_region(which, request):
    for plan, _ in zip(*request.getfixturevalue(which)):
        _, n = ndi.label(plan.free)
        assert n == 1


def test_rooms_are_reachable_and_mostly_kept(plans):
    # every room rectangle keeps most of its floor after furniture and cut-outs
    for plan, info in zip(*plans):
        kept = [plan.free[y0:y1, x0:x1].mean() for y0, y1, x0, x1 in info["rooms"]]
        assert np.median(kept) > 0.6


@pytest.mark.parametrize("which", ["plans", "turned"])
def test_doorways_lie_in_wall_gaps(which, request):
    # locally, a doorway joins two free regions that the wall separates
    for plan, _ in zip(*request.getfixturevalue(which)):
        door = plan.labels == DOORWAY
        comp, n = ndi.label(door)
        for k, sl in enumerate(ndi.find_objects(comp), start=1):
            ys = slice(max(sl[0].start - 2, 0), sl[0].stop + 2)
            xs = slice(max(sl[1].start - 2, 0), sl[1].stop + 2)
            sides = plan.free[ys, xs] & (comp[ys, xs] != k)
            _, n_sides = ndi.label(sides)
            assert n_sides >= 2, f"doorway {k} at {sl} is not in a wall gap"
            # the opening itself: doorway cells with a wall on both sides across it
            occ = ~plan.free[ys, xs]
            dk = comp[ys, xs] == k
            walls_lr = ndi.binary_dilation(occ, structure=np.ones((1, 3))) & dk
            walls_ud = ndi.binary_dilation(occ, structure=np.ones((3, 1))) & dk
            assert walls_lr.any() or walls_ud.any()


def test_corridor_widths_in_range_and_measured(plans):
    all_widths = []
    for plan, info in zip(*plans):
        for (y0, y1, x0, x1), width, axis in zip(info["corridors"], info["corridor_widths"],
                                                 info["corridor_axes"]):
            assert 1.2 - 0.05 <= width <= 5.0 + 0.05
            all_widths.append(width)
            # the free run across the corridor, at the corridor's most common profile
            horizontal = axis == "horizontal"
            strip = plan.free[y0:y1, x0:x1]
            runs = strip.sum(axis=0) if horizontal else strip.sum(axis=1)
            values, counts = np.unique(runs, return_counts=True)
            mode = values[np.argmax(counts)] * plan.resolution
            assert abs(mode - width) < 1e-9
            # walls bound it: the cells just outside its long sides are mostly occupied
            if horizontal and y0 > 0 and y1 < plan.shape[0]:
                outside = np.r_[plan.free[y0 - 1, x0:x1], plan.free[y1, x0:x1]]
                assert outside.mean() < 0.5
    assert max(all_widths) - min(all_widths) > 1.0  # the buildings differ


def test_door_widths_several(plans):
    widths = np.concatenate([info["door_widths"] for info in plans[1]])
    assert widths.min() >= 0.7 - 0.05 and widths.max() <= 2.2 + 0.05
    assert (widths > 1.3).any() and (widths < 1.1).any()


def test_deterministic_and_independent_of_n():
    a = make_floor_plans(3, building_length=(18, 25), random_state=7)
    b = make_floor_plans(5, building_length=(18, 25), random_state=7)
    for p, q in zip(a, b):
        np.testing.assert_array_equal(p.occupancy, q.occupancy)
        np.testing.assert_array_equal(p.labels, q.labels)
    c = make_floor_plans(1, building_length=(18, 25), random_state=8)[0]
    assert c.shape != a[0].shape or not np.array_equal(c.labels, a[0].labels)


def test_corridor_width_parameter_respected():
    narrow = make_floor_plans(4, corridor_width=(1.2, 1.5), building_length=(18, 25),
                              random_state=0, return_info=True, rotation_prob=0)[1]
    wide = make_floor_plans(4, corridor_width=(4.0, 5.0), building_length=(18, 25),
                            random_state=0, return_info=True, rotation_prob=0)[1]
    for info in narrow:
        assert max(info["corridor_widths"]) <= 1.5 + 0.05
    for info in wide:
        assert min(info["corridor_widths"]) >= 4.0 - 0.05


def test_turned_plans_have_diagonal_walls(turned):
    for plan, info in zip(*turned):
        assert 5 <= info["rotation"] <= 85
        # an axis-aligned plan has its free cells' bounding box nearly full of the
        # building; a turned one leaves the corners of the image empty
        rows, cols = np.nonzero(plan.free)
        box = (np.ptp(rows) + 1) * (np.ptp(cols) + 1)
        assert plan.free.sum() / box < 0.8


def test_crossings_meet_every_horizontal_corridor(plans, junctions):
    def crossed(info):
        horizontal = [c for c, a in zip(info["corridors"], info["corridor_axes"])
                      if a == "horizontal"]
        vertical = [c for c, a in zip(info["corridors"], info["corridor_axes"])
                    if a == "vertical"]
        # a four-way junction: vertical corridors at the same columns end on the two
        # long sides of a horizontal corridor
        return [any(a[2:] == b[2:] and a[1] == y0 and b[0] == y1
                    for a in vertical for b in vertical) for y0, y1, _, _ in horizontal]

    for plan, info in zip(*junctions):
        assert all(crossed(info))
        # on the map: corridor cells on both sides of every horizontal corridor
        for (y0, y1, x0, x1), axis in zip(info["corridors"], info["corridor_axes"]):
            if axis == "horizontal":
                above = plan.labels[y0 - 1, x0:x1] == CORRIDOR
                below = plan.labels[y1, x0:x1] == CORRIDOR
                assert (above & below).any()
    # by default four-way junctions are rare
    assert np.mean([c for info in plans[1] for c in crossed(info)]) < 0.5


def test_lobbies_widen_corridors(plans, junctions):
    assert all(info["lobbies"] == [] for info in plans[1])
    lobbies = [(plan, lob, info) for plan, info in zip(*junctions) for lob in info["lobbies"]]
    assert len(lobbies) >= 2
    for plan, (y0, y1, x0, x1), info in lobbies:
        assert 4.0 - 0.05 <= (x1 - x0) * plan.resolution <= 8.0 + 0.05
        cells = plan.labels[y0:y1, x0:x1]
        # a corridor bay, apart from doorway labels and furniture of the rooms around
        assert np.mean(cells[cells >= 0] == CORRIDOR) > 0.85
        # it opens onto a horizontal corridor across its whole width
        assert any(a == "horizontal" and (c[1] == y0 or c[0] == y1) and c[2] <= x0
                   and x1 <= c[3] for c, a in zip(info["corridors"], info["corridor_axes"]))


def test_scans_can_be_cast(plans):
    plan = plans[0][0]
    poses = plan.sample_poses("stride", stride=40)
    scans = plan.simulate_scans(poses, n_beams=36)
    X = np.asarray(getattr(scans, "ranges", scans))  # an array or LaserScans
    y = plan.labels_at(poses).astype(str)
    assert X.shape[1] == 36 and (X > 0).all()
    assert set(np.unique(y)) <= {"room", "corridor", "doorway"}


@pytest.mark.parametrize("kwargs, match", [
    (dict(n_plans=0), "n_plans"),
    (dict(corridor_width=(2.0, 1.0)), "corridor_width"),
    (dict(hall_prob=1.5), "hall_prob"),
    (dict(irregular=-0.1), "irregular"),
    (dict(door_width=(0.7, 3.0)), "door_width"),
    (dict(random_state="a"), "random_state"),
    (dict(crossing_prob=2.0), "crossing_prob"),
    (dict(lobby_prob=-0.5), "lobby_prob"),
    (dict(lobby_size=(8.0, 4.0)), "lobby_size"),
])
def test_bad_parameters(kwargs, match):
    kwargs = {"n_plans": 1, **kwargs}
    with pytest.raises(ValueError, match=match):
        make_floor_plans(**kwargs)
