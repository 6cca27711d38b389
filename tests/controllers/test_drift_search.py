"""The adversarial search on objectives whose maxima are known in closed form."""

import numpy as np
import pytest

from controllers.robust.drift_search import CORNER, SearchBudget, corner_biased_points, search

LOWER, UPPER = np.array([0.0, -1.0, 2.0]), np.array([1.0, 1.0, 5.0])


def objective(x):
    """Joint 0: an interior peak of height 1 at (0.3, 0.2, 3.1); joint 1: linear, largest at
    the corner (1, -1, 5) where it is 1 + 1 + 5 = 7."""
    peak = 1.0 - np.sum((x - np.array([0.3, 0.2, 3.1])) ** 2)
    return np.array([peak, x[0] - x[1] + x[2]])


def test_the_search_finds_interior_and_corner_maxima():
    found = search(objective, LOWER, UPPER, SearchBudget(200, 2, 400), seed=4)
    assert found.values[0] == pytest.approx(1.0, abs=1e-6)
    np.testing.assert_allclose(found.arguments[0], [0.3, 0.2, 3.1], atol=1e-3)
    assert found.values[1] == pytest.approx(7.0, abs=1e-12)
    np.testing.assert_array_equal(found.arguments[1], [1.0, -1.0, 5.0])
    assert found.evaluations > 200


def test_points_are_in_the_box_at_the_ends_as_often_as_biased():
    points = corner_biased_points(LOWER, UPPER, 20_000, seed=1)
    assert np.all((points >= LOWER) & (points <= UPPER))
    for end in (LOWER, UPPER):
        share = np.mean(points == end, axis=0)
        np.testing.assert_allclose(share, CORNER, atol=0.02)
    np.testing.assert_array_equal(points, corner_biased_points(LOWER, UPPER, 20_000, seed=1))


def test_an_empty_box_is_refused():
    with pytest.raises(ValueError, match="empty"):
        search(objective, UPPER, LOWER, SearchBudget(5, 1, 5), seed=0)
