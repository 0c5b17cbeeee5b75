"""Sampled situations lie in the domain and have the runtime's types."""

from __future__ import annotations

from arbitration import Domain, boolean, enum, integer, real
from verification.sampling import boundary_constants, samples

V = real("v", low=0.0, high=10.0)
W = real("w", low=5.0)
N = integer("n", low=-3, high=3)
B = boolean("b")
E = enum("mode", ("urban", "highway"))


def test_samples_satisfy_bounds_and_assumptions_with_runtime_types() -> None:
    domain = Domain([V, W, N, B, E], assumptions=[V + N <= 6.0, B | (E.eq("urban"))])
    found = list(samples(domain, 200, seed=3, near=boundary_constants([V > 2.5, W < 7.0])))
    assert len(found) > 50
    for values in found:
        assert domain.check(values) == ()
        assert type(values["v"]) is float and type(values["w"]) is float
        assert type(values["n"]) is int and type(values["b"]) is bool and values["mode"] in E.values


def test_boundary_constants_are_the_compared_numbers() -> None:
    assert boundary_constants([V > 2.5, (W < 7.0) & B, N.eq(1)]) == [1.0, 2.5, 7.0]
