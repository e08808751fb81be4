"""Per-track features of a leader candidate (Stein, Spalanzani, Santos & Laugier 2014).

The rows are sorted by ``(track, t)`` a single time (vectorised numpy, as are the
checks and the finite-difference velocities); compiled passes over the sorted rows
(``_leader_kernels.pyx``) give the trailing-window starts, the constant-velocity Kalman
filter, the base features, and the derivatives and sliding-window standard deviations,
restarted at every track boundary; one gather of whole rows restores the input's order.
"""

from __future__ import annotations

from numbers import Real
from typing import Literal

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike
from sklearn.base import BaseEstimator, TransformerMixin, _fit_context
from sklearn.utils._param_validation import Interval, StrOptions
from sklearn.utils.validation import check_is_fitted, validate_data

from skboostrange._doc_link import DocLinkMixin
from skboostrange._validation import check_finite
from skboostrange.features import _leader_kernels as _kernels

__all__ = ["LeaderTrackFeatures"]

#: The input roles and their default column names.
DEFAULT_COLUMNS = {
    "track_id": "track_id",
    "t": "t",
    "x": "x",
    "y": "y",
    "robot_x": "robot_x",
    "robot_y": "robot_y",
    "robot_theta": "robot_theta",
    "vx": "vx",
    "vy": "vy",
    "robot_vx": "robot_vx",
    "robot_vy": "robot_vy",
}
_REQUIRED = ("track_id", "t", "x", "y", "robot_x", "robot_y", "robot_theta")

BASE_FEATURES = (
    "speed",
    "relative_heading",
    "rel_vx",
    "rel_vy",
    "bearing",
    "distance",
    "lateral_displacement",
    "sagittal_displacement",
)
_IS_ANGLE = np.array([0, 1, 0, 0, 1, 0, 0, 0], dtype=np.uint8)  # relative_heading, bearing

#: Prior standard deviation of the velocity at a track's first observation (m/s).
KALMAN_INITIAL_SPEED_STD = 2.0

# Rows whose time lies within this tolerance (seconds) of the window start are inside.
_WINDOW_TOL = 1e-9


def _track_time_order(codes, t, n_tracks):
    """Permutation sorting rows by (track, t), or None when they already are.

    Timestamps are sorted first (quicksort: equal times within a track are rejected
    later anyway), then track codes with a stable sort (a radix sort for small codes).
    """
    dc = np.diff(codes)
    if (dc >= 0).all() and (np.diff(t)[dc == 0] > 0).all():
        return None
    by_t = np.argsort(t)
    code_dtype = np.uint16 if n_tracks <= np.iinfo(np.uint16).max else np.int64
    return by_t[np.argsort(codes.astype(code_dtype)[by_t], kind="stable")]


def _as_frame(X):
    if isinstance(X, pd.DataFrame):
        return X
    if isinstance(X, np.ndarray) and X.dtype.names is not None:
        return pd.DataFrame(X.reshape(-1))
    raise TypeError(
        "LeaderTrackFeatures needs named columns: pass a pandas DataFrame or a "
        f"structured numpy array, got {type(X).__name__}"
        + (f" with dtype {X.dtype}" if isinstance(X, np.ndarray) else "")
        + "."
    )


class LeaderTrackFeatures(DocLinkMixin, TransformerMixin, BaseEstimator):
    """The 24 leader-candidate features of Stein et al. (IROS 2014), per track.

    One sample is one tracked candidate at one time step. For every row, the eight
    base features are computed in the robot frame (x forward, y left) from the
    candidate's position and velocity and the robot's pose and velocity:

    * ``speed``: the candidate's speed ``||v_c||``;
    * ``relative_heading``: ``atan2(v_cy, v_cx) - robot_theta``, wrapped to
      (-pi, pi]; 0 when the candidate's velocity is exactly zero;
    * ``rel_vx``, ``rel_vy``: ``v_c - v_robot`` rotated into the robot frame;
    * ``bearing``: the angle of the candidate's position in the robot frame;
    * ``distance``: the robot-candidate distance;
    * ``lateral_displacement``, ``sagittal_displacement``: with
      ``displacement_frame="robot"``, the candidate's position in the robot frame
      (y, signed, and x); with ``displacement_frame="track"``, the candidate's
      displacement over the trailing ``window`` split across (left positive) and
      along its own heading at the window's first row (the robot's heading when the
      candidate's velocity there is exactly zero).

    Then, per track and in time order, the time derivative of each base feature
    (``d_<name>``: backward difference divided by the time step, angle differences
    wrapped to (-pi, pi] so that angles are unwrapped first; 0 on a track's first row)
    and its standard deviation over the trailing time window (``std_<name>``:
    population standard deviation, ddof=0, over the rows of the same track with
    ``t_i - window <= t_j <= t_i``; angles are unwrapped along the track first).
    Every feature of a row uses that row and earlier rows of its track only.

    Parameters
    ----------
    columns : dict, default=None
        Overrides of the input column names, keyed by role: ``track_id``, ``t``
        (seconds, or datetime/timedelta values), ``x``, ``y`` (candidate position, world frame, metres),
        ``robot_x``, ``robot_y``, ``robot_theta`` (robot pose, world frame), and the
        optional velocities ``vx``, ``vy`` (candidate, world frame, m/s) and
        ``robot_vx``, ``robot_vy``. Unlisted roles keep their default name (the role
        itself). Other columns of ``X`` are ignored.
    window : float, default=2.0
        Length in seconds of the trailing window of the standard deviations and of
        the track-frame displacement.
    displacement_frame : {"robot", "track"}, default="robot"
        How ``lateral_displacement`` and ``sagittal_displacement`` are defined (see
        above).
    smoother : {"kalman", "diff", "given"}, default="kalman"
        Where the candidate's velocity comes from. ``"kalman"``: a constant-velocity
        Kalman filter run forward along each track on the measured positions
        (x and y independent; white-noise acceleration of spectral density
        ``kalman_process_noise``, position noise of standard deviation
        ``kalman_measurement_noise``; a track starts at its first position with zero
        velocity of prior standard deviation ``KALMAN_INITIAL_SPEED_STD`` = 2 m/s).
        ``"diff"``: backward finite differences of the positions (0 on a track's
        first row). ``"given"``: the ``vx``, ``vy`` columns. Positions are used as
        measured in all cases. The robot's velocity is read from ``robot_vx``,
        ``robot_vy`` when both columns exist, else taken as backward differences
        of the robot positions along each track (0 on its first row).
    kalman_process_noise : float, default=1.0
        Spectral density ``q`` (m^2/s^3) of the white-noise acceleration of the
        Kalman filter: over a step ``dt`` the velocity variance grows by ``q dt``.
    kalman_measurement_noise : float, default=0.05
        Standard deviation (m) of the position measurements, per axis.

    Attributes
    ----------
    n_features_in_ : int
        Number of columns of the table seen in ``fit``.
    feature_names_in_ : ndarray of str
        Column names of the table seen in ``fit`` (all of them, as in scikit-learn;
        ``transform`` reads only ``input_columns_``).
    input_columns_ : dict of str -> str
        The columns read, by role: the required roles, ``vx``/``vy`` with
        ``smoother="given"``, and ``robot_vx``/``robot_vy`` when both were in the
        table seen in ``fit``.

    See Also
    --------
    skboostrange.datasets.make_leader_tracks : Simulated runs of a robot following
        candidates, in the input format of this transformer.
    skboostrange.datasets.load_pedestrian_tracks : Real pedestrian trajectories with a
        virtual follower, in the same format.

    Notes
    -----
    ``transform`` selects its columns by name, so a table may carry other columns
    than the one seen in ``fit`` (a tracker's extra fields, labels), in any order:
    they are ignored, like scikit-learn's ``ColumnTransformer`` ignores columns
    added after fitting. The columns of ``input_columns_`` must be present (a
    ``ValueError`` names the missing ones); in particular a transformer fitted with
    the robot's velocity columns needs them again, and one fitted without them
    keeps differencing the robot's positions even when they appear later, so that
    a fitted transformer computes its features one way only.

    Rows may come in any order; the output follows the input's row order. A track of
    one row gets zero velocity (except with ``smoother="given"``), zero derivatives
    and zero standard deviations. Gaps in time are allowed: derivatives divide by the
    actual time step and the window is measured in time. Two rows of one track with
    the same time, missing or infinite values in a used column, and missing columns
    raise a ``ValueError``. The standard deviations come from a sliding (Welford)
    update of the window's mean and sum of squared deviations, restarted on every
    track: constant features get exactly 0, and the rounding error scales with the
    spread inside the window, not with the values' magnitude or the track's length.

    Finite input gives finite features or a ``ValueError``: norms use ``hypot`` and
    windows whose squared deviations overflow are recomputed with scaled values, so
    positions up to about 1e307 are fine; a feature that still overflows (e.g. a
    velocity from positions 1e300 apart in 0.1 s, or times closer than float64
    resolves) raises a ``ValueError`` naming the feature, the row and the input
    columns it is computed from.

    Since the features of a row depend on the earlier rows of its track, split data
    by track or by run (e.g. :class:`~sklearn.model_selection.GroupKFold`), never
    by row.

    References
    ----------
    .. [1] P. Stein, A. Spalanzani, V. Santos and C. Laugier, "On leader following
       and classification", IEEE/RSJ IROS, 2014.

    Examples
    --------
    >>> import numpy as np, pandas as pd
    >>> from skboostrange.features import LeaderTrackFeatures
    >>> t = np.arange(5) * 0.5
    >>> X = pd.DataFrame({"track_id": 1, "t": t, "x": 2.0 + t, "y": 0.0,
    ...                   "robot_x": t, "robot_y": 0.0, "robot_theta": 0.0})
    >>> feats = LeaderTrackFeatures(smoother="diff").set_output(transform="pandas")
    >>> out = feats.fit_transform(X)
    >>> out.shape
    (5, 24)
    >>> out[["distance", "rel_vx", "std_distance"]].iloc[-1].tolist()
    [2.0, 0.0, 0.0]
    """

    _parameter_constraints = {
        "columns": [dict, None],
        "window": [Interval(Real, 0, None, closed="neither")],
        "displacement_frame": [StrOptions({"robot", "track"})],
        "smoother": [StrOptions({"kalman", "diff", "given"})],
        "kalman_process_noise": [Interval(Real, 0, None, closed="left")],
        "kalman_measurement_noise": [Interval(Real, 0, None, closed="neither")],
    }

    def __init__(self, columns: dict[str, str] | None = None, *, window: float = 2.0,
                 displacement_frame: Literal["robot", "track"] = "robot",
                 smoother: Literal["kalman", "diff", "given"] = "kalman",
                 kalman_process_noise: float = 1.0,
                 kalman_measurement_noise: float = 0.05) -> None:
        self.columns = columns
        self.window = window
        self.displacement_frame = displacement_frame
        self.smoother = smoother
        self.kalman_process_noise = kalman_process_noise
        self.kalman_measurement_noise = kalman_measurement_noise

    # ------------------------------------------------------------------ helpers
    def _column_names(self):
        names = dict(DEFAULT_COLUMNS)
        if self.columns is not None:
            unknown = sorted(set(self.columns) - set(DEFAULT_COLUMNS))
            if unknown:
                raise ValueError(
                    f"columns has unknown roles {unknown}; the roles are "
                    f"{list(DEFAULT_COLUMNS)}."
                )
            names.update(self.columns)
        return names

    def _check_columns(self, frame, used=None):
        """The columns to read by role: those of ``used`` (fitted), else the roles
        needed by the parameters plus the robot velocity when both columns exist."""
        if used is None:
            names = self._column_names()
            roles = list(_REQUIRED)
            if self.smoother == "given":
                roles += ["vx", "vy"]
            if names["robot_vx"] in frame and names["robot_vy"] in frame:
                roles += ["robot_vx", "robot_vy"]
            used = {role: names[role] for role in roles}
            hint = "set them with the `columns` parameter"
        else:
            hint = "the transformer was fitted on a table with them"
        missing = [f"{role}={name!r}" for role, name in used.items() if name not in frame]
        if missing:
            raise ValueError(
                f"X is missing the column(s) {', '.join(missing)} (found columns "
                f"{list(map(str, frame.columns))}); {hint}."
            )
        if len(frame) == 0:
            raise ValueError("X has 0 rows; LeaderTrackFeatures needs at least one row.")
        return used

    # ------------------------------------------------------------------ API
    @_fit_context(prefer_skip_nested_validation=True)
    def fit(self, X: pd.DataFrame | np.ndarray,
            y: ArrayLike | None = None) -> LeaderTrackFeatures:
        """Check the table's columns (the transformer learns nothing from data).

        Parameters
        ----------
        X : DataFrame or structured ndarray of shape (n_rows,)
            The observations, one row per candidate and time step.
        y : None
            Ignored.

        Returns
        -------
        self : LeaderTrackFeatures
            The fitted transformer.
        """
        frame = _as_frame(X)
        validate_data(self, frame, skip_check_array=True, reset=True)
        self.input_columns_ = self._check_columns(frame)
        return self

    def transform(self, X: pd.DataFrame | np.ndarray) -> np.ndarray:
        """Compute the 24 features of every row.

        Parameters
        ----------
        X : DataFrame or structured ndarray of shape (n_rows,)
            The observations, in any row order. The columns of ``input_columns_``
            are selected by name; other columns are ignored.

        Returns
        -------
        features : ndarray of shape (n_rows, 24)
            The features in the input's row order, columns as in
            :meth:`get_feature_names_out`.
        """
        check_is_fitted(self, "input_columns_")
        frame = _as_frame(X)
        # no feature-name check against the whole fitted table: the columns are
        # selected by name below, and the ones that matter must be there
        names = self._check_columns(frame, used=self.input_columns_)
        with np.errstate(over="ignore", invalid="ignore"):  # checked at the end
            return self._compute(frame, names)

    def get_feature_names_out(self, input_features=None):
        """Get the names of the 24 output features.

        Parameters
        ----------
        input_features : None
            Ignored (the output names do not depend on the input's).

        Returns
        -------
        names : ndarray of str
            The 8 base features, then ``d_<name>``, then ``std_<name>``.
        """
        check_is_fitted(self, "n_features_in_")
        base = list(BASE_FEATURES)
        return np.asarray(
            base + [f"d_{b}" for b in base] + [f"std_{b}" for b in base], dtype=object
        )

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.input_tags.two_d_array = False
        tags.input_tags.string = True
        return tags

    # ------------------------------------------------------------------ work
    @staticmethod
    def _numeric(frame, name, role):
        try:
            values = frame[name].to_numpy(dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"Column {name!r} ({role}) must be numeric: {exc}") from None
        check_finite(lambda count, row: (
            f"Column {name!r} ({role}) has {count} missing or infinite value(s), the "
            f"first in row {row}; drop or fill them before computing leader features."),
            values)
        return values

    def _compute(self, frame, names):
        n = len(frame)
        track_raw = frame[names["track_id"]]
        if track_raw.isna().any():
            row = int(np.flatnonzero(track_raw.isna().to_numpy())[0])
            raise ValueError(
                f"Column {names['track_id']!r} (track_id) has missing values, the first "
                f"in row {row}."
            )
        codes, uniques = pd.factorize(track_raw, sort=False)
        t_col = frame[names["t"]]
        if pd.api.types.is_datetime64_any_dtype(t_col) or pd.api.types.is_timedelta64_dtype(
            t_col
        ):
            if t_col.isna().any():
                raise ValueError(f"Column {names['t']!r} (t) has missing times.")
            origin = t_col.min()
            t = ((t_col - origin) / pd.Timedelta(seconds=1)).to_numpy(dtype=np.float64)
        else:
            t = self._numeric(frame, names["t"], "t")
        use = {role: self._numeric(frame, names[role], role) for role in _REQUIRED[2:]}
        if self.smoother == "given":
            if "vx" not in names:
                raise ValueError(
                    "smoother='given' reads the vx, vy columns, which the transformer "
                    "was not fitted with; fit it again after set_params."
                )
            use["vx"] = self._numeric(frame, names["vx"], "vx")
            use["vy"] = self._numeric(frame, names["vy"], "vy")
        robot_v_given = "robot_vx" in names
        if robot_v_given:
            use["robot_vx"] = self._numeric(frame, names["robot_vx"], "robot_vx")
            use["robot_vy"] = self._numeric(frame, names["robot_vy"], "robot_vy")

        order = _track_time_order(codes, t, len(uniques))
        if order is None:
            c, ts, s = codes, t, use
        else:
            c = codes[order]
            ts = t[order]
            s = {role: v[order] for role, v in use.items()}

        first = np.empty(n, dtype=bool)
        first[0] = True
        np.not_equal(c[1:], c[:-1], out=first[1:])
        starts = np.flatnonzero(first)
        start_of = np.repeat(starts, np.diff(np.append(starts, n))).astype(np.intp)

        dt = np.empty(n)
        dt[0] = 1.0
        np.subtract(ts[1:], ts[:-1], out=dt[1:])
        dup = (dt == 0) & ~first
        if dup.any():
            i = int(np.flatnonzero(dup)[0])
            track = uniques[c[i]]
            track = track.item() if isinstance(track, np.generic) else track
            raise ValueError(
                f"{int(dup.sum())} duplicate timestamp(s) in column {names['t']!r} over "
                f"all tracks, the first in track {track!r} at t={float(ts[i])!r}; a "
                f"track needs one row per time."
            )
        dt[first] = 1.0  # placeholder; derivatives are zeroed on first rows
        inv_dt = 1.0 / dt
        inv_dt[first] = 0.0

        def diff(v):
            d = np.empty(n)
            d[0] = 0.0
            np.subtract(v[1:], v[:-1], out=d[1:])
            return d

        # velocities
        if self.smoother == "given":
            vx, vy = s["vx"], s["vy"]
        elif self.smoother == "diff":
            vx = diff(s["x"]) * inv_dt
            vy = diff(s["y"]) * inv_dt
        else:
            vx, vy = _kernels.kalman_cv(
                ts, s["x"], s["y"], start_of,
                float(self.kalman_process_noise),
                float(self.kalman_measurement_noise) ** 2,
                KALMAN_INITIAL_SPEED_STD**2,
            )
        if robot_v_given:
            rvx, rvy = s["robot_vx"], s["robot_vy"]
        else:
            rvx = diff(s["robot_x"]) * inv_dt
            rvy = diff(s["robot_y"]) * inv_dt

        # first row of each row's trailing window (same track, t_j >= t_i - window)
        win_start = _kernels.window_start(ts, start_of, float(self.window), _WINDOW_TOL)
        base = _kernels.base_features(
            s["x"], s["y"], s["robot_x"], s["robot_y"], s["robot_theta"],
            np.ascontiguousarray(vx), np.ascontiguousarray(vy),
            np.ascontiguousarray(rvx), np.ascontiguousarray(rvy),
            win_start, self.displacement_frame == "track",
        )
        out = np.empty((n, 24))
        _kernels.derivatives_and_stds(
            base, ts, start_of, win_start, _IS_ANGLE, np.arange(n, dtype=np.intp), out
        )
        if order is not None:
            # back to the input's row order (a gather of whole rows beats a scatter)
            inverse = np.empty(n, dtype=np.intp)
            inverse[order] = np.arange(n, dtype=np.intp)
            out = np.take(out, inverse, axis=0)
        if not np.isfinite(out).all():
            self._raise_overflow(out, names, codes, uniques, t)
        return out

    def _raise_overflow(self, out, names, codes, uniques, t):
        """Name the first non-finite feature and the input columns it comes from."""
        row, col = (int(v[0]) for v in np.nonzero(~np.isfinite(out)))
        feature = self.get_feature_names_out()[col]
        base = BASE_FEATURES[col % len(BASE_FEATURES)]
        if self.smoother == "given":
            velocity = ["vx", "vy"]
        else:
            velocity = ["x", "y", "t"]
        robot_velocity = (["robot_vx", "robot_vy"] if "robot_vx" in names
                          else ["robot_x", "robot_y", "t"])
        position = ["x", "y", "robot_x", "robot_y", "robot_theta"]
        roles = {
            "speed": velocity,
            "relative_heading": velocity + ["robot_theta"],
            "rel_vx": velocity + robot_velocity + ["robot_theta"],
            "rel_vy": velocity + robot_velocity + ["robot_theta"],
            "bearing": position,
            "distance": position,
        }.get(base, position if self.displacement_frame == "robot"
              else ["x", "y", "robot_theta"] + velocity)
        if col >= len(BASE_FEATURES):
            roles = roles + ["t"]  # derivatives divide by the time step; windows use t
        columns = [names[r] for r in dict.fromkeys(roles)]
        track = uniques[codes[row]]
        track = track.item() if isinstance(track, np.generic) else track
        raise ValueError(
            f"Feature {feature!r} is not finite in row {row} (track {track!r}, "
            f"t={float(t[row])!r}): it is computed from the "
            f"column(s) {columns}, whose values are too large, too far apart or too "
            "close in time for float64; rescale them (e.g. to metres and seconds)."
        )
