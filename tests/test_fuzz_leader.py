"""Property-based tests of LeaderTrackFeatures on random and hostile track tables.

The number of examples comes from the active hypothesis profile.
"""

import numpy as np
import pandas as pd
import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from skboostrange.features import LeaderTrackFeatures  # noqa: E402

SETTINGS = settings(deadline=None, suppress_health_check=[HealthCheck.too_slow])
COLUMNS = ["track_id", "t", "x", "y", "robot_x", "robot_y", "robot_theta"]
OPTIONAL = ["vx", "vy", "robot_vx", "robot_vy"]


@st.composite
def tables(draw, coord=st.floats(-1e3, 1e3), max_rows=40):
    """Tracks with distinct times per track, in a random row order."""
    n_tracks = draw(st.integers(1, 4))
    rows = []
    for tid in range(n_tracks):
        n = draw(st.integers(1, max_rows // n_tracks))
        steps = draw(st.lists(st.floats(1e-3, 5.0), min_size=n, max_size=n))
        t = np.cumsum(steps) + draw(st.floats(-100, 100))
        for k in range(n):
            rows.append({"track_id": tid, "t": t[k],
                         **{c: draw(coord) for c in COLUMNS[2:] + OPTIONAL}})
    frame = pd.DataFrame(rows)
    if draw(st.booleans()):
        frame = frame.drop(columns=["robot_vx", "robot_vy"])
    perm = draw(st.permutations(range(len(frame))))
    return frame.iloc[list(perm)].reset_index(drop=True)


params = st.fixed_dictionaries({
    "smoother": st.sampled_from(["kalman", "diff", "given"]),
    "displacement_frame": st.sampled_from(["robot", "track"]),
    "window": st.floats(0.01, 10.0),
})


@SETTINGS
@given(X=tables(), kw=params, seed=st.integers(0, 2**31 - 1))
def test_row_order_does_not_change_the_features(X, kw, seed):
    feats = LeaderTrackFeatures(**kw)
    ref = feats.fit_transform(X)
    perm = np.random.default_rng(seed).permutation(len(X))
    shuffled = feats.fit_transform(X.iloc[perm])
    # the same features for the same (track_id, t), bit for bit
    np.testing.assert_array_equal(shuffled, ref[perm])


@SETTINGS
@given(X=tables(), kw=params)
def test_finite_features_on_ordinary_tracks(X, kw):
    out = LeaderTrackFeatures(**kw).fit_transform(X)
    assert out.shape == (len(X), 24)
    assert np.isfinite(out).all()
    stds = out[:, 16:]
    assert (stds >= 0).all()


@SETTINGS
@given(X=tables(coord=st.floats(-1e300, 1e300)), kw=params)
def test_extreme_finite_values_give_finite_features_or_name_a_column(X, kw):
    feats = LeaderTrackFeatures(**kw)
    try:
        out = feats.fit_transform(X)
    except ValueError as exc:
        assert "is not finite" in str(exc)
        assert any(f"'{c}'" in str(exc) for c in COLUMNS + OPTIONAL)
        return
    assert np.isfinite(out).all()


hostile_values = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True), st.integers(-2**70, 2**70),
    st.text(max_size=3), st.none(), st.booleans(),
)


@SETTINGS
@given(data=st.data(), n=st.integers(0, 6), kw=params,
       drop=st.sets(st.sampled_from(COLUMNS + OPTIONAL), max_size=3))
def test_hostile_tables_only_raise_errors_naming_a_column(data, n, kw, drop):
    columns = [c for c in COLUMNS + OPTIONAL if c not in drop]
    frame = pd.DataFrame({c: data.draw(st.lists(hostile_values, min_size=n, max_size=n))
                          for c in columns})
    feats = LeaderTrackFeatures(**kw)
    try:
        out = feats.fit_transform(frame)
    except (ValueError, TypeError) as exc:
        message = str(exc)
        assert ("0 rows" in message
                or any(f"'{c}'" in message or f"{c}=" in message for c in columns + list(drop))
                ), message
        return
    assert out.shape == (n, 24) and np.isfinite(out).all()
