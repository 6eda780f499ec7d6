"""Accuracy of the EHL solver's default numerics (issue 15); prints one JSON line per table.

``--defaults`` (the default when no table is named): the central film of the default settings
(``EhlNumerics()``: domain from the Moes parameters, flow-following grid refined until the
discretization-error estimate is below 2%) against a converged reference, over circular
contacts M = 10-1000, L = 0-20 and elliptical ones up to R_y/R_x = 300 at EHL loads (entrainment
along the minor axis, Barus, incompressible, Newtonian; tests/ehl/conftest.py ``moes_contact``). The
reference is the same discrete problem on a domain with a 1.5x longer inlet and side extent,
Richardson-extrapolated from the grid the defaults ended on and the next finer one (tight
tolerance): H_ref = H_h + (H_h - H_2h)/3; where the defaults ended on 513 nodes along the flow,
from that grid and the next coarser one. Target: |error| <= 3%.

``--oblique``: the Table 1 contact (configs/contact.yaml: the gear's own contact, R_y/R_x =
200) and the compact R_y/R_x = 10 contact (15/150 mm, 9000 N, p_H = 2.5 GPa), slide-to-roll
0.13, entrainment at 0, 45 and 90 degrees off the minor axis: the change of the central film
in the last refinement step of the defaults (from the previous grid of the family to the one
they ended on, 3x the estimate) and from their grid to the next finer one (same domain,
warm-started; beyond the family's 513 nodes along the flow 1025 along and as many across as
before, with its converged flag: on the compact contact only 90 degrees converges there); next
to the change from 129^2 to 257^2 on square cells (same domain). Target: < 3%.

``--thermal``: the thermal robustness table of tests/ehl/test_thermal_sliding.py in full
(2, 6, 10 kN x slide-to-roll -1.5 ... 1.5 at 8 m/s on 65^2 and 129^2): converged, outer
iterations, friction, largest film temperature rise and its bound.

Run from the repository root: ``python scripts/validate_ehl_defaults.py [--defaults]
[--oblique] [--thermal]`` (tens of minutes each).
"""

from __future__ import annotations

import json
import platform
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from facegear_cli.ehl import EhlNumerics, auto, solve_contact  # noqa: E402
from tests.ehl.conftest import (  # noqa: E402
    moes_contact,
    surface_velocities,
    table1_contact,
    table1_gear_contact,
    table1_lubricant,
)
from tests.ehl.test_defaults import extrapolated_reference  # noqa: E402
from tests.ehl.test_thermal_sliding import film_rise_bound  # noqa: E402


def _platform() -> dict:
    return {"python": sys.version.split()[0], "machine": platform.machine()}


def _reference(con, lub, sol):
    """Richardson-extrapolated central film on the longer domain (module docstring), at most
    513 nodes along the flow (1025 costs minutes), and whether both of its solutions converged."""
    film, solutions = extrapolated_reference(con, lub, sol, max_along=513, max_cycles=100)
    return film, all(s.converged for s in solutions)


def defaults_table() -> dict:
    points = []
    cases = [(M, L, 1.0) for M in (10, 20, 50, 100, 200, 500, 1000) for L in (0, 2, 5, 10, 20)]
    # ellipses (entrainment along the minor axis) at loads where the film stays EHL (the
    # Table 1 gear contacts: R_y/R_x = 160-430 at M ~ 3000): M = 20 at R_y/R_x >= 100 has a
    # film 20-100x the Hertzian approach, wants an inlet of 80-200 semi-axes and is flagged
    cases += [(M, L, 10.0) for M, L in ((20, 10), (200, 10), (1000, 5))]
    cases += [(M, L, 100.0) for M, L in ((200, 10), (1000, 5), (3000, 10))]
    cases += [(M, L, 300.0) for M, L in ((1000, 10), (3000, 10), (3000, 20))]
    for M, L, ratio in cases:
        con, lub, _ = moes_contact(float(M), float(L), ratio=ratio)
        t = time.perf_counter()
        sol = solve_contact(con, lub, EhlNumerics(max_cycles=60))
        runtime = time.perf_counter() - t
        ref, ref_ok = _reference(con, lub, sol)
        points.append(
            {
                "M": M,
                "L": L,
                "ratio": ratio,
                "grid": list(sol.grids[-1]),
                "grids_tried": len(sol.grids),
                "domain": [round(v, 3) for v in sol.domain],
                "error": round(sol.central_film_thickness / ref - 1.0, 4),
                "estimate": round(sol.discretization_error_estimate, 4),
                "converged": sol.converged,
                "starved_inlet_flagged": "starves" in sol.message,
                "reference_converged": ref_ok,
                "work_units": round(sol.work_units, 1),
                "runtime_s": round(runtime, 2),
            }
        )
        print(json.dumps(points[-1]), file=sys.stderr, flush=True)
    worst = float(max(abs(p["error"]) for p in points))
    return {
        "validation": "ehl_default_numerics",
        "target": 0.03,
        "within_target": int(sum(abs(p["error"]) <= 0.03 for p in points)),
        "points_total": len(points),
        "worst_error": worst,
        "points": points,
    }


def oblique_table() -> dict:
    lub = table1_lubricant("eyring")
    contacts = {
        "table1_gear_contact": lambda a: table1_gear_contact(
            9000.0, *surface_velocities(6.24, 0.13, a)
        ),
        "compact_ry_rx_10": lambda a: table1_contact(9000.0, slide_roll=0.13, angle_deg=a),
    }
    points = []
    for name, make in contacts.items():
        for angle in (0.0, 45.0, 90.0):
            con = make(angle)
            t = time.perf_counter()
            sol = solve_contact(con, lub)
            runtime = time.perf_counter() - t
            along, across = sol.grids[-1]
            # the next finer grid (same domain; beyond the family's 513 along the flow, 1025
            # along and as many across), warm-started from the automatic solution
            shape = (2 * along - 1, 2 * across - 1) if along < 513 else (2 * along - 1, across)
            start = auto.refined_start(sol, shape)
            finer = EhlNumerics(grid=shape, domain=sol.domain)
            fine = solve_contact(con, lub, finer, initial=start)
            change_next = abs(fine.central_film_thickness / sol.central_film_thickness - 1.0)
            square = [
                solve_contact(con, lub, EhlNumerics(grid=n, domain=sol.domain, tolerance=1e-5))
                for n in (129, 257)
            ]
            h = [s.central_film_thickness for s in square]
            points.append(
                {
                    "contact": name,
                    "angle_deg": angle,
                    "grid": [along, across],
                    "estimate": round(sol.discretization_error_estimate, 4),
                    "change_last_refinement": round(3.0 * sol.discretization_error_estimate, 4),
                    "next_grid": list(shape),
                    "change_to_next_grid": round(change_next, 4),
                    "next_grid_converged": fine.converged,
                    "square_change_129_257": round(abs(h[1] / h[0] - 1.0), 4),
                    "converged": sol.converged,
                    "runtime_s": round(runtime, 2),
                }
            )
            print(json.dumps(points[-1]), file=sys.stderr, flush=True)
    return {"validation": "ehl_oblique_grid_change", "target": 0.03, "points": points}


def thermal_table() -> dict:
    lub = table1_lubricant("eyring")
    points = []
    for grid in (65, 129):
        for load in (2000.0, 6000.0, 10000.0):
            for srr in (-1.5, -1.2, -0.8, -0.4, -0.1, 0.0, 0.1, 0.4, 0.8, 1.2, 1.5):
                con = table1_contact(load, speed=8.0, slide_roll=srr)
                t = time.perf_counter()
                sol = solve_contact(con, lub, EhlNumerics(grid=grid, thermal=True))
                points.append(
                    {
                        "grid": grid,
                        "load_n": load,
                        "slide_roll": srr,
                        "converged": sol.converged,
                        "thermal_iterations": sol.thermal_iterations,
                        "friction": round(sol.friction_coefficient, 5),
                        "max_rise_k": round(sol.max_temperature_rise, 1),
                        "rise_bound_k": round(film_rise_bound(con, lub, sol), 1),
                        "runtime_s": round(time.perf_counter() - t, 2),
                    }
                )
                print(json.dumps(points[-1]), file=sys.stderr, flush=True)
    return {
        "validation": "ehl_thermal_high_sliding",
        "converged": int(sum(p["converged"] for p in points)),
        "points_total": len(points),
        "points": points,
    }


def main() -> None:
    args = set(sys.argv[1:]) or {"--defaults"}
    for flag, table in (
        ("--defaults", defaults_table),
        ("--oblique", oblique_table),
        ("--thermal", thermal_table),
    ):
        if flag in args:
            t = time.perf_counter()
            out = table()
            out["runtime_s"] = round(time.perf_counter() - t, 1)
            out["platform"] = _platform()
            print(json.dumps(out), flush=True)


if __name__ == "__main__":
    main()
