import numpy as np
import pandas as pd
import pytest

from skboostrange.experiments import ExperimentReport, run_leader_experiment


@pytest.fixture(scope="module")
def simulated_report():
    return run_leader_experiment(simulated=True, quick=True, random_state=0)


def test_leader_experiment_simulated(simulated_report):
    report = simulated_report
    assert isinstance(report, ExperimentReport)
    res = report.results
    assert res["data_source"] == "simulated" and res["real"] is None
    table2 = res["table2"]
    assert list(table2.index) == ["gd", "as", "fr", "st", "nm", "od", "total"]
    # the rates are fractions of the rows: totals are the row-weighted means
    rows = table2["rows"].iloc[:-1]
    for col in ("false_good", "false_bad", "bad_share"):
        weighted = (table2[col].iloc[:-1] * rows).sum() / rows.sum()
        assert table2.loc["total", col] == pytest.approx(weighted)
    np.testing.assert_allclose(table2["error"], table2["false_good"] + table2["false_bad"])
    # "gd" has no bad rows, "nm"/"od" no good ones: only one error kind each
    assert table2.loc["gd", "false_good"] == 0
    assert table2.loc["nm", "false_bad"] == 0 and table2.loc["od", "false_bad"] == 0
    # recomputed from the stored out-of-fold predictions
    data = res["data"]
    wrong = (data["pred_24"] != data["label"]).mean()
    assert table2.loc["total", "error"] == pytest.approx(wrong)
    assert table2.loc["total", "error"] < 0.12  # the paper: about 3 %; quick mode is small

    contrib = res["contributions"]
    assert len(contrib) == 24
    np.testing.assert_allclose(contrib.drop(columns="mean").sum(axis=0), 1.0)
    selected = res["selected"]
    assert [len(selected[k]) for k in (24, 16, 12, 8)] == [24, 16, 12, 8]
    assert set(selected[8]) <= set(selected[12]) <= set(selected[16]) <= set(selected[24])
    elim = res["elimination"]
    assert list(elim.index) == [24, 16, 12, 8]
    assert (elim["error"] < 0.2).all()
    top8 = res["top8"]
    assert top8["ours"].notna().sum() == 8
    assert top8["ours"].sum() == pytest.approx(1.0)
    assert top8["paper"].notna().sum() == 8
    comp = res["comparison"]
    assert 0 <= comp["spatial_share_24"] <= 1 and 0 <= comp["derivative_share_24"] <= 1
    text = str(report)
    assert "Table II" in text and "Comparison with the paper" in text


def test_leader_experiment_real(shared_data):
    report = run_leader_experiment(shared_data, simulated=False, quick=True)
    res = report.results
    assert res["data_source"] == "real+simulated"
    real = res["real"]
    assert "followed pedestrian" in real.index
    # the followed pedestrian is predicted good far more often than people walking
    # the other way or standing
    assert real.loc["followed pedestrian", "all scenes"] > 0.5
    assert real.loc["others: opposite direction", "all scenes"] < 0.2
    assert real.loc["others: standing", "all scenes"] < 0.2
    assert "Pellegrini" in str(report) and "Lerner" in str(report)
    # with and without crowds: the shipped model run here gives the figures recorded
    # when it was trained; the per-scene AUCs agree with sklearn's
    crowds = res["crowds"]
    live = crowds.loc["with crowds (shipped model)"].set_index("scene")
    recorded = crowds.loc["with crowds (recorded)"].set_index("scene")
    pd.testing.assert_frame_equal(live.sort_index(), recorded.sort_index(),
                                  check_exact=False, atol=1e-9)
    here = crowds.loc["without crowds (here, scripted runs at 0.4 s)"].set_index("scene")
    per = here.drop(index=["mean", "worst"])
    assert here.loc["mean", "roc auc"] == pytest.approx(per["roc auc"].mean())
    assert here.loc["worst", "others called good"] == pytest.approx(
        per["others called good"].max())
    assert set(per.index) == set(res["real"].columns) - {"all scenes", "rows"}
    # the crowd runs are what keeps other pedestrians from being called good
    assert live.loc["mean", "others called good"] < here.loc["mean", "others called good"]


def test_leader_experiment_requires_data_when_not_simulated(tmp_path):
    with pytest.raises(FileNotFoundError):
        run_leader_experiment(tmp_path, simulated=False, quick=True)
