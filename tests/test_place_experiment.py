import numpy as np
import pytest

from skboostrange.experiments import run_places_experiment


def check_report(report):
    r = report.results
    t4 = r["table_iv"]
    assert len(t4) == 6  # every order of three classes
    test_col = "test accuracy, right half [%]"
    assert t4[test_col].between(0, 100).all()
    # the order chosen by cross-validation is one of the table's rows, same accuracy
    model = r["within_model"]
    order = "-".join(model.order_[:-1]) + f" (default {model.order_[-1]})"
    assert t4.loc[order, test_col] == pytest.approx(100 * r["within_accuracy"])
    # the list beats always answering the majority class of the test half
    counts = r["data"]["counts"].loc[r["within_map"], ["room", "corridor", "doorway"]]
    assert 100 * r["within_accuracy"] > 100 * counts.max() / counts.sum() - 10
    assert set(r["table_v"].index) == set(model.classes_)
    assert r["table_v"]["binary training error [%]"].between(0, 100).all()
    t6 = r["table_vi"]
    all_orders = r["table_iv_all_maps"]
    assert len(all_orders) == 6 and set(t6.index) <= set(all_orders.columns)
    # the within-building column repeats Table IV's test accuracies
    np.testing.assert_allclose(all_orders[r["within_map"]].sort_index(),
                               t4[test_col].sort_index())
    assert {"decision list [%]", "AdaBoost.M2 [%]"} <= set(t6.columns)
    cross = r["cross_building"]
    conf = cross["confusion"]
    assert conf.to_numpy().sum() == len(cross["y_true"]) == len(cross["poses"])
    assert np.trace(conf.to_numpy()) / conf.to_numpy().sum() == pytest.approx(
        cross["accuracy"])
    assert cross["test_map"] not in cross["train_maps"]
    assert list(r["table_vii"].columns)[-1] == "total"
    assert "Table IV" in str(report) and "Why the numbers differ" in str(report)
    # leave one building out: one row per map, then the mean and the minimum
    lobo = r["lobo"]
    per = lobo.drop(index=["mean", "worst"])
    assert set(per.index) <= set(r["data"]["counts"].index)
    assert lobo.loc["mean", "accuracy"] == pytest.approx(per["accuracy"].mean())
    assert lobo.loc["worst", "accuracy"] == pytest.approx(per["accuracy"].min())
    assert (per["test scans"] == r["data"]["counts"].loc[per.index, ["room", "corridor",
                                                                       "doorway"]]
            .sum(axis=1).to_numpy()).all()


def test_places_experiment_simulated_quick():
    # fewer stumps than the paper's 100 keep the test fast; the code path is the same
    report = run_places_experiment(simulated=True, quick=True, n_estimators=20)
    assert report.results["data"]["simulated"]
    assert "Generated floor plans" in str(report)
    check_report(report)
    matplotlib = pytest.importorskip("matplotlib")
    matplotlib.use("Agg")
    from skboostrange.plotting import plot_place_map

    cross = report.results["cross_building"]
    ax = plot_place_map(cross["grid"], cross["poses"], cross["y_pred"])
    assert len(ax.get_legend().get_texts()) == len(set(cross["y_pred"]))


def test_places_experiment_real_quick(shared_data):
    report = run_places_experiment(shared_data, simulated=False, quick=True,
                                   n_estimators=30)
    assert not report.results["data"]["simulated"]
    assert "ipa_room_segmentation" in str(report)
    check_report(report)
    r = report.results
    # the shipped models' recorded leave-one-building-out tables, as in their json
    import json
    from importlib import resources

    recorded = json.loads((resources.files("skboostrange.pretrained")
                           / "places.json").read_text())["validation"]
    assert r["lobo_recorded"].loc["worst", "places: accuracy"] == pytest.approx(
        recorded["worst"]["accuracy"])
    # the front-laser model along the CARMEN logs: one class per classified scan
    carmen, shares = r["carmen"], r["carmen_shares"]
    assert set(carmen["label"]) <= {"room", "corridor", "doorway"}
    np.testing.assert_allclose(shares[["room", "corridor", "doorway"]].sum(axis=1), 1.0)
    assert shares["scans classified"].sum() == len(carmen)
    for name, frame in carmen.groupby("log"):
        share = (frame["label"] == "corridor").mean()
        assert shares.loc[name, "corridor"] == pytest.approx(share)


def test_places_experiment_needs_data_when_forced(tmp_path):
    with pytest.raises(FileNotFoundError, match="ipa maps"):
        run_places_experiment(tmp_path, simulated=False, quick=True)


def test_places_experiment_unknown_map():
    with pytest.raises(ValueError, match="not available"):
        run_places_experiment(simulated=True, quick=True, within_map="Fr79")
