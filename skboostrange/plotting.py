"""Optional matplotlib helpers (``pip install skboostrange[plots]``).

Every plot of the library lives here: :func:`plot_contributions` (which features
matter), :func:`plot_place_map` (a labelled map with the classes of scan poses) and
:func:`plot_trajectory_classes` (a trajectory coloured by the class of each scan).
``import skboostrange`` does not import this module, and matplotlib is imported only
when a plotting function is called, so the rest of the library works without it.
"""

import numpy as np
import pandas as pd

from skboostrange._optional import import_optional
from skboostrange.ensemble import contribution_ratio
from skboostrange.scans import LaserScans

__all__ = ["plot_contributions", "plot_place_map", "plot_trajectory_classes"]

_PLACE_COLOURS = {"room": "#4c72b0", "corridor": "#dd8452", "doorway": "#c44e52",
                  "hallway": "#55a868"}
_FALLBACK_COLOURS = ["#8172b3", "#937860", "#da8bc3", "#8c8c8c", "#ccb974", "#64b5cd"]


def _pyplot():
    return import_optional("matplotlib.pyplot", extra="plots", purpose="plotting")


def plot_contributions(estimator_or_ratio, *, column="total", top=None, ax=None,
                       color="C0", title=None):
    """Bar chart of the contribution ratio, largest first (Stein et al., Fig. 8).

    Parameters
    ----------
    estimator_or_ratio : fitted estimator, pandas.Series or pandas.DataFrame
        A fitted boosting estimator of the library (its
        :func:`~skboostrange.contribution_ratio` is computed) or a ratio already
        computed.
    column : str or class label, default="total"
        For a DataFrame (decision list): which column to draw, a class label or
        ``"total"``.
    top : int, default=None
        Draw only the ``top`` largest contributions; None draws every feature.
    ax : matplotlib.axes.Axes, default=None
        Axes to draw into; None creates a new figure.
    color : color, default="C0"
        Bar color.
    title : str, default=None
        Axes title; None gives "Contribution ratio" (with the column for a DataFrame).

    Returns
    -------
    ax : matplotlib.axes.Axes
        The axes with one bar per feature, sorted by decreasing contribution, labelled
        with the feature names.

    See Also
    --------
    skboostrange.contribution_ratio : The numbers drawn.

    References
    ----------
    .. [1] P. Stein, A. Spalanzani, V. Santos, C. Laugier, "On Leader Following and
       Classification", IROS 2014, Fig. 8.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import pandas as pd
    >>> from skboostrange.plotting import plot_contributions
    >>> ratio = pd.Series([0.5, 0.2, 0.3], index=["speed", "dist", "angle"])
    >>> ax = plot_contributions(ratio)
    >>> [t.get_text() for t in ax.get_xticklabels()]
    ['speed', 'angle', 'dist']
    """
    ratio = estimator_or_ratio
    if not isinstance(ratio, (pd.Series, pd.DataFrame)):
        ratio = contribution_ratio(ratio)
    label = None
    if isinstance(ratio, pd.DataFrame):
        if column not in ratio.columns:
            raise ValueError(
                f"column must be one of {list(ratio.columns)!r}; got {column!r}."
            )
        label = column
        ratio = ratio[column]
    if top is not None:
        if int(top) < 1:
            raise ValueError(f"top must be a positive integer or None; got {top!r}.")
    values = np.asarray(ratio.to_numpy(), dtype=float)
    order = np.argsort(-values, kind="stable")
    if top is not None:
        order = order[: int(top)]
    names = [str(ratio.index[i]) for i in order]
    plt = _pyplot()
    created = ax is None
    if created:
        longest = max((len(s) for s in names), default=1)
        height = 3.0 + (0.065 * longest if len(order) > 6 else 0.3)
        _, ax = plt.subplots(figsize=(max(4.0, 0.35 * len(order) + 1.5), height))
    pos = np.arange(len(order))
    ax.bar(pos, values[order], color=color)
    ax.set_xticks(pos)
    ax.set_xticklabels(names, rotation=60 if len(order) > 6 else 0,
                       ha="right" if len(order) > 6 else "center")
    ax.set_ylabel("contribution ratio")
    ax.set_xlabel("feature")
    if title is None:
        title = "Contribution ratio" if label is None else f"Contribution ratio ({label})"
    ax.set_title(title)
    ax.set_xlim(-0.6, len(order) - 0.4)
    if created:
        ax.figure.tight_layout()
    return ax


def plot_place_map(grid, poses=None, classes=None, *, ax=None, show_labels=True,
                   marker_size=4.0, colours=None):
    """Draw a map with the class of each pose (e.g. predicted places, Fig. 8 of the paper).

    Parameters
    ----------
    grid : LabelledMap
        The map; occupied cells are drawn black, free cells white, or light colours of
        their true class when ``show_labels`` and the map has labels.
    poses : array-like of shape (n, 2) or (n, 3) or LaserScans, default=None
        World positions to mark, or scans whose ``poses`` are marked (e.g. from
        :meth:`LabelledMap.labelled_scans <skboostrange.LabelledMap.labelled_scans>`).
    classes : array-like of shape (n,), default=None
        The class name of each pose (e.g. the predictions), which picks its colour.
    ax : matplotlib Axes, default=None
        Where to draw; a new figure when None.
    show_labels : bool, default=True
        Tint free cells with their true class.
    marker_size : float, default=4.0
        Marker size of the poses.
    colours : dict of str -> colour, default=None
        Colour per class name.

    Returns
    -------
    ax : matplotlib Axes
        The axes drawn on.

    See Also
    --------
    skboostrange.LabelledMap.labels_at : True classes at poses.
    skboostrange.LabelledMap.labelled_scans : Scans with their poses and classes.

    References
    ----------
    .. [1] O. Martinez Mozos, C. Stachniss and W. Burgard, "Supervised learning of
       places from range data using AdaBoost", ICRA 2005, Fig. 8.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from skboostrange.datasets import make_floor_plan
    >>> from skboostrange.plotting import plot_place_map
    >>> plan = make_floor_plan(n_rooms=2, random_state=0)
    >>> poses = plan.sample_poses(stride=20)
    >>> ax = plot_place_map(plan, poses, plan.labels_at(poses))
    >>> scans = plan.labelled_scans(stride=20, n_beams=36)
    >>> ax = plot_place_map(plan, scans, scans.labels)
    """
    if isinstance(poses, LaserScans):
        if poses.poses is None:
            raise ValueError("poses is a LaserScans without poses.")
        poses = poses.poses
    plt = _pyplot()
    from matplotlib.colors import to_rgb
    from matplotlib.lines import Line2D

    palette = dict(_PLACE_COLOURS)
    if colours:
        palette.update(colours)
    names = [] if grid.classes is None else list(grid.classes)
    if classes is not None:
        names += [c for c in dict.fromkeys(np.asarray(classes, dtype=object).tolist())
                  if c not in names and c is not None]
    for i, name in enumerate(n for n in names if n not in palette):
        palette[name] = _FALLBACK_COLOURS[i % len(_FALLBACK_COLOURS)]
    if ax is None:
        _, ax = plt.subplots(figsize=(8, 8 * grid.shape[0] / max(grid.shape[1], 1)))
    rgb = np.ones(grid.shape + (3,))
    rgb[grid.occupancy != 0] = 0.0
    if show_labels and grid.labels is not None:
        for i, name in enumerate(grid.classes):
            tint = 0.75 + 0.25 * np.asarray(to_rgb(palette[name]))
            rgb[(grid.labels == i) & grid.free] = tint
    h, w = grid.shape
    x0, y0 = grid.origin[:2]
    extent = (x0, x0 + w * grid.resolution, y0, y0 + h * grid.resolution)
    ax.imshow(rgb, extent=extent, origin="upper", interpolation="nearest")
    if poses is not None:
        poses = np.asarray(poses, dtype=np.float64)
        if classes is None:
            ax.plot(poses[:, 0], poses[:, 1], ".", color="k", markersize=marker_size)
        else:
            classes = np.asarray(classes, dtype=object)
            if classes.shape[0] != poses.shape[0]:
                raise ValueError(
                    f"classes has {classes.shape[0]} entries, poses has {poses.shape[0]}."
                )
            handles = []
            present = set(classes.tolist())
            for name in [n for n in names if n in present]:
                sel = classes == name
                ax.plot(poses[sel, 0], poses[sel, 1], "s", color=palette.get(name, "k"),
                        markersize=marker_size, markeredgewidth=0, linestyle="none")
                handles.append(Line2D([], [], marker="s", linestyle="none",
                                      color=palette.get(name, "k"), label=str(name)))
            ax.legend(handles=handles, loc="upper right", fontsize="small")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal")
    return ax


def plot_trajectory_classes(poses, classes, *, ax=None, marker_size=4.0, colours=None,
                            show_path=True, title=None):
    """Draw a robot's trajectory with the class of each scan (Fig. 7 of the paper).

    Parameters
    ----------
    poses : array-like of shape (n, 2) or (n, 3) or LaserScans
        The robot's positions (x, y in metres; a heading column is ignored), or scans
        whose ``poses`` are drawn (e.g. from :func:`~skboostrange.scans.read_carmen_log`).
    classes : array-like of shape (n,)
        The class of each pose (e.g. the predicted place), which picks its colour.
    ax : matplotlib Axes, default=None
        Where to draw; a new figure when None.
    marker_size : float, default=4.0
        Marker size of the poses.
    colours : dict of str -> colour, default=None
        Colour per class name (defaults as :func:`plot_place_map`).
    show_path : bool, default=True
        Join the poses in their order by a thin grey line.
    title : str, default=None
        Title of the axes.

    Returns
    -------
    ax : matplotlib Axes
        The axes drawn on; one line of markers per class present (in order of first
        appearance), labelled with the class name and its share of the poses.

    See Also
    --------
    plot_place_map : Classes of poses drawn over a map.

    References
    ----------
    .. [1] O. Martinez Mozos, C. Stachniss and W. Burgard, "Supervised learning of
       places from range data using AdaBoost", ICRA 2005, Sec. V-B and Fig. 7.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import numpy as np
    >>> from skboostrange.plotting import plot_trajectory_classes
    >>> t = np.linspace(0, 2 * np.pi, 50)
    >>> poses = np.c_[np.cos(t), np.sin(t)]
    >>> ax = plot_trajectory_classes(poses, np.where(t < 3, "corridor", "room"))
    >>> [line.get_label() for line in ax.get_lines()[1:]]
    ['corridor (48 %)', 'room (52 %)']
    """
    if isinstance(poses, LaserScans):
        if poses.poses is None:
            raise ValueError("poses is a LaserScans without poses.")
        poses = poses.poses
    poses = np.asarray(poses, dtype=np.float64)
    if poses.ndim != 2 or poses.shape[1] < 2:
        raise ValueError(f"poses must have shape (n, 2) or (n, 3); got {poses.shape}.")
    classes = np.asarray(classes, dtype=object).ravel()
    if classes.shape[0] != poses.shape[0]:
        raise ValueError(
            f"classes has {classes.shape[0]} entries, poses has {poses.shape[0]}.")
    plt = _pyplot()
    palette = dict(_PLACE_COLOURS)
    if colours:
        palette.update(colours)
    names = list(dict.fromkeys(classes.tolist()))
    for i, name in enumerate(n for n in names if n not in palette):
        palette[name] = _FALLBACK_COLOURS[i % len(_FALLBACK_COLOURS)]
    if ax is None:
        _, ax = plt.subplots(figsize=(8, 6))
    if show_path:
        ax.plot(poses[:, 0], poses[:, 1], "-", color="0.75", linewidth=0.5, zorder=1)
    n = max(len(classes), 1)
    for name in names:
        sel = classes == name
        ax.plot(poses[sel, 0], poses[sel, 1], "o", color=palette[name],
                markersize=marker_size, markeredgewidth=0, linestyle="none", zorder=2,
                label=f"{name} ({100 * sel.sum() / n:.0f} %)")
    if names:
        ax.legend(loc="best", fontsize="small")
    if title is not None:
        ax.set_title(title)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal", adjustable="datalim")
    return ax
