"""LTCA of the paper's Table 1 drive (maps of the default resolution on 33^2, 64 phases).

Kind 3 (published values): mean mesh stiffness against ISO 6336-1 method B. Kind 2
(invariants and limits): load balance, single-contact sharing, deflection parts, stiffness
rising with load, the zero-force rule, the MeshCycle conventions against the analytic cycle
at the pitch point, and the thermal profile deformation of Eq. 25 against a hand calculation.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from facegear_cli.dynamics import MeshCycle, analytic_mesh_cycle
from facegear_cli.ltca.problem import FORCE_FLOOR

from .conftest import small_config


def test_mean_stiffness_within_iso_magnitude(ehl_problem):
    # ISO 6336-1 method B for the spur equivalent of Table 1 (standard rack): c_gamma_alpha
    # ~ 20 N/(mm um) over b = 25 mm, ~4.9e8 N/m (DESIGN.md §3). A face gear in point contact is
    # softer locally (Liu, Zhu & Gou 2023), and ISO's value is a band for spur gears: issue 12
    # asks for +-35%.
    result = ehl_problem.solve(ehl_problem.static_force)
    mean = float(np.mean(result.stiffness))
    assert mean == pytest.approx(4.9e8, rel=0.35)
    assert result.converged


def test_loads_balance_and_single_contact_carries_all(ehl_problem):
    f = ehl_problem.static_force
    result = ehl_problem.solve(f)
    np.testing.assert_allclose(result.pair_load.sum(axis=1), f, rtol=1e-9)  # Eq. 29
    single = result.in_contact.sum(axis=1) == 1
    assert single.any() and (~single).any()
    np.testing.assert_array_equal(result.cycle.load_sharing[single].max(axis=1), 1.0)
    double = ~single
    assert np.all(result.cycle.load_sharing[double] > 0.2)  # both pairs carry in double contact


def test_deflection_parts_sum_to_the_common_deflection(ehl_problem):
    # Eq. 24 + 26 + 28: global (both teeth) + local + film + thermal + separation = C for every
    # loaded pair
    result = ehl_problem.solve(ehl_problem.static_force)
    total = sum(result.parts[name] for name in result.parts)
    loaded = result.loaded
    c = np.broadcast_to(result.deflection[:, None], loaded.shape)
    np.testing.assert_allclose(total[loaded], c[loaded], rtol=1e-8)
    assert np.all(result.parts["film"][loaded] < 0.0)  # the film holds the teeth apart
    assert np.all(result.parts["local"][loaded] > 0.0)
    assert np.all(result.parts["global_pinion"][loaded] > 0.0)
    assert np.all(result.parts["global_face_gear"][loaded] > 0.0)


def test_local_part_is_measured_to_the_tooth_centrelines(ehl_problem):
    # the local part is the EHL elastic approach less the half-space displacement at the two
    # centreline depths (problem module docstring): below the half-space approach, above zero
    result = ehl_problem.solve(ehl_problem.static_force)
    loaded = result.loaded
    interp_map = ehl_problem.response_map
    from facegear_cli.ltca.maps import MapInterpolant

    interp = MapInterpolant(interp_map)
    values = interp.values(result.positions[loaded], result.pair_load[loaded], ehl_problem.speed)
    elastic = values["elastic_approach"]
    local = result.parts["local"][loaded]
    assert np.all(local < elastic)
    assert np.all(local > 0.3 * elastic)


def test_stiffness_rises_with_load(ehl_problem):
    # Liu, Zhu & Gou (Mech. Mach. Theory 182, 2023): the point-contact mesh stiffness grows
    # with load (Hertzian local law F^(2/3), ellipse spreading over the face)
    f = ehl_problem.static_force
    means = [float(np.mean(ehl_problem.solve(s * f).stiffness)) for s in (0.5, 1.0, 2.0)]
    assert means[0] < means[1] < means[2]


def test_per_phase_force_and_the_zero_force_rule(ehl_problem):
    # one force per phase (the coupled loop's input); where |F| < F_floor the mesh is taken at
    # F_floor (problem module docstring): positive, finite stiffness
    problem = ehl_problem
    f = problem.static_force
    force = f * (1.0 + 0.5 * np.sin(2 * np.pi * problem.phase))
    force[::8] = 0.0
    force[1] = -f  # back-side force: the drive flank at |F|
    result = problem.solve(force)
    floor = FORCE_FLOOR * f
    np.testing.assert_allclose(result.pair_load.sum(axis=1), np.maximum(np.abs(force), floor))
    assert np.all(np.isfinite(result.stiffness)) and np.all(result.stiffness > 0)
    assert result.force_floored[::8].all() and not result.force_floored[2]
    at_floor = problem.solve(floor)
    np.testing.assert_allclose(result.stiffness[::8], at_floor.stiffness[::8], rtol=1e-9)
    np.testing.assert_allclose(result.stiffness[1], problem.solve(f).stiffness[1], rtol=1e-9)
    with pytest.raises(ValueError, match="one per phase"):
        problem.solve(np.ones(problem.n_phase + 1))


def test_cycle_passes_mesh_cycle_checks(ehl_problem):
    cycle = ehl_problem.solve(ehl_problem.static_force).cycle
    again = MeshCycle(**{f.name: getattr(cycle, f.name) for f in dataclasses.fields(MeshCycle)})
    assert again.n_phase == 64 and again.n_pairs == 2
    assert set(np.unique(cycle.friction_sign)) <= {-1.0, 0.0, 1.0}
    assert np.all(cycle.friction_coefficient[cycle.load_sharing > 0] > 0.0)
    np.testing.assert_array_equal(cycle.friction_coefficient[cycle.load_sharing == 0], 0.0)


def test_friction_conventions_match_the_analytic_cycle(ehl_problem, table1_config):
    # analytic_mesh_cycle (dynamics/mesh_cycle.py) reads the path on the LOA of a spur rack:
    # sign +1 before the pitch point, -1 after; arms r_bp tan(alpha) and R_g tan(alpha) at the
    # pitch point. The TCA's arms are (r x a) . axis of the tilted minor axis a (ellipse angle
    # ~14 degrees): within 6% of the nominal ones.
    problem = ehl_problem
    path = problem.path
    design = problem.compliance.design
    alpha = design.pressure_angle
    pitch = path.pitch_angle
    r_bp = design.pinion_base_radius
    r_g = design.pitch_line_radius * math.cos(alpha)
    analytic = analytic_mesh_cycle(
        mean_stiffness=4.9e8,
        stiffness_ratio=1.5,
        contact_ratio=path.contact_ratio,
        friction_coefficient=0.05,
        pinion_base_radius=r_bp,
        face_gear_radius=r_g,
        pressure_angle=alpha,
        n_phase=64,
        pinion_teeth=design.pinion_teeth,
    )
    assert path.interpolate("pinion_friction_arm", pitch) == pytest.approx(
        r_bp * math.tan(alpha), rel=0.06
    )
    assert path.interpolate("face_gear_friction_arm", pitch) == pytest.approx(
        r_g * math.tan(alpha), rel=0.06
    )
    cycle = problem.solve(problem.static_force).cycle
    before = (problem.positions < pitch - 1e-3) & (cycle.load_sharing > 0)
    after = (problem.positions > pitch + 1e-3) & (cycle.load_sharing > 0)
    np.testing.assert_array_equal(cycle.friction_sign[before], 1.0)
    np.testing.assert_array_equal(cycle.friction_sign[after], -1.0)
    # the analytic cycle has the same signs at its start (approach) and end (recess)
    assert analytic.friction_sign[0, 0] == 1.0 and analytic.friction_sign[0, 1] == -1.0
    assert np.all(cycle.pinion_arm[cycle.load_sharing > 0] > 0)
    assert np.all(cycle.face_gear_arm[cycle.load_sharing > 0] > 0)
    # arms grow along the path on the pinion (contact climbs the flank), as analytically
    assert cycle.pinion_arm[0, 1] > cycle.pinion_arm[0, 0]
    assert analytic.pinion_arm[0, 1] > analytic.pinion_arm[0, 0]


def test_edge_contact_is_flagged_and_clipped(ehl_problem):
    # the Table 1 ellipse (2b ~ 21 mm at 9.6 kN on a 25 mm face) reaches the tooth ends
    result = ehl_problem.solve(ehl_problem.static_force)
    loaded = result.loaded
    assert result.edge_contact[loaded].any()
    b = result.semi_axes[..., 1][loaded]
    length = result.loaded_length[loaded]
    assert np.all(length <= 2 * b * (1 + 1e-9))
    assert np.all(length[result.edge_contact[loaded]] < 2 * b[result.edge_contact[loaded]])


def test_dry_model_uses_the_configured_friction(hertz_problem):
    result = hertz_problem.solve(hertz_problem.static_force)
    mu = result.cycle.friction_coefficient[result.loaded]
    np.testing.assert_allclose(mu, hertz_problem.config.mesh.friction_coefficient)
    np.testing.assert_array_equal(result.parts["film"], 0.0)
    np.testing.assert_array_equal(result.parts["thermal"], 0.0)


def test_film_stiffens_the_mesh_against_dry_contact(ehl_problem, hertz_problem):
    # at 3000 rpm the central film (~1 um) takes up part of the approach: the EHL mesh is
    # stiffer than the dry one, by about h_c / C (a few percent)
    wet = ehl_problem.solve(ehl_problem.static_force)
    dry = hertz_problem.solve(hertz_problem.static_force)
    ratio = np.mean(wet.stiffness) / np.mean(dry.stiffness)
    film = -np.mean(np.sum(wet.cycle.load_sharing * wet.parts["film"], axis=1))
    assert 1.0 < ratio < 1.0 + 3.0 * film / np.mean(wet.deflection)


def test_thermal_profile_deformation_matches_a_hand_calculation(ehl_problem, tmp_path):
    # Eq. 25 with given surface temperature rises (a map with the thermal key whose rises are
    # set to 20 K on the pinion and 10 K on the face gear). To first order in lambda dT it is
    # -lambda dT (l/2 - r_b (inv alpha_k - inv alpha_n)) per tooth (ehl.thermal docstring):
    # the heated teeth thicken and lower the deflection. The second-order denominator term is
    # ~2e-5 relative: tolerance 1e-3.
    from facegear_cli.ltca import ltca_problem
    from facegear_cli.ltca.cache import map_file, write_map
    from facegear_cli.ltca.problem import map_spec

    config = small_config(local_contact="thermal-ehl")
    spec = map_spec(config)
    rmap = ehl_problem.response_map
    fields = dict(rmap.fields)
    fields["temperature_rise_pinion"] = np.full_like(fields["temperature_rise_pinion"], 20.0)
    fields["temperature_rise_face_gear"] = np.full_like(fields["temperature_rise_face_gear"], 10.0)
    synthetic = dataclasses.replace(
        rmap, key=spec.key(), local_contact="thermal-ehl", fields=fields
    )
    write_map(map_file(spec.key(), tmp_path), synthetic)
    problem = ltca_problem(config, cache_dir=tmp_path, compliance=ehl_problem.compliance)
    assert problem.cache_status == "hit"
    result = problem.solve(problem.static_force)
    lam = config.material.thermal_expansion_1_per_k
    alpha_n = spec.design.pressure_angle

    def inv(a):
        return math.tan(a) - a

    single = np.flatnonzero(result.in_contact.sum(axis=1) == 1)
    for p in single[:: max(1, single.size // 4)]:
        geo = problem.compliance.tooth_geometry(np.array([result.positions[p, 0]]))
        expected = 0.0
        for rise, body in ((20.0, "pinion"), (10.0, "face_gear")):
            half = float(getattr(geo, f"{body}_thickness")[0]) / 2.0
            rb = float(getattr(geo, f"{body}_base_radius")[0])
            ak = float(getattr(geo, f"{body}_pressure_angle")[0])
            expected += -lam * rise * (half - rb * (inv(ak) - inv(alpha_n)))
        assert result.parts["thermal"][p, 0] == pytest.approx(expected, rel=1e-3)
        assert -2e-6 < expected < -0.2e-6  # lambda dT l/2: 0.3-0.8 um for 6-9 mm teeth
    # the heated mesh deflects less and is stiffer than the isothermal one at equal films
    iso = ehl_problem.solve(ehl_problem.static_force)
    assert np.all(result.deflection < iso.deflection)


def _thick_film(problem, factor: float = 40.0):
    """The problem with its film ``factor`` times thicker (ln h shifted in the deflection laws)."""
    coefficients = dict(problem.curves.coefficients)
    log_film = coefficients["log_film"].copy()
    log_film[3] += math.log(factor)  # constant term of every interval: h -> factor h
    coefficients["log_film"] = log_film
    return dataclasses.replace(
        problem, curves=dataclasses.replace(problem.curves, coefficients=coefficients)
    )


def test_tangent_stiffness_where_the_film_outweighs_the_deflection(ehl_problem):
    # zero-force rule, second branch (problem module docstring): a film thicker than the
    # elastic deflection at F_floor makes C(F_floor) <= 0 and the secant meaningless; the
    # tangent dF/dC is taken there, positive and finite. A film 40x thicker than Table 1's
    # makes it happen.
    thick = _thick_film(ehl_problem)
    result = thick.solve(0.0)
    assert np.all(result.deflection <= 0.0) and result.tangent_stiffness.all()
    assert np.all(np.isfinite(result.stiffness)) and np.all(result.stiffness > 0.0)
    # the tangent stiffness is the inverse slope of C(F_m): a central difference agrees, at a
    # force whose pair loads lie inside the map (outside, the continuation levels off within an
    # e-fold of load, and a difference across the map's end mixes the two)
    f = 4.0 * FORCE_FLOOR * ehl_problem.static_force
    mid = thick.solve(f)
    assert mid.tangent_stiffness.all()
    up, down = thick.solve(1.01 * f), thick.solve(0.99 * f)
    slope = (up.deflection - down.deflection) / (0.02 * f)
    lightest = ehl_problem.response_map.loads[0]
    inside = np.ones(mid.phase.size, dtype=bool)
    for r in (mid, up, down):  # no pair entering or at the map's lightest load
        inside &= np.all((r.pair_load == 0) | (r.pair_load > 1.1 * lightest), axis=1)
        inside &= np.all((r.pair_load > 0) == (mid.pair_load > 0), axis=1)
    assert inside.sum() > 20  # a third of the 64 phases at least (28 measured)
    np.testing.assert_allclose(mid.stiffness[inside], 1.0 / slope[inside], rtol=0.01)


@pytest.mark.parametrize("film_factor", [1.0, 40.0])
def test_stiffness_is_continuous_in_the_force_at_the_floor(ehl_problem, film_factor):
    # The coupled loop is a fixed point of the phase forces, and an impacting orbit takes the
    # force of a phase through zero, so through F_floor: the stiffness must not jump there.
    # Below the floor the mesh is the one at F_floor (the zero-force rule); just above, the
    # single pair carries F > F_floor inside the map. The tangent at F_floor is the map's slope
    # from inside; the constant continuation below the map has zero slope and gave a tangent
    # 21 % stiffer at F_floor than just above it (measured at 8000 rpm in the coupled map).
    problem = _thick_film(ehl_problem, film_factor)
    floor = FORCE_FLOOR * problem.static_force
    below, above = problem.solve(floor * (1.0 - 1e-9)), problem.solve(floor * (1.0 + 1e-7))
    single = problem.in_contact.sum(axis=1) == 1
    assert single.any() and (film_factor == 1.0 or below.tangent_stiffness[single].all())
    np.testing.assert_allclose(below.stiffness, above.stiffness, rtol=1e-5)
