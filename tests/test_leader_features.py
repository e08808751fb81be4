import pickle

import numpy as np
import pandas as pd
import pytest
from sklearn.base import clone
from sklearn.model_selection import GridSearchCV, GroupKFold, cross_val_score
from sklearn.pipeline import make_pipeline
from sklearn.utils._param_validation import InvalidParameterError

from skboostrange.datasets import make_leader_tracks
from skboostrange.ensemble import StumpAdaBoost
from skboostrange.features import LeaderTrackFeatures

NAMES = [
    "speed", "relative_heading", "rel_vx", "rel_vy", "bearing", "distance",
    "lateral_displacement", "sagittal_displacement",
]
ANGLE_COLS = [1, 4, 9, 12, 17, 20]  # only the base angles need modular comparison
ANGLE_BASE = [1, 4]


def _straight(v=1.2, gap=1.5, phi=0.7, n=60, dt=0.1, origin=(3.0, -2.0), robot_v=False):
    """A candidate walking ``gap`` metres straight ahead of a robot at the same speed."""
    t = np.arange(n) * dt
    ux, uy = np.cos(phi), np.sin(phi)
    s = v * t
    frame = pd.DataFrame({
        "track_id": 7, "t": t,
        "x": origin[0] + (s + gap) * ux, "y": origin[1] + (s + gap) * uy,
        "robot_x": origin[0] + s * ux, "robot_y": origin[1] + s * uy,
        "robot_theta": phi,
    })
    if robot_v:
        frame["robot_vx"] = v * ux
        frame["robot_vy"] = v * uy
    return frame


def _sim(n_runs=6, seed=0):
    return make_leader_tracks(n_runs=n_runs, random_state=seed)


def _reference(frame, window, frame_kind="robot"):
    """Plain per-track, per-row loops (smoother="diff", robot velocity by differences)."""
    out = np.zeros((len(frame), 24))
    for _, g in frame.groupby("track_id", sort=False):
        g = g.sort_values("t")
        idx = g.index.to_numpy()
        t = g["t"].to_numpy()
        x, y = g["x"].to_numpy(), g["y"].to_numpy()
        rx, ry, th = g["robot_x"].to_numpy(), g["robot_y"].to_numpy(), g["robot_theta"].to_numpy()
        n = len(g)
        rows = []
        vel = np.zeros((n, 4))
        for i in range(1, n):
            h = t[i] - t[i - 1]
            vel[i] = [(x[i] - x[i - 1]) / h, (y[i] - y[i - 1]) / h,
                      (rx[i] - rx[i - 1]) / h, (ry[i] - ry[i - 1]) / h]
        for i in range(n):
            vx, vy, rvx, rvy = vel[i]
            c, s = np.cos(th[i]), np.sin(th[i])
            speed = np.hypot(vx, vy)
            heading = np.arctan2(vy, vx) if speed > 0 else th[i]
            rh = np.angle(np.exp(1j * (heading - th[i])))
            dx, dy = x[i] - rx[i], y[i] - ry[i]
            sag, lat = c * dx + s * dy, -s * dx + c * dy
            if frame_kind == "track":
                j = np.flatnonzero(t >= t[i] - window - 1e-9)[0]
                vj = vel[j]
                hj = np.arctan2(vj[1], vj[0]) if np.hypot(vj[0], vj[1]) > 0 else th[j]
                ddx, ddy = x[i] - x[j], y[i] - y[j]
                sag = np.cos(hj) * ddx + np.sin(hj) * ddy
                lat = -np.sin(hj) * ddx + np.cos(hj) * ddy
            bearing = np.arctan2(-s * dx + c * dy, c * dx + s * dy)
            rows.append([speed, rh, c * (vx - rvx) + s * (vy - rvy),
                         -s * (vx - rvx) + c * (vy - rvy), bearing, np.hypot(dx, dy), lat, sag])
        base = np.array(rows)
        unwrapped = base.copy()
        for k in ANGLE_BASE:
            unwrapped[:, k] = np.unwrap(base[:, k])
        deriv = np.zeros_like(base)
        deriv[1:] = np.diff(unwrapped, axis=0) / np.diff(t)[:, None]
        std = np.zeros_like(base)
        for i in range(n):
            inside = (t >= t[i] - window - 1e-9) & (t <= t[i])
            std[i] = unwrapped[inside].std(axis=0)
        out[idx] = np.hstack([base, deriv, std])
    return out


def _assert_features_close(a, b, atol=1e-7):
    a, b = np.asarray(a), np.asarray(b)
    angle_diff = np.angle(np.exp(1j * (a[:, ANGLE_BASE] - b[:, ANGLE_BASE])))
    np.testing.assert_allclose(angle_diff, 0.0, atol=atol)
    other = [k for k in range(24) if k not in ANGLE_BASE]
    np.testing.assert_allclose(a[:, other], b[:, other], atol=atol, rtol=1e-7)


# ---------------------------------------------------------------- closed forms
@pytest.mark.parametrize("robot_v", [False, True])
def test_same_speed_straight_ahead_closed_form(robot_v):
    v, gap, window, dt = 1.2, 1.5, 2.0, 0.1
    X = _straight(v=v, gap=gap, dt=dt, robot_v=robot_v)
    F = LeaderTrackFeatures(smoother="diff", window=window).set_output(transform="pandas")
    out = F.fit_transform(X)
    later = X["t"].to_numpy() > dt / 2  # the first row has no velocity estimate
    np.testing.assert_allclose(out["distance"], gap, atol=1e-12)
    np.testing.assert_allclose(out["sagittal_displacement"], gap, atol=1e-12)
    np.testing.assert_allclose(out["lateral_displacement"], 0.0, atol=1e-12)
    np.testing.assert_allclose(out["bearing"], 0.0, atol=1e-12)
    np.testing.assert_allclose(out["speed"][later], v, atol=1e-9)
    np.testing.assert_allclose(out["relative_heading"], 0.0, atol=1e-9)
    if not robot_v:  # robot velocity also by differences: zero on the first row too
        np.testing.assert_allclose(out[["rel_vx", "rel_vy"]], 0.0, atol=1e-9)
    np.testing.assert_allclose(out.loc[later, ["rel_vx", "rel_vy"]], 0.0, atol=1e-9)
    filled = X["t"].to_numpy() > window + dt / 2  # window no longer holds the first row
    stds = out.filter(regex="^std_")
    assert stds.shape[1] == 8
    np.testing.assert_allclose(stds[filled], 0.0, atol=1e-6)
    np.testing.assert_allclose(out["std_distance"], 0.0, atol=1e-12)  # constant distance
    derivs = out.filter(regex="^d_").drop(columns=["d_speed", "d_rel_vx", "d_rel_vy"])
    np.testing.assert_allclose(derivs, 0.0, atol=1e-9)
    # while the window still holds the zero first speed, std_speed is the closed form
    # of a window holding one 0 and (n - 1) values v
    n_in = np.arange(1, 22)
    expected = v * np.sqrt(n_in - 1) / n_in
    np.testing.assert_allclose(out["std_speed"].to_numpy()[:21], expected, atol=1e-9)


def test_kalman_converges_to_true_velocity_on_straight_walk():
    X = _straight(v=1.2, n=200, robot_v=True)
    out = LeaderTrackFeatures(smoother="kalman").fit_transform(X)
    np.testing.assert_allclose(out[-50:, 0], 1.2, atol=1e-3)
    np.testing.assert_allclose(out[-50:, 2:4], 0.0, atol=1e-3)


def _kalman_reference(t, z, q, r, v0_sd=2.0):
    """Textbook 4-state constant-velocity Kalman filter, one track, plain loops."""
    x = np.array([z[0, 0], z[0, 1], 0.0, 0.0])
    P = np.diag([r, r, v0_sd**2, v0_sd**2])
    H = np.array([[1.0, 0, 0, 0], [0, 1.0, 0, 0]])
    out = [x[2:].copy()]
    for k in range(1, len(t)):
        h = t[k] - t[k - 1]
        Fm = np.eye(4)
        Fm[0, 2] = Fm[1, 3] = h
        Q1 = q * np.array([[h**3 / 3, h**2 / 2], [h**2 / 2, h]])
        Q = np.zeros((4, 4))
        Q[np.ix_([0, 2], [0, 2])] = Q1
        Q[np.ix_([1, 3], [1, 3])] = Q1
        x = Fm @ x
        P = Fm @ P @ Fm.T + Q
        S = H @ P @ H.T + r * np.eye(2)
        K = P @ H.T @ np.linalg.inv(S)
        x = x + K @ (z[k] - H @ x)
        P = (np.eye(4) - K @ H) @ P
        out.append(x[2:].copy())
    return np.array(out)


def test_kalman_matches_textbook_filter():
    rng = np.random.default_rng(3)
    frames, refs = [], []
    q, sd = 0.7, 0.06
    for tid, n in enumerate([1, 2, 17, 40]):
        t = np.cumsum(rng.uniform(0.05, 0.3, n))
        z = np.cumsum(rng.normal(0, 0.2, (n, 2)), axis=0)
        frames.append(pd.DataFrame({"track_id": tid, "t": t, "x": z[:, 0], "y": z[:, 1],
                                    "robot_x": 0.0, "robot_y": 0.0, "robot_theta": 0.0,
                                    "robot_vx": 0.0, "robot_vy": 0.0}))
        refs.append(_kalman_reference(t, z, q, sd**2))
    X = pd.concat(frames, ignore_index=True).sample(frac=1.0, random_state=0)
    out = LeaderTrackFeatures(kalman_process_noise=q, kalman_measurement_noise=sd).fit_transform(X)
    expected = np.concatenate(refs)[X.index.to_numpy()]
    np.testing.assert_allclose(out[:, 2:4], expected, atol=1e-10)
    np.testing.assert_allclose(out[:, 0], np.hypot(*expected.T), atol=1e-10)


@pytest.mark.parametrize("frame_kind", ["robot", "track"])
@pytest.mark.parametrize("window", [0.35, 2.0])
def test_matches_plain_loop_reference(frame_kind, window):
    X = _sim(n_runs=6, seed=1)
    X = X[X["t"] < 8.0].reset_index(drop=True)
    X = X.drop(columns=["robot_vx", "robot_vy"])
    out = LeaderTrackFeatures(smoother="diff", window=window,
                              displacement_frame=frame_kind).fit_transform(X)
    _assert_features_close(out, _reference(X, window, frame_kind), atol=1e-7)


def test_track_frame_displacement_closed_form():
    # straight walk: sagittal displacement = distance walked within the window
    v, dt, window = 1.0, 0.1, 2.0
    X = _straight(v=v, dt=dt, phi=-2.5)
    out = LeaderTrackFeatures(smoother="diff", window=window,
                              displacement_frame="track").set_output(transform="pandas")
    res = out.fit_transform(X)
    t = X["t"].to_numpy()
    # the window starts at the first row (zero velocity -> robot heading, equal here)
    # or later; along-track displacement is v * (t_i - t_start)
    expected = v * np.minimum(t, window)
    np.testing.assert_allclose(res["sagittal_displacement"], expected, atol=1e-9)
    np.testing.assert_allclose(res["lateral_displacement"], 0.0, atol=1e-9)


def test_bearing_and_lateral_signs():
    # candidate 1 m ahead and 1 m to the left of a robot facing +y
    X = pd.DataFrame({"track_id": [0], "t": [0.0], "x": [-1.0], "y": [1.0],
                      "robot_x": [0.0], "robot_y": [0.0], "robot_theta": [np.pi / 2]})
    res = LeaderTrackFeatures(smoother="diff").set_output(transform="pandas").fit_transform(X)
    assert res["bearing"].iloc[0] == pytest.approx(np.pi / 4)
    assert res["lateral_displacement"].iloc[0] == pytest.approx(1.0)
    assert res["sagittal_displacement"].iloc[0] == pytest.approx(1.0)
    assert res["distance"].iloc[0] == pytest.approx(np.sqrt(2))


def test_heading_derivative_unwraps_across_pi():
    # candidate circles the origin at constant turn rate; its heading crosses +-pi
    w, dt = 0.8, 0.1
    t = np.arange(80) * dt
    ang = np.pi / 2 + w * t  # heading = ang + pi/2 crosses pi at t ~ 0
    X = pd.DataFrame({"track_id": 0, "t": t, "x": 5 * np.cos(ang), "y": 5 * np.sin(ang),
                      "vx": -5 * w * np.sin(ang), "vy": 5 * w * np.cos(ang),
                      "robot_x": 0.0, "robot_y": 0.0, "robot_theta": 0.0,
                      "robot_vx": 0.0, "robot_vy": 0.0})
    res = LeaderTrackFeatures(smoother="given").set_output(transform="pandas").fit_transform(X)
    assert res["relative_heading"].max() > 3.0 and res["relative_heading"].min() < -3.0
    np.testing.assert_allclose(res["d_relative_heading"][1:], w, atol=1e-9)
    np.testing.assert_allclose(res["d_bearing"][1:], w, atol=1e-9)
    # std over the window of an angle growing linearly at rate w: w * dt * std(0..n-1)
    n_full = int(round(2.0 / dt)) + 1
    expected = w * dt * np.std(np.arange(n_full))
    np.testing.assert_allclose(res["std_relative_heading"][n_full:], expected, atol=1e-7)
    np.testing.assert_allclose(res["std_bearing"][n_full:], expected, atol=1e-7)


def test_window_std_accurate_on_a_long_drifting_track():
    # 200,000 rows walking away from a robot at the origin: values grow to ~20 km
    # while the spread inside a 2 s window stays ~0.2 m
    rng = np.random.default_rng(0)
    n, dt = 200_000, 0.1
    t = np.arange(n) * dt
    x = 1e3 + t + rng.normal(0, 0.05, n)
    X = pd.DataFrame({"track_id": 0, "t": t, "x": x, "y": rng.normal(0, 0.05, n),
                      "robot_x": 0.0, "robot_y": 0.0, "robot_theta": 0.0})
    out = LeaderTrackFeatures(smoother="diff").set_output(transform="pandas").fit_transform(X)
    for i in (25, 100_000, n - 1):
        w = slice(max(0, i - 20), i + 1)  # 2 s window at 10 Hz: 21 rows
        for name in ("distance", "sagittal_displacement", "lateral_displacement", "speed"):
            expected = out[name].to_numpy()[w].std()
            assert out[f"std_{name}"].iloc[i] == pytest.approx(expected, rel=1e-9)


# ---------------------------------------------------------------- invariances
@pytest.mark.parametrize("smoother", ["kalman", "diff"])
@pytest.mark.parametrize("frame_kind", ["robot", "track"])
def test_invariant_to_rigid_motion_of_world(smoother, frame_kind):
    X = _sim(n_runs=6, seed=2)
    phi, tx, ty = 2.3, -40.0, 17.0
    c, s = np.cos(phi), np.sin(phi)
    Y = X.copy()
    Y["x"], Y["y"] = c * X["x"] - s * X["y"] + tx, s * X["x"] + c * X["y"] + ty
    Y["robot_x"] = c * X["robot_x"] - s * X["robot_y"] + tx
    Y["robot_y"] = s * X["robot_x"] + c * X["robot_y"] + ty
    Y["robot_vx"] = c * X["robot_vx"] - s * X["robot_vy"]
    Y["robot_vy"] = s * X["robot_vx"] + c * X["robot_vy"]
    Y["robot_theta"] = X["robot_theta"] + phi
    feats = LeaderTrackFeatures(smoother=smoother, displacement_frame=frame_kind)
    _assert_features_close(feats.fit_transform(X), feats.fit_transform(Y), atol=1e-6)


@pytest.mark.parametrize("smoother", ["kalman", "diff"])
def test_row_order_does_not_matter(smoother):
    X = _sim(n_runs=6, seed=3)
    feats = LeaderTrackFeatures(smoother=smoother)
    ref = feats.fit_transform(X)
    perm = np.random.default_rng(0).permutation(len(X))
    out = feats.fit_transform(X.iloc[perm])
    np.testing.assert_allclose(out, ref[perm], rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize("smoother", ["kalman", "diff"])
@pytest.mark.parametrize("frame_kind", ["robot", "track"])
def test_no_leakage_from_the_future(smoother, frame_kind):
    X = _sim(n_runs=6, seed=4)
    feats = LeaderTrackFeatures(smoother=smoother, displacement_frame=frame_kind)
    ref = feats.fit_transform(X)
    track = X["track_id"].to_numpy()
    rng = np.random.default_rng(1)
    for tid in (0, 3, 5):
        rows = np.flatnonzero(track == tid)
        cut = rows[len(rows) // 2]
        Y = X.copy()
        later = rows[rows > cut]
        Y.loc[later, "x"] += rng.normal(0, 1.0, len(later))
        Y.loc[later, "robot_theta"] += 1.0
        Y.loc[rows[-1], "t"] += 5.0
        out = feats.fit_transform(Y)
        earlier = rows[rows <= cut]
        np.testing.assert_array_equal(out[earlier], ref[earlier])
        assert not np.allclose(out[later], ref[later])


# ---------------------------------------------------------------- edge cases
def test_single_row_tracks_and_gaps():
    X = pd.DataFrame({"track_id": ["a", "b", "b", "b", "b"],
                      "t": [5.0, 0.0, 0.1, 3.1, 3.2],  # a 3 s gap in track b
                      "x": [1.0, 2.0, 2.05, 3.55, 3.6], "y": 0.0,
                      "robot_x": 0.0, "robot_y": 0.0, "robot_theta": 0.0})
    res = LeaderTrackFeatures(smoother="diff", window=1.0).set_output(
        transform="pandas").fit_transform(X)
    assert np.isfinite(res.to_numpy()).all()
    a = res.iloc[0]
    assert a["speed"] == 0.0 and a["distance"] == 1.0
    assert (a.filter(regex="^d_") == 0).all() and (a.filter(like="std_") == 0).all()
    # uniform 0.5 m/s: time-aware derivatives are 0.5 across the gap
    np.testing.assert_allclose(res["speed"].iloc[2:], 0.5)
    np.testing.assert_allclose(res["d_distance"].iloc[2:], 0.5)
    # after the gap the 1 s window holds only the rows after it
    assert res["std_distance"].iloc[3] == 0.0
    assert res["std_distance"].iloc[4] == pytest.approx(0.025)


def test_bad_input_errors():
    X = _straight(n=10)
    feats = LeaderTrackFeatures(smoother="diff")
    with pytest.raises(ValueError, match="duplicate timestamp") as exc:
        feats.fit_transform(pd.concat([X, X.iloc[[3]]], ignore_index=True))
    # plain values, not numpy reprs such as np.int64(...)
    track, t = X["track_id"].iloc[3], X["t"].iloc[3]
    assert f"first in track {track.item()!r} at t={float(t)!r}" in str(exc.value)
    assert "np." not in str(exc.value)
    Y = X.copy()
    Y.loc[4, "x"] = np.nan
    with pytest.raises(ValueError, match=r"'x' \(x\) has 1 missing"):
        feats.fit_transform(Y)
    Y = X.copy()
    Y.loc[2, "track_id"] = None
    with pytest.raises(ValueError, match="track_id"):
        feats.fit_transform(Y)
    with pytest.raises(ValueError, match="robot_theta='robot_theta'"):
        feats.fit_transform(X.drop(columns="robot_theta"))
    with pytest.raises(ValueError, match="unknown roles"):
        LeaderTrackFeatures(columns={"xx": "x"}).fit(X)
    with pytest.raises(ValueError, match="vx='vx'"):
        LeaderTrackFeatures(smoother="given").fit(X)
    with pytest.raises(ValueError, match="0 rows"):
        feats.fit(X.iloc[:0])
    with pytest.raises(TypeError, match="named columns"):
        feats.fit(X.to_numpy())
    Y = X.copy()
    Y["x"] = "a"
    with pytest.raises(ValueError, match="numeric"):
        feats.fit_transform(Y)
    with pytest.raises(InvalidParameterError):
        LeaderTrackFeatures(window=0).fit(X)
    with pytest.raises(InvalidParameterError):
        LeaderTrackFeatures(smoother="spline").fit(X)
    with pytest.raises(InvalidParameterError):
        LeaderTrackFeatures(displacement_frame="world").fit(X)


def test_extra_columns_ignored_and_renamed_columns():
    X = _sim(n_runs=3)
    ref = LeaderTrackFeatures().fit_transform(X)
    renamed = X.rename(columns={"x": "px", "track_id": "id", "robot_theta": "yaw"})
    feats = LeaderTrackFeatures(columns={"x": "px", "track_id": "id", "robot_theta": "yaw"})
    np.testing.assert_array_equal(feats.fit_transform(renamed), ref)
    np.testing.assert_array_equal(clone(feats).fit_transform(renamed), ref)
    with pytest.raises(ValueError, match="x='px'"):
        feats.fit(X)  # the renamed column is absent from the original table


def test_datetime_times_are_seconds():
    X = _sim(n_runs=3)
    ref = LeaderTrackFeatures().fit_transform(X)
    Y = X.assign(t=pd.Timestamp("2024-05-01 12:00") + pd.to_timedelta(X["t"], unit="s"))
    np.testing.assert_allclose(LeaderTrackFeatures().fit_transform(Y), ref, atol=1e-9)


def test_structured_array_input():
    X = _sim(n_runs=3).drop(columns=["situation", "label"])
    rec = X.to_records(index=False)
    feats = LeaderTrackFeatures()
    np.testing.assert_array_equal(feats.fit_transform(rec), feats.fit_transform(X))


# ---------------------------------------------------------------- sklearn contract
def test_sklearn_contract():
    X = _sim(n_runs=12)
    y = X["label"].to_numpy()
    groups = X["run"].to_numpy()
    feats = LeaderTrackFeatures(window=1.5, smoother="diff")
    assert clone(feats).get_params() == feats.get_params()
    assert feats.set_params(window=3.0).window == 3.0
    feats.fit(X)
    assert feats.n_features_in_ == X.shape[1]
    names = feats.get_feature_names_out()
    assert list(names[:8]) == NAMES and names[8] == "d_speed"
    assert names[-1] == "std_sagittal_displacement"
    restored = pickle.loads(pickle.dumps(feats))
    np.testing.assert_array_equal(restored.transform(X), feats.transform(X))
    out = clone(feats).set_output(transform="pandas").fit_transform(X.iloc[::-1])
    assert list(out.columns) == list(names)
    assert out.index.equals(X.index[::-1])
    assert feats.__sklearn_tags__().input_tags.two_d_array is False

    pipe = make_pipeline(LeaderTrackFeatures(), StumpAdaBoost(n_estimators=20))
    scores = cross_val_score(pipe, X, y, groups=groups, cv=GroupKFold(n_splits=3))
    assert scores.shape == (3,) and scores.mean() > 0.8
    search = GridSearchCV(pipe, {"leadertrackfeatures__window": [1.0, 2.0]},
                          cv=GroupKFold(n_splits=3))
    search.fit(X, y, groups=groups)
    assert search.best_params_["leadertrackfeatures__window"] in (1.0, 2.0)
    assert search.predict(X).shape == y.shape


def test_transform_before_fit_raises():
    from sklearn.exceptions import NotFittedError

    with pytest.raises(NotFittedError):
        LeaderTrackFeatures().transform(_straight(n=3))


# ---------------------------------------------------------------- hostile input
@pytest.mark.parametrize("scale", [1e154, 1e200, 1e300])
def test_huge_positions_give_finite_features(scale):
    # the squared distances overflowed at 1e154: distance and its std came out inf
    X = _straight(n=30)
    Y = X.copy()
    for col in ("x", "y", "robot_x", "robot_y"):
        Y[col] = X[col] * scale
    out = LeaderTrackFeatures(smoother="diff").fit_transform(Y)
    assert np.isfinite(out).all()
    ref = LeaderTrackFeatures(smoother="diff").fit_transform(X)
    # lengths scale, angles do not; speeds scale too (the times are the same)
    lengths = [0, 2, 3, 5, 6, 7]
    for block in (0, 8, 16):
        cols = [block + k for k in lengths]
        np.testing.assert_allclose(out[:, cols], ref[:, cols] * scale, rtol=1e-9,
                                   atol=1e-9 * scale)
        angles = [block + 1, block + 4]
        np.testing.assert_allclose(out[:, angles], ref[:, angles], atol=1e-9)


def test_window_std_of_a_spread_that_overflows_when_squared():
    x = 1e200 * np.array([1.0, -1.0, 1.0, -1.0, 1.0, 1.0])
    X = pd.DataFrame({"track_id": 0, "t": np.arange(6) * 0.5, "x": x, "y": 0.0,
                      "robot_x": 0.0, "robot_y": 0.0, "robot_theta": 0.0,
                      "robot_vx": 0.0, "robot_vy": 0.0})
    out = LeaderTrackFeatures(smoother="diff").set_output(
        transform="pandas").fit_transform(X)
    sag = out["sagittal_displacement"].to_numpy()
    for i in range(6):
        w = slice(max(0, i - 4), i + 1)  # 2 s window at 0.5 s steps: 5 rows
        expected = 1e200 * np.std(sag[w] / 1e200)
        assert out["std_sagittal_displacement"].iloc[i] == pytest.approx(expected,
                                                                         rel=1e-12)
    # the state recovers once the huge values leave the window
    Z = pd.concat([X, X.assign(t=X["t"] + 10, x=np.arange(6.0))], ignore_index=True)
    res = LeaderTrackFeatures(smoother="diff").set_output(transform="pandas").fit_transform(Z)
    tail = res["std_sagittal_displacement"].to_numpy()[-1]
    assert tail == pytest.approx(np.std(np.arange(1.0, 6.0)), rel=1e-12)


def test_features_that_still_overflow_raise_naming_the_columns():
    X = _straight(n=5, dt=1e-3)
    X["x"] = 1e306 * np.array([1.0, -1.0, 1.0, -1.0, 1.0])
    with pytest.raises(ValueError, match=r"'speed' is not finite.*\['x', 'y', 't'\]"):
        LeaderTrackFeatures(smoother="diff").fit_transform(X)
    renamed = X.rename(columns={"t": "stamp"})
    with pytest.raises(ValueError, match=r"'stamp'"):
        LeaderTrackFeatures(smoother="kalman", columns={"t": "stamp"}).fit_transform(renamed)


def test_fitted_model_scores_a_table_with_extra_columns():
    X = _sim(n_runs=3)
    y = X["label"].to_numpy()
    feats = LeaderTrackFeatures().fit(X.drop(columns=["label", "situation"]))
    ref = feats.transform(X)
    # more columns, in another order, and fewer unrelated ones: the same features
    wide = X.assign(confidence=0.9, sensor="front")[::-1].iloc[:, ::-1].iloc[::-1]
    np.testing.assert_array_equal(feats.transform(wide), ref)
    narrow = X[list(feats.input_columns_.values())]
    np.testing.assert_array_equal(feats.transform(narrow), ref)
    pipe = make_pipeline(LeaderTrackFeatures(), StumpAdaBoost(n_estimators=10)).fit(X, y)
    assert pipe.predict(X.assign(extra=1.0, more="x")).shape == y.shape


def test_fitted_columns_must_be_there_at_transform():
    X = _straight(n=10, robot_v=True)
    feats = LeaderTrackFeatures(smoother="diff").fit(X)
    assert set(feats.input_columns_) >= {"robot_vx", "robot_vy"}
    with pytest.raises(ValueError, match="robot_vx='robot_vx'.*fitted"):
        feats.transform(X.drop(columns=["robot_vx", "robot_vy"]))
    with pytest.raises(ValueError, match="robot_theta"):
        feats.transform(X.drop(columns="robot_theta"))
    # fitted without the robot's velocity: keeps differencing positions
    plain = LeaderTrackFeatures(smoother="diff").fit(X.drop(columns=["robot_vx", "robot_vy"]))
    wrong_v = X.assign(robot_vx=100.0, robot_vy=-100.0)
    np.testing.assert_array_equal(plain.transform(wrong_v),
                                  plain.transform(X.drop(columns=["robot_vx", "robot_vy"])))
    with pytest.raises(ValueError, match="fit it again"):
        plain.set_params(smoother="given").transform(X)
