"""Optional matplotlib helpers (``pip install skboostrange[plots]``).

matplotlib is imported only when a plotting function is called, so the rest of the
library works without it.
"""

import numpy as np

__all__ = ["plot_contributions"]


def _pyplot():
    try:
        import matplotlib.pyplot as plt
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError(
            "plotting needs matplotlib: pip install 'skboostrange[plots]' "
            "(or pip install matplotlib)."
        ) from exc
    return plt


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
    import pandas as pd

    from skboostrange.ensemble._importance import contribution_ratio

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
