"""
People detection (Arras et al., ICRA 2007)
==========================================

Leg segments of 2D laser scans told from the rest by boosted segment features,
evaluated out of fold with whole recordings held out
(:func:`~skboostrange.experiments.run_people_experiment`, quick version).
"""

import matplotlib.pyplot as plt

from skboostrange.experiments import run_people_experiment
from skboostrange.plotting import (
    plot_confusion_matrix,
    plot_contributions,
    plot_precision_recall,
    plot_scan_segments,
)

report = run_people_experiment(quick=True)
results = report.results
print(report.sections[0][1])

# %%
# Precision and recall
# --------------------
# Every segment gets the decision function of the model that did not see its
# recording; the dots mark the models' own threshold (score 0) and the square the
# hand-tuned heuristic of the paper on the same segments.

fig, ax = plt.subplots(figsize=(6.5, 5.2))
for name in ("AdaBoost T=100", "AdaBoost T=10", "AdaBoost T=100, no motion (14)"):
    plot_precision_recall(results["y"], results["scores"][name], pos_label=1, name=name,
                          threshold=0.0, ax=ax)
heuristic = results["summary"].loc["heuristic on the 0.15 m segments"]  # same segments
ax.plot(heuristic["recall"], heuristic["precision"], "s", color="black",
        label="hand-tuned heuristic")
ax.legend(loc="lower left", fontsize="small")
ax.set_title("People detection, out-of-fold scores")
fig.tight_layout()

# %%
# Confusion matrix
# ----------------
# Persons are a small share of the segments, so each cell also gives the share of its
# true class.

label = {1: "person", 0: "no person"}
plot_confusion_matrix([label[v] for v in results["y"]],
                      [label[v] for v in results["predictions"]["AdaBoost T=100"]],
                      labels=["person", "no person"],
                      title="AdaBoost T=100, out of fold")
plt.tight_layout()

# %%
# Which features matter
# ---------------------
# The contribution ratio of each of the 14 features: the share of the boosting weight
# of the stumps that use it (mean over the folds).

ax = plot_contributions(results["contributions"],
                        title="Contribution ratio (AdaBoost T=100)")

# %%
# Held-out scans
# --------------
# Whole scans of the first held-out recording, with the segments the model of that
# fold detects as people (red) and the annotated legs (circles).

example = results["example"]
segments = example["segments"]
scan = int(segments.scan_index[example["truth"] == 1][0])
ax = plot_scan_segments(segments, scan, detected=example["detected"] == 1,
                        truth=example["truth"] == 1)
ax.figure.tight_layout()
