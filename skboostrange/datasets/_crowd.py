"""A social-force crowd in a corridor, seen by a robot that follows one pedestrian.

The pedestrians move by the social-force model of Helbing & Molnar (1995): each
relaxes towards its desired velocity with time constant ``tau`` and is pushed away
from the other pedestrians, from the robot and from the walls by exponential
potentials; the repulsion of people behind is weakened (anisotropy, Helbing et al.
2000). Members of a group are pulled towards their group's centre (Moussaid et al.
2010) so that they walk together. Stein et al. (IROS 2014, Sec. II) build their
leader-following simulator on this model.
"""

import numpy as np

__all__ = ["SocialForce", "simulate_crowd_runs", "CROWD_ROLES", "snap"]

#: Roles of the pedestrians of a crowd run.
CROWD_ROLES = ("leader", "leader_group", "same_direction", "counter_flow", "crossing",
               "standing")

_V_MAX = 1.4
_ACCEL = 1.0
_OMEGA_MAX = 1.0
_K_SPEED = 1.2
_K_TURN = 2.0


def _wrap(a):
    return np.remainder(a + np.pi, 2 * np.pi) - np.pi


#: Grid of the simulated state and of the reported tracks: 2**-20 (about 1e-6 m,
#: m/s or rad).
_GRID = 2.0 ** 20


def snap(a):
    """Round to the 2**-20 grid (about a micrometre), exactly.

    The social-force dynamics are chaotic: a last-bit difference in ``exp`` or
    ``hypot``, which numpy and libm versions and CPUs are free to make, grows until
    the crowd takes another course and a seeded run is another run. Rounding the
    state to a grid after every step removes such a difference before it can grow,
    unless a value falls within a rounding error of a grid midpoint (a chance of
    about 1e-10 per value and step). Scaling by a power of two and ``rint`` are
    exact, so the rounding itself is the same everywhere.
    """
    return np.rint(np.asarray(a, dtype=float) * _GRID) / _GRID


class SocialForce:
    """The social-force model of Helbing & Molnar (1995) in a straight corridor.

    Parameters
    ----------
    tau : float, default=0.5
        Relaxation time to the desired velocity, s.
    strength, reach : float, default=5.0, 0.5
        Pedestrian repulsion ``strength * exp((r_ij - d_ij) / reach)`` in m/s^2,
        where ``r_ij`` is the sum of the radii and ``d_ij`` the distance of the
        centres: the circular specification (Helbing et al. 2000) of the 1995
        potential. The 1995 values (``V0 = 2.1 m^2/s^2``, ``sigma = 0.3 m``) belong
        to its elliptical, velocity-dependent potential; in the circular form they
        let two people meeting head-on walk into each other, so the defaults are
        chosen such that they pass without touching (test_crowd checks it).
    anisotropy : float, default=0.35
        Weight ``lambda`` of the repulsion of a pedestrian behind (1 is isotropic).
    wall_strength, wall_reach : float, default=5.0, 0.2
        Wall repulsion ``wall_strength * exp((r_i - d_iW) / wall_reach)``.
    group_strength : float, default=1.5
        Pull towards the group centre per metre beyond ``group_slack``, 1/s^2.
    group_slack : float, default=0.6
        Distance from the group centre within which no pull acts, m.
    speed_factor : float, default=1.3
        Speeds are capped at ``speed_factor`` times the desired speed.

    Examples
    --------
    >>> import numpy as np
    >>> from skboostrange.datasets._crowd import SocialForce
    >>> sf = SocialForce()
    >>> acc = sf.acceleration(np.array([[0.0, 0.0], [1.0, 0.0]]), np.zeros((2, 2)),
    ...                       np.zeros((2, 2)), np.full(2, 0.3))
    >>> bool(acc[0, 0] < 0 < acc[1, 0])  # pushed apart
    True
    """

    def __init__(self, *, tau=0.5, strength=5.0, reach=0.5, anisotropy=0.35,
                 wall_strength=5.0, wall_reach=0.2, group_strength=1.5, group_slack=0.6,
                 speed_factor=1.3):
        self.tau = tau
        self.strength = strength
        self.reach = reach
        self.anisotropy = anisotropy
        self.wall_strength = wall_strength
        self.wall_reach = wall_reach
        self.group_strength = group_strength
        self.group_slack = group_slack
        self.speed_factor = speed_factor

    def acceleration(self, pos, vel, desired, radius, *, walls=None, groups=None,
                     obstacles=None):
        """Acceleration of every pedestrian.

        Parameters
        ----------
        pos, vel, desired : ndarray of shape (n, 2)
            Positions, velocities and desired velocities.
        radius : ndarray of shape (n,)
            Body radii.
        walls : (float, float) or None
            ``(y_low, y_high)`` of two walls along the x axis, or None.
        groups : ndarray of shape (n,) of int or None
            Group id per pedestrian (-1: alone).
        obstacles : (ndarray (m, 2), ndarray (m,)) or None
            Other bodies (e.g. a robot) that repel but are not moved.

        Returns
        -------
        acc : ndarray of shape (n, 2)
        """
        pos = np.asarray(pos, dtype=float)
        n = len(pos)
        acc = (desired - vel) / self.tau
        if n > 1 or obstacles is not None:
            others, orad = pos, radius
            if obstacles is not None:
                others = np.vstack([pos, obstacles[0]])
                orad = np.concatenate([radius, obstacles[1]])
            diff = pos[:, None, :] - others[None, :, :]           # i <- j
            dist = np.hypot(diff[..., 0], diff[..., 1])
            idx = np.arange(n)
            dist[idx, idx] = np.inf
            unit = diff / np.maximum(dist, 1e-9)[..., None]
            mag = self.strength * np.exp((radius[:, None] + orad[None, :] - dist) / self.reach)
            # anisotropy: weaker for sources behind the direction of motion
            speed = np.hypot(vel[:, 0], vel[:, 1])
            heading = vel / np.maximum(speed, 1e-9)[:, None]
            cos_phi = -(unit * heading[:, None, :]).sum(axis=2)
            lam = self.anisotropy
            weight = np.where(speed[:, None] > 1e-9, lam + (1 - lam) * (1 + cos_phi) / 2, 1.0)
            acc += ((mag * weight)[..., None] * unit).sum(axis=1)
        if walls is not None:
            lo, hi = walls
            d_lo = pos[:, 1] - lo
            d_hi = hi - pos[:, 1]
            acc[:, 1] += self.wall_strength * np.exp((radius - d_lo) / self.wall_reach)
            acc[:, 1] -= self.wall_strength * np.exp((radius - d_hi) / self.wall_reach)
        if groups is not None:
            groups = np.asarray(groups)
            for g in np.unique(groups[groups >= 0]):
                members = np.flatnonzero(groups == g)
                if len(members) < 2:
                    continue
                centre = pos[members].mean(axis=0)
                off = centre - pos[members]
                d = np.hypot(off[:, 0], off[:, 1])
                pull = self.group_strength * np.maximum(d - self.group_slack, 0.0)
                acc[members] += off / np.maximum(d, 1e-9)[:, None] * pull[:, None]
        return acc

    def step(self, pos, vel, desired, radius, dt, **kwargs):
        """One semi-implicit Euler step; speeds capped at ``speed_factor * |desired|``."""
        acc = self.acceleration(pos, vel, desired, radius, **kwargs)
        vel = vel + acc * dt
        cap = self.speed_factor * np.maximum(np.hypot(desired[:, 0], desired[:, 1]), 0.3)
        sp = np.hypot(vel[:, 0], vel[:, 1])
        vel = vel * np.minimum(1.0, cap / np.maximum(sp, 1e-9))[:, None]
        return pos + vel * dt, vel


def _one_run(rng, run, situation, *, dt, corridor_width, n_pedestrians, group_prob,
             position_noise, dropout, radius_max, fov, max_gap, crossing_rate, model):
    half = corridor_width / 2.0
    length = 40.0
    n_sub = max(1, int(np.ceil(dt / 0.05)))
    h = dt / n_sub
    transition = rng.uniform(14.0, 20.0) if situation in ("as", "fr", "st") else np.inf
    duration = rng.uniform(24.0, 30.0) if situation == "gd" else transition + \
        rng.uniform(8.0, 11.0)
    n_steps = int(np.ceil(duration / dt)) + 1

    # ---- the people: leader (id 0), its group, flows, standing, crossing later
    roles, pos, goal_dir, v0, groups = [], [], [], [], []
    lead_v0 = rng.uniform(0.9, 1.3)
    roles.append("leader")
    pos.append((rng.uniform(1.4, 2.0), rng.uniform(-0.4, 0.4) * min(1, half - 0.5)))
    goal_dir.append((1.0, 0.0))
    v0.append(lead_v0)
    groups.append(-1)
    if rng.rand() < group_prob:
        for k in range(rng.randint(1, 3)):
            roles.append("leader_group")
            side = (-1) ** k * rng.uniform(0.6, 0.8)
            pos.append((pos[0][0] + rng.uniform(-0.3, 0.3),
                        float(np.clip(pos[0][1] + side, -half + 0.35, half - 0.35))))
            goal_dir.append((1.0, 0.0))
            v0.append(lead_v0)
            groups.append(0)
        groups[0] = 0
    n_extra = rng.randint(n_pedestrians[0], n_pedestrians[1] + 1)
    next_group = 1
    i = 0
    while i < n_extra:
        kind = rng.choice(["same_direction", "counter_flow", "standing"], p=[0.4, 0.45, 0.15])
        size = 1 if kind == "standing" or rng.rand() >= group_prob else rng.randint(2, 4)
        if kind == "same_direction":
            x0, d = rng.uniform(-6.0, length), 1.0
        elif kind == "counter_flow":
            x0, d = rng.uniform(4.0, length + 8.0), -1.0
        else:
            x0, d = rng.uniform(3.0, length - 5.0), 0.0
        y0 = rng.uniform(-half + 0.4, half - 0.4)
        if kind == "standing":
            y0 = np.sign(y0 or 1.0) * (half - rng.uniform(0.35, 0.8))
        speed = rng.uniform(0.8, 1.5) if d != 0 else 0.0
        gid = next_group if size > 1 else -1
        next_group += size > 1
        for k in range(size):
            roles.append(kind)
            yk = float(np.clip(y0 + 0.7 * k, -half + 0.35, half - 0.35))
            pos.append((x0 + rng.uniform(-0.3, 0.3), yk))
            goal_dir.append((d, 0.0))
            v0.append(speed)
            groups.append(gid)
        i += size
    # people who cross the corridor at a junction, entering over time
    x_cross = rng.uniform(10.0, 25.0)
    n_cross = rng.poisson(crossing_rate * duration)
    cross_t = np.sort(rng.uniform(0, duration, n_cross))
    cross_dir = rng.choice([-1.0, 1.0], n_cross)
    for tk, dk in zip(cross_t, cross_dir):
        roles.append("crossing")
        pos.append((x_cross + rng.uniform(-1.0, 1.0), -dk * (half + 6.0)))
        goal_dir.append((0.0, dk))
        v0.append(rng.uniform(0.9, 1.4))
        groups.append(-1)
    roles = np.array(roles)
    pos = np.array(pos, dtype=float)
    goal_dir = np.array(goal_dir, dtype=float)
    v0 = np.array(v0, dtype=float)
    groups = np.array(groups)
    n = len(pos)
    radius = rng.uniform(0.22, 0.3, n)
    start = np.zeros(n)
    crossing = roles == "crossing"
    start[crossing] = cross_t
    vel = goal_dir * v0[:, None]
    side_sign = rng.choice([-1.0, 1.0])

    # ---- robot and stepping
    follow_dist = rng.uniform(1.0, 1.5)
    cruise = rng.uniform(0.6, 0.9)
    robot = np.array([0.0, 0.0, 0.0, lead_v0])  # x, y, theta, v
    lane = 0.0
    following_run = situation in ("gd", "as", "fr", "st")
    hist_pos = np.full((n_steps, n, 2), np.nan)
    hist_robot = np.zeros((n_steps, 4))
    active_hist = np.zeros((n_steps, n), dtype=bool)
    for k in range(n_steps):
        t = k * dt
        active = (start <= t) & (np.abs(pos[:, 1]) < half + 7.0) & (pos[:, 0] > -15) & \
            (pos[:, 0] < length + 15)
        hist_pos[k] = pos
        hist_robot[k] = robot
        active_hist[k] = active
        # desired velocities; the leader's situation changes at the transition
        desired = goal_dir * v0[:, None]
        after = t - transition
        if after >= 0:
            ramp = min(1.0, after / 1.5)
            if situation == "fr":
                desired[0] = (1 - ramp) * desired[0] + ramp * np.array([2.2, 0.0])
            elif situation == "st":
                desired[0] = (1 - ramp) * desired[0]
            elif situation == "as":
                target_y = side_sign * (half - 0.35)
                desired[0] = np.array([0.25, np.clip(1.5 * (target_y - pos[0, 1]), -0.8, 0.8)])
        # standing people hold their spot
        standing = roles == "standing"
        if standing.any():
            desired[standing] = 0.0
        # walls everywhere but at the junction for people who cross there
        for _ in range(n_sub):
            idx = np.flatnonzero(active)
            if idx.size == 0:
                break
            # walls act inside the corridor, except on people crossing at the junction
            walled = (np.abs(pos[idx, 1]) <= half) & ~(
                crossing[idx] & (np.abs(pos[idx, 0] - x_cross) < 1.5))
            acc = model.acceleration(pos[idx], vel[idx], desired[idx], radius[idx],
                                     groups=groups[idx],
                                     obstacles=(robot[None, :2], np.array([0.35])))
            r_ = radius[idx]
            wall_acc = model.wall_strength * (
                np.exp((r_ - (pos[idx, 1] + half)) / model.wall_reach)
                - np.exp((r_ - (half - pos[idx, 1])) / model.wall_reach))
            acc[:, 1] += np.where(walled, wall_acc, 0.0)
            v = vel[idx] + acc * h
            cap = model.speed_factor * np.maximum(np.hypot(desired[idx, 0],
                                                           desired[idx, 1]), 0.3)
            sp = np.hypot(v[:, 0], v[:, 1])
            v = v * np.minimum(1.0, cap / np.maximum(sp, 1e-9))[:, None]
            p = pos[idx] + v * h
            p[walled, 1] = np.clip(p[walled, 1], -half + 0.15, half - 0.15)
            pos[idx], vel[idx] = snap(p), snap(v)
        # robot controller (as in the scripted simulator), blocked by anyone in its lane
        x_, y_, th_, v_ = robot
        following = following_run and t < transition
        ddx, ddy = pos[0, 0] - x_, pos[0, 1] - y_
        if following:
            dist = np.hypot(ddx, ddy)
            v_des = np.clip(_K_SPEED * (dist - follow_dist), 0.0, _V_MAX)
            h_des = np.arctan2(ddy, ddx)
            lane = y_
        else:
            ct, st = np.cos(th_), np.sin(th_)
            rel = pos[active] - np.array([x_, y_])
            sag = ct * rel[:, 0] + st * rel[:, 1]
            lat = ct * rel[:, 1] - st * rel[:, 0]
            ahead = (sag > 0) & (sag < 3.0) & (np.abs(lat) < 0.55)
            v_des = cruise if not ahead.any() else \
                float(np.clip(_K_SPEED * (sag[ahead].min() - 1.0), 0.0, cruise))
            h_des = np.arctan2(lane - y_, 2.0)
        v_ = v_ + np.clip(v_des - v_, -_ACCEL * dt, _ACCEL * dt)
        omega = np.clip(_K_TURN * _wrap(h_des - th_), -_OMEGA_MAX, _OMEGA_MAX)
        th_ = th_ + omega * dt
        robot = snap([x_ + v_ * np.cos(th_) * dt, y_ + v_ * np.sin(th_) * dt, th_, v_])

    # ---- what the robot's laser tracker reports: visible, unoccluded, in range
    T = np.arange(n_steps) * dt
    rx, ry, rth, rv = hist_robot.T
    dx = hist_pos[:, :, 0] - rx[:, None]
    dy = hist_pos[:, :, 1] - ry[:, None]
    dist = np.hypot(dx, dy)
    bearing = _wrap(np.arctan2(dy, dx) - rth[:, None])
    in_view = active_hist & (dist <= radius_max) & (np.abs(bearing) <= fov / 2) & \
        (np.abs(hist_pos[:, :, 1]) <= half + 0.5)
    half_width = np.arcsin(np.clip(radius[None, :] / np.maximum(dist, 1e-9), 0, 1))
    visible = in_view.copy()
    for k in range(n_steps):
        idx = np.flatnonzero(in_view[k])
        if idx.size < 2:
            continue
        d, b, w = dist[k, idx], bearing[k, idx], half_width[k, idx]
        closer = d[None, :] < d[:, None]                  # j closer than i
        overlap = np.abs(_wrap(b[:, None] - b[None, :])) < w[None, :] * 0.9
        visible[k, idx] = ~(closer & overlap).any(axis=1)
    visible &= rng.uniform(size=visible.shape) >= dropout
    # tracks: a new track id after a gap longer than max_gap
    gap_steps = max(1, int(round(max_gap / dt)))
    rows = []
    track_no = 0
    rho = np.exp(-dt / 0.5)
    bias_sd = position_noise / 2.0
    for p in range(n):
        seen = np.flatnonzero(visible[:, p])
        if seen.size == 0:
            continue
        breaks = np.flatnonzero(np.diff(seen) > gap_steps) + 1
        for seg in np.split(seen, breaks):
            if seg.size < 3:
                continue
            bias = np.zeros((seg.size, 2))
            bias[0] = rng.normal(0, bias_sd, 2)
            for q in range(1, seg.size):
                r = rho ** (seg[q] - seg[q - 1])
                bias[q] = r * bias[q - 1] + rng.normal(0, bias_sd * np.sqrt(1 - r ** 2), 2)
            noise = rng.normal(0, position_noise, (seg.size, 2))
            label = np.full(seg.size, "bad", dtype=object)
            if p == 0 and following_run:
                label[T[seg] < transition] = "good"
            rows.append(dict(
                ped=p, track=track_no, seg=seg,
                x=hist_pos[seg, p, 0] + bias[:, 0] + noise[:, 0],
                y=hist_pos[seg, p, 1] + bias[:, 1] + noise[:, 1],
                label=label))
            track_no += 1
    return rows, roles, hist_robot, T


def simulate_crowd_runs(n_runs, situations, *, dt, position_noise, dropout,
                        corridor_width, n_pedestrians, group_prob, crossing_rate,
                        sensor_range, field_of_view, max_gap, rng):
    """Crowd runs as one table (see :func:`make_leader_tracks` with ``crowd=True``)."""
    import pandas as pd

    model = SocialForce()
    frames = []
    for run in range(n_runs):
        sit = situations[run % len(situations)]
        cw = rng.uniform(*corridor_width)
        rows, roles, robot, T = _one_run(
            rng, run, sit, dt=dt, corridor_width=cw, n_pedestrians=n_pedestrians,
            group_prob=group_prob, position_noise=position_noise, dropout=dropout,
            radius_max=sensor_range, fov=field_of_view, max_gap=max_gap,
            crossing_rate=crossing_rate, model=model)
        phi = rng.uniform(-np.pi, np.pi)
        ox, oy = rng.uniform(-20, 20, 2)
        c, s = np.cos(phi), np.sin(phi)
        for r in rows:
            seg = r["seg"]
            rx, ry, rth, rv = robot[seg].T
            frames.append(pd.DataFrame({
                "run": run,
                "track_id": run * 10000 + r["track"],
                "situation": sit,
                "role": roles[r["ped"]],
                "ped_id": r["ped"],
                "is_leader": r["ped"] == 0,
                "t": T[seg],
                "x": snap(c * r["x"] - s * r["y"] + ox),
                "y": snap(s * r["x"] + c * r["y"] + oy),
                "robot_x": snap(c * rx - s * ry + ox),
                "robot_y": snap(s * rx + c * ry + oy),
                "robot_theta": snap(_wrap(rth + phi)),
                "robot_vx": snap(rv * np.cos(rth + phi)),
                "robot_vy": snap(rv * np.sin(rth + phi)),
                "label": r["label"],
            }))
    frame = pd.concat(frames, ignore_index=True)
    return frame.sort_values(["run", "track_id", "t"], kind="stable").reset_index(drop=True)
