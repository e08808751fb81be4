"""Figures of the experiments' reports, written as PNG files.

:func:`experiment_figures` turns the report of one experiment into named matplotlib
figures; :func:`write_figures` saves them (Agg backend) as ``<experiment>_<name>.png``.
``python -m skboostrange.experiments --plots DIR`` and ``skboostrange experiments
--plots DIR`` call it.
"""

from pathlib import Path

import numpy as np

from skboostrange.datasets import LEADER_SITUATION_NAMES
from skboostrange.plotting import (
    plot_confusion_matrix,
    plot_contributions,
    plot_leader_run,
    plot_place_map,
    plot_precision_recall,
    plot_scan_segments,
)

__all__ = ["experiment_figures", "write_figures", "FIGURE_NAMES"]

#: The figures of every experiment, in the order they are written.
FIGURE_NAMES = {
    "people": ("precision_recall", "confusion", "contributions", "scans"),
    "places": ("confusion", "map", "contributions"),
    "leader": ("confusion", "precision_recall", "contributions", "runs"),
}


def _new_figure(nrows=1, ncols=1, **kw):
    """A figure outside pyplot (no GUI, nothing to close) drawn by the Agg canvas."""
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError(
            "writing the figures needs the optional package 'matplotlib': install it "
            "with `pip install 'skboostrange[plots]'` (or `pip install matplotlib`)."
        ) from exc

    fig = Figure(layout="constrained", **kw)
    FigureCanvasAgg(fig)
    axes = fig.subplots(nrows, ncols, squeeze=False)
    return fig, axes


def _people(report):

    r = report.results
    y = r["y"]
    figs = {}
    fig, ax = _new_figure(figsize=(6.5, 5.2))
    ax = ax[0, 0]
    for name, colour in (("AdaBoost T=100", "C0"), ("AdaBoost T=10", "C1"),
                         ("AdaBoost T=100, no motion (14)", "C2")):
        plot_precision_recall(y, r["scores"][name], pos_label=1, name=name, threshold=0.0,
                              ax=ax, color=colour)
    # the paper's heuristic on the boosted detectors' own segments (same samples)
    same = next(i for i in r["summary"].index if str(i).startswith("heuristic on the"))
    heuristic = r["summary"].loc[same]
    ax.plot([heuristic["recall"]], [heuristic["precision"]], "s", color="black",
            label="hand-tuned heuristic (same segments)")
    ax.legend(loc="lower left", fontsize="small")
    ax.set_xlabel("recall (share of the leg segments detected)")
    ax.set_ylabel("precision (share of the detections that are legs)")
    ax.set_title(f"People detection, out-of-fold scores ({_source(r['data'])})")
    figs["precision_recall"] = fig

    fig, ax = _new_figure(figsize=(5.2, 4.2))
    plot_confusion_matrix(np.where(y == 1, "person", "no person"),
                          np.where(r["predictions"]["AdaBoost T=100"] == 1, "person",
                                   "no person"),
                          labels=["person", "no person"], ax=ax[0, 0],
                          title="People detection, AdaBoost T=100 (segments)")
    figs["confusion"] = fig

    fig, ax = _new_figure(figsize=(7, 4.5))
    plot_contributions(r["contributions"], ax=ax[0, 0],
                       title="People: contribution ratio of the 14 segment features\n"
                       "(AdaBoost T=100, mean over the folds)")
    _rotate(ax[0, 0])
    figs["contributions"] = fig

    ex = r["example"]
    segs = ex["segments"]
    picks = _example_scans(segs, ex["truth"])
    fig, axes = _new_figure(1, len(picks), figsize=(5.2 * len(picks), 5.2))
    for ax, k in zip(axes[0], picks):
        sel = segs.scan_index == k
        window = _window(segs, sel, ex["truth"])
        plot_scan_segments(segs, k, detected=ex["detected"] == 1, truth=ex["truth"] == 1,
                           ax=ax, extent=window,
                           title=f"scan {k}: {int(ex['detected'][sel].sum())} detected, "
                           f"{int(ex['truth'][sel].sum())} annotated")
    fig.suptitle("Held-out scans (fold 0) with the detections of AdaBoost T=100; circles: "
                 + ("annotated legs" if r["data"] == "leg_tracker" else "true legs"))
    figs["scans"] = fig
    return figs


def _source(data):
    return "leg_tracker bags" if data == "leg_tracker" else "simulated scans"


def _rotate(ax):
    for label in ax.get_xticklabels():
        label.set_rotation(50)
        label.set_ha("right")


def _example_scans(segs, truth, n=3):
    """Up to ``n`` scans spread over the sequence, preferring scans with people."""
    scans = np.unique(segs.scan_index[truth == 1])
    if scans.size == 0:
        scans = np.unique(segs.scan_index)
    idx = np.linspace(0, scans.size - 1, min(n, scans.size)).round().astype(int)
    return [int(k) for k in scans[np.unique(idx)]]


def _window(segs, sel, truth, margin=2.5):
    """A square window around the true people of a scan (or None: the whole scan)."""
    people = np.flatnonzero(sel & (truth == 1))
    if people.size == 0:
        return None
    pts = np.concatenate([segs.points[segs.offsets[i]:segs.offsets[i + 1]]
                          for i in people])
    (x0, y0), (x1, y1) = pts.min(axis=0), pts.max(axis=0)
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    half = max(x1 - x0, y1 - y0) / 2 + margin
    # keep the sensor in view when it is close, so the geometry reads naturally
    lo_x, hi_x = min(cx - half, -0.5), cx + half
    lo_y, hi_y = cy - half, cy + half
    return (lo_x, hi_x, lo_y, hi_y)


def _places(report):

    r = report.results
    cross = r["cross_building"]
    figs = {}
    labels = list(cross["model"].classes_)
    fig, ax = _new_figure(figsize=(5.8, 4.8))
    plot_confusion_matrix(cross["y_true"], cross["y_pred"], labels=labels, ax=ax[0, 0],
                          title=f"Places: {cross['test_map']} never seen\n(decision list "
                          f"trained on {', '.join(cross['train_maps'])})")
    figs["confusion"] = fig

    grid = cross["grid"]
    h, w = grid.shape
    landscape = w >= h
    fig, axes = _new_figure(2 if not landscape else 1, 1 if not landscape else 2,
                            figsize=(13, 6.5 * h / w + 1.2) if landscape
                            else (7.5 * w / h + 1.0, 13))
    axes = axes.ravel()
    plot_place_map(grid, cross["poses"], cross["y_true"], ax=axes[0])
    axes[0].set_title(f"{cross['test_map']}: labelled places")
    plot_place_map(grid, cross["poses"], cross["y_pred"], ax=axes[1])
    axes[1].set_title(f"{cross['test_map']}: predicted "
                      f"({100 * cross['accuracy']:.1f} % of the scans right)")
    fig.suptitle("Place classification of a building never seen "
                 "(squares: scan poses coloured by class; tint: the map's labels)")
    figs["map"] = fig

    ratio = r["contribution_ratio"]
    columns = [c for c in ratio.columns if c != "total"]
    fig, axes = _new_figure(1, len(columns), figsize=(4.6 * len(columns), 4.8))
    for ax, col in zip(axes[0], columns):
        used = ratio[col][ratio[col] > 0]  # as Table VII: no bar for unused features
        plot_contributions(used, top=10, ax=ax, title=f"{col} vs rest")
        _rotate(ax)
    fig.suptitle(f"Places: the 10 features with the largest contribution ratio per binary "
                 f"classifier ({r['within_map']}, of 302)")
    figs["contributions"] = fig
    return figs


def _leader(report):

    r = report.results
    data = r["data"]
    figs = {}
    fig, ax = _new_figure(figsize=(5.2, 4.2))
    plot_confusion_matrix(data["label"], data["pred_24"], labels=["good", "bad"],
                          ax=ax[0, 0], title="Leader classification, 24 features\n"
                          "(held-out runs)")
    figs["confusion"] = fig

    fig, ax = _new_figure(figsize=(6, 5))
    plot_precision_recall(data["label"], r["scores"], pos_label=r["positive_class"],
                          name="StumpAdaBoost, 24 features", threshold=0.0, ax=ax[0, 0],
                          title="Leader classification, out-of-fold scores")
    figs["precision_recall"] = fig

    fig, ax = _new_figure(figsize=(8, 4.8))
    plot_contributions(r["contributions"]["mean"], ax=ax[0, 0],
                       title="Leader: contribution ratio of the 24 features "
                       "(StumpAdaBoost, mean over the folds)")
    _rotate(ax[0, 0])
    figs["contributions"] = fig

    runs = data.groupby("situation", sort=False)["run"].first()
    fig, axes = _new_figure(len(runs), 1, figsize=(9, 2.6 * len(runs)))
    for ax, (situation, run) in zip(axes[:, 0], runs.items()):
        plot_leader_run(data, run, prediction=data["pred_24"].to_numpy(), ax=ax,
                        title=f"run {run}: {LEADER_SITUATION_NAMES.get(situation, situation)}"
                        f" ({situation})")
    fig.suptitle("Simulated leader runs: candidate positions by label, held-out errors "
                 "(24 features)")
    figs["runs"] = fig
    return figs


_BUILDERS = {"people": _people, "places": _places, "leader": _leader}


def experiment_figures(name, report):
    """The figures of one experiment's report.

    Parameters
    ----------
    name : {"people", "places", "leader"}
        The experiment.
    report : ExperimentReport
        Its report (``run_<name>_experiment(...)``).

    Returns
    -------
    figures : dict of str -> matplotlib.figure.Figure
        Named as in ``FIGURE_NAMES[name]``; the figures are not registered with
        pyplot (no window opens, nothing to close).
    """
    if name not in _BUILDERS:
        raise ValueError(f"name must be one of {sorted(_BUILDERS)}; got {name!r}.")
    return _BUILDERS[name](report)


def write_figures(name, report, directory, *, dpi=110):
    """Write the figures of one experiment as ``<directory>/<name>_<figure>.png``.

    Parameters
    ----------
    name : {"people", "places", "leader"}
        The experiment.
    report : ExperimentReport
        Its report.
    directory : str or path-like
        Folder of the PNG files (created when missing).
    dpi : int, default=110
        Resolution.

    Returns
    -------
    paths : list of pathlib.Path
        The files written, in the order of ``FIGURE_NAMES[name]``.
    """
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    paths = []
    for key, fig in experiment_figures(name, report).items():
        path = directory / f"{name}_{key}.png"
        fig.savefig(path, dpi=dpi)
        paths.append(path)
    return paths
