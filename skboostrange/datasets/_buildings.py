"""Many different labelled buildings for training place classifiers that transfer."""

from __future__ import annotations

import numbers

import numpy as np
from scipy import ndimage as ndi

from skboostrange.maps import LabelledMap

__all__ = ["make_floor_plans"]

ROOM, CORRIDOR, DOORWAY = 0, 1, 2
_FREE, _OCC = 0, 1


def _pair(name, value, low=0.0):
    if isinstance(value, numbers.Real):
        lo = hi = float(value)
    else:
        try:
            lo, hi = (float(v) for v in value)
        except (TypeError, ValueError):
            raise ValueError(f"{name} must be a number or a (low, high) pair, "
                             f"got {value!r}.") from None
    if not (np.isfinite(lo) and np.isfinite(hi) and low < lo <= hi):
        raise ValueError(f"{name} must be a number or a (low, high) pair with "
                         f"{low} < low <= high, got {value!r}.")
    return lo, hi


def _prob(name, value):
    if not isinstance(value, numbers.Real) or not 0.0 <= value <= 1.0:
        raise ValueError(f"{name} must be a probability in [0, 1], got {value!r}.")
    return float(value)


class _Plan:
    """Grid under construction: occupancy, labels and the rectangles drawn so far."""

    def __init__(self, height, width, res, rng):
        self.occ = np.full((height, width), _OCC, dtype=np.uint8)
        self.lab = np.full((height, width), -1, dtype=np.intp)
        self.res = res
        self.rng = rng
        self.keep_clear = np.zeros((height, width), dtype=bool)
        self.doors = []  # (y0, y1, x0, x1) of each opening through a wall
        self.door_widths = []

    def cells(self, metres):
        return max(1, int(round(metres / self.res)))

    def draw(self, bounds):
        return self.cells(self.rng.uniform(*bounds))

    def carve(self, rect, label):
        y0, y1, x0, x1 = rect
        self.occ[y0:y1, x0:x1] = _FREE
        self.lab[y0:y1, x0:x1] = label

    def block(self, y0, y1, x0, x1):
        h, w = self.occ.shape
        y0, y1, x0, x1 = max(y0, 0), min(y1, h), max(x0, 0), min(x1, w)
        if y1 <= y0 or x1 <= x0 or self.keep_clear[y0:y1, x0:x1].any():
            return False
        self.occ[y0:y1, x0:x1] = _OCC
        self.lab[y0:y1, x0:x1] = -1
        return True


def _split_bsp(rect, max_side, min_side, t, rng, cells_of):
    """Split ``rect`` (y0, y1, x0, x1) recursively until no side exceeds ``max_side``."""
    y0, y1, x0, x1 = rect
    h, w = y1 - y0, x1 - x0
    if max(h, w) <= max_side or max(h, w) < 2 * min_side + t:
        return [rect]
    along_y = h > w if h != w else rng.rand() < 0.5
    side = h if along_y else w
    if side < 2 * min_side + t:
        along_y = not along_y
        side = w if along_y is False else h
        if side < 2 * min_side + t:
            return [rect]
    lo, hi = min_side, side - min_side - t
    s = rng.randint(lo, hi + 1)
    if along_y:
        a, b = (y0, y0 + s, x0, x1), (y0 + s + t, y1, x0, x1)
    else:
        a, b = (y0, y1, x0, x0 + s), (y0, y1, x0 + s + t, x1)
    return (_split_bsp(a, max_side, min_side, t, rng, cells_of)
            + _split_bsp(b, max_side, min_side, t, rng, cells_of))


def _shared_wall(a, b, t):
    """The wall between rectangles ``a`` and ``b`` separated by ``t`` cells, or None.

    Returns ``(axis, wall0, wall1, lo, hi)``: for ``axis == 0`` the wall occupies rows
    ``wall0:wall1`` and the two rectangles overlap in columns ``lo:hi``; for
    ``axis == 1`` columns ``wall0:wall1`` and rows ``lo:hi``.
    """
    ay0, ay1, ax0, ax1 = a
    by0, by1, bx0, bx1 = b
    for (p1, q0), axis in (((ay1, by0), 0), ((by1, ay0), 0), ((ax1, bx0), 1),
                           ((bx1, ax0), 1)):
        if q0 - p1 != t:
            continue
        if axis == 0:
            lo, hi = max(ax0, bx0), min(ax1, bx1)
        else:
            lo, hi = max(ay0, by0), min(ay1, by1)
        if hi > lo:
            return axis, p1, q0, lo, hi
    return None


def _open_door(plan, wall, width, depth, margin):
    """Cut a door of ``width`` cells through ``wall``; False when it does not fit."""
    axis, w0, w1, lo, hi = wall
    if hi - lo < width + 2 * margin:
        return False
    occ = plan.occ
    for _ in range(8):
        p = plan.rng.randint(lo + margin, hi - width - margin + 1)
        if axis == 0:
            ok = (occ[w0 - 1, p:p + width] == _FREE).all() and \
                (occ[w1, p:p + width] == _FREE).all()
        else:
            ok = (occ[p:p + width, w0 - 1] == _FREE).all() and \
                (occ[p:p + width, w1] == _FREE).all()
        if ok:
            break
    else:
        return False
    if axis == 0:
        rect = (w0, w1, p, p + width)
        zone = (w0 - depth, w1 + depth, p, p + width)
    else:
        rect = (p, p + width, w0, w1)
        zone = (p, p + width, w0 - depth, w1 + depth)
    plan.carve(rect, DOORWAY)
    plan.doors.append(zone)
    plan.door_widths.append(width * plan.res)
    y0, y1, x0, x1 = zone
    plan.keep_clear[max(y0 - margin, 0):y1 + margin, max(x0 - margin, 0):x1 + margin] = True
    return True


def _one_plan(rng, *, res, corridor_width, room_size, hall_size, hall_prob, l_room_prob,
              open_plan_prob, chamfer_prob, rotation_prob, clutter, door_widths, wide_door_prob, irregular,
              doorway_depth, wall_thickness, building_length, crossing_prob=0.0, lobby_prob=0.0,
              lobby_size=(4.0, 10.0)):
    cells = lambda m: max(1, int(round(m / res)))  # noqa: E731
    t = cells(rng.uniform(*wall_thickness))
    depth = cells(doorway_depth)
    margin = cells(0.15)
    min_room = cells(room_size[0])
    max_room = cells(room_size[1])
    # ---- vertical layout: strips of rooms between horizontal corridors
    n_h = 1 if rng.rand() < 0.55 else 2
    lo_w, hi_w = corridor_width
    base_w = rng.triangular(lo_w, lo_w + 0.25 * (hi_w - lo_w), hi_w)
    def corr_w():  # noqa: E306 - corridors of one building have similar widths
        lo, hi = corridor_width
        return cells(float(np.clip(base_w * rng.uniform(0.8, 1.25), lo, hi)))
    strip_depths = [cells(rng.uniform(room_size[0], min(2 * room_size[1], 14.0)))
                    for _ in range(n_h + 1)]
    h_widths = [corr_w() for _ in range(n_h)]
    length = cells(rng.uniform(*building_length))
    width = t + length + t
    rows = [t]
    for i in range(n_h):
        rows.append(rows[-1] + strip_depths[i] + t)        # start of corridor i
        rows.append(rows[-1] + h_widths[i] + t)            # start of strip i + 1
    height = rows[-1] + strip_depths[-1] + t
    plan = _Plan(height, width, res, rng)
    strips = []
    for i in range(n_h + 1):
        y0 = rows[2 * i]
        strips.append((y0, y0 + strip_depths[i]))
    corridors = []
    for i in range(n_h):
        y0 = rows[2 * i + 1]
        corridors.append((y0, y0 + h_widths[i], t, width - t))
    corridor_axes = ["horizontal"] * n_h
    # ---- a corridor across the whole building: crossings with every horizontal one
    cross = None
    if crossing_prob > 0 and rng.rand() < crossing_prob:
        vw = corr_w()
        x0 = t + int(rng.uniform(0.2, 0.8) * (length - vw))
        cross = (x0, x0 + vw)
    # ---- vertical corridors: connectors between two corridors, branches to the edge
    blocks = []
    lobbies = []
    for si, (sy0, sy1) in enumerate(strips):
        between = 0 < si < n_h
        n_v = 0
        if between:
            n_v = rng.choice([0, 1, 2], p=[0.3, 0.45, 0.25])
        elif rng.rand() < 0.35:
            n_v = 1
        xs = [cross] if cross is not None else []
        if n_v:
            spots = np.sort(rng.uniform(0, 1, size=n_v))
            for s in spots:
                vw = corr_w()
                x0 = t + int(s * (length - vw))
                x0 = int(np.clip(x0, t, width - t - vw))
                if cross is None and xs and x0 < xs[-1][1] + t + min_room:
                    continue
                if cross is not None and any(x0 < b + t + min_room and a < x0 + vw + t + min_room
                                             for a, b in xs):
                    continue
                xs.append((x0, x0 + vw))
        if cross is not None:
            xs.sort()
        # the corridor reaches through the walls into the corridors it joins
        for x0, x1 in xs:
            ya = sy0 - t if si > 0 else sy0
            yb = sy1 + t if si < n_h else sy1
            corridors.append((ya, yb, x0, x1))
            corridor_axes.append("vertical")
        # a lobby: a wide bay of a corridor reaching into the strip from one side
        lobby = None
        if lobby_prob > 0 and rng.rand() < lobby_prob:
            sides = ([0] if si > 0 else []) + ([1] if si < n_h else [])
            side = sides[rng.randint(len(sides))]
            lw = cells(rng.uniform(*lobby_size))
            ld = min(cells(rng.uniform(0.5, 1.0) * lobby_size[1]), sy1 - sy0)
            if sy1 - sy0 - ld < t + min_room:
                ld = sy1 - sy0  # the whole depth of the strip
            free_x = [(a, b) for a, b in zip(
                [t] + [x1 + t for _, x1 in xs], [x0 - t for x0, _ in xs] + [width - t])
                if b - a >= lw]
            if free_x:
                a, b = free_x[rng.randint(len(free_x))]
                lx0 = a + rng.randint(0, b - a - lw + 1)
                if side == 0:
                    lobby = (sy0 - t, sy0 + ld, lx0, lx0 + lw)
                    rest = (sy0 + ld + t, sy1)
                else:
                    lobby = (sy1 - ld, sy1 + t, lx0, lx0 + lw)
                    rest = (sy0, sy1 - ld - t)
                lobbies.append(lobby)
                if rest[1] - rest[0] >= min_room:
                    blocks.append((rest[0], rest[1], lx0, lx0 + lw))
        # blocks of rooms between the vertical corridors (and the lobby)
        cuts = sorted(xs + ([lobby[2:]] if lobby else []))
        edges = [t] + [v for x0, x1 in cuts for v in (x0 - t, x1 + t)] + [width - t]
        for a, b in zip(edges[0::2], edges[1::2]):
            if b - a >= min_room:
                blocks.append((sy0, sy1, a, b))
    for c in corridors + lobbies:
        plan.carve(c, CORRIDOR)
    # ---- rooms: halls, subdivided blocks, L-shapes, open-plan offices
    rooms = []
    for blk in blocks:
        if rng.rand() < hall_prob:
            side = cells(rng.uniform(*hall_size))
            rooms += _split_bsp(blk, max(side, max_room), min_room, t, rng, cells)
        else:
            rooms += _split_bsp(blk, cells(rng.uniform(room_size[0] * 1.6, room_size[1])),
                                min_room, t, rng, cells)
    for r in rooms:
        plan.carve(r, ROOM)
    cutouts = []
    for y0, y1, x0, x1 in rooms:
        h, w = y1 - y0, x1 - x0
        if h >= cells(3.5) and w >= cells(3.5) and rng.rand() < l_room_prob:
            ch = int(h * rng.uniform(0.3, 0.6))
            cw = int(w * rng.uniform(0.3, 0.6))
            cy = y0 if rng.rand() < 0.5 else y1 - ch
            cx = x0 if rng.rand() < 0.5 else x1 - cw
            plan.occ[cy:cy + ch, cx:cx + cw] = _OCC  # a shaft or a neighbour's corner
            plan.lab[cy:cy + ch, cx:cx + cw] = -1
            cutouts.append((cy, cy + ch, cx, cx + cw))

    # chamfered corners: diagonal walls (octagonal halls, wedge-shaped rooms)
    for y0, y1, x0, x1 in rooms:
        h, w = y1 - y0, x1 - x0
        if min(h, w) < cells(3.0) or rng.rand() >= chamfer_prob:
            continue
        size = int(min(h, w) * rng.uniform(0.15, 0.45))
        yy, xx = np.mgrid[0:size, 0:size]
        tri = yy + xx < size
        for corner in rng.permutation(4)[: rng.randint(1, 5)]:
            t_ = tri[::-1] if corner in (2, 3) else tri
            t_ = t_[:, ::-1] if corner in (1, 3) else t_
            ys = slice(y0, y0 + size) if corner in (0, 1) else slice(y1 - size, y1)
            xs = slice(x0, x0 + size) if corner in (0, 2) else slice(x1 - size, x1)
            plan.occ[ys, xs][t_] = _OCC
            plan.lab[ys, xs][t_] = -1

    def door_width():
        if rng.rand() < wide_door_prob:
            return cells(rng.uniform(*door_widths[1]))
        return cells(rng.uniform(*door_widths[0]))

    # ---- doors: every room opens onto a corridor or onto a room that is reachable
    connected = [False] * len(rooms)
    for i, r in enumerate(rooms):
        walls = [w for c in corridors + lobbies if (w := _shared_wall(r, c, t)) is not None]
        rng.shuffle(walls)
        n_doors = 1 + (rng.rand() < 0.2)
        for w in walls:
            if n_doors and _open_door(plan, w, door_width(), depth, margin):
                connected[i] = True
                n_doors -= 1
    for _ in range(len(rooms)):
        changed = False
        for i, r in enumerate(rooms):
            if connected[i]:
                continue
            for j in rng.permutation(len(rooms)):
                if not connected[j]:
                    continue
                w = _shared_wall(r, rooms[j], t)
                if w is not None and _open_door(plan, w, door_width(), depth, margin):
                    connected[i] = changed = True
                    break
        if not changed:
            break
    # extra inner doors between neighbouring rooms
    for i, r in enumerate(rooms):
        for j in range(i + 1, len(rooms)):
            if rng.rand() < 0.15:
                w = _shared_wall(r, rooms[j], t)
                if w is not None:
                    _open_door(plan, w, door_width(), depth, margin)
    # wide openings between neighbouring rooms join them into one irregular room
    for i, r in enumerate(rooms):
        for j in range(i + 1, len(rooms)):
            w = _shared_wall(r, rooms[j], t)
            if w is None or rng.rand() >= 0.5 * l_room_prob:
                continue
            axis, w0, w1, lo, hi = w
            span = hi - lo
            if span < cells(2.5):
                continue
            a = lo + rng.randint(0, span // 3 + 1)
            b = hi - rng.randint(0, span // 3 + 1)
            rect = (w0, w1, a, b) if axis == 0 else (a, b, w0, w1)
            y0, y1, x0, x1 = rect
            if plan.keep_clear[y0:y1, x0:x1].any():
                continue
            plan.carve(rect, ROOM)
            connected[i] = connected[j] = connected[i] or connected[j]
    # ---- irregular walls: pillars along corridors, bumps and niches along room walls
    for (cy0, cy1, cx0, cx1), axis in zip(corridors, corridor_axes):
        horizontal = axis == "horizontal"
        if rng.rand() < irregular * 0.6:
            step = cells(rng.uniform(2.5, 6.0))
            size = cells(rng.uniform(0.25, 0.5))
            prot = cells(rng.uniform(0.1, 0.35))
            both = rng.rand() < 0.5
            if horizontal:
                for x in range(cx0 + step // 2, cx1 - size, step):
                    plan.block(cy0, cy0 + prot, x, x + size)
                    if both:
                        plan.block(cy1 - prot, cy1, x, x + size)
            else:
                for y in range(cy0 + step // 2, cy1 - size, step):
                    plan.block(y, y + size, cx0, cx0 + prot)
                    if both:
                        plan.block(y, y + size, cx1 - prot, cx1)
    for y0, y1, x0, x1 in rooms:
        n_bumps = rng.poisson(irregular * 2.0)
        for _ in range(n_bumps):
            prot = cells(rng.uniform(0.1, 0.6))
            run = cells(rng.uniform(0.3, 1.8))
            side = rng.randint(4)
            if side < 2 and x1 - x0 > run + 2:
                x = rng.randint(x0, x1 - run)
                yy = y0 if side == 0 else y1 - prot
                plan.block(yy, yy + prot, x, x + run)
            elif side >= 2 and y1 - y0 > run + 2:
                y = rng.randint(y0, y1 - run)
                xx = x0 if side == 2 else x1 - prot
                plan.block(y, y + run, xx, xx + prot)
    # ---- furniture
    for y0, y1, x0, x1 in rooms:
        h, w = y1 - y0, x1 - x0
        area = h * w * res * res
        if h >= cells(6) and w >= cells(6) and rng.rand() < open_plan_prob:
            # rows of desks with aisles
            dw_, dd = cells(rng.uniform(1.2, 2.0)), cells(rng.uniform(0.6, 0.9))
            aisle = cells(rng.uniform(1.0, 1.6))
            for yy in range(y0 + aisle, y1 - dd - aisle, dd * 2 + aisle):
                for xx in range(x0 + aisle, x1 - dw_ - aisle, dw_ + cells(0.3)):
                    plan.block(yy, yy + 2 * dd, xx, xx + dw_)
            n_extra = rng.poisson(area * clutter / 20.0)
        else:
            n_extra = rng.poisson(area * clutter / 10.0)
        for _ in range(n_extra):
            kind = rng.rand()
            if kind < 0.3:  # cabinet or shelf against a wall
                long, deep = cells(rng.uniform(0.6, 2.5)), cells(rng.uniform(0.3, 0.7))
                side = rng.randint(4)
                if side < 2 and w > long + 2:
                    xx = rng.randint(x0, x1 - long)
                    yy = y0 if side == 0 else y1 - deep
                    plan.block(yy, yy + deep, xx, xx + long)
                elif side >= 2 and h > long + 2:
                    yy = rng.randint(y0, y1 - long)
                    xx = x0 if side == 2 else x1 - deep
                    plan.block(yy, yy + long, xx, xx + deep)
            elif kind < 0.55:  # table or desk
                bh, bw = cells(rng.uniform(0.5, 1.8)), cells(rng.uniform(0.5, 1.8))
                if h > bh + 2 and w > bw + 2:
                    yy, xx = rng.randint(y0 + 1, y1 - bh), rng.randint(x0 + 1, x1 - bw)
                    plan.block(yy, yy + bh, xx, xx + bw)
            elif kind < 0.93:  # a table seen at leg height: four legs
                th_, tw_ = cells(rng.uniform(0.6, 1.8)), cells(rng.uniform(0.6, 1.8))
                leg = cells(rng.uniform(0.04, 0.1))
                if h > th_ + 4 and w > tw_ + 4:
                    yy, xx = rng.randint(y0 + 2, y1 - th_), rng.randint(x0 + 2, x1 - tw_)
                    for ly in (yy, yy + th_ - leg):
                        for lx in (xx, xx + tw_ - leg):
                            plan.block(ly, ly + leg, lx, lx + leg)
            else:  # chairs, bins, pillars: small obstacles
                s = cells(rng.uniform(0.05, 0.4))
                if h > s + 2 and w > s + 2:
                    yy, xx = rng.randint(y0 + 1, y1 - s), rng.randint(x0 + 1, x1 - s)
                    plan.block(yy, yy + s, xx, xx + s)
    # a few benches and cabinets in corridors
    for (cy0, cy1, cx0, cx1), axis in zip(corridors, corridor_axes):
        horizontal = axis == "horizontal"
        long_side = max(cy1 - cy0, cx1 - cx0) * res
        for _ in range(rng.poisson(clutter * long_side / 15.0)):
            run, deep = cells(rng.uniform(0.5, 2.0)), cells(rng.uniform(0.2, 0.5))
            if horizontal and cx1 - cx0 > run + 2:
                xx = rng.randint(cx0, cx1 - run)
                yy = cy0 if rng.rand() < 0.5 else cy1 - deep
                plan.block(yy, yy + deep, xx, xx + run)
            elif not horizontal and cy1 - cy0 > run + 2:
                yy = rng.randint(cy0, cy1 - run)
                xx = cx0 if rng.rand() < 0.5 else cx1 - deep
                plan.block(yy, yy + run, xx, xx + deep)
    # ---- doorway labels around each opening (the ipa maps label about 1 m squares)
    for y0, y1, x0, x1 in plan.doors:
        ys = slice(max(y0, 0), min(y1, height))
        xs = slice(max(x0, 0), min(x1, width))
        sub = plan.occ[ys, xs] == _FREE
        plan.lab[ys, xs][sub] = DOORWAY
    angle = 0.0
    if rng.rand() < rotation_prob:
        # the whole building turned: walls at any angle, as rasterised by a map
        angle = float(rng.uniform(5.0, 85.0))
        occ = ndi.rotate(plan.occ.astype(np.float32), angle, order=1, reshape=True,
                         cval=1.0, prefilter=False) > 0.35
        lab = ndi.rotate(plan.lab + 1, angle, order=0, reshape=True, cval=0,
                         prefilter=False) - 1
        free = ~occ
        unlabelled = free & (lab < 0)
        if unlabelled.any():
            _, (ir, ic) = ndi.distance_transform_edt(lab < 0, return_indices=True)
            lab[unlabelled] = lab[ir[unlabelled], ic[unlabelled]]
        lab[~free] = -1
        plan.occ = np.where(free, _FREE, _OCC).astype(np.uint8)
        plan.lab = lab.astype(np.intp)
    # ---- keep the part reachable from the corridors; the rest is closed off
    free = plan.occ == _FREE
    comp, n_comp = ndi.label(free)
    if n_comp > 1:
        seed = comp[plan.lab == CORRIDOR]
        seed = seed[seed > 0]
        main = np.bincount(seed).argmax() if seed.size else \
            np.bincount(comp[comp > 0]).argmax()
        drop = free & (comp != main)
        plan.occ[drop] = _OCC
        plan.lab[drop] = -1
    info = dict(
        corridors=[tuple(int(v) for v in c) for c in corridors],
        corridor_axes=list(corridor_axes),
        corridor_widths=[(c[1] - c[0] if a == "horizontal" else c[3] - c[2]) * res
                         for c, a in zip(corridors, corridor_axes)],
        lobbies=[tuple(int(v) for v in r) for r in lobbies],
        rooms=[tuple(int(v) for v in r) for r in rooms],
        doors=[tuple(int(v) for v in d) for d in plan.doors],
        door_widths=list(plan.door_widths),
        wall_thickness=t * res,
        cutouts=cutouts,
        rotation=angle,
    )
    return plan.occ, plan.lab, info


def make_floor_plans(
    n_plans: int = 10,
    *,
    corridor_width: tuple[float, float] = (1.2, 5.0),
    room_size: tuple[float, float] = (2.5, 9.0),
    hall_size: tuple[float, float] = (10.0, 20.0),
    hall_prob: float = 0.15,
    l_room_prob: float = 0.3,
    open_plan_prob: float = 0.3,
    chamfer_prob: float = 0.2,
    rotation_prob: float = 0.5,
    crossing_prob: float = 0.0,
    lobby_prob: float = 0.0,
    lobby_size: tuple[float, float] = (4.0, 10.0),
    clutter: float | tuple[float, float] = (0.0, 1.5),
    door_width: tuple[float, float] = (0.7, 1.1),
    wide_door_width: tuple[float, float] = (1.3, 2.2),
    wide_door_prob: float = 0.2,
    irregular: float = 0.5,
    building_length: tuple[float, float] = (18.0, 55.0),
    wall_thickness: float | tuple[float, float] = (0.1, 0.3),
    doorway_depth: float = 0.4,
    resolution: float = 0.05,
    random_state: int | np.random.RandomState | None = None,
    return_info: bool = False,
) -> list[LabelledMap] | tuple[list[LabelledMap], list[dict]]:
    """Generate many different labelled buildings.

    Each building is a stack of strips of rooms between one or two horizontal
    corridors; vertical corridors join the two corridors (a ring or a ladder) or branch
    off to the outer wall (T and L layouts). Every strip is cut into rooms by binary
    space partitioning; some blocks stay whole as halls. Rooms get corner cut-outs
    (L-shaped rooms) or diagonal corners, wide openings into a neighbour (irregular,
    merged rooms), rows of desks (open-plan offices), cabinets, tables (boxes, or
    four legs as a laser at leg height sees them) and small obstacles; corridors get
    pillars and benches, walls get bumps and niches; half of the buildings are turned
    by an arbitrary angle. Every room is reachable: it has a
    door onto a corridor or onto a room that has one. Free cells that furniture cuts off
    are closed (made occupied), so the free space is one connected region.

    Labels follow the ipa_room_segmentation encoding of
    :func:`~skboostrange.datasets.load_ipa_map`: the cells of each door opening and
    the free cells within ``doorway_depth`` of it on both sides, across the door's
    width, are ``"doorway"``; corridor cells are ``"corridor"``; the rest of the free
    space (halls included) is ``"room"``.

    Plan ``i`` depends only on ``random_state`` and ``i`` (each plan has its own
    child seed), not on ``n_plans``, so more plans extend a training set without
    changing the earlier ones.

    Parameters
    ----------
    n_plans : int, default=10
        Number of buildings.
    corridor_width : (float, float), default=(1.2, 5.0)
        Range of corridor widths in metres. Each building draws a base width from a
        triangular distribution with its mode at a quarter of the range (narrow
        corridors are the common ones: 2.15 m for the default range); its corridors
        vary around it by -20 % to +25 % and stay in the range.
    room_size : (float, float), default=(2.5, 9.0)
        Smallest and largest side of an ordinary room, metres.
    hall_size : (float, float), default=(10.0, 20.0)
        Largest side of a hall, metres.
    hall_prob : float, default=0.15
        Probability that a block of rooms is cut into halls instead.
    l_room_prob : float, default=0.3
        Probability that a room loses a corner (an L-shaped room), and (half of it)
        that two neighbouring rooms are joined by a wide opening.
    open_plan_prob : float, default=0.3
        Probability that a room of at least 6 m x 6 m is an open-plan office.
    chamfer_prob : float, default=0.2
        Probability that a room of at least 3 m x 3 m has one to four corners cut
        off diagonally (octagonal halls, wedge-shaped rooms).
    rotation_prob : float, default=0.5
        Probability that the whole building is turned by an angle in 5-85 degrees
        (walls at any angle, rasterised as in a scanned map). The rectangles of
        ``return_info`` are those before the rotation (``info["rotation"]`` is the
        angle in degrees, counter-clockwise).
    crossing_prob : float, default=0.0
        Probability that a building has a corridor running across all its strips at
        one place, so that it crosses every horizontal corridor (four-way junctions;
        without it, junctions are T-shaped, or four-way only where a connector and a
        branch happen to meet).
    lobby_prob : float, default=0.0
        Probability, per strip of rooms, of a lobby: a bay labelled ``"corridor"``
        that widens a corridor into the strip (``lobby_size[0]`` to ``lobby_size[1]``
        along the corridor, half to all of ``lobby_size[1]`` deep, or the whole strip
        when the rest would be too small for a room); rooms behind it open onto it.
    lobby_size : (float, float), default=(4.0, 10.0)
        Range of lobby sizes in metres (see ``lobby_prob``).
    clutter : float or (float, float), default=(0.0, 1.5)
        Furniture per 10 m^2 of room (and per 15 m of corridor); a pair draws one value
        per building.
    door_width, wide_door_width : (float, float)
        Widths of single doors and of double doors or wide openings, metres.
    wide_door_prob : float, default=0.2
        Share of doors drawn from ``wide_door_width``.
    irregular : float, default=0.5
        Strength of wall irregularities: the probability of pillars along a corridor
        is ``0.6 * irregular``, and each room gets ``Poisson(2 * irregular)`` bumps.
    building_length : (float, float), default=(18.0, 55.0)
        Length of the building along its horizontal corridors, metres.
    wall_thickness : float or (float, float), default=(0.1, 0.3)
        Wall thickness in metres, drawn per building.
    doorway_depth : float, default=0.4
        How far the doorway label reaches from the opening into both sides.
    resolution : float, default=0.05
        Metres per cell.
    random_state : int, RandomState or None, default=None
        Seed.
    return_info : bool, default=False
        Also return, per plan, a dict with the corridor rectangles
        (``(row0, row1, col0, col1)`` in cells), their widths in metres and axes
        (``"horizontal"`` or ``"vertical"``), the room rectangles, the doorway
        rectangles, the door widths, the wall thickness and the clutter; ``"lobbies"``
        lists the lobby rectangles (not among the corridors).

    Returns
    -------
    plans : list of LabelledMap
        The buildings, classes ``["room", "corridor", "doorway"]``, origin ``(0, 0)``.
    infos : list of dict
        Only with ``return_info=True``.

    See Also
    --------
    skboostrange.maps.make_floor_plan : One simpler plan of rooms along corridors.
    skboostrange.model_selection.leave_one_domain_out : Validate across buildings.

    References
    ----------
    .. [1] O. Martinez Mozos, C. Stachniss and W. Burgard, "Supervised learning of
       places from range data using AdaBoost", ICRA 2005.

    Examples
    --------
    >>> from skboostrange.datasets import make_floor_plans
    >>> plans = make_floor_plans(2, building_length=(15, 20), random_state=0)
    >>> len(plans), list(plans[0].classes)
    (2, ['room', 'corridor', 'doorway'])
    >>> bool((plans[0].labels[plans[0].free] >= 0).all())
    True
    """
    from skboostrange.maps import IPA_CLASS_VALUES, LabelledMap

    if not isinstance(n_plans, numbers.Integral) or isinstance(n_plans, bool) \
            or n_plans < 1:
        raise ValueError(f"n_plans must be a positive integer, got {n_plans!r}.")
    if not isinstance(resolution, numbers.Real) or not resolution > 0:
        raise ValueError(f"resolution must be a positive number, got {resolution!r}.")
    cw = _pair("corridor_width", corridor_width)
    rs = _pair("room_size", room_size)
    hs = _pair("hall_size", hall_size)
    cl = _pair("clutter", clutter, low=-1e-12)
    dw = _pair("door_width", door_width)
    wdw = _pair("wide_door_width", wide_door_width)
    bl = _pair("building_length", building_length)
    wt = _pair("wall_thickness", wall_thickness)
    ls = _pair("lobby_size", lobby_size)
    if dw[1] + 0.3 > rs[0]:
        raise ValueError(f"door_width={door_width!r} must be at least 0.3 m smaller than "
                         f"the smallest room side {rs[0]!r}.")
    if bl[0] < 2 * rs[0]:
        raise ValueError(f"building_length={building_length!r} must be at least twice "
                         f"the smallest room side {rs[0]!r}.")
    if not isinstance(doorway_depth, numbers.Real) or doorway_depth < 0:
        raise ValueError(f"doorway_depth must be >= 0, got {doorway_depth!r}.")
    if not isinstance(irregular, numbers.Real) or not 0 <= irregular <= 1:
        raise ValueError(f"irregular must be in [0, 1], got {irregular!r}.")
    probs = {k: _prob(k, v) for k, v in dict(
        hall_prob=hall_prob, l_room_prob=l_room_prob, open_plan_prob=open_plan_prob,
        chamfer_prob=chamfer_prob, rotation_prob=rotation_prob,
        wide_door_prob=wide_door_prob, crossing_prob=crossing_prob,
        lobby_prob=lobby_prob).items()}
    if isinstance(random_state, np.random.RandomState):
        entropy = int(random_state.randint(2**31 - 1))
    elif random_state is None:
        entropy = None
    elif isinstance(random_state, numbers.Integral):
        entropy = int(random_state)
    else:
        raise ValueError(f"random_state must be an int, a RandomState or None, got "
                         f"{random_state!r}.")
    children = np.random.SeedSequence(entropy).spawn(int(n_plans))
    classes = [IPA_CLASS_VALUES[v] for v in (77, 115, 179)]
    plans, infos = [], []
    for child in children:
        rng = np.random.RandomState(np.random.MT19937(child))
        plan_clutter = rng.uniform(*cl)
        occ, lab, info = _one_plan(
            rng, res=float(resolution), corridor_width=cw, room_size=rs, hall_size=hs,
            clutter=plan_clutter, door_widths=(dw, wdw), irregular=float(irregular),
            doorway_depth=float(doorway_depth), wall_thickness=wt, building_length=bl,
            lobby_size=ls, **probs)
        info["clutter"] = plan_clutter
        plans.append(LabelledMap(occ, resolution=float(resolution), origin=(0.0, 0.0, 0.0),
                                 labels=lab, classes=classes))
        infos.append(info)
    return (plans, infos) if return_info else plans
