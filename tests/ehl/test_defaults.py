"""Kind 2 (DESIGN.md section 7): the default numerics (issue 15) against converged references.

With neither ``grid`` nor ``domain`` given, the solver chooses the domain from the Moes
parameters and the ellipticity and refines flow-following grids until its estimate of the
central film's discretization error is below ``film_accuracy`` (2%). The target: the central
film within 3% of a converged reference. The reference here is the same discrete equations on
a domain with a 1.5x longer inlet and side extent, Richardson-extrapolated from the grid the
defaults ended on and the next finer one, H_ref = H_h + (H_h - H_2h)/3 for the second-order
scheme, each solved to a tight algebraic tolerance (scripts/validate_ehl_defaults.py prints
the whole table: M = 10-1000, L = 0-20, and ellipses up to R_y/R_x = 300; CI runs the issue's
light circular contact, the Table 1 gear contact and two long ellipses). Also: explicit grids
and domains are honoured, warm starts keep the grid and domain of the solution they start
from, and the domain rule behaves as stated.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from facegear_cli.ehl import EhlNumerics, solve_contact
from facegear_cli.ehl.auto import INLET_MIN, OUTLET, auto_domain, grid_family

from .conftest import LEGACY_DOMAIN, moes_contact, table1_gear_contact, table1_lubricant


def reference_domain(domain):
    """The domain with 1.5x the inlet and side extent beyond the Hertz edge (centre a node)."""
    inlet = 1.0 + 1.5 * (-domain[0] - 1.0)
    side = 1.0 + 1.5 * (domain[2] - 1.0)
    k = math.floor(16.0 * inlet / (inlet + OUTLET))
    return (-inlet, inlet * (16 - k) / k, side)


def extrapolated_reference(contact, lubricant, solution, *, max_along=None, max_cycles=80):
    """Central film [m] Richardson-extrapolated, ``H_h + (H_h - H_2h)/3``, on the longer
    reference domain, and the two solutions it came from: ``solution``'s last grid and the next
    finer one, or, where that would exceed ``max_along`` nodes along the flow, the next coarser
    one and the last grid. Both are solved to 1e-6."""
    along, across = solution.grids[-1]
    steps = (0, 1) if max_along is None or 2 * (along - 1) + 1 <= max_along else (-1, 0)
    solutions = []
    for k in steps:
        grid = (int(2.0**k * (along - 1)) + 1, int(2.0**k * (across - 1)) + 1)
        num = EhlNumerics(
            grid=grid,
            domain=reference_domain(solution.domain),
            tolerance=1e-6,
            max_cycles=max_cycles,
        )
        solutions.append(solve_contact(contact, lubricant, num))
    h0, h1 = (s.central_film_thickness for s in solutions)
    return h1 + (h1 - h0) / 3.0, solutions


def converged_reference(contact, lubricant, solution):
    """:func:`extrapolated_reference` from solutions that converged [m]."""
    film, solutions = extrapolated_reference(contact, lubricant, solution)
    for sol in solutions:
        assert sol.converged, sol.message
    return film


def test_domain_rule():
    # the inlet grows as the load falls (longer inlet zone: (X - 1) ~ H^(2/3)), heavy contacts
    # take the shortest inlet, the side extent follows, and the contact centre is a node of
    # every level of every grid (the central film and the elastic approach are read there)
    inlets = []
    for M in (10.0, 20.0, 100.0, 1000.0):
        con, lub, _ = moes_contact(M, 10.0)
        x_in, x_out, y_half = auto_domain(con, lub)
        inlets.append(-x_in)
        assert OUTLET <= x_out < 2.0 and 2.0 <= y_half <= 4.0
        for n in (17, 33, 65, 129, 257, 513):
            assert np.abs(np.linspace(x_in, x_out, n)).min() < 1e-12
    assert inlets == sorted(inlets, reverse=True)
    assert inlets[-1] == INLET_MIN and inlets[0] > 4.5
    # the light contact (M = 20, L = 10) gets an inlet well beyond the old 2.5
    con, lub, _ = moes_contact(20.0, 10.0)
    assert auto_domain(con, lub)[0] < -4.5


def test_explicit_grid_and_domain_are_honoured():
    con, lub, _ = moes_contact(50.0, 10.0)
    sol = solve_contact(con, lub, EhlNumerics(grid=33, domain=(-3.0, 1.5, 2.0)))
    assert sol.converged, sol.message
    assert sol.grids == ((33, 33),) and sol.domain == (-3.0, 1.5, 2.0)
    assert sol.x.size == sol.y.size == 33
    rect = solve_contact(con, lub, EhlNumerics(grid=(65, 33), domain=(-3.0, 1.5, 2.0)))
    assert rect.converged, rect.message
    assert rect.pressure.shape == (33, 65) and rect.grids == ((65, 33),)
    # a grid alone: the domain is still the automatic one
    only_grid = solve_contact(con, lub, EhlNumerics(grid=33))
    assert only_grid.domain == auto_domain(con, lub) and only_grid.grids == ((33, 33),)
    summary = only_grid.to_summary()
    assert summary["domain"] == list(only_grid.domain)
    assert summary["grids_tried"] == [[33, 33]]


def test_automatic_grid_family_follows_the_flow():
    # cells half as many across the flow where it runs along the (Hertzian) x axis; square
    # where it turns 30 degrees or more off it; 65 ... 513 nodes along the flow
    gear = table1_gear_contact()
    assert grid_family(gear) == [(65, 33), (129, 65), (257, 129), (513, 257)]
    con, _lub, _ = moes_contact(50.0, 10.0)
    u = con.velocity_1[0]
    oblique = replace(con, velocity_1=(u, u), velocity_2=(u, u))  # 45 degrees, circular
    assert grid_family(oblique)[0] == (65, 65)


@pytest.mark.slow
def test_default_light_contact_within_3_percent_of_converged_reference():
    # issue 15: Moes M = 20, L = 10 lost 5% with the old default (129^2 on an inlet of 2.5
    # semi-axes) and reported converged: true. Measured: defaults (-7.2, 1.66, 4.0) on 129 x 65,
    # estimate 1.9%, -2.3% against the reference; the old default -6.4%.
    con, lub, _ = moes_contact(20.0, 10.0)
    sol = solve_contact(con, lub)
    assert sol.converged, sol.message
    assert sol.discretization_error_estimate < 0.02
    ref = converged_reference(con, lub, sol)
    assert sol.central_film_thickness == pytest.approx(ref, rel=0.03)
    old = solve_contact(con, lub, EhlNumerics(grid=129, domain=LEGACY_DOMAIN))
    assert old.converged
    assert old.central_film_thickness < 0.97 * ref  # what the issue reported, so can fail


@pytest.mark.slow
def test_default_gear_contact_within_3_percent_of_converged_reference():
    # configs/contact.yaml, the Table 1 gear's own contact (R_y/R_x = 200, entrainment 15
    # degrees off the minor axis, Eyring): the defaults refine to 257 x 129 nodes on an inlet of
    # 4.8 semi-axes. Measured: -1.1% against the reference, estimate 0.7%; the old default
    # (129^2 on an inlet of 2.5) was -4.6%.
    con, lub = table1_gear_contact(), table1_lubricant("eyring")
    sol = solve_contact(con, lub)
    assert sol.converged, sol.message
    assert sol.discretization_error_estimate < 0.02
    assert sol.grids[-1] == (257, 129)
    ref = converged_reference(con, lub, sol)
    assert sol.central_film_thickness == pytest.approx(ref, rel=0.03)


@pytest.mark.slow
@pytest.mark.parametrize("M,L,ratio", [(1000.0, 5.0, 100.0), (1000.0, 10.0, 300.0)])
def test_default_ellipse_within_3_percent_of_converged_reference(M, L, ratio):
    # long ellipses at EHL loads, entrainment along the minor axis (the Table 1 gear contacts
    # have R_y/R_x = 160-430). Measured (scripts/validate_ehl_defaults.py): 129 x 65 on inlets
    # of 4.2 and 6.7 semi-axes, -2.6% and -2.1% against the reference (the worst of the table
    # where its reference converges)
    con, lub, _ = moes_contact(M, L, ratio=ratio)
    sol = solve_contact(con, lub)
    assert sol.converged, sol.message
    assert sol.discretization_error_estimate < 0.02
    ref = converged_reference(con, lub, sol)
    assert sol.central_film_thickness == pytest.approx(ref, rel=0.03)


def test_warm_start_keeps_the_automatic_grid_and_domain():
    # the LTCA maps warm-start each entry from its neighbour: with automatic numerics the
    # solve takes the neighbour's grid and domain (one solve, fewer work units) and lands on
    # the cold solution of that grid
    con, lub, _ = moes_contact(50.0, 10.0)
    cold = solve_contact(con, lub)
    assert cold.converged, cold.message
    near = replace(con, load=1.05 * con.load)
    warm = solve_contact(near, lub, initial=cold)
    assert warm.converged, warm.message
    assert warm.grids == (cold.grids[-1],) and warm.domain == cold.domain
    fixed = EhlNumerics(grid=cold.grids[-1], domain=cold.domain)
    cold_near = solve_contact(near, lub, fixed)
    assert warm.work_units < cold_near.work_units
    assert warm.central_film_thickness == pytest.approx(cold_near.central_film_thickness, rel=5e-3)


def test_warm_start_from_another_domain_lands_on_the_same_solution():
    # the maps warm-start each load of a column from the lighter one, whose automatic domain
    # differs (the inlet follows the film): the pressure is carried over in Hertzian units
    # (auto.regridded_state, P = 0 on the new edge). Solved tightly, the warm start lands on
    # the cold solution of the new domain (measured: equal to 7 digits; an edge left loaded gave
    # another solution, -0.35% in elastic approach); at the default stop it is cheaper and its
    # local approach (the maps' quantity) within 0.3% (measured: 17 against 25 work units,
    # -0.07% against +0.03% of the cold start)
    con, lub, _ = moes_contact(50.0, 10.0)
    near = replace(con, load=1.45 * con.load)
    lighter = solve_contact(con, lub, EhlNumerics(grid=65, domain=auto_domain(con, lub)))
    domain = auto_domain(near, lub)
    assert domain != lighter.domain
    tight = EhlNumerics(grid=65, domain=domain, tolerance=1e-8, max_cycles=200)
    ref = solve_contact(near, lub, tight)
    again = solve_contact(near, lub, tight, initial=lighter)
    assert ref.converged and again.converged, again.message
    assert again.elastic_approach == pytest.approx(ref.elastic_approach, rel=1e-6)
    assert again.central_film_thickness == pytest.approx(ref.central_film_thickness, rel=1e-6)

    def local(s):
        return s.elastic_approach - s.central_film_thickness

    default = EhlNumerics(grid=65, domain=domain)
    warm = solve_contact(near, lub, default, initial=lighter)
    cold = solve_contact(near, lub, default)
    assert warm.converged, warm.message
    assert warm.work_units < cold.work_units
    assert local(warm) == pytest.approx(local(ref), rel=3e-3)


def test_nearly_hydrodynamic_contact_is_flagged():
    # Moes M = 20, L = 10 on an ellipse of R_y/R_x = 100: the film is ~20x the Hertzian
    # approach and asks for an inlet of ~30 semi-axes; the automatic domain stops at 8 and the
    # film is starved (21% low against a converged reference, scripts/validate_ehl_defaults.py).
    # The solution says so, the CLI prints it (facegear_cli.cli._warn_discretization)
    from facegear_cli.ehl.auto import INLET_MAX, starved_inlet

    con, lub, _ = moes_contact(20.0, 10.0, ratio=100.0)
    sol = solve_contact(con, lub)
    assert sol.domain[0] == -INLET_MAX
    assert starved_inlet(sol, con) and "starves" in sol.message
    light, lub, _ = moes_contact(20.0, 10.0)
    assert not starved_inlet(solve_contact(light, lub), light)
