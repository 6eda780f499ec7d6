"""From a validated configuration to the SI objects of each stage.

This is where the YAML's units end: every function takes a :class:`FacegearConfig` and returns
the frozen inputs of one stage (face-gear design, dynamic model, run settings, mesh cycle).

Masses and inertias not given in ``blank`` follow from the blank geometry and the density:
the pinion as a cylinder of its pitch radius over the face width (minus the bore), the face gear
as a disc from its bore to the outer tooth radius, of the blank thickness. Both are rigid disks
as in the paper's §2.1.
"""

from __future__ import annotations

import dataclasses
import math
from functools import lru_cache

from facegear_cli.config import FacegearConfig

__all__ = [
    "face_gear_design",
    "blank_properties",
    "gear_model",
    "run_settings",
    "mesh_frequency",
    "mesh_cycle",
    "contact_ratio",
    "ltca_problem",
]

MM = 1e-3
UM = 1e-6


def face_gear_design(config: FacegearConfig):
    """The geometry stage's input: :class:`facegear_cli.geometry.FaceGearDesign` in SI.

    Kept here for the callers of this module; the construction lives with the geometry
    (:func:`facegear_cli.geometry.face_gear_design`).
    """
    from facegear_cli.geometry.design import face_gear_design as design_of

    return design_of(config)


def pitch_radii(config: FacegearConfig) -> tuple[float, float]:
    """Pitch radius of the pinion and of the face gear (m N / 2) [m]."""
    g = config.gear
    return 0.5 * g.module_mm * MM * g.pinion_teeth, 0.5 * g.module_mm * MM * g.face_gear_teeth


def blank_properties(config: FacegearConfig) -> tuple[float, float, float, float]:
    """Masses [kg] and polar inertias [kg m^2] of pinion and face gear."""
    b, rho = config.blank, config.material.density_kg_m3
    r_p, _ = pitch_radii(config)
    r_bore_p = b.pinion_bore_radius_mm * MM
    width = config.gear.face_width * MM
    m_p = rho * math.pi * (r_p**2 - r_bore_p**2) * width
    i_p = 0.5 * m_p * (r_p**2 + r_bore_p**2)
    r_out = config.gear.outer_radius_mm * MM
    r_bore_g = b.face_gear_bore_radius_mm * MM
    thickness = b.face_gear_thickness_mm * MM
    m_g = rho * math.pi * (r_out**2 - r_bore_g**2) * thickness
    i_g = 0.5 * m_g * (r_out**2 + r_bore_g**2)
    return (
        b.pinion_mass_kg or m_p,
        b.face_gear_mass_kg or m_g,
        b.pinion_inertia_kg_m2 or i_p,
        b.face_gear_inertia_kg_m2 or i_g,
    )


def mesh_frequency(config: FacegearConfig) -> float:
    """Tooth mesh frequency f_m = n_p / 60 * N_p [Hz]."""
    return config.operating.pinion_speed_rpm / 60.0 * config.gear.pinion_teeth


def run_settings(config: FacegearConfig):
    """Time-integration settings of the dynamics stage."""
    from facegear_cli.dynamics import RunSettings

    d = config.dynamics
    return RunSettings(
        mesh_frequency=mesh_frequency(config),
        steps_per_period=d.steps_per_period,
        transient_periods=d.transient_periods,
        recorded_periods=d.recorded_periods,
        samples_per_period=d.samples_per_period,
    )


def gear_model(config: FacegearConfig, mean_stiffness: float):
    """The 6-DOF model of paper Eq. 5 in SI, with damping ratios turned into coefficients.

    The LOA radii are the base radii of pinion and face gear (r_p cos α and R_g cos α with R_g
    = m N_g / 2), so that rigid rotation gives equal LOA displacements (w_p = w_g): the paper's
    ``R cos γ`` torque arms of Eq. 5 with γ the pressure angle.
    """
    from facegear_cli.dynamics import GearModel, damping_coefficient, equivalent_mesh_mass

    alpha = math.radians(config.gear.pressure_angle_deg)
    r_p, r_g = pitch_radii(config)
    m_p, m_g, i_p, i_g = blank_properties(config)
    kp = config.supports.pinion.stiffness_yz
    kg = config.supports.face_gear.stiffness_yz
    zp, zg = config.supports.pinion.damping_ratio, config.supports.face_gear.damping_ratio
    d = config.dynamics
    b = d.half_backlash_um * UM
    model = GearModel(
        pinion_mass=m_p,
        face_gear_mass=m_g,
        pinion_inertia=i_p,
        face_gear_inertia=i_g,
        pinion_base_radius=r_p * math.cos(alpha),
        face_gear_radius=r_g * math.cos(alpha),
        line_of_action_angle=alpha,
        support_stiffness=(kp[0], kp[1], kg[0], kg[1]),
        support_damping=(
            damping_coefficient(zp, kp[0], m_p),
            damping_coefficient(zp, kp[1], m_p),
            damping_coefficient(zg, kg[0], m_g),
            damping_coefficient(zg, kg[1], m_g),
        ),
        mesh_damping=0.0,
        half_backlash=b,
        characteristic_length=(d.characteristic_length_um or d.half_backlash_um) * UM,
        input_torque=config.operating.input_torque_nm,
        transmission_error_amplitude=d.transmission_error_um * UM,
        transmission_error_harmonics=tuple(d.transmission_error_harmonics),
    )
    c_m = damping_coefficient(d.mesh_damping_ratio, mean_stiffness, equivalent_mesh_mass(model))
    return dataclasses.replace(model, mesh_damping=c_m)


def contact_ratio(config: FacegearConfig) -> float:
    """Contact ratio: the configured one, else the TCA's (cached per design)."""
    if config.mesh.contact_ratio is not None:
        return config.mesh.contact_ratio
    from facegear_cli.geometry import unit_speed_path

    return float(unit_speed_path(face_gear_design(config)).contact_ratio)


@lru_cache(maxsize=8)
def _read_table(path: str):
    from facegear_cli.io.mesh_table import read_mesh_table

    return read_mesh_table(path)


_LTCA_PROBLEMS: dict = {}


def ltca_problem(config: FacegearConfig):
    """The configuration's LTCA problem, reused within a process for equal LTCA inputs.

    The EHL maps come from the cache (``$FACEGEAR_CACHE`` or the user cache), where the sweep's
    parent process put them before fanning out (:func:`facegear_cli.sweep.runner.prepare_mesh`).
    """
    from facegear_cli.ltca import ltca_problem as build_problem
    from facegear_cli.ltca.problem import problem_key

    key = problem_key(config)
    problem = _LTCA_PROBLEMS.get(key)
    if problem is None:
        if len(_LTCA_PROBLEMS) >= 4:
            _LTCA_PROBLEMS.pop(next(iter(_LTCA_PROBLEMS)))
        problem = _LTCA_PROBLEMS[key] = build_problem(config)
    return problem


def mesh_cycle(config: FacegearConfig):
    """The mesh cycle of ``mesh.source``: analytic stand-in, the user's table, or the LTCA
    under (thermal) EHL at the static mesh force."""
    from facegear_cli.dynamics import analytic_mesh_cycle

    mesh = config.mesh
    if mesh.source == "file":
        return _read_table(mesh.file)
    if mesh.source == "ltca":
        problem = ltca_problem(config)
        return problem.solve(problem.static_force).cycle
    alpha = math.radians(config.gear.pressure_angle_deg)
    r_p, r_g = pitch_radii(config)
    return analytic_mesh_cycle(
        mean_stiffness=mesh.mean_stiffness_n_per_m,
        stiffness_ratio=mesh.stiffness_ratio,
        contact_ratio=contact_ratio(config),
        friction_coefficient=mesh.friction_coefficient,
        pinion_base_radius=r_p * math.cos(alpha),
        face_gear_radius=r_g * math.cos(alpha),
        pressure_angle=alpha,
        n_phase=mesh.phase_points,
        pinion_teeth=config.gear.pinion_teeth,
    )


def solid(material):
    """An EHL body from a material section."""
    from facegear_cli.ehl import Solid

    return Solid(
        youngs_modulus=material.youngs_modulus_pa,
        poisson_ratio=material.poisson_ratio,
        density=material.density_kg_m3,
        specific_heat=material.specific_heat_j_per_kg_k,
        thermal_conductivity=material.thermal_conductivity_w_per_m_k,
    )


def lubricant(section):
    """The EHL lubricant from a lubricant section (ambient temperature in kelvin)."""
    from facegear_cli.ehl import Lubricant

    return Lubricant(
        viscosity=section.viscosity_pa_s,
        pressure_viscosity=section.pressure_viscosity_1_per_pa,
        density=section.density_kg_m3,
        specific_heat=section.specific_heat_j_per_kg_k,
        thermal_conductivity=section.thermal_conductivity_w_per_m_k,
        temperature_viscosity=section.temperature_viscosity_1_per_k,
        eyring_stress=section.eyring_stress_pa,
        ambient_temperature=section.ambient_temperature_c + 273.15,
        viscosity_model=section.viscosity_model,
        density_model=section.density_model,
        rheology=section.rheology,
    )


def ehl_inputs(config):
    """(contact, lubricant, numerics) of ``solve_contact`` from a :class:`ContactConfig`."""
    from facegear_cli.ehl import Contact, EhlNumerics

    c, n = config.contact, config.numerics
    contact = Contact(
        load=c.load_n,
        radius_x=c.radius_x_mm * MM,
        radius_y=c.radius_y_mm * MM,
        velocity_1=tuple(c.velocity_1_m_s),
        velocity_2=tuple(c.velocity_2_m_s),
        body_1=solid(config.body_1),
        body_2=solid(config.body_2),
    )
    options = {"thermal": n.thermal, "film_accuracy": n.film_accuracy}
    for name in ("grid", "domain", "levels", "tolerance"):
        value = getattr(n, name)
        if value is not None:  # None: the solver's automatic choice (or its default)
            options[name] = tuple(value) if isinstance(value, (tuple, list)) else value
    return contact, lubricant(config.lubricant), EhlNumerics(**options)
