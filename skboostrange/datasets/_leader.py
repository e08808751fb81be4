"""Leader-following data: a corridor simulator and real pedestrian trajectories.

``make_leader_tracks`` scripts the six situations of Stein et al. (IROS 2014) with a
robot that follows a candidate down a corridor; ``load_pedestrian_tracks`` turns the
ETH/UCY ``obsmat.txt`` annotations into the same table with a virtual follower.
"""

from __future__ import annotations

from collections.abc import Sequence
from os import PathLike
from pathlib import Path

import numpy as np
import pandas as pd
from sklearn.utils import check_random_state

from skboostrange.datasets._base import get_data_home
from skboostrange.datasets._crowd import snap

__all__ = [
    "make_leader_tracks",
    "load_pedestrian_tracks",
    "LEADER_SITUATIONS",
    "LEADER_SITUATION_NAMES",
]

#: The paper's six situations, in its order.
LEADER_SITUATIONS = ("gd", "as", "fr", "st", "nm", "od")
#: What each situation code means.
LEADER_SITUATION_NAMES = {
    "gd": "good leader",
    "as": "moved aside",
    "fr": "too far or fast",
    "st": "stopped",
    "nm": "not moving",
    "od": "opposite direction",
}
_FOLLOWING = ("gd", "as", "fr", "st")

# robot controller (corridor frame)
_V_MAX = 1.4  # m/s
_ACCEL = 1.0  # m/s^2
_OMEGA_MAX = 1.0  # rad/s
_K_SPEED = 1.2  # 1/s
_K_TURN = 2.0  # 1/s


def _smoothstep(u):
    u = np.clip(u, 0.0, 1.0)
    return u * u * (3.0 - 2.0 * u)


def _wrap(a):
    return np.remainder(a + np.pi, 2 * np.pi) - np.pi


def make_leader_tracks(n_runs: int = 48, *, situations: Sequence[str] | None = None,
                       dt: float = 0.1, position_noise: float = 0.04,
                       dropout: float = 0.03,
                       corridor_width: float | tuple[float, float] = 3.0,
                       random_state: int | np.random.RandomState | None = None,
                       crowd: bool = False, n_pedestrians: tuple[int, int] = (6, 20),
                       group_prob: float = 0.3, crossing_rate: float = 0.15,
                       sensor_range: float = 8.0, field_of_view: float = 1.5 * np.pi,
                       max_gap: float = 0.5) -> pd.DataFrame:
    """Simulate a robot following leader candidates through the six situations.

    A corridor runs along the x axis of each run's own frame. In the four following
    situations a candidate walks ahead of the robot (speed 0.9-1.3 m/s with slow
    variations, lateral wander) and the robot follows it (pursuit at 1.0-1.5 m,
    at most 1.4 m/s, 1 m/s^2 and 1 rad/s). At a scripted transition time (14-20 s)
    the candidate turns into a bad leader: ``"as"`` it moves aside to a wall and
    slows to 0-0.4 m/s, ``"fr"`` it speeds up to 1.9-2.5 m/s, ``"st"`` it stops;
    ``"gd"`` stays a good leader for the whole run. From the transition on, the
    robot drives on along the corridor at 0.6-0.9 m/s and stops about 1 m behind a
    candidate standing in its lane. In ``"nm"`` a person stands in the corridor
    0.5-1.2 m off the robot's lane and in ``"od"`` one walks towards the robot; both
    are bad for their whole track. A track ends when the candidate falls behind the
    robot (as a tracker in front of the robot would lose it) or at the end of the
    run.

    The candidate's measured position adds, to the true one, a gait sway of 3 cm
    across the direction of motion, a slowly varying bias (first-order
    autoregressive, time constant 0.5 s, standard deviation ``position_noise / 2``)
    and white noise of standard deviation ``position_noise``; a fraction
    ``dropout`` of the rows is missing (time gaps), as with a laser tracker. The
    robot's pose and velocity are exact (odometry). Each run is finally placed in
    the world by a random rotation and translation.

    Parameters
    ----------
    n_runs : int, default=48
        Number of runs (one candidate track per run). The paper has 47.
    situations : sequence of str, default=None
        The situations to cycle through (run ``r`` gets ``situations[r % len]``);
        None means all six of :data:`LEADER_SITUATIONS`.
    dt : float, default=0.1
        Time step of the observations in seconds (10 Hz tracker).
    position_noise : float, default=0.04
        Standard deviation (m) of the white position noise, per axis.
    dropout : float, default=0.03
        Probability that an observation (other than a track's first) is missing.
    corridor_width : float or (float, float), default=3.0
        Width of the corridor in metres; ``"as"`` candidates step to 0.35 m from a
        wall. With ``crowd=True`` a pair draws one width per run.
    random_state : int, RandomState instance or None, default=None
        Seed of the simulation.
    crowd : bool, default=False
        Simulate a crowd instead of one scripted candidate (see Notes).
    n_pedestrians : (int, int), default=(6, 20)
        Crowd mode: range of the number of pedestrians walking or standing in the
        corridor besides the leader and its group (people who cross come on top).
    group_prob : float, default=0.3
        Crowd mode: probability that the leader walks with one or two companions,
        and that a walker of the crowd is part of a group of 2-3.
    crossing_rate : float, default=0.15
        Crowd mode: people per second who cross the corridor at a junction.
    sensor_range : float, default=8.0
        Crowd mode: the tracker reports people within this distance (m) ...
    field_of_view : float, default=1.5 * pi
        ... and within this angle (radians) centred on the robot's heading.
    max_gap : float, default=0.5
        Crowd mode: a person unseen (occluded, out of view or dropped) for longer
        than this many seconds gets a new track when seen again.

    Returns
    -------
    frame : pandas.DataFrame
        One row per observation, sorted by run and time, with columns ``run``,
        ``track_id`` (equal to ``run``), ``situation`` (one of
        :data:`LEADER_SITUATIONS`), ``t`` (s, from 0 in each run), ``x``, ``y``
        (measured candidate position), ``robot_x``, ``robot_y``, ``robot_theta``,
        ``robot_vx``, ``robot_vy`` and ``label`` (``"good"`` before the scripted
        transition of a following situation, else ``"bad"``).

    See Also
    --------
    skboostrange.features.LeaderTrackFeatures : The features of these tracks.

    Notes
    -----
    With ``crowd=True`` every run is a 40 m corridor with a crowd moved by the
    social-force model (Helbing & Molnar 1995; pedestrian and wall repulsion,
    anisotropy, group cohesion), as the simulator of Stein et al., Sec. II: the
    leader (pedestrian 0, its situation one of the following situations ``"gd"``,
    ``"as"``, ``"fr"``, ``"st"`` cycled from ``situations``), possibly with
    companions; walkers in both directions (counter-flow), alone or in groups;
    people standing by the walls; people crossing the corridor at a junction. The
    robot follows the leader with the controller above and, after the leader's
    transition, drives on and stops behind anyone in its lane. The robot's tracker
    reports every person within ``sensor_range`` and ``field_of_view`` whose centre
    is not hidden behind a closer person's body (occlusion), with the measurement
    noise and ``dropout`` above; a person unseen for more than ``max_gap`` seconds
    comes back under a new ``track_id`` (a track break). Only the leader's rows
    before its transition are ``"good"``; every other person is ``"bad"`` (the
    robot follows one person, the leader's companions included). Extra columns:
    ``role`` (one of ``"leader"``, ``"leader_group"``, ``"same_direction"``,
    ``"counter_flow"``, ``"crossing"``, ``"standing"``), ``ped_id`` and
    ``is_leader``; ``situation`` is the leader's situation of the run.

    Positions, velocities and angles, of the simulated state after every step and of
    the output columns, lie on a grid of 2**-20 (about a micrometre; see
    ``skboostrange.datasets._crowd.snap``): the social-force crowd is chaotic, and
    without the grid a last-bit difference of ``exp`` or ``hypot`` between two
    machines' numpy or libm would make a seeded run another run.

    References
    ----------
    .. [1] P. Stein, A. Spalanzani, V. Santos and C. Laugier, "On leader following
       and classification", IEEE/RSJ IROS, 2014.
    .. [2] D. Helbing and P. Molnar, "Social force model for pedestrian dynamics",
       Physical Review E 51, 1995.
    .. [3] M. Moussaid, N. Perozo, S. Garnier, D. Helbing and G. Theraulaz, "The
       walking behaviour of pedestrian social groups and its impact on crowd
       dynamics", PLoS ONE 5, 2010.

    Examples
    --------
    >>> from skboostrange.datasets import make_leader_tracks
    >>> frame = make_leader_tracks(n_runs=6, random_state=0)
    >>> sorted(frame["situation"].unique())
    ['as', 'fr', 'gd', 'nm', 'od', 'st']
    >>> sorted(frame["label"].unique())
    ['bad', 'good']
    >>> crowd = make_leader_tracks(n_runs=2, crowd=True, random_state=0)
    >>> bool(crowd.loc[crowd["label"] == "good", "is_leader"].all())
    True
    """
    if not isinstance(n_runs, (int, np.integer)) or n_runs < 1:
        raise ValueError(f"n_runs must be a positive integer, got {n_runs!r}.")
    if situations is None:
        situations = LEADER_SITUATIONS
    situations = [situations] if isinstance(situations, str) else list(situations)
    unknown = [s for s in situations if s not in LEADER_SITUATIONS]
    if unknown or not situations:
        raise ValueError(
            f"situations must be a non-empty list of {list(LEADER_SITUATIONS)}, "
            f"got {situations!r}."
        )
    if crowd:
        return _crowd_tracks(n_runs, situations, dt=dt, position_noise=position_noise,
                             dropout=dropout, corridor_width=corridor_width,
                             n_pedestrians=n_pedestrians, group_prob=group_prob,
                             crossing_rate=crossing_rate, sensor_range=sensor_range,
                             field_of_view=field_of_view, max_gap=max_gap,
                             random_state=random_state)
    for name, value, low in (("dt", dt, 0.0), ("position_noise", position_noise, None),
                             ("corridor_width", corridor_width, 1.5)):
        if not np.isfinite(value) or (low is None and value < 0) or (
            low is not None and value <= low
        ):
            raise ValueError(f"{name} has an invalid value {value!r}.")
    if not 0.0 <= dropout < 1.0:
        raise ValueError(f"dropout must be in [0, 1), got {dropout!r}.")
    rng = check_random_state(random_state)

    sit = np.array([situations[r % len(situations)] for r in range(n_runs)])
    follow_run = np.isin(sit, _FOLLOWING)
    u = lambda lo, hi: rng.uniform(lo, hi, n_runs)  # noqa: E731
    sign = rng.choice([-1.0, 1.0], n_runs)

    transition = np.where(np.isin(sit, ("as", "fr", "st")), u(14.0, 20.0), np.inf)
    duration = np.where(
        sit == "gd", u(24.0, 30.0), np.where(follow_run, transition + u(8.0, 11.0), 0.0)
    )
    duration = np.where(sit == "nm", u(9.0, 13.0), duration)
    duration = np.where(sit == "od", u(8.0, 10.0), duration)
    n_steps = int(np.ceil(duration.max() / dt)) + 1
    t = np.arange(n_steps) * dt  # (K,)
    T = t[None, :]

    # ---- the candidate's true path (corridor frame), open loop
    v0 = u(0.9, 1.3)[:, None]
    speed = v0 + 0.12 * np.sin(2 * np.pi * T / u(6.0, 12.0)[:, None] + u(0, 2 * np.pi)[:, None])
    after = T - transition[:, None]
    ramp = _smoothstep(after / 1.5)
    target = np.select(
        [sit == "as", sit == "fr", sit == "st"], [u(0.0, 0.4), u(1.9, 2.5), np.zeros(n_runs)],
        default=0.0,
    )[:, None]
    speed = np.where(np.isin(sit, ("as", "fr", "st"))[:, None], (1 - ramp) * speed + ramp * target,
                     speed)
    half = corridor_width / 2.0
    # the lateral wander follows the distance walked (a standing person stays put)
    walked = np.concatenate([np.zeros((n_runs, 1)), np.cumsum(speed[:, :-1] * dt, axis=1)], axis=1)
    wavelength = (v0[:, 0] * u(8.0, 15.0))[:, None]
    centre = np.clip(u(-0.4, 0.4), -half + 0.4, half - 0.4)[:, None]
    amplitude = u(0.1, 0.35)[:, None]
    lateral = centre + amplitude * np.sin(
        2 * np.pi * walked / wavelength + u(0, 2 * np.pi)[:, None]
    )
    aside = _smoothstep(after / u(1.5, 2.5)[:, None])
    side = (sign * (half - 0.35))[:, None]
    lateral = np.where((sit == "as")[:, None], (1 - aside) * lateral + aside * side, lateral)
    x0 = u(1.4, 2.0)
    cx = x0[:, None] + walked
    cy = lateral
    # standing / oncoming people
    off = (sign * u(0.5, 1.2))[:, None]
    nm = (sit == "nm")[:, None]
    cx = np.where(nm, u(5.0, 9.0)[:, None], cx)
    cy = np.where(nm, off, cy)
    od = (sit == "od")[:, None]
    cx = np.where(od, u(8.0, 12.0)[:, None] - u(1.0, 1.4)[:, None] * T, cx)
    cy = np.where(od, off * (1.0 + 0.1 * np.sin(0.7 * T)), cy)

    # ---- the robot, closed loop, stepped for all runs at once
    follow_dist = u(1.0, 1.5)
    cruise = u(0.6, 0.9)
    rx = np.zeros((n_runs, n_steps))
    ry = np.zeros((n_runs, n_steps))
    rth = np.zeros((n_runs, n_steps))
    rv = np.zeros((n_runs, n_steps))
    x_, y_, th_ = np.zeros(n_runs), np.zeros(n_runs), np.zeros(n_runs)
    v_ = np.where(follow_run, v0[:, 0], cruise)
    lane = np.zeros(n_runs)
    for k in range(n_steps):
        rx[:, k], ry[:, k], rth[:, k], rv[:, k] = x_, y_, th_, v_
        ddx, ddy = cx[:, k] - x_, cy[:, k] - y_
        following = follow_run & (t[k] < transition)
        dist = np.hypot(ddx, ddy)
        v_follow = np.clip(_K_SPEED * (dist - follow_dist), 0.0, _V_MAX)
        h_follow = np.arctan2(ddy, ddx)
        lane = np.where(following, y_, lane)
        h_cruise = np.arctan2(lane - y_, 2.0)
        ct, st = np.cos(th_), np.sin(th_)
        sag = ct * ddx + st * ddy
        lat = ct * ddy - st * ddx
        blocked = (sag > 0) & (sag < 3.0) & (np.abs(lat) < 0.55)
        v_cruise = np.where(blocked, np.clip(_K_SPEED * (sag - 1.0), 0.0, cruise), cruise)
        v_des = np.where(following, v_follow, v_cruise)
        h_des = np.where(following, h_follow, h_cruise)
        v_ = v_ + np.clip(v_des - v_, -_ACCEL * dt, _ACCEL * dt)
        omega = np.clip(_K_TURN * _wrap(h_des - th_), -_OMEGA_MAX, _OMEGA_MAX)
        th_ = th_ + omega * dt
        x_ = x_ + v_ * np.cos(th_) * dt
        y_ = y_ + v_ * np.sin(th_) * dt

    # ---- measurement of the candidate
    vxc = np.gradient(cx, dt, axis=1)
    vyc = np.gradient(cy, dt, axis=1)
    sp = np.hypot(vxc, vyc)
    nx, ny = -vyc / np.maximum(sp, 1e-9), vxc / np.maximum(sp, 1e-9)
    sway = 0.03 * np.minimum(sp / 0.5, 1.0) * np.sin(2 * np.pi * 0.9 * T + u(0, 2 * np.pi)[:, None])
    rho = np.exp(-dt / 0.5)
    bias_sd = position_noise / 2.0
    innov = rng.normal(0.0, bias_sd * np.sqrt(1 - rho**2), (2, n_runs, n_steps))
    bias = np.empty_like(innov)
    bias[:, :, 0] = rng.normal(0.0, bias_sd, (2, n_runs))
    for k in range(1, n_steps):
        bias[:, :, k] = rho * bias[:, :, k - 1] + innov[:, :, k]
    mx = cx + sway * nx + bias[0] + rng.normal(0.0, position_noise, cx.shape)
    my = cy + sway * ny + bias[1] + rng.normal(0.0, position_noise, cy.shape)

    # ---- which rows exist
    ct, st = np.cos(rth), np.sin(rth)
    sag = ct * (cx - rx) + st * (cy - ry)
    behind = np.cumsum(sag < -0.5, axis=1) > 0
    keep = (T <= duration[:, None]) & ~behind
    keep &= rng.uniform(size=keep.shape) >= dropout
    keep[:, 0] = True
    label = np.where(follow_run[:, None] & (T < transition[:, None]), "good", "bad")

    # ---- place every run in the world
    phi = u(-np.pi, np.pi)[:, None]
    ox, oy = u(-20.0, 20.0)[:, None], u(-20.0, 20.0)[:, None]
    cp, sp_ = np.cos(phi), np.sin(phi)

    def world(px, py):
        return cp * px - sp_ * py + ox, sp_ * px + cp * py + oy

    wx, wy = world(mx, my)
    wrx, wry = world(rx, ry)
    rvx = rv * np.cos(rth + phi)
    rvy = rv * np.sin(rth + phi)
    run = np.broadcast_to(np.arange(n_runs)[:, None], keep.shape)
    frame = pd.DataFrame(
        {
            "run": run[keep],
            "track_id": run[keep],
            "situation": np.broadcast_to(sit[:, None], keep.shape)[keep],
            "t": np.broadcast_to(T, keep.shape)[keep],
            "x": snap(wx[keep]),
            "y": snap(wy[keep]),
            "robot_x": snap(wrx[keep]),
            "robot_y": snap(wry[keep]),
            "robot_theta": snap(_wrap(rth + phi)[keep]),
            "robot_vx": snap(rvx[keep]),
            "robot_vy": snap(rvy[keep]),
            "label": label[keep],
        }
    )
    return frame


def _crowd_tracks(n_runs, situations, *, dt, position_noise, dropout, corridor_width,
                  n_pedestrians, group_prob, crossing_rate, sensor_range, field_of_view,
                  max_gap, random_state):
    from skboostrange.datasets._crowd import simulate_crowd_runs

    leader_sits = [s for s in situations if s in _FOLLOWING]
    if not leader_sits:
        raise ValueError(f"crowd=True needs at least one following situation of "
                         f"{list(_FOLLOWING)} in situations, got {situations!r}.")
    cw = np.atleast_1d(np.asarray(corridor_width, dtype=float))
    if cw.size == 1:
        cw = np.repeat(cw, 2)
    if cw.size != 2 or not np.all(np.isfinite(cw)) or cw[0] < 2.0 or cw[1] < cw[0]:
        raise ValueError(f"corridor_width must be a width >= 2 m or a (low, high) pair "
                         f"for crowd=True, got {corridor_width!r}.")
    lo_hi = np.asarray(n_pedestrians)
    if lo_hi.shape != (2,) or lo_hi[0] < 0 or lo_hi[1] < lo_hi[0]:
        raise ValueError(f"n_pedestrians must be a (low, high) pair of counts, got "
                         f"{n_pedestrians!r}.")
    checks = (("dt", dt, dt > 0), ("position_noise", position_noise, position_noise >= 0),
              ("dropout", dropout, 0 <= dropout < 1),
              ("group_prob", group_prob, 0 <= group_prob <= 1),
              ("crossing_rate", crossing_rate, crossing_rate >= 0),
              ("sensor_range", sensor_range, sensor_range > 0),
              ("field_of_view", field_of_view, 0 < field_of_view <= 2 * np.pi),
              ("max_gap", max_gap, max_gap >= 0))
    for name, value, ok in checks:
        if not (np.isfinite(value) and ok):
            raise ValueError(f"{name} has an invalid value {value!r}.")
    rng = check_random_state(random_state)
    return simulate_crowd_runs(
        n_runs, leader_sits, dt=float(dt), position_noise=float(position_noise),
        dropout=float(dropout), corridor_width=(float(cw[0]), float(cw[1])),
        n_pedestrians=(int(lo_hi[0]), int(lo_hi[1])), group_prob=float(group_prob),
        crossing_rate=float(crossing_rate), sensor_range=float(sensor_range),
        field_of_view=float(field_of_view), max_gap=float(max_gap), rng=rng)


# --------------------------------------------------------------------- real tracks
_SCENES = ("ucy_zara01", "ucy_zara02", "eth_hotel")
_OBS_PERIOD = 0.4  # seconds between annotated positions


def _read_obsmat(path):
    raw = np.loadtxt(path, ndmin=2)
    if raw.shape[1] != 8:
        raise ValueError(f"{path} does not have the 8 obsmat.txt columns (found {raw.shape[1]}).")
    frame = pd.DataFrame(
        {
            "frame": raw[:, 0].astype(np.int64),
            "ped_id": raw[:, 1].astype(np.int64),
            "x": raw[:, 2],
            "y": raw[:, 4],
            "vx": raw[:, 5],
            "vy": raw[:, 7],
        }
    )
    steps = np.diff(np.sort(np.unique(frame["frame"].to_numpy())))
    step = int(np.bincount(steps[steps > 0]).argmax()) if len(steps) else 1
    frame["step"] = (frame["frame"] - frame["frame"].min()) // step
    return frame.sort_values(["ped_id", "step"], kind="stable").reset_index(drop=True)


def _read_groups(path):
    """Ordered pairs (a, b), a != b, of pedestrians listed in one group."""
    pairs = set()
    if not path.exists():
        return pairs
    for line in path.read_text().splitlines():
        ids = [int(float(v)) for v in line.split()]
        pairs.update((a, b) for a in ids for b in ids if a != b)
    return pairs


def load_pedestrian_tracks(data_home: str | PathLike[str] | None = None, *,
                           scenes: Sequence[str] | None = None, delay: float = 1.2,
                           radius: float = 8.0, min_leader_duration: float = 6.0,
                           min_leader_speed: float = 0.3) -> pd.DataFrame:
    """Real pedestrian trajectories (ETH/UCY) with a virtual follower.

    Reads ``tracks/<scene>/obsmat.txt`` (one annotated position every 0.4 s) and
    makes every pedestrian who is annotated for at least ``min_leader_duration``
    seconds and walks at ``min_leader_speed`` or more on average a leader of one
    *run*. The follower rule: a virtual robot walks in the leader's footsteps with a
    time ``delay``, i.e. at step ``k`` it stands where the leader was at step
    ``k - round(delay / 0.4 s)``, faces the leader's direction of motion there (the
    annotated velocity; the last heading is kept while the leader stands still) and
    moves with the leader's annotated velocity there. The run lasts while both the
    leader and its delayed copy are annotated. Every pedestrian annotated at a step
    of the run within ``radius`` metres of the robot is a candidate of that run,
    including the leader itself.

    Parameters
    ----------
    data_home : str or path-like, default=None
        The data folder (see :func:`~skboostrange.datasets.get_data_home`); it must
        hold ``tracks/``.
    scenes : sequence of str, default=None
        Among ``"ucy_zara01"``, ``"ucy_zara02"``, ``"eth_hotel"``; None means all
        three.
    delay : float, default=1.2
        Time lag (s) of the follower behind its leader, rounded to whole 0.4 s steps
        (at least one).
    radius : float, default=8.0
        Largest robot-candidate distance (m) of a candidate row.
    min_leader_duration : float, default=6.0
        Shortest annotated duration (s) of a leader.
    min_leader_speed : float, default=0.3
        Lowest mean annotated speed (m/s) of a leader.

    Returns
    -------
    frame : pandas.DataFrame
        One row per candidate and time step, sorted by run, track and time, with the
        input columns of :class:`~skboostrange.features.LeaderTrackFeatures`
        (``track_id``, ``t``, ``x``, ``y``, ``robot_x``, ``robot_y``,
        ``robot_theta``, ``robot_vx``, ``robot_vy``, and the annotated candidate
        velocity ``vx``, ``vy``) plus ``scene``, ``run`` (an integer per scene and
        leader), ``leader_id``, ``ped_id``, ``is_leader`` (the candidate is the
        followed pedestrian) and ``same_group`` (``groups.txt`` puts the candidate
        in the leader's group).

    See Also
    --------
    make_leader_tracks : Simulated runs with labels.

    Notes
    -----
    Sources: UCY "Crowds by example" (A. Lerner, Y. Chrysanthou and D. Lischinski,
    Eurographics 2007), scenes zara01 and zara02, and ETH/BIWI "hotel" (S.
    Pellegrini, A. Ess, K. Schindler and L. van Gool, "You'll never walk alone",
    ICCV 2009), as collected by the OpenTraj project. These annotations have no
    robot in them; the follower is virtual and the data carries no good/bad
    labels. ``is_leader`` marks who is being followed by construction.

    Examples
    --------
    A scene of two pedestrians walking side by side (written here; the real scenes
    live in the data folder's ``tracks/``):

    >>> import tempfile, pathlib, numpy as np
    >>> from skboostrange.datasets import load_pedestrian_tracks
    >>> home = pathlib.Path(tempfile.mkdtemp())
    >>> (home / "tracks" / "ucy_zara01").mkdir(parents=True)
    >>> k = np.arange(20)
    >>> obs = [[10 * i, p, 0.4 * i, 0, p - 1.0, 1.0, 0, 0] for i in k for p in (1, 2)]
    >>> np.savetxt(home / "tracks" / "ucy_zara01" / "obsmat.txt", obs)
    >>> frame = load_pedestrian_tracks(home, scenes="ucy_zara01", delay=1.2)
    >>> frame["run"].nunique(), int(frame["is_leader"].sum())
    (2, 34)
    """
    home = get_data_home(data_home, required=True)
    root = Path(home) / "tracks"
    if scenes is None:
        scenes = list(_SCENES)
    scenes = [scenes] if isinstance(scenes, str) else list(scenes)
    bad = [s for s in scenes if s not in _SCENES]
    if bad or not scenes:
        raise ValueError(f"scenes must be among {list(_SCENES)}, got {scenes!r}.")
    if not delay > 0:
        raise ValueError(f"delay must be positive, got {delay!r}.")
    lag = max(1, int(round(delay / _OBS_PERIOD)))
    out = []
    run_offset = 0
    for scene in scenes:
        path = root / scene / "obsmat.txt"
        if not path.exists():
            raise FileNotFoundError(f"{path} not found (scene {scene!r}).")
        obs = _read_obsmat(path)
        groups = _read_groups(root / scene / "groups.txt")
        stats = pd.DataFrame({
            "n": obs.groupby("ped_id").size(),
            "speed": np.hypot(obs["vx"], obs["vy"]).groupby(obs["ped_id"]).mean(),
        })
        leaders = stats.index[
            (stats["n"] * _OBS_PERIOD >= min_leader_duration)
            & (stats["speed"] >= min_leader_speed)
        ].to_numpy()
        # the robot of each leader: the leader's delayed pose
        lead = obs[obs["ped_id"].isin(leaders)]
        head = np.arctan2(lead["vy"], lead["vx"]).where(
            np.hypot(lead["vx"], lead["vy"]) > 0.05
        )
        head = head.groupby(lead["ped_id"]).ffill().groupby(lead["ped_id"]).bfill()
        lead = lead.assign(theta=head)
        robot = lead.assign(step=lead["step"] + lag)[
            ["ped_id", "step", "x", "y", "theta", "vx", "vy"]
        ].rename(columns={"ped_id": "leader_id", "x": "robot_x", "y": "robot_y",
                          "theta": "robot_theta", "vx": "robot_vx", "vy": "robot_vy"})
        present = lead[["ped_id", "step"]].rename(columns={"ped_id": "leader_id"})
        robot = robot.merge(present, on=["leader_id", "step"], how="inner")
        robot["robot_theta"] = robot["robot_theta"].fillna(0.0)
        rows = robot.merge(obs[["ped_id", "step", "x", "y", "vx", "vy"]], on="step")
        dist = np.hypot(rows["x"] - rows["robot_x"], rows["y"] - rows["robot_y"])
        rows = rows[dist <= radius]
        leader_codes = {lid: i for i, lid in enumerate(np.sort(leaders))}
        rows = rows.assign(
            scene=scene,
            run=run_offset + rows["leader_id"].map(leader_codes).astype(np.int64),
            is_leader=rows["ped_id"] == rows["leader_id"],
            t=rows["step"] * _OBS_PERIOD,
        )
        pairs = pd.DataFrame(sorted(groups), columns=["leader_id", "ped_id"], dtype=np.int64)
        rows = rows.merge(pairs.assign(same_group=True), on=["leader_id", "ped_id"], how="left")
        rows["same_group"] = rows["same_group"].fillna(False).astype(bool)
        run_offset += len(leaders)
        out.append(rows)
    frame = pd.concat(out, ignore_index=True)
    frame["track_id"] = frame["scene"] + ":" + frame["leader_id"].astype(str) + ":" + frame[
        "ped_id"
    ].astype(str)
    frame = frame.sort_values(["run", "track_id", "t"], kind="stable").reset_index(drop=True)
    cols = ["scene", "run", "leader_id", "ped_id", "track_id", "t", "x", "y", "vx", "vy",
            "robot_x", "robot_y", "robot_theta", "robot_vx", "robot_vy", "is_leader",
            "same_group"]
    return frame[cols]
