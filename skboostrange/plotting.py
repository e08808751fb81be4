"""Optional matplotlib helpers (``pip install skboostrange[plots]``).

Every plot of the library lives here: :func:`plot_contributions` (which features
matter), :func:`plot_place_map` (a labelled map with the classes of scan poses),
:func:`plot_trajectory_classes` (a trajectory coloured by the class of each scan) and
the experiments' figures (confusion matrix, precision-recall curve, scan segments,
a leader run). ``import skboostrange`` does not import this module, and matplotlib is
imported only when a plotting function is called, so the rest of the library works
without it.
"""

import numpy as np
import pandas as pd

from skboostrange._optional import import_optional
from skboostrange.ensemble import contribution_ratio
from skboostrange.scans import LaserScans

__all__ = ["plot_confusion_matrix", "plot_contributions", "plot_leader_run", "plot_place_map",
           "plot_precision_recall", "plot_scan_segments", "plot_trajectory_classes"]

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


# ---------------------------------------------------------------- experiment figures


def plot_confusion_matrix(y_true, y_pred, *, labels=None, ax=None, title=None,
                          cmap="Blues"):
    """Confusion matrix with counts and the share of each true class.

    Cell ``(i, j)`` counts the samples of true class ``labels[i]`` predicted as
    ``labels[j]`` (:func:`sklearn.metrics.confusion_matrix`); its colour is that count
    divided by the row total, so a small class is as readable as a large one.

    Parameters
    ----------
    y_true, y_pred : array-like of shape (n_samples,)
        True and predicted classes.
    labels : array-like, default=None
        The classes, in the order of the rows and columns; None takes the sorted
        union of ``y_true`` and ``y_pred``.
    ax : matplotlib Axes, default=None
        Where to draw; a new figure when None.
    title : str, default=None
        Axes title; None gives "Confusion matrix".
    cmap : str or Colormap, default="Blues"
        Colour map of the row shares.

    Returns
    -------
    ax : matplotlib Axes
        The axes; ``ax.texts`` holds one text per cell, row by row, reading
        ``"<count>\\n<percent of the row> %"``.

    See Also
    --------
    sklearn.metrics.confusion_matrix : The counts drawn.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from skboostrange.plotting import plot_confusion_matrix
    >>> ax = plot_confusion_matrix(["room", "room", "corridor"],
    ...                            ["room", "corridor", "corridor"])
    >>> [t.get_text().split()[0] for t in ax.texts]
    ['1', '0', '1', '1']
    """
    from sklearn.metrics import confusion_matrix

    y_true = np.asarray(y_true)
    y_pred = np.asarray(y_pred)
    if labels is None:
        labels = np.unique(np.concatenate([y_true, y_pred]))
    labels = list(labels)
    cm = confusion_matrix(y_true, y_pred, labels=labels)
    share = cm / np.maximum(cm.sum(axis=1, keepdims=True), 1)
    plt = _pyplot()
    if ax is None:
        size = 2.0 + 1.1 * len(labels)
        _, ax = plt.subplots(figsize=(size + 1.2, size))
    image = ax.imshow(share, cmap=cmap, vmin=0.0, vmax=1.0, interpolation="nearest")
    for i in range(len(labels)):
        for j in range(len(labels)):
            ax.text(j, i, f"{cm[i, j]}\n{100 * share[i, j]:.1f} %", ha="center",
                    va="center", color="white" if share[i, j] > 0.5 else "black")
    ticks = np.arange(len(labels))
    ax.set_xticks(ticks)
    ax.set_xticklabels([str(c) for c in labels])
    ax.set_yticks(ticks)
    ax.set_yticklabels([str(c) for c in labels])
    ax.set_xlabel("predicted class")
    ax.set_ylabel("true class")
    ax.set_title("Confusion matrix" if title is None else title)
    colorbar = ax.figure.colorbar(image, ax=ax, fraction=0.046, pad=0.04)
    colorbar.set_label("share of the true class")
    return ax


def plot_precision_recall(y_true, scores, *, pos_label=None, name=None, threshold=None,
                          ax=None, title=None, **line_kw):
    """Precision-recall curve of scores, with the average precision in the legend.

    Parameters
    ----------
    y_true : array-like of shape (n_samples,)
        True classes (two of them).
    scores : array-like of shape (n_samples,)
        Scores, higher meaning ``pos_label`` (a ``decision_function`` or the
        ``predict_proba`` column of ``pos_label``).
    pos_label : int or str, default=None
        The positive class; None means 1 for 0/1 and -1/1 labels (as scikit-learn).
    name : str, default=None
        The curve's name in the legend.
    threshold : float, default=None
        Also mark the point of the curve at this score (a detection when
        ``score >= threshold``), e.g. the classifier's own threshold.
    ax : matplotlib Axes, default=None
        Where to draw (several calls can share one); a new figure when None.
    title : str, default=None
        Axes title; None gives "Precision-recall curve".
    **line_kw
        Passed to the line (colour, style).

    Returns
    -------
    ax : matplotlib Axes
        The axes; the curve is the line labelled with ``name``, its data
        ``(recall, precision)`` of :func:`sklearn.metrics.precision_recall_curve`.

    See Also
    --------
    sklearn.metrics.precision_recall_curve : The curve drawn.
    sklearn.metrics.average_precision_score : The AP in the legend.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from skboostrange.plotting import plot_precision_recall
    >>> ax = plot_precision_recall([0, 0, 1, 1], [0.1, 0.4, 0.35, 0.8], name="demo",
    ...                            threshold=0.5)
    >>> ax.get_legend_handles_labels()[1]
    ['demo (AP = 0.83)', 'demo at score >= 0.5']
    """
    from sklearn.metrics import average_precision_score, precision_recall_curve

    plt = _pyplot()
    if ax is None:
        _, ax = plt.subplots(figsize=(5.5, 4.5))
    y_true = np.asarray(y_true)
    scores = np.asarray(scores, dtype=np.float64)
    precision, recall, _ = precision_recall_curve(y_true, scores, pos_label=pos_label)
    if pos_label is None:  # scikit-learn's rule: 1 for {0, 1} and {-1, 1} labels
        pos_label = 1
    ap = average_precision_score(y_true, scores, pos_label=pos_label)
    line_kw.setdefault("drawstyle", "steps-post")
    (line,) = ax.plot(recall, precision,
                      label=f"{name + ' ' if name else ''}(AP = {ap:.2f})", **line_kw)
    if threshold is not None:
        hit = scores >= threshold
        positive = y_true == pos_label
        point_p = positive[hit].mean() if hit.any() else 1.0
        point_r = (hit & positive).sum() / max(positive.sum(), 1)
        ax.plot([point_r], [point_p], "o", color=line.get_color(),
                markeredgecolor="black", label=f"{name or 'classifier'} at score >= "
                f"{threshold:g}")
    ax.set_xlim(-0.01, 1.01)
    ax.set_ylim(-0.01, 1.03)
    ax.set_xlabel(f"recall (share of the true {pos_label!s} found)")
    ax.set_ylabel(f"precision (share of the predicted {pos_label!s} right)")
    ax.set_title("Precision-recall curve" if title is None else title)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="lower left", fontsize="small")
    return ax


def plot_scan_segments(segments, scan=0, *, detected=None, truth=None, ax=None,
                       title=None, extent=None):
    """One laser scan in the sensor frame with its segments and their classes.

    The scan's points are grey, the segments detected as people red, the other
    segments blue; a black circle marks the true people segments.

    Parameters
    ----------
    segments : Segments
        Segments with their scans (``segments.scans``, as :func:`segment_scans`
        returns them).
    scan : int, default=0
        The scan to draw (an index into ``segments.scans``).
    detected : array-like of bool of shape (n_segments,), default=None
        The segments detected as people; None draws every segment blue.
    truth : array-like of bool of shape (n_segments,), default=None
        The segments that are people; None draws no circle.
    ax : matplotlib Axes, default=None
        Where to draw; a new figure when None.
    title : str, default=None
        Axes title; None gives "Scan <scan>".
    extent : (xmin, xmax, ymin, ymax), default=None
        The window shown, metres; None shows the whole scan.

    Returns
    -------
    ax : matplotlib Axes
        The axes; the lines labelled "detected as person" and "other segments" hold
        the points of those segments, the circles (a collection labelled "true person")
        sit at the centroids of the true people segments.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from skboostrange.datasets import make_people_scans
    >>> from skboostrange.plotting import plot_scan_segments
    >>> from skboostrange.scans import label_segments, segment_scans
    >>> segs = segment_scans(make_people_scans(n_scans=2, n_sequences=1, random_state=0))
    >>> people = label_segments(segs) == 1
    >>> ax = plot_scan_segments(segs, 0, detected=people, truth=people)
    """
    from skboostrange.scans import Segments

    if not isinstance(segments, Segments):
        raise TypeError(f"segments must be a Segments; got {type(segments).__name__}.")
    if segments.scans is None:
        raise ValueError("segments has no scans (segments.scans is None).")
    n_scans = segments.scans.n_scans
    if not -n_scans <= int(scan) < n_scans:
        raise ValueError(f"scan must be in [0, {n_scans}); got {scan!r}.")
    scan = int(scan) % n_scans
    n = len(segments)
    flags = {}
    for key, value in (("detected", detected), ("truth", truth)):
        value = np.zeros(n, bool) if value is None else np.asarray(value, dtype=bool)
        if value.shape != (n,):
            raise ValueError(f"{key} must have shape ({n},); got {value.shape}.")
        flags[key] = value
    mine = segments.scan_index == scan
    point_seg = segments.segment_id
    plt = _pyplot()
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 6))
    cloud = segments.scans[scan:scan + 1].to_points()[0]
    ax.plot(cloud[:, 0], cloud[:, 1], ".", color="0.7", markersize=2,
            label="scan points")
    for sel, colour, label in ((mine & ~flags["detected"], "#4c72b0", "other segments"),
                               (mine & flags["detected"], "#c44e52",
                                "detected as person")):
        pts = segments.points[sel[point_seg]]
        ax.plot(pts[:, 0], pts[:, 1], ".", color=colour, markersize=4, label=label)
    people = np.flatnonzero(mine & flags["truth"])
    if people.size:
        centroids = np.array([segments.points[segments.offsets[i]:segments.offsets[i + 1]]
                              .mean(axis=0) for i in people])
    else:
        centroids = np.zeros((0, 2))
    ax.scatter(centroids[:, 0], centroids[:, 1], s=250, facecolors="none",
               edgecolors="black", linewidths=1.2, label="true person")
    ax.plot([0], [0], marker=(3, 0, -90), color="black", markersize=10, linestyle="none",
            label="sensor")
    if extent is not None:
        ax.set_xlim(extent[0], extent[1])
        ax.set_ylim(extent[2], extent[3])
    ax.set_aspect("equal", adjustable="box" if extent is not None else "datalim")
    ax.set_xlabel("x (sensor frame) [m]")
    ax.set_ylabel("y (sensor frame) [m]")
    ax.set_title(f"Scan {scan}" if title is None else title)
    ax.legend(loc="upper right", fontsize="small")
    return ax


def plot_leader_run(table, run, *, prediction=None, ax=None, title=None):
    """A run of the leader table: the robot's path and the candidates coloured by label.

    Parameters
    ----------
    table : pandas.DataFrame
        The input table of :class:`~skboostrange.LeaderTrackFeatures` with the columns
        ``run``, ``x``, ``y``, ``robot_x``, ``robot_y`` and ``label`` (``"good"`` /
        ``"bad"``), as :func:`~skboostrange.datasets.make_leader_tracks` returns.
    run : int or str
        The run to draw (a value of ``table["run"]``).
    prediction : array-like of shape (len(table),), default=None
        Predicted labels for every row of ``table``; the rows where they differ
        from ``label`` get a black cross.
    ax : matplotlib Axes, default=None
        Where to draw; a new figure when None.
    title : str, default=None
        Axes title; None gives "run <run>".

    Returns
    -------
    ax : matplotlib Axes
        The axes; one scatter collection per label (labelled ``"good leader"`` and
        ``"bad leader"``) holds the candidate positions of the rows with that label.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from skboostrange.datasets import make_leader_tracks
    >>> from skboostrange.plotting import plot_leader_run
    >>> runs = make_leader_tracks(n_runs=6, random_state=0)
    >>> ax = plot_leader_run(runs, 1)
    """
    missing = [c for c in ("run", "x", "y", "robot_x", "robot_y", "label")
               if c not in table.columns]
    if missing:
        raise ValueError(f"table lacks the columns {missing}.")
    rows = (table["run"] == run).to_numpy()
    if not rows.any():
        raise ValueError(f"run {run!r} is not in table['run'].")
    part = table.loc[rows]
    plt = _pyplot()
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 3.5))
    order = np.argsort(part["t"].to_numpy(), kind="stable") if "t" in part else None
    robot = part[["robot_x", "robot_y"]].to_numpy()
    if order is not None:
        robot = robot[order]
    ax.plot(robot[:, 0], robot[:, 1], "-", color="0.45", linewidth=1.5, label="robot")
    ax.plot(robot[:1, 0], robot[:1, 1], "o", color="0.45", label="robot's start")
    labels = part["label"].to_numpy()
    for label, colour in (("good", "#55a868"), ("bad", "#c44e52")):
        sel = labels == label
        ax.scatter(part["x"].to_numpy()[sel], part["y"].to_numpy()[sel], s=6,
                   color=colour, label=f"{label} leader")
    if prediction is not None:
        prediction = np.asarray(prediction, dtype=object)
        if prediction.shape != (len(table),):
            raise ValueError(
                f"prediction must have shape ({len(table)},); got {prediction.shape}.")
        wrong = prediction[rows] != labels
        ax.scatter(part["x"].to_numpy()[wrong], part["y"].to_numpy()[wrong], s=14,
                   marker="x", color="black", linewidths=0.8,
                   label=f"misclassified ({int(wrong.sum())})")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"run {run}" if title is None else title)
    ax.legend(loc="best", fontsize="small", markerscale=2)
    return ax
