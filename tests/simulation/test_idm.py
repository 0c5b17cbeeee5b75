"""The Intelligent Driver Model: free road, equilibrium gap, braking bound."""

from __future__ import annotations

import numpy as np
import pytest

from simulation.idm import (
    IDMParameters,
    ModelParameterError,
    equilibrium_gap,
    idm_acceleration,
)


def test_free_road_accelerates_at_the_comfortable_rate_from_rest() -> None:
    assert float(idm_acceleration(0.0, 30.0, np.inf, 0.0)) == pytest.approx(3.0)


def test_desired_velocity_on_a_free_road_is_an_equilibrium() -> None:
    assert float(idm_acceleration(30.0, 30.0, np.inf, 0.0)) == pytest.approx(0.0)


@pytest.mark.parametrize("v", [5.0, 15.0, 25.0])
def test_equilibrium_gap_has_zero_acceleration(v: float) -> None:
    gap = equilibrium_gap(v, 30.0)
    assert float(idm_acceleration(v, 30.0, gap, v)) == pytest.approx(0.0, abs=1e-9)
    assert float(idm_acceleration(v, 30.0, 0.9 * gap, v)) < 0
    assert float(idm_acceleration(v, 30.0, 1.1 * gap, v)) > 0


def test_follower_settles_at_the_equilibrium_gap() -> None:
    dt, v_lead, v0 = 0.1, 15.0, 30.0
    gap, v = 60.0, 25.0
    for _ in range(2000):
        a = float(idm_acceleration(v, v0, gap, v_lead))
        v_next = max(v + a * dt, 0.0)
        gap += (v_lead - 0.5 * (v + v_next)) * dt
        v = v_next
    assert v == pytest.approx(v_lead, abs=1e-3)
    assert gap == pytest.approx(equilibrium_gap(v_lead, v0), abs=1e-2)


def test_braking_is_bounded() -> None:
    a = float(idm_acceleration(30.0, 30.0, 0.5, 0.0, IDMParameters(max_braking=8.0)))
    assert a == -8.0


def test_no_equilibrium_above_the_desired_velocity() -> None:
    with pytest.raises(ModelParameterError):
        equilibrium_gap(31.0, 30.0)
