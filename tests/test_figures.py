"""The experiment figures: each plot holds exactly the numbers it claims to draw, and
``skboostrange experiments --plots DIR`` writes every figure of every experiment."""

import numpy as np
import pandas as pd
import pytest
from sklearn.metrics import (
    average_precision_score,
    confusion_matrix,
    precision_recall_curve,
)

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from PIL import Image  # noqa: E402

from skboostrange import StumpAdaBoost, contribution_ratio  # noqa: E402
from skboostrange.cli import main  # noqa: E402
from skboostrange.datasets import make_leader_tracks, make_people_scans  # noqa: E402
from skboostrange.experiments import _figures  # noqa: E402
from skboostrange.plotting import (  # noqa: E402
    plot_confusion_matrix,
    plot_contributions,
    plot_leader_run,
    plot_precision_recall,
    plot_scan_segments,
)
from skboostrange.scans import label_segments, segment_scans  # noqa: E402


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def _cells(ax):
    """Counts and percentages of the cell texts, row by row."""
    counts, pcts = [], []
    for text in ax.texts:
        count, pct, _ = text.get_text().split()
        counts.append(int(count))
        pcts.append(float(pct))
    return np.array(counts), np.array(pcts)


def _check_confusion(ax, y_true, y_pred, labels):
    cm = confusion_matrix(y_true, y_pred, labels=labels)
    counts, pcts = _cells(ax)
    np.testing.assert_array_equal(counts, cm.ravel())
    share = 100 * cm / np.maximum(cm.sum(axis=1, keepdims=True), 1)
    np.testing.assert_allclose(pcts, share.ravel(), atol=0.051)
    assert [t.get_text() for t in ax.get_xticklabels()] == [str(c) for c in labels]
    assert [t.get_text() for t in ax.get_yticklabels()] == [str(c) for c in labels]
    image = ax.images[0].get_array()
    np.testing.assert_allclose(image, share / 100)


def test_confusion_matrix_cells_are_sklearns():
    rng = np.random.default_rng(0)
    classes = np.array(["room", "corridor", "doorway"])
    y_true = rng.choice(classes, 200, p=[0.7, 0.25, 0.05])
    y_pred = np.where(rng.random(200) < 0.8, y_true, rng.choice(classes, 200))
    labels = ["room", "corridor", "doorway", "hallway"]  # a class never seen: zero row
    ax = plot_confusion_matrix(y_true, y_pred, labels=labels, title="t")
    _check_confusion(ax, y_true, y_pred, labels)
    assert ax.get_title() == "t"
    assert ax.get_xlabel() == "predicted class" and ax.get_ylabel() == "true class"
    # default labels: the sorted union, as sklearn
    ax = plot_confusion_matrix(y_true, y_pred)
    _check_confusion(ax, y_true, y_pred, sorted(set(y_true) | set(y_pred)))


def test_precision_recall_curve_is_sklearns():
    rng = np.random.default_rng(1)
    y = rng.integers(0, 2, 300)
    scores = y + rng.normal(0, 0.8, 300)
    fig, ax = plt.subplots()
    out = plot_precision_recall(y, scores, name="model", threshold=0.5, ax=ax)
    assert out is ax
    precision, recall, _ = precision_recall_curve(y, scores)
    curve = next(line for line in ax.lines if line.get_label().startswith("model ("))
    np.testing.assert_allclose(curve.get_xdata(), recall)
    np.testing.assert_allclose(curve.get_ydata(), precision)
    ap = average_precision_score(y, scores)
    assert curve.get_label() == f"model (AP = {ap:.2f})"
    point = next(line for line in ax.lines if "score >=" in line.get_label())
    hit = scores >= 0.5
    np.testing.assert_allclose(point.get_xdata(), [(hit & (y == 1)).sum() / (y == 1).sum()])
    np.testing.assert_allclose(point.get_ydata(), [(y[hit] == 1).mean()])
    # string labels with an explicit positive class: the curve of that class
    names = np.where(y == 1, "bad", "good")
    ax2 = plot_precision_recall(names, -scores, pos_label="good")
    p2, r2, _ = precision_recall_curve(names, -scores, pos_label="good")
    np.testing.assert_allclose(ax2.lines[0].get_xdata(), r2)
    np.testing.assert_allclose(ax2.lines[0].get_ydata(), p2)
    assert "good" in ax2.get_xlabel()


def test_contribution_bars_one_per_feature():
    rng = np.random.default_rng(2)
    X = pd.DataFrame(rng.normal(size=(200, 6)), columns=list("abcdef"))
    y = (X["a"] + 0.5 * X["d"] > 0).astype(int)
    model = StumpAdaBoost(n_estimators=20, random_state=0).fit(X, y)
    ax = plot_contributions(model)
    assert len(ax.patches) == X.shape[1]
    ratio = contribution_ratio(model).sort_values(ascending=False, kind="stable")
    np.testing.assert_allclose([p.get_height() for p in ax.patches], ratio.to_numpy())


@pytest.fixture(scope="module")
def people_segments():
    scans = make_people_scans(n_scans=4, n_sequences=1, random_state=3)
    segs = segment_scans(scans)
    return segs, label_segments(segs) == 1


def test_scan_segments_draws_the_segments_of_its_scan(people_segments):
    segs, truth = people_segments
    rng = np.random.default_rng(4)
    detected = rng.random(len(segs)) < 0.3
    scan = int(segs.scan_index[np.flatnonzero(truth)[0]])
    ax = plot_scan_segments(segs, scan, detected=detected, truth=truth)
    lines = {line.get_label(): line for line in ax.lines}
    mine = segs.scan_index == scan
    for label, sel in (("detected as person", mine & detected),
                       ("other segments", mine & ~detected)):
        pts = segs.points[sel[segs.segment_id]]
        np.testing.assert_allclose(lines[label].get_xdata(), pts[:, 0])
        np.testing.assert_allclose(lines[label].get_ydata(), pts[:, 1])
    cloud = segs.scans.to_points()[scan]
    np.testing.assert_allclose(lines["scan points"].get_xdata(), cloud[:, 0])
    people = np.flatnonzero(mine & truth)
    centroids = [segs.points[segs.offsets[i]:segs.offsets[i + 1]].mean(axis=0)
                 for i in people]
    circles = next(c for c in ax.collections if c.get_label() == "true person")
    np.testing.assert_allclose(circles.get_offsets(), centroids)
    with pytest.raises(ValueError, match="detected must have shape"):
        plot_scan_segments(segs, scan, detected=detected[:-1])
    with pytest.raises(ValueError, match="scan must be in"):
        plot_scan_segments(segs, segs.scans.n_scans)
    with pytest.raises(TypeError, match="segments must be a Segments"):
        plot_scan_segments(segs.points)


def test_leader_run_points_by_label():
    table = make_leader_tracks(n_runs=6, random_state=0)
    prediction = np.where(np.arange(len(table)) % 7 == 0, "good", table["label"])
    ax = plot_leader_run(table, 2, prediction=prediction)
    part = table[table["run"] == 2]
    by_label = {c.get_label(): c for c in ax.collections}
    for label in ("good", "bad"):
        rows = part[part["label"] == label]
        np.testing.assert_allclose(by_label[f"{label} leader"].get_offsets(),
                                   rows[["x", "y"]].to_numpy())
    wrong = (prediction[table["run"] == 2] != part["label"].to_numpy()).sum()
    assert f"misclassified ({wrong})" in by_label
    assert len(by_label[f"misclassified ({wrong})"].get_offsets()) == wrong
    with pytest.raises(ValueError, match="not in table"):
        plot_leader_run(table, 99)
    with pytest.raises(ValueError, match="lacks the columns"):
        plot_leader_run(table.drop(columns="label"), 2)


@pytest.fixture(scope="module")
def cli_run(tmp_path_factory):
    """``skboostrange experiments --quick --simulated --plots DIR``, keeping the
    reports the figures were drawn from."""
    out = tmp_path_factory.mktemp("figures")
    seen = {}
    original = _figures.write_figures

    def spy(name, report, directory, **kw):
        seen[name] = report
        return original(name, report, directory, **kw)

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(_figures, "write_figures", spy)
        code = main(["experiments", "--quick", "--simulated", "-q", "--plots",
                     str(out / "png"), "--output", str(out / "results.md")])
    assert code == 0
    return out, seen


def test_cli_writes_every_figure(cli_run):
    out, reports = cli_run
    assert set(reports) == set(_figures.FIGURE_NAMES)
    expected = {f"{name}_{key}.png" for name, keys in _figures.FIGURE_NAMES.items()
                for key in keys}
    assert {p.name for p in (out / "png").iterdir()} == expected
    for name in expected:
        with Image.open(out / "png" / name) as image:
            assert image.format == "PNG"
            assert min(image.size) >= 300
    assert (out / "results.md").read_text().count("\n# ") >= 2


def test_people_figures_hold_the_reports_numbers(cli_run):
    report = cli_run[1]["people"]
    r = report.results
    figs = _figures.experiment_figures("people", report)
    assert tuple(figs) == _figures.FIGURE_NAMES["people"]
    ax = figs["precision_recall"].axes[0]
    curve = next(line for line in ax.lines if line.get_label().startswith("AdaBoost T=100 ("))
    precision, recall, _ = precision_recall_curve(r["y"], r["scores"]["AdaBoost T=100"])
    np.testing.assert_allclose(curve.get_xdata(), recall)
    np.testing.assert_allclose(curve.get_ydata(), precision)
    assert "recall" in ax.get_xlabel() and "precision" in ax.get_ylabel()
    # the out-of-fold predictions are the ones the report's confusion matrix counts
    pred = r["predictions"]["AdaBoost T=100"]
    (tp, fn), (fp, tn) = r["confusion"]["AdaBoost T=100"]
    counts, _ = _cells(figs["confusion"].axes[0])
    np.testing.assert_array_equal(counts, [tp, fn, fp, tn])
    np.testing.assert_array_equal(pred, r["scores"]["AdaBoost T=100"] > 0)
    bars = figs["contributions"].axes[0].patches
    assert len(bars) == len(r["contributions"]) == 14
    scans_axes = [a for a in figs["scans"].axes if a.get_xlabel()]
    assert 1 <= len(scans_axes) <= 3


def test_places_figures_hold_the_reports_numbers(cli_run):
    report = cli_run[1]["places"]
    cross = report.results["cross_building"]
    figs = _figures.experiment_figures("places", report)
    labels = list(cross["model"].classes_)
    _check_confusion(figs["confusion"].axes[0], cross["y_true"], cross["y_pred"], labels)
    counts, _ = _cells(figs["confusion"].axes[0])
    np.testing.assert_array_equal(counts, cross["confusion"].to_numpy().ravel())
    true_ax, pred_ax = figs["map"].axes[:2]
    assert "labelled" in true_ax.get_title() and "predicted" in pred_ax.get_title()
    assert f"{100 * cross['accuracy']:.1f} %" in pred_ax.get_title()
    ratio = report.results["contribution_ratio"]
    bar_axes = [a for a in figs["contributions"].axes if a.patches]
    assert len(bar_axes) == len(ratio.columns) - 1  # one per binary classifier
    for ax in bar_axes:
        col = ax.get_title().split(" vs rest")[0]
        used = ratio[col][ratio[col] > 0]
        np.testing.assert_allclose([p.get_height() for p in ax.patches],
                                   used.sort_values(ascending=False).head(10))
        assert [t.get_text() for t in ax.get_xticklabels()] == list(
            used.sort_values(ascending=False, kind="stable").head(10).index)


def test_leader_figures_hold_the_reports_numbers(cli_run):
    report = cli_run[1]["leader"]
    r = report.results
    data = r["data"]
    figs = _figures.experiment_figures("leader", report)
    _check_confusion(figs["confusion"].axes[0], data["label"], data["pred_24"],
                     ["good", "bad"])
    ax = figs["precision_recall"].axes[0]
    precision, recall, _ = precision_recall_curve(data["label"], r["scores"],
                                                  pos_label=r["positive_class"])
    np.testing.assert_allclose(ax.lines[0].get_xdata(), recall)
    np.testing.assert_allclose(ax.lines[0].get_ydata(), precision)
    assert len(figs["contributions"].axes[0].patches) == 24
    runs = [a for a in figs["runs"].axes if a.get_title().startswith("run ")]
    assert len(runs) == data["situation"].nunique()
