"""Local contact of the LTCA: numerical dry contact and the half-space displacement below it.

Kind 3 (published values): the dry solver against Hertz's closed form (Johnson 1985, §3.4), the
Boussinesq sum against an independent Gauss-Legendre quadrature of the Hertz pressure
(``compliance.centreline_indentation``) and, for long ellipses, against Weber & Banaschek's
plane-strain flattening of a line contact measured to a depth d. Kind 2 (limits): the EHL local
approach at vanishing entrainment speed tends to the dry (Hertz) approach.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from facegear_cli.ehl import Contact, Lubricant, Solid, hertz_scaling, solve_contact
from facegear_cli.ltca import _kernels
from facegear_cli.ltca.compliance import centreline_indentation
from facegear_cli.ltca.dry import solve_dry_contact
from facegear_cli.ltca.maps import ehl_numerics

E, NU = 2.1e11, 0.3
E_REDUCED = E / (1.0 - NU**2)
STEEL = Solid(E, NU)


@pytest.mark.parametrize(
    ("load", "radius_x", "radius_y"),
    [
        (9600.0, 0.0179, 4.0),  # Table 1 pitch contact: R_b/R_a = 220
        (480.0, 0.010, 3.9),  # Table 1 path start at 0.05 F_s
        (1000.0, 0.010, 0.010),  # circular
        (5000.0, 0.015, 0.15),  # moderate ellipticity
    ],
)
def test_dry_contact_matches_hertz(load, radius_x, radius_y):
    # Johnson 1985 Eq. 3.63-3.69 (exact Hertz, elliptic integrals). The 65^2 grid over +-1.25
    # semi-axes resolves the approach to < 0.1% and the semi-axes to < 1% (the edge estimate
    # sits within a cell of 2.5/64 semi-axes): tolerances 0.2% and 1%.
    hz = hertz_scaling(load, radius_x, radius_y, E_REDUCED)
    dry = solve_dry_contact(load, radius_x, radius_y, E_REDUCED, grid=65)
    assert dry.converged
    assert dry.approach == pytest.approx(hz.approach, rel=2e-3)
    assert dry.semi_axes[0] == pytest.approx(hz.a, rel=1e-2)
    assert dry.semi_axes[1] == pytest.approx(hz.b, rel=1e-2)
    assert dry.max_pressure == pytest.approx(hz.pressure, rel=1e-2)
    area = (dry.x[1] - dry.x[0]) * (dry.y[1] - dry.y[0])
    assert dry.pressure.sum() * area == pytest.approx(load, rel=1e-12)


@pytest.mark.parametrize("ratio", [0.05, 0.7, 3.0])
def test_dry_contact_scales_with_the_load_like_hertz(ratio):
    # Hertz similarity (Johnson 1985 section 4.2: a, p_0 ~ F^1/3, approach ~ F^2/3) holds for the
    # discrete problem too (its box spans fixed semi-axes): the scaled solution equals a direct
    # solve at the new load to rounding, which is what lets the map build solve one dry contact
    # per column. Tolerance 1e-9 relative (measured ~1e-13).
    load, radius_x, radius_y = 2000.0, 0.012, 2.5
    base = solve_dry_contact(load, radius_x, radius_y, E_REDUCED, grid=33)
    direct = solve_dry_contact(ratio * load, radius_x, radius_y, E_REDUCED, grid=33)
    scaled = base.at_load_ratio(ratio)
    assert scaled.iterations == direct.iterations
    assert scaled.approach == pytest.approx(direct.approach, rel=1e-9)
    assert scaled.max_pressure == pytest.approx(direct.max_pressure, rel=1e-9)
    assert scaled.semi_axes == pytest.approx(direct.semi_axes, rel=1e-9)
    np.testing.assert_allclose(scaled.x, direct.x, rtol=1e-12)
    np.testing.assert_allclose(
        scaled.pressure, direct.pressure, rtol=1e-9, atol=1e-9 * direct.max_pressure
    )
    hz = hertz_scaling(ratio * load, radius_x, radius_y, E_REDUCED)
    assert scaled.approach == pytest.approx(hz.approach, rel=1e-2)  # and it is still Hertz's


def _hertz_field(load, radius_x, radius_y, nx=401, ny=2001):
    hz = hertz_scaling(load, radius_x, radius_y, E_REDUCED)
    x = np.linspace(-hz.a, hz.a, nx)
    y = np.linspace(-hz.b, hz.b, ny)
    p = np.sqrt(np.maximum(1.0 - (x[None, :] / hz.a) ** 2 - (y[:, None] / hz.b) ** 2, 0.0))
    p *= load / (p.sum() * (x[1] - x[0]) * (y[1] - y[0]))
    return hz, x, y, p


def _centreline(x, y, p, depths):
    out = np.empty(len(depths))
    _kernels.centreline_displacement(x, y, p, np.asarray(depths, dtype=float), E, NU, out)
    return out


def test_boussinesq_sum_matches_independent_quadrature():
    # The compliance module's Gauss-Legendre quadrature of the Hertz pressure (Johnson 1985,
    # Eq. 3.19 summed over the ellipse), written independently: both are accurate to ~1e-5 on
    # these grids, tolerance 1e-4.
    hz, x, y, p = _hertz_field(9600.0, 0.0179, 4.0)
    depths = np.array([0.5e-3, 2e-3, 4e-3, 1e-2])
    got = _centreline(x, y, p, depths)
    ref = centreline_indentation(9600.0, hz.a, hz.b, depths, youngs_modulus=E, poisson_ratio=NU)
    np.testing.assert_allclose(got, ref, rtol=1e-4)
    # far below the contact the point-load value F (1 + nu)(3 - 2 nu) / (2 pi E d)
    far = _centreline(x, y, p, [1.0])[0]
    assert far == pytest.approx(9600.0 * (1 + NU) * (3 - 2 * NU) / (2 * math.pi * E), rel=1e-3)


def test_long_ellipse_tends_to_weber_line_contact():
    # Weber & Banaschek (1953), plane strain: the flattening of one body of a line contact
    # between its surface and a point at depth d is w = 2 q (1 - nu^2)/(pi E) [ln(2 d/a) -
    # nu/(2 (1 - nu))] with q the line load and a the half-width. A long ellipse (b >> d) is
    # locally a line contact with q = pi p0 a / 2 at its centre. The 3-D correction decays like
    # (d/b)^1.3 here (2.9% at b/d = 92, 1.0% at b/d = 211): it must shrink and be < 2% at 211.
    errors = []
    for radius_y in (100.0, 1000.0):
        hz, x, y, p = _hertz_field(20000.0, 0.01, radius_y)
        d = 5e-4
        relative = hz.approach / 2.0 - _centreline(x, y, p, [d])[0]
        q = math.pi * hz.pressure * hz.a / 2.0
        weber = 2 * q * (1 - NU**2) / (math.pi * E) * (math.log(2 * d / hz.a) - NU / (2 * (1 - NU)))
        errors.append((hz.b / d, abs(relative / weber - 1.0)))
    (ratio_1, err_1), (ratio_2, err_2) = errors
    assert ratio_2 > 200 > ratio_1
    assert err_2 < err_1
    assert err_2 < 0.02


@pytest.mark.parametrize(("index", "load"), [(0, 4000.0), (100, 9600.0), (199, 20000.0)])
def test_ehl_local_approach_tends_to_dry_at_vanishing_speed(table1_path, index, load):
    # Limit: as the entrainment vanishes, the film vanishes and the EHL pressure tends to
    # Hertz's, so the local approach (elastic approach minus central film, Eq. 26) tends to
    # the dry approach. At 2% of the Table 1 speed (60 rpm) the film is 0.1-0.3% of the
    # approach; issue 12 asks for agreement within 3% (129^2: the thin film closes on 65^2).
    # The multigrid converges slowly on such a thin film: at the path end under 20 kN the
    # residual reaches its discretization target after 46 cycles on one machine and within the
    # default 40 on another (floating-point detail), so 80 are allowed here; the answer is the
    # same to six digits either way.
    path = table1_path
    speed = 60.0 * math.pi / 30.0
    v1 = tuple(path.pinion_rolling_velocity_per_unit_speed[index] * speed)
    v2 = tuple(path.face_gear_rolling_velocity_per_unit_speed[index] * speed)
    contact = Contact(load, path.radius_a[index], path.radius_b[index], v1, v2, STEEL, STEEL)
    lubricant = Lubricant(0.04, 2.2e-8, rheology="eyring")
    numerics = dataclasses.replace(ehl_numerics(contact, lubricant, 129, False), max_cycles=80)
    sol = solve_contact(contact, lubricant, numerics)
    dry = solve_dry_contact(load, contact.radius_x, contact.radius_y, E_REDUCED, grid=65)
    assert sol.converged, sol.message
    local = sol.elastic_approach - sol.central_film_thickness
    assert local == pytest.approx(dry.approach, rel=0.03)
