"""Kind 2 (DESIGN.md section 7): grids that follow the flow at oblique entrainment (issue 15).

On square Hertzian grids the central film of the compact Table 1 ellipse (15/150 mm, 9000 N,
p_H = 2.5 GPa) changed 9% at 0, 11-18% at 45 and 18-26% at 90 degrees from 129^2 to 257^2. The
central film is set by the resolution along the main flow (measured with a tight tolerance:
halving the nodes across it changed the film by < 0.02% at 0 degrees, doubling them along it by
2-26%), so the automatic grids put the nodes there: 65 ... 513 along the flow in the frame where
it runs along x, half as many across, refined until the change between two grids / 3 is below
film_accuracy. The target (< 3%) is the change of the central film between grids of that
family: on the Table 1 gear's own contact (configs/contact.yaml, R_y/R_x = 200) from the
automatic grid to the next finer one (same domain); on the compact R_y/R_x = 10 contact
(2.5 GPa, alpha p_H = 55), where 1025 nodes along the flow converge only at 90 degrees, from
the previous grid to the automatic one (513 along, the last of the family) at 0 and 45
degrees, and from the automatic grid to the next finer one at 90 degrees, where the step to
the automatic grid is itself 4.4% (a discretization change: 4.6% with both grids solved to
1e-6). scripts/validate_ehl_defaults.py --oblique prints the whole table (both contacts,
0/45/90 degrees, with the square-grid changes next to them).
"""

from __future__ import annotations

import pytest

from facegear_cli.ehl import EhlNumerics, auto, solve_contact

from .conftest import surface_velocities, table1_contact, table1_gear_contact, table1_lubricant


def _gear(angle_deg):
    """The Table 1 gear's contact at 9000 N, 6.24 m/s, slide-to-roll 0.13, entrainment
    ``angle_deg`` off the minor axis."""
    return table1_gear_contact(9000.0, *surface_velocities(6.24, 0.13, angle_deg))


@pytest.mark.slow
@pytest.mark.parametrize("angle", [0.0, 45.0, 90.0])
def test_central_film_changes_below_3_percent_to_the_next_grid(angle):
    # measured (flow-following grids, 257 x 129 automatic; change to 513 x 257 / from 129 x 65):
    # 0 degrees 0.75% / 2.1% (square 129^2 -> 257^2: 2.3%); 45 degrees 0.70% / 2.2% (square
    # 3.1%); 90 degrees, nodes along the long axis, 1.7% / 4.3% (square 6.7%)
    con, lub = _gear(angle), table1_lubricant("eyring")
    sol = solve_contact(con, lub)
    assert sol.converged, sol.message
    along, across = sol.grids[-1]
    assert along == 2 * across - 1  # cells follow the flow
    finer = EhlNumerics(grid=(2 * along - 1, 2 * across - 1), domain=sol.domain)
    fine = solve_contact(con, lub, finer)
    assert fine.converged, fine.message
    change = abs(fine.central_film_thickness / sol.central_film_thickness - 1.0)
    assert change < 0.03
    assert sol.discretization_error_estimate < 0.02
    # in the caller's frame the nodes lie along the flow: x at 0 and 45 degrees (|u_m| >=
    # |v_m|), y at 90 (whichever frame the solver ran in)
    shape = sol.pressure.shape  # (ny, nx)
    assert shape == ((across, along) if angle < 90.0 else (along, across))


def _compact_default(angle):
    """The defaults on the compact R_y/R_x = 10 contact at 9000 N, 6 m/s, slide-to-roll 0.13."""
    con = table1_contact(9000.0, slide_roll=0.13, angle_deg=angle)
    lub = table1_lubricant("eyring")
    sol = solve_contact(con, lub)
    assert sol.converged, sol.message
    assert sol.grids[-1] == (513, 257)
    return con, lub, sol


@pytest.mark.slow
@pytest.mark.parametrize("angle", [0.0, 45.0])
def test_compact_contact_last_refinement_below_3_percent(angle):
    # the change from 257 x 129 to the automatic 513 x 257, measured: 0 degrees 1.7%, 45
    # degrees 1.1% (square 129^2 -> 257^2: 8.9%, 11%). At 45 degrees it was 7.6% while the
    # solve left its own frame after 12 cycles for the other one, which stopped 3.7% from the
    # discrete solution on 257 x 129 (solver.CAPPED_ABOVE); to a tight tolerance in its own
    # frame the step is 2.6% (6.9953e-7 -> 7.1830e-7 m). 1025 nodes along the flow do not
    # converge at 0 and 45 degrees, so the next finer grid is not compared there.
    _con, _lub, sol = _compact_default(angle)
    assert sol.grid_change < 0.03
    assert not sol.state.get("transposed")  # the flow frame, x along the flow's main direction


@pytest.mark.slow
def test_compact_contact_at_90_degrees_below_3_percent_to_the_next_grid():
    # entrainment along the ellipse's long axis: the step from 257 x 129 to the automatic
    # 513 x 257 is itself 4.4% (4.6% between the two grids solved to 1e-6: a discretization
    # change, the estimate 1.5% is below film_accuracy), and the automatic grid is within 3% of
    # the next finer one, as for the Table 1 gear's contact above. Measured: 1025 x 257 (same
    # domain, warm-started) +0.8%; stop 20, from a solution in the other frame, 1.35%
    # (1025 x 513: 1.6%).
    con, lub, sol = _compact_default(90.0)
    finer = EhlNumerics(grid=(1025, 257), domain=sol.domain)
    start = auto.refined_start(sol, (1025, 257))
    fine = solve_contact(con, lub, finer, initial=start)
    assert fine.converged, fine.message
    change = abs(fine.central_film_thickness / sol.central_film_thickness - 1.0)
    assert change < 0.03
