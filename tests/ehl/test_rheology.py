"""Lubricant laws (paper Eq. 18-19).

Kind 1 (published): Roelands' viscosity (Eq. 18) against the form of Hamrock, Schmid &
Jacobson, Fundamentals of Machine Elements / Fluid Film Lubrication (2004), eta = eta0
(eta_inf/eta0)^(1 - (1 + p/c_p)^Z) with eta_inf = 6.31e-5 Pa s and c_p = 1.96e8 Pa. Kind 2
(invariants): its pressure-viscosity and temperature-viscosity coefficients at ambient
conditions are the lubricant's alpha and beta; the temperature factor the thermal film computes
once per pressure solve gives the same viscosity as the temperature itself.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from facegear_cli.ehl import Lubricant
from facegear_cli.ehl.rheology import (
    temperature_factor,
    viscosity,
    viscosity_temperature_slope,
)


def _table1(model="roelands"):
    return Lubricant(
        viscosity=0.04,
        pressure_viscosity=2.2e-8,
        temperature_viscosity=0.0476,
        ambient_temperature=313.15,
        viscosity_model=model,
    )


def test_roelands_against_the_hamrock_form():
    lub = _table1()
    p = np.array([0.0, 1e8, 5e8, 1e9, 2e9])
    # Hamrock et al.: ln(eta_inf) = -9.67, 1/c_p = 5.10e-9 1/Pa; Z from alpha (the same
    # initial slope); the paper's A2 = 5.1e-9 against 1/1.96e8 = 5.102e-9: 4e-4 apart, which
    # moves ln(eta) by < 0.2% up to 2 GPa
    z = lub.pressure_viscosity / ((math.log(lub.viscosity) + 9.67) / 1.96e8)
    ref = lub.viscosity * (6.31e-5 / lub.viscosity) ** (1.0 - (1.0 + p / 1.96e8) ** z)
    got = viscosity(lub, p)
    np.testing.assert_allclose(np.log(got), np.log(ref), rtol=2e-3)
    assert got[0] == pytest.approx(lub.viscosity, rel=1e-14)


@pytest.mark.parametrize("model", ["roelands", "barus"])
def test_ambient_coefficients_are_alpha_and_beta(model):
    lub = _table1(model)
    t0, dp, dt = lub.ambient_temperature, 1e3, 1e-3
    alpha = (np.log(viscosity(lub, dp)) - np.log(viscosity(lub, 0.0))) / dp
    beta = -(np.log(viscosity(lub, 0.0, t0 + dt)) - np.log(viscosity(lub, 0.0, t0 - dt))) / (2 * dt)
    assert alpha == pytest.approx(lub.pressure_viscosity, rel=1e-5)
    assert beta == pytest.approx(lub.temperature_viscosity, rel=1e-6)
    assert float(viscosity_temperature_slope(lub, 0.0, t0)) == pytest.approx(
        lub.temperature_viscosity, rel=1e-12
    )


@pytest.mark.parametrize("model", ["roelands", "barus"])
def test_the_temperature_factor_gives_the_same_viscosity(model):
    lub = _table1(model)
    rng = np.random.default_rng(1)
    p = rng.uniform(-1e8, 2.5e9, (7, 5))  # negative pressures count as zero
    t = rng.uniform(300.0, 500.0, (3, 7, 5))
    direct = viscosity(lub, p[None], t)
    np.testing.assert_allclose(
        viscosity(lub, p[None], factor=temperature_factor(lub, t)), direct, rtol=1e-13
    )
    assert np.all(temperature_factor(lub, lub.ambient_temperature) == 1.0)
    np.testing.assert_allclose(
        viscosity_temperature_slope(lub, p[None], t, direct),
        viscosity_temperature_slope(lub, p[None], t),
        rtol=1e-13,
    )
