"""The place trainers' data and validation: perturbed training scans, and every
held-out building scored on its clean scans and on a perturbed copy of them."""

import math

import numpy as np
import pytest
from sklearn.metrics import accuracy_score, balanced_accuracy_score

from skboostrange.datasets import add_people_to_scans, make_floor_plans, perturb_scans
from skboostrange.features import PlaceScanFeatures
from skboostrange.pretrained import _places_common as common
from skboostrange.pretrained._train_places import CONFIG, FOV

TINY = dict(CONFIG, n_plans=2, ipa_stride=40, gen_stride=30, n_estimators=5,
            perturb=dict(share=0.5, seed=3))


def _scans():
    plan = make_floor_plans(1, random_state=0, building_length=(20, 30))[0]
    return common.scans_of(plan, 30, FOV)


def test_perturbed_leaves_clean_scans_without_a_spec_and_perturbs_a_seeded_share():
    X, _ = _scans()
    assert common.perturbed(X, dict(CONFIG, perturb=None, people=None), 0) is X
    a = common.perturbed(X, dict(CONFIG, people=None, perturb=dict(share=0.5, seed=1)), 4)
    b = common.perturbed(X, dict(CONFIG, people=None, perturb=dict(share=0.5, seed=1)), 4)
    c = common.perturbed(X, dict(CONFIG, people=None, perturb=dict(share=0.5, seed=1)), 5)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    changed = (a != X).any(axis=1)
    assert 0.3 < changed.mean() < 0.7  # about half of the scans, the rest untouched
    full = common.perturbed(X, dict(CONFIG, people=None, perturb=dict(share=1.0, seed=1)), 4)
    assert (full != X).any(axis=1).all()
    # the perturb_scans arguments pass through: no noise, only missing returns
    drop = common.perturbed(X, dict(CONFIG, people=None, perturb=dict(
        share=1.0, seed=1, range_noise=(0.0, 0.0), dropout_rate=0.2)), 4)
    moved = drop != X
    assert moved.any() and (drop[moved] == 30.0).all()


def test_perturbed_adds_people_at_the_scans_angles():
    from skboostrange.pretrained._train_places180 import FOV as FOV180

    X, _ = common.scans_of(make_floor_plans(1, random_state=0, building_length=(20, 30))[0],
                           30, FOV180, seed=0)
    cfg = dict(CONFIG, perturb=None, people=dict(share=1.0, seed=1, n_people=(1, 3)))
    got = common.perturbed(X, cfg, 4, FOV180)
    rng = np.random.RandomState(1 + 4)
    assert (rng.random_sample(len(X)) < 1.0).all()
    # the front laser's 360 beams span 180 degrees from -pi/2
    want = add_people_to_scans(X, random_state=rng, n_people=(1, 3),
                               angle_min=-math.pi / 2, field_of_view=math.pi)
    np.testing.assert_array_equal(got, want)
    assert (got <= X).all() and (got < X).any(axis=1).mean() > 0.5
    with pytest.raises(ValueError, match="fov"):
        common.perturbed(X, cfg, 4)


def test_dataset_and_validation_score_clean_and_perturbed_held_out_scans(shared_data):
    features = PlaceScanFeatures(max_range=30.0, angle_min=-math.pi)
    F, y, domains, ipa, tests = common.dataset(TINY, shared_data, features, FOV)
    assert list(tests) == ipa and len(ipa) == 6
    assert F.shape == (len(y), 302) and len(domains) == len(y)
    name = ipa[0]
    clean, noisy, short, people = tests[name]
    rows = domains == name
    assert clean.shape == noisy.shape == short.shape == people.shape == (rows.sum(), 302)
    # the clean test rows are the features of the map's clean scans; the perturbed
    # ones those of perturb_scans with the fixed test seed
    grid = common.ipa_maps(shared_data)[name]
    X, truth = common.scans_of(grid, TINY["ipa_stride"], FOV, seed=0)
    np.testing.assert_array_equal(clean, features.fit_transform(X))
    P = perturb_scans(X, random_state=common.TEST_PERTURB_SEED)
    np.testing.assert_array_equal(noisy, features.fit_transform(P))
    # the short-range copy: the perturbed one with every beam beyond 5.6 m lost
    np.testing.assert_array_equal(short, features.fit_transform(
        np.where(P > common.SHORT_RANGE, 30.0, P)))
    # the people copy: the clean scans with add_people_to_scans' defaults
    np.testing.assert_array_equal(people, features.fit_transform(add_people_to_scans(
        X, random_state=common.TEST_PEOPLE_SEED)))
    np.testing.assert_array_equal(truth, y[rows])
    # half of the training scans are perturbed: the training rows are not all clean
    assert (F[rows] != clean).any(axis=1).mean() > 0.2

    w = common.domain_weights(domains, TINY["generated_weight"])
    table = common.validate(common.make_classifier(TINY), F, y, domains, tests,
                            sample_weight=w)
    assert list(table.index) == [*ipa, "mean", "worst"]
    assert list(table.columns) == ["n_train", "n_test", "accuracy", "balanced_accuracy",
                                   "accuracy_perturbed", "balanced_accuracy_perturbed",
                                   "accuracy_short_range", "balanced_accuracy_short_range",
                                   "accuracy_people", "balanced_accuracy_people"]
    # one fold by hand: train on every other domain, score the four test sets
    model = common.make_classifier(TINY).fit(F[~rows], y[~rows], sample_weight=w[~rows])
    for suffix, Fd in (("", clean), ("_perturbed", noisy), ("_short_range", short),
                       ("_people", people)):
        pred = model.predict(Fd)
        assert table.loc[name, "accuracy" + suffix] == pytest.approx(
            accuracy_score(truth, pred))
        assert table.loc[name, "balanced_accuracy" + suffix] == pytest.approx(
            balanced_accuracy_score(truth, pred))
    body = table.loc[ipa]
    np.testing.assert_allclose(table.loc["mean"].iloc[2:], body.iloc[:, 2:].mean())
    np.testing.assert_allclose(table.loc["worst"].iloc[2:], body.iloc[:, 2:].min())


def test_generated_buildings_can_be_held_out_too(shared_data):
    features = PlaceScanFeatures(max_range=30.0, angle_min=-math.pi)
    F, y, domains, ipa, tests = common.dataset(TINY, shared_data, features, FOV,
                                               test_generated=True)
    generated = [f"generated{i:02d}" for i in range(TINY["n_plans"])]
    assert list(tests) == ipa + generated
    # the training rows are the same as without the option
    F0, y0, d0, _, _ = common.dataset(TINY, shared_data, features, FOV)
    np.testing.assert_array_equal(F, F0)
    np.testing.assert_array_equal(domains, d0)
    name = generated[1]
    plan = common.generated_maps(TINY)[name]
    X, truth = common.scans_of(plan, TINY["gen_stride"], FOV, seed=101)
    clean, noisy, _, _ = tests[name]
    np.testing.assert_array_equal(clean, features.fit_transform(X))
    np.testing.assert_array_equal(noisy, features.fit_transform(
        perturb_scans(X, random_state=common.TEST_PERTURB_SEED + 101)))
    np.testing.assert_array_equal(truth, y[domains == name])
    table = common.validate(common.make_classifier(TINY), F, y, domains, tests,
                            sample_weight=common.domain_weights(domains, 0.5))
    assert list(table.index) == [*ipa, *generated, "mean", "worst"]
    # the held-out building is out of its fold's training rows
    assert table.loc[name, "n_train"] == len(y) - len(truth)
