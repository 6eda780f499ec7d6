"""Naming a bifurcation from the Floquet multipliers next to a class change (issue 14), Kind 2.

A smooth bifurcation needs a multiplier on the unit circle at the boundary. The periodic side's
critical multiplier is extrapolated across the interval from its neighbour of the same class,
on the side that loses its attractor or, for an orbit born at the boundary (a window opening out
of quasi-periodic motion), on the side that keeps it; a window of one point has nothing to
extrapolate from and is consistent only near the circle.
"""

import pytest

from facegear_cli.sweep.regimes import NO_TREND_GAP, name_bifurcation


def _side(label, mu, at):
    return {"label": label, "multipliers": [mu, 0.1], "at": at}


def _born_window(mu_near, mu_far):
    """Going up: quasi-periodic at 100, a period-14 window from 110 on (110: mu_near, 120: far)."""
    return name_bifurcation(
        _side("quasi-periodic", complex("nan"), 100.0),
        _side("period-14", mu_near, 110.0),
        at_lose=100.0,
        at_keep=110.0,
        trend=None,
        keep_trend=_side("period-14", mu_far, 120.0),
    )


def test_an_orbit_born_at_the_boundary_is_extrapolated_back():
    # |mu| 0.95 at 110, 0.80 at 120: 1 - |mu| reaches 0 at 106.7, inside (100, 110)
    entry = _born_window(0.95j, 0.80j)
    assert entry["type"] == "neimark-sacker" and entry["consistent"]
    assert entry["at"] == pytest.approx(110.0 - 10.0 * 0.05 / 0.15)
    # |mu| 0.21 at 110, 0.15 at 120: still 0.73 inside the circle at 100, no smooth birth
    entry = _born_window(0.21j, 0.15j)
    assert entry["type"] == "neimark-sacker" and not entry["consistent"]


@pytest.mark.parametrize(("modulus", "consistent"), [(0.97, True), (0.002, False)])
def test_a_window_of_one_point_is_consistent_only_near_the_circle(modulus, consistent):
    entry = name_bifurcation(
        _side("quasi-periodic", complex("nan"), 100.0),
        _side("period-65", modulus * 1j, 110.0),
        at_lose=100.0,
        at_keep=110.0,
        trend=None,
        keep_trend=_side("quasi-periodic", complex("nan"), 120.0),
    )
    assert entry["type"] == "neimark-sacker"
    assert entry["consistent"] is consistent
    assert (1.0 - modulus > NO_TREND_GAP) is not consistent
