"""A procedural generator of labelled floor plans (rooms along corridors, doorways)."""

from __future__ import annotations

import numbers

import numpy as np
from sklearn.utils import check_random_state

from skboostrange.maps import IPA_CLASS_VALUES, LabelledMap
from skboostrange.maps._grid import FREE, OCCUPIED

__all__ = ["make_floor_plan"]


def _check_range(name, value, low=0.0):
    lo, hi = (value, value) if isinstance(value, numbers.Real) else tuple(value)
    if not low < lo <= hi:
        raise ValueError(f"{name} must be a positive number or a (low, high) pair with "
                         f"{low} < low <= high, got {value!r}.")
    return float(lo), float(hi)


def make_floor_plan(
    n_rooms: int = 8,
    *,
    n_corridors: int = 1,
    corridor_width: float | tuple[float, float] = (1.6, 2.6),
    room_width: float | tuple[float, float] = (3.0, 6.0),
    room_depth: float | tuple[float, float] = (3.0, 6.0),
    wall_thickness: float = 0.15,
    door_width: float | tuple[float, float] = (0.8, 1.1),
    doorway_depth: float = 0.4,
    inner_door_prob: float = 0.3,
    clutter: float = 0.0,
    resolution: float = 0.05,
    random_state: int | np.random.RandomState | None = None,
) -> LabelledMap:
    """Generate a labelled occupancy grid of rooms on both sides of corridors.

    Each corridor is a horizontal strip with rooms above and below it; rooms are
    separated by walls, each room opens onto its corridor through one door, and
    neighbouring rooms are sometimes connected by an inner door. Corridors are stacked
    vertically (the rooms between two corridors open onto the lower one) and joined at
    their left end by a vertical corridor. The cells in a door opening and within
    ``doorway_depth`` of it on both sides are labelled ``"doorway"`` (the ipa maps label
    a similar square around each door); the other free cells are ``"room"`` or
    ``"corridor"``. Clutter adds occupied boxes (furniture) inside the rooms.

    Parameters
    ----------
    n_rooms : int, default=8
        Approximate number of rooms along each side of each corridor (the corridor
        length is ``n_rooms`` mean room widths).
    n_corridors : int, default=1
        Number of horizontal corridors.
    corridor_width, room_width, room_depth : float or (float, float)
        Sizes in metres (defaults (1.6, 2.6), (3, 6), (3, 6)); a pair draws uniformly
        in that range.
    wall_thickness : float, default=0.15
        Wall thickness in metres (at least one cell).
    door_width : float or (float, float), default=(0.8, 1.1)
        Width of the doors in metres.
    doorway_depth : float, default=0.4
        How far the doorway label extends from the door into both sides, metres.
    inner_door_prob : float, default=0.3
        Probability that a wall between two neighbouring rooms has a door.
    clutter : float, default=0.0
        Expected number of furniture boxes (0.3 to 1.2 m) per room.
    resolution : float, default=0.05
        Metres per cell.
    random_state : int, RandomState or None, default=None
        Seed.

    Returns
    -------
    floor_plan : LabelledMap
        The grid with ``classes == ["room", "corridor", "doorway"]`` and the origin at
        ``(0, 0)``; :meth:`LabelledMap.save` writes it as PGM images with the ipa
        label encoding and a map_server YAML file.

    See Also
    --------
    LabelledMap.simulate_scans : Ray-cast scans from the free cells.

    References
    ----------
    .. [1] O. Martinez Mozos, C. Stachniss and W. Burgard, "Supervised learning of
       places from range data using AdaBoost", ICRA 2005 (training on simulated
       scans of labelled maps).

    Examples
    --------
    >>> from skboostrange.datasets import make_floor_plan
    >>> plan = make_floor_plan(n_rooms=3, random_state=0)
    >>> list(plan.classes)
    ['room', 'corridor', 'doorway']
    >>> bool(plan.free.any())
    True
    """
    if not isinstance(n_rooms, numbers.Integral) or n_rooms < 1:
        raise ValueError(f"n_rooms must be a positive integer, got {n_rooms!r}.")
    if not isinstance(n_corridors, numbers.Integral) or n_corridors < 1:
        raise ValueError(f"n_corridors must be a positive integer, got {n_corridors!r}.")
    if not isinstance(resolution, numbers.Real) or not resolution > 0:
        raise ValueError(f"resolution must be positive, got {resolution!r}.")
    if not 0 <= inner_door_prob <= 1:
        raise ValueError(f"inner_door_prob must be in [0, 1], got {inner_door_prob!r}.")
    if not clutter >= 0:
        raise ValueError(f"clutter must be >= 0, got {clutter!r}.")
    cw = _check_range("corridor_width", corridor_width)
    rw = _check_range("room_width", room_width)
    rd = _check_range("room_depth", room_depth)
    dw = _check_range("door_width", door_width)
    if dw[1] >= rw[0]:
        raise ValueError(f"door_width={door_width!r} must be smaller than room_width.")
    rng = check_random_state(random_state)

    def cells(metres):
        return max(1, int(round(metres / resolution)))

    def draw(bounds):
        return cells(rng.uniform(*bounds))

    t = cells(wall_thickness)
    margin = cells(doorway_depth)
    length = cells(n_rooms * (rw[0] + rw[1]) / 2)
    vert_w = draw(cw)  # the vertical corridor at the left joins the corridors
    x_start = t + vert_w + t
    width = x_start + length + t
    # vertical layout, rows counted from the bottom: rooms, corridor, rooms, ...
    bands = []  # (kind, y0, height, room depths) for rooms below/above each corridor
    y = t
    depth_max = cells(rd[1])
    for c in range(n_corridors):
        if c == 0:
            bands.append(("rooms_below", y, depth_max))
            y += depth_max + t
        c_w = draw(cw)
        bands.append(("corridor", y, c_w))
        y += c_w + t
        bands.append(("rooms_above", y, depth_max))
        y += depth_max + t
    height = y
    room_id, corr_id, door_id = 0, 1, 2
    occ = np.full((height, width), OCCUPIED, dtype=np.uint8)
    lab = np.full((height, width), -1, dtype=np.intp)

    def carve(y0, y1, x0, x1, label):
        occ[y0:y1, x0:x1] = FREE
        lab[y0:y1, x0:x1] = label

    def door_label(y0, y1, x0, x1):
        # the doorway label overwrites room/corridor labels of free cells near the door
        ys, xs = slice(max(y0, 0), min(y1, height)), slice(max(x0, 0), min(x1, width))
        sub_free = occ[ys, xs] == FREE
        lab[ys, xs][sub_free] = door_id

    corridors = [(y0, h) for kind, y0, h in bands if kind == "corridor"]
    # the vertical corridor joins every horizontal corridor at the left
    vy0 = corridors[0][0]
    vy1 = corridors[-1][0] + corridors[-1][1]
    carve(vy0, vy1, t, t + vert_w, corr_id)
    for y0, h in corridors:
        carve(y0, y0 + h, t, width - t, corr_id)

    doors = []  # rectangles (y0, y1, x0, x1) of openings, labelled after the clutter
    rooms = []
    for kind, y0, h in bands:
        if kind == "corridor":
            continue
        # the corridor this band of rooms opens onto
        below = kind == "rooms_above"  # the band's corridor lies below it
        x = x_start
        prev = None
        while x < width - t - cells(rw[0]) // 2:
            w = min(draw(rw), width - t - x)
            d = draw(rd)
            if below:  # room sits on top of the corridor's upper wall
                ry0, ry1 = y0, y0 + d
                wy0, wy1 = y0 - t, y0
            else:  # room hangs below the corridor's lower wall
                ry0, ry1 = y0 + h - d, y0 + h
                wy0, wy1 = y0 + h, y0 + h + t
            carve(ry0, ry1, x, x + w, room_id)
            rooms.append((ry0, ry1, x, x + w))
            # the door onto the corridor
            door = min(draw(dw), w - 2)
            dx0 = x + 1 + rng.randint(0, max(1, w - door - 1))
            carve(wy0, wy1, dx0, dx0 + door, door_id)
            doors.append((wy0 - margin, wy1 + margin, dx0, dx0 + door))
            # an inner door to the previous room of this band
            if prev is not None and rng.rand() < inner_door_prob:
                py0, py1 = max(prev[0], ry0), min(prev[1], ry1)
                if py1 - py0 > door + 2:
                    dy0 = py0 + 1 + rng.randint(0, py1 - py0 - door - 1)
                    carve(dy0, dy0 + door, x - t, x, door_id)
                    doors.append((dy0, dy0 + door, x - t - margin, x + margin))
            prev = (ry0, ry1)
            x += w + t
    # furniture: boxes inside rooms, away from the doors
    n_boxes = rng.poisson(clutter * len(rooms)) if clutter > 0 else 0
    keep_clear = np.zeros_like(occ, dtype=bool)
    for y0, y1, x0, x1 in doors:
        keep_clear[max(y0 - margin, 0):y1 + margin, max(x0 - margin, 0):x1 + margin] = True
    for _ in range(n_boxes):
        ry0, ry1, rx0, rx1 = rooms[rng.randint(len(rooms))]
        bh, bw = draw((0.3, 1.2)), draw((0.3, 1.2))
        if ry1 - ry0 <= bh + 2 or rx1 - rx0 <= bw + 2:
            continue
        by0 = rng.randint(ry0 + 1, ry1 - bh)
        bx0 = rng.randint(rx0 + 1, rx1 - bw)
        if keep_clear[by0:by0 + bh, bx0:bx0 + bw].any():
            continue
        occ[by0:by0 + bh, bx0:bx0 + bw] = OCCUPIED
        lab[by0:by0 + bh, bx0:bx0 + bw] = -1
    for y0, y1, x0, x1 in doors:
        door_label(y0, y1, x0, x1)
    classes = [IPA_CLASS_VALUES[v] for v in (77, 115, 179)]
    return LabelledMap(occ[::-1].copy(), resolution=float(resolution),
                       origin=(0.0, 0.0, 0.0), labels=lab[::-1].copy(), classes=classes)
