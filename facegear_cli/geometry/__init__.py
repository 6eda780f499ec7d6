"""Face-gear geometry and unloaded tooth contact analysis (paper §2.2.1, Eq. 8-14).

Modules
-------
design     : :class:`FaceGearDesign`, the frozen drive geometry (tooth numbers, module, radii)
             and its derived radii and angles; :func:`face_gear_design` builds it from the
             configuration's ``gear`` section.
_kernels   : numba leaves: involute flanks of pinion and shaper, equation of meshing, the
             generated face-gear surface and its tangents, the Newton solver of the tangency
             equations (Eq. 8) with analytic Jacobian, shape operators (curvatures), and the
             singularity and top-land functions behind the limits.
limits     : Litvin's undercut (inner radius) and pointing (outer radius) limits computed on the
             generated surface, :func:`face_width_limits`, :func:`check_design`.
tca        : :func:`tca` and :class:`ContactPath`: contact path over one engagement, curvatures,
             contact ellipse and equivalent radii (Eq. 9), velocities, entrainment, sliding and
             slide-to-roll (Eq. 11-14), moment arms, contact ratio; how mesh phase maps to angle.
surfaces   : plain-numpy access to the surfaces (points, normals, generated face-gear points)
             for tests, plots and checks.
"""

from facegear_cli.geometry.design import FaceGearDesign, face_gear_design
from facegear_cli.geometry.limits import FaceWidthLimits, check_design, face_width_limits
from facegear_cli.geometry.tca import ContactPath, contact_at, tca, unit_speed_path

__all__ = [
    "FaceGearDesign",
    "face_gear_design",
    "FaceWidthLimits",
    "face_width_limits",
    "check_design",
    "tca",
    "unit_speed_path",
    "contact_at",
    "ContactPath",
]
