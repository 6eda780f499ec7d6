"""Coexisting attractors of a two-direction sweep (issue 14), Kind 2 (invariants).

``facegear info`` lists where the up and down branches land on different attractors: a different
class, or one class on orbits further apart than the classifier resolves. A point of the coupled
loop is a fixed point only to its force residual, so its two branches differ by that much without
being two attractors (``regimes.COUPLED_SPREAD``); points without the loop keep the classifier's
own tolerance.
"""

import numpy as np

from facegear_cli.analysis.poincare import PERIOD_RTOL
from facegear_cli.sweep.regimes import COUPLED_SPREAD, coexistence, map_coexistence


def _two_branches(gaps, residuals, period=1):
    """A sweep file's arrays: n points on both branches, period-``period`` orbits whose down
    branch lies ``gaps`` (relative to the orbit's scale) from the up branch."""
    n = len(gaps)
    rng = np.random.default_rng(7)
    orbit = rng.normal(size=(period, 10))
    scale = np.linalg.norm(orbit) if period == 1 else np.linalg.norm(np.ptp(orbit, axis=0))
    up = np.tile(orbit, (n, 50 // period, 1))
    shift = np.zeros(10)
    shift[0] = 1.0
    down = up + np.asarray(gaps)[:, None, None] * scale * shift
    motion = np.array([[f"period-{period}"] * n] * 2)
    return {
        "branch": np.array(["up", "down"]),
        "parameter": np.linspace(1000.0, 2000.0, n),
        "motion": motion,
        "status": np.full((2, n), "ok"),
        "period": np.full((2, n), period),
        "poincare": np.stack([up, down]),
        "coupling_residual": np.tile(np.asarray(residuals, dtype=float), (2, 1)),
        "attrs": {},
    }


def test_without_the_loop_the_classifier_tolerance_decides():
    # residual 0: an analytic or table mesh; a gap of twice the classifier's tolerance is a
    # second attractor, half of it is not
    data = _two_branches([0.5 * PERIOD_RTOL, 2.0 * PERIOD_RTOL, 0.0], [0.0, 0.0, 0.0])
    (entry,) = coexistence(data)
    assert (entry["start"], entry["stop"]) == (1500.0, 1500.0)


def test_coupled_points_differ_by_their_residual_without_being_two_attractors():
    # a converged coupled point (r = 8e-4) whose branches differ by 10 r (the measured spread
    # reaches 21 r on one attractor) is one attractor; 0.12 of the scale (the closest coexisting
    # pair measured, 318 r) is two; a point far from converged (r = 0.27) is not claimed
    r = 8e-4
    data = _two_branches([10.0 * r, 0.12, 0.05], [r, r, 0.27])
    (entry,) = coexistence(data)
    assert (entry["start"], entry["stop"], entry["up"], entry["down"]) == (
        1500.0, 1500.0, "period-1", "period-1",
    )  # fmt: skip
    assert 21.0 < COUPLED_SPREAD < 318.0


def test_period_two_orbits_use_the_orbit_extent():
    r = 5e-4
    data = _two_branches([30.0 * r, 0.2], [r, r], period=2)
    (entry,) = coexistence(data)
    assert entry["start"] == entry["stop"] == 2000.0


def test_a_different_class_is_always_a_different_attractor():
    data = _two_branches([0.0, 0.0], [0.5, 0.5])
    data["motion"][1, 1] = "period-2"
    (entry,) = coexistence(data)
    assert (entry["up"], entry["down"]) == ("period-1", "period-2")


def test_map_cells_where_the_branches_differ():
    # a 3 x 4 map: a 2-cell region of two attractors (gap 0.5), one coupled cell whose gap is
    # the loop's spread (10 r), one cell of another class on the down branch
    r = 8e-4
    gaps = np.zeros(12)
    gaps[[5, 6]] = 0.5
    gaps[0] = 10.0 * r
    residuals = np.where(np.arange(12) == 0, r, 0.0)
    sweep = _two_branches(gaps, residuals)
    sweep["motion"][1, 11] = "chaotic"
    data = {
        "branch": sweep["branch"],
        "parameter_x": np.array([1.0, 2.0, 3.0, 4.0]),
        "parameter_y": np.array([10.0, 20.0, 30.0]),
        "attrs": {},
    }
    for key in ("motion", "status", "period", "coupling_residual"):
        data[key] = sweep[key].reshape(2, 3, 4)
    data["poincare"] = sweep["poincare"].reshape(2, 3, 4, *sweep["poincare"].shape[2:])
    mask, fraction, regions = map_coexistence(data)
    assert mask.sum() == 3 and fraction == 3 / 12
    assert mask[1, 1] and mask[1, 2] and mask[2, 3] and not mask[0, 0]
    assert regions[0] == {
        "cells": 2, "x": [2.0, 3.0], "y": [20.0, 20.0], "up": ["period-1"], "down": ["period-1"],
    }  # fmt: skip
    assert regions[1]["down"] == ["chaotic"]
