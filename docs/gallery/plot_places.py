"""
Place classification (Martinez Mozos et al., ICRA 2005)
=======================================================

Room, corridor or doorway from one 360-degree scan, trained on some buildings and
tested on a building never seen
(:func:`~skboostrange.experiments.run_places_experiment`, quick version).
"""

import matplotlib.pyplot as plt

from skboostrange.experiments import run_places_experiment
from skboostrange.plotting import (
    plot_confusion_matrix,
    plot_contributions,
    plot_place_map,
)

report = run_places_experiment(quick=True)
cross = report.results["cross_building"]
print(f"trained on {', '.join(cross['train_maps'])}, tested on {cross['test_map']}: "
      f"{100 * cross['accuracy']:.1f} % of the scans right")

# %%
# The building never seen
# -----------------------
# Left the map's labels at the scan poses, right the decision list's predictions.

fig, (left, right) = plt.subplots(1, 2, figsize=(13, 4.8))
plot_place_map(cross["grid"], cross["poses"], cross["y_true"], ax=left)
left.set_title(f"{cross['test_map']}: labelled")
plot_place_map(cross["grid"], cross["poses"], cross["y_pred"], ax=right)
right.set_title(f"{cross['test_map']}: predicted")
fig.tight_layout()

# %%
# Confusion matrix
# ----------------

plot_confusion_matrix(cross["y_true"], cross["y_pred"],
                      labels=list(cross["model"].classes_),
                      title=f"{cross['test_map']}, never seen")
plt.tight_layout()

# %%
# The most useful features
# ------------------------
# The ten features of the 302 with the largest contribution ratio in each binary
# classifier of the decision list (Table VII of the paper); a classifier that found a
# perfect stump early uses fewer.

ratio = report.results["contribution_ratio"]
classes = [c for c in ratio.columns if c != "total"]
fig, axes = plt.subplots(1, len(classes), figsize=(4.6 * len(classes), 4.8))
for ax, name in zip(axes, classes):
    used = ratio[name][ratio[name] > 0]
    plot_contributions(used, top=10, ax=ax, title=f"{name} vs rest")
    ax.tick_params(axis="x", labelrotation=60)
fig.tight_layout()
