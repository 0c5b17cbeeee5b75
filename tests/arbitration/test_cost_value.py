"""The one rule for what a cost estimate counts as, shared by the cost arbitrator and the trace."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest

from arbitration.cost_value import cost_rejection, is_finite_cost, valid_cost


@pytest.mark.parametrize(
    ("cost", "value"),
    [
        (2, 2.0),
        (0.5, 0.5),
        (np.float64(1.25), 1.25),
        (Fraction(1, 4), 0.25),
        (True, None),
        ("1", None),
        (None, None),
    ],
)
def test_only_real_numbers_that_are_not_booleans_are_costs(cost: object, value: float | None) -> None:
    assert valid_cost(cost) == value


@pytest.mark.parametrize("cost", [math.nan, math.inf, -math.inf, "x", False])
def test_a_cost_that_cannot_compete_says_why(cost: object) -> None:
    assert not is_finite_cost(cost)
    reason = cost_rejection(cost)
    assert reason is not None and reason.startswith("cost ")
    assert ("not finite" in reason) == (valid_cost(cost) is not None)


@pytest.mark.parametrize("cost", [0, -3.0, 1e300, np.float64(7.0)])
def test_a_finite_cost_competes_and_is_not_rejected(cost: object) -> None:
    assert is_finite_cost(cost) and cost_rejection(cost) is None
