"""Plot a labelled map and the classes predicted at scan poses (matplotlib optional)."""

import numpy as np

__all__ = ["plot_place_map"]

_COLOURS = {"room": "#4c72b0", "corridor": "#dd8452", "doorway": "#c44e52",
            "hallway": "#55a868"}
_FALLBACK = ["#8172b3", "#937860", "#da8bc3", "#8c8c8c", "#ccb974", "#64b5cd"]


def plot_place_map(grid, poses=None, classes=None, *, ax=None, show_labels=True,
                   marker_size=4.0, colours=None):
    """Draw a map with the class of each pose (e.g. predicted places, Fig. 8 of the paper).

    Parameters
    ----------
    grid : LabelledMap
        The map; occupied cells are drawn black, free cells white, or light colours of
        their true class when ``show_labels`` and the map has labels.
    poses : array-like of shape (n, 2) or (n, 3), default=None
        World positions to mark.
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
    LabelledMap.labels_at : True classes at poses.

    References
    ----------
    .. [1] O. Martinez Mozos, C. Stachniss and W. Burgard, "Supervised learning of
       places from range data using AdaBoost", ICRA 2005, Fig. 8.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from skboostrange.maps import make_floor_plan, plot_place_map
    >>> plan = make_floor_plan(n_rooms=2, random_state=0)
    >>> poses = plan.sample_poses(stride=20)
    >>> ax = plot_place_map(plan, poses, plan.labels_at(poses))
    """
    try:
        import matplotlib.pyplot as plt
        from matplotlib.colors import to_rgb
        from matplotlib.lines import Line2D
    except ImportError as exc:  # pragma: no cover - optional dependency
        raise ImportError(
            "plot_place_map needs matplotlib (pip install matplotlib)."
        ) from exc
    palette = dict(_COLOURS)
    if colours:
        palette.update(colours)
    names = [] if grid.classes is None else list(grid.classes)
    if classes is not None:
        names += [c for c in dict.fromkeys(np.asarray(classes, dtype=object).tolist())
                  if c not in names and c is not None]
    for i, name in enumerate(n for n in names if n not in palette):
        palette[name] = _FALLBACK[i % len(_FALLBACK)]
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
