"""Loaded tooth contact analysis under thermal EHL (paper §2.3, Eq. 24-30; DESIGN.md §3).

Modules
-------
problem         : :func:`ltca_problem` (TCA path, global compliance, EHL maps and the pairs'
                  deflection laws of a configuration) and :meth:`LtcaProblem.solve` (load
                  sharing at a mesh force, the mesh cycle of Eq. 30 with friction, per-pair
                  diagnostics); how the local and the global part meet at the tooth centreline.
sharing         : deflection laws of the pairs as splines in ln F and the load sharing of
                  Eq. 28-29 (Newton on the common deflection, started from the dry solution).
maps            : EHL response maps over contact position, pair load and speed: specification
                  and key, parallel build with warm starts, self-check, smart-variable
                  interpolation; the one rule for the grid and domain of their EHL solves.
cache           : on-disk cache of the maps (platformdirs, ``FACEGEAR_CACHE``, ``--cache``),
                  atomic writes, verified reads.
dry             : numerical dry contact (Polonsky-Keer conjugate gradients on the DC-FFT
                  deformation): the ``hertz`` local model and the Newton start.
spur            : spur tooth by the potential-energy method on the rack-generated profile
                  (involute + trochoid fillet, Sainsot fillet foundation);
                  :func:`spur_mesh_stiffness`, the spur-pair TVMS of the literature.
face_gear_tooth : sections of the generated face-gear tooth along the radius (shaper envelope
                  and tip-corner trace) and their slice compliance on the web.
coupling        : coupling of neighbouring slices (tooth strip in series with its foundation).
compliance      : :func:`global_compliance`, the global compliance of both teeth along the
                  TCA path under the ellipse's semi-elliptic load, clipped at the tooth ends.
_kernels        : numba kernels: spline evaluation, pair deflection, load sharing, Boussinesq
                  displacement below a contact.
"""

from facegear_cli.ltca.compliance import global_compliance
from facegear_cli.ltca.maps import LtcaError
from facegear_cli.ltca.problem import LtcaProblem, LtcaResult, ltca_problem
from facegear_cli.ltca.spur import spur_mesh_stiffness

__all__: list[str] = [
    "LtcaError",
    "LtcaProblem",
    "LtcaResult",
    "global_compliance",
    "ltca_problem",
    "spur_mesh_stiffness",
]
