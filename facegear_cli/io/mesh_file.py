"""HDF5 file of one LTCA (``facegear mesh -o``, DESIGN.md §5).

The file is a valid ``mesh.source: file`` table (:func:`facegear_cli.io.mesh_table.read_mesh_table`
reads it back): ``phase`` (n_phase,) with ``units = "1"``, ``stiffness_n_per_m`` (n_phase,) and
per pair (n_phase, n_pairs) ``friction_coefficient``, ``load_sharing``, ``friction_sign``,
``pinion_arm_m``, ``face_gear_arm_m``. Diagnostics per phase: ``mesh_force_n`` (the requested
force), ``effective_force_n`` (the force shared, after the zero-force rule), ``deflection_m``
(the common deflection C), ``sharing_converged``; per phase and pair: ``converged``,
``pair_load_n``, the deflection parts ``deflection_global_pinion_m``,
``deflection_global_face_gear_m``, ``deflection_local_m`` (elastic approach to the tooth
centrelines), ``deflection_thermal_m`` (Eq. 25, both teeth),
``deflection_film_m`` (minus the central film), ``deflection_separation_m`` (unloaded, from the
TCA), ``semi_axis_a_m``, ``semi_axis_b_m``, ``edge_contact``, ``loaded_length_m``,
``temperature_rise_pinion_k``, ``temperature_rise_face_gear_k``, ``in_contact``,
``map_converged``, ``engagement_position_rad``. ``phase`` and ``pair`` (1..n_pairs) are
dimension scales. The root carries the provenance attributes and the ``facegear mesh --json``
summary (nested values as JSON text). Written to a temporary file and renamed into place.
"""

from __future__ import annotations

import json

import h5py
import numpy as np

from facegear_cli.io._hdf5 import dimension_scale
from facegear_cli.io.files import atomic_output

__all__ = ["write_mesh_result"]


def write_mesh_result(
    path, result, summary: dict, attrs: dict, section: dict | None = None
) -> None:
    """Write an :class:`facegear_cli.ltca.LtcaResult` with its summary to HDF5 atomically.

    Parameters
    ----------
    path : str or os.PathLike
        Output file.
    result : LtcaResult
    summary : dict
        The ``facegear mesh --json`` summary (stored as root attributes).
    attrs : dict
        Provenance root attributes (software, version, created, config, ...).
    section : dict, optional
        Each pair's contact on the face-gear tooth,
        :meth:`facegear_cli.geometry.ContactPath.axial_section` at ``result.positions``:
        written as ``contact_radius_m``, ``contact_height_m`` and the (radial, axial)
        components of the ellipse axes, ``major_axis_section`` and ``minor_axis_section``
        (n_phase, n_pairs, 2), which ``facegear plot --kind contact`` draws.
    """
    with atomic_output(path) as tmp, h5py.File(tmp, "w") as f:
        for key, value in attrs.items():
            f.attrs[key] = value
        for key, value in summary.items():
            if isinstance(value, dict | list):
                value = json.dumps(value)
            f.attrs[key] = "null" if value is None else value
        _write(f, result, section)


def _write(f, result, section: dict | None) -> None:
    cycle = result.cycle
    n_pairs = cycle.n_pairs
    phase = dimension_scale(
        f, "phase", np.asarray(cycle.phase), "1", long_name="fraction of a mesh period"
    )
    pair = dimension_scale(
        f,
        "pair",
        np.arange(1, n_pairs + 1),
        "1",
        long_name="tooth pair: k + 1 for the pair that entered k mesh periods ago",
    )

    def per_phase(name, data, units, description):
        d = f.create_dataset(name, data=np.asarray(data))
        d.attrs["units"] = units
        d.attrs["description"] = description
        d.dims[0].attach_scale(phase)

    def per_pair(name, data, units, description):
        d = f.create_dataset(name, data=np.asarray(data))
        d.attrs["units"] = units
        d.attrs["description"] = description
        d.dims[0].attach_scale(phase)
        d.dims[1].attach_scale(pair)

    per_phase("stiffness_n_per_m", cycle.stiffness, "N/m", "mesh stiffness k_m (Eq. 30)")
    per_pair("friction_coefficient", cycle.friction_coefficient, "1", "mu_n (Eq. 23)")
    per_pair("load_sharing", cycle.load_sharing, "1", "xi_n = F_n / F_m")
    per_pair("friction_sign", cycle.friction_sign, "1", "friction on the pinion along t")
    per_pair("pinion_arm_m", cycle.pinion_arm, "m", "friction arm about the pinion axis")
    per_pair("face_gear_arm_m", cycle.face_gear_arm, "m", "friction arm about the face-gear axis")
    per_phase("mesh_force_n", result.mesh_force, "N", "requested mesh force")
    per_phase(
        "effective_force_n", result.effective_force, "N", "mesh force shared, max(|F|, F_floor)"
    )
    per_phase("deflection_m", result.deflection, "m", "common deflection C (Eq. 28)")
    per_phase(
        "sharing_converged",
        result.phase_converged.astype(np.uint8),
        "1",
        "load sharing converged and every loaded pair's map entries converged",
    )
    per_pair("pair_load_n", result.pair_load, "N", "pair load F_n")
    descriptions = {
        "global_pinion": "global deflection of the pinion tooth (centreline)",
        "global_face_gear": "global deflection of the face-gear tooth (centreline)",
        "local": "local elastic approach of the surfaces to the tooth centrelines",
        "thermal": "thermal profile deformation of both teeth (Eq. 25)",
        "film": "minus the central film (Eq. 26)",
        "separation": "unloaded separation from the TCA transmission error",
    }
    for name, text in descriptions.items():
        per_pair(f"deflection_{name}_m", result.parts[name], "m", text)
    per_pair("semi_axis_a_m", result.semi_axes[..., 0], "m", "contact semi-axis across the tooth")
    per_pair("semi_axis_b_m", result.semi_axes[..., 1], "m", "contact semi-axis along the tooth")
    per_pair(
        "edge_contact",
        result.edge_contact.astype(np.uint8),
        "1",
        "ellipse clipped at a tooth boundary (face end, top land, fillet start, pinion tip)",
    )
    per_pair("loaded_length_m", result.loaded_length, "m", "major axis inside both teeth")
    per_pair(
        "temperature_rise_pinion_k",
        result.temperature_rise[..., 0],
        "K",
        "surface flash temperature",
    )
    per_pair(
        "temperature_rise_face_gear_k",
        result.temperature_rise[..., 1],
        "K",
        "surface flash temperature",
    )
    per_pair("in_contact", result.in_contact.astype(np.uint8), "1", "pair in contact (TCA)")
    per_pair("map_converged", result.map_converged.astype(np.uint8), "1", "map entries converged")
    per_pair(
        "converged",
        (result.phase_converged[:, None] & result.map_converged).astype(np.uint8),
        "1",
        "the pair's sharing and its map entries converged",
    )
    per_pair("engagement_position_rad", result.positions, "rad", "pinion angle on the TCA path")
    if section is None:
        return
    per_pair("contact_radius_m", section["radius"], "m", "contact point: face-gear radius")
    per_pair("contact_height_m", section["height"], "m", "contact point: along the face-gear axis")
    for axis, what in (("major", "b, along the tooth"), ("minor", "a, across the tooth")):
        per_pair(
            f"{axis}_axis_section",
            section[f"{axis}_axis"],
            "1",
            f"ellipse axis {what}: (radial, axial) components in the face gear's axial section",
        )
