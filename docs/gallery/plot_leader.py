"""
Leader classification (Stein et al., IROS 2014)
===============================================

Is the tracked person a good leader for the robot to follow? Simulated runs of the
paper's six situations, classified by StumpAdaBoost on 24 track features with whole
runs held out (:func:`~skboostrange.experiments.run_leader_experiment`, quick
version).
"""

import matplotlib.pyplot as plt

from skboostrange.datasets import LEADER_SITUATION_NAMES
from skboostrange.experiments import run_leader_experiment
from skboostrange.plotting import (
    plot_confusion_matrix,
    plot_contributions,
    plot_leader_run,
    plot_precision_recall,
)

report = run_leader_experiment(quick=True)
results = report.results
data = results["data"]  # the simulated table with its out-of-fold predictions

# %%
# Confusion matrix and precision-recall curve
# -------------------------------------------

fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.5))
plot_confusion_matrix(data["label"], data["pred_24"], labels=["good", "bad"], ax=left,
                      title="24 features, held-out runs")
plot_precision_recall(data["label"], results["scores"],
                      pos_label=results["positive_class"], name="StumpAdaBoost",
                      threshold=0.0, ax=right, title="Out-of-fold scores")
fig.tight_layout()

# %%
# Which features matter (Fig. 8 of the paper)
# -------------------------------------------

ax = plot_contributions(results["contributions"]["mean"],
                        title="Contribution ratio of the 24 features")

# %%
# The runs
# --------
# One run per situation: the robot's path and the candidate's positions by label;
# crosses mark the rows the held-out model gets wrong, mostly right after the
# scripted change from good to bad.

runs = data.groupby("situation", sort=False)["run"].first()
fig, axes = plt.subplots(len(runs), 1, figsize=(9, 2.6 * len(runs)))
for ax, (situation, run) in zip(axes, runs.items()):
    plot_leader_run(data, run, prediction=data["pred_24"].to_numpy(), ax=ax,
                    title=LEADER_SITUATION_NAMES[situation])
fig.tight_layout()
