"""Unloaded tooth contact analysis of the pinion and the generated face gear (paper Eq. 8-14).

For each pinion angle the six tangency equations of Eq. (8) are solved by Newton's method with the
analytic Jacobian (:func:`facegear_cli.geometry._kernels.tca_newton`), with continuation along the
path. At each contact point the principal curvatures of both surfaces come from the shape operator
(Weingarten equations; the face gear's from the generated surface with the shaper angle implicit
through the equation of meshing), the contact ellipse from their sum, the equivalent radii from
Eq. (9) and the velocities from Eq. (11)-(14).

Mesh phase and tooth pairs
--------------------------
The path covers one engagement of one tooth pair, from ``engagement_start`` (the first pinion angle
at which the pair touches inside both tooth boundaries) to ``engagement_end``. The pinion's angular
pitch is ``angular_pitch = 2 pi / N_p``. At mesh phase ``phase`` (pinion angle measured from the
engagement start, taken modulo the angular pitch) the pairs in contact are those at engagement
positions ``engagement_start + phase + k * angular_pitch`` for ``k = 0, 1, ...`` while they do not
exceed ``engagement_end`` (see :meth:`ContactPath.pairs_in_contact`); ``k = 0`` is the pair that
entered last. Quantities of a pair at a position are interpolated along the path
(:meth:`ContactPath.interpolate`).

Conventions
-----------
Fixed frame as in :mod:`facegear_cli.geometry._kernels`: face-gear axis ``e_z``, pinion axis
``e_x`` through the origin, both gears turn positively about their axes, face-gear speed
``omega_g = omega_p N_p / N_g``. ``normal`` is the pinion's outward normal (the force on the face
gear acts along it). Ellipse axes: axis ``a`` is the minor axis (largest relative curvature,
the rolling direction across the profile), oriented so that the pinion's tangential velocity along
it is positive at positive pinion speed; axis ``b = normal x a`` is the major axis. Two-column
velocity arrays hold the components along ``(a, b)`` (Eq. 13). Sliding is pinion minus face gear.
Curvatures are positive where the surface is convex towards the other body; the first principal
curvature is the algebraically larger.

Eq. (13) of the paper projects ``u`` on the major axis; the rolling of a face-gear contact runs
across the profile, along the minor axis, so column 0 (``u``) is taken along the minor axis ``a``
(the EHL convention x = entrainment, R_x = R_a). The face-gear flank is twisted (its profile angle
changes across the face width), so the ellipse axes are tilted from the profile direction
(``ellipse_angle``, about 14 degrees for Table 1) and the entrainment has a component along ``b``.
With N_s - N_p = 2 the along-tooth relative curvature is small: R_b is metres, R_a millimetres.
Eq. (14) is used in the corrected form ``S = 2 (u_p - u_g) / (u_p + u_g)`` (DESIGN.md §3).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, fields, replace
from functools import lru_cache

import numpy as np
from scipy.optimize import brentq

from facegear_cli.geometry import _kernels as K
from facegear_cli.geometry.design import FaceGearDesign
from facegear_cli.geometry.limits import check_basic, face_width_limits

log = logging.getLogger(__name__)

_TOL = 1e-14  # Newton stopping test on residuals scaled by the module
_MAX_ITER = 30
_FLANKS = {"drive": 1.0, "coast": -1.0}


@dataclass(frozen=True)
class ContactPath:
    """Unloaded contact path over one tooth engagement (arrays over the pinion angle, n points).

    SI units. Velocities per unit pinion speed carry ``_per_unit_speed`` in their name; the
    values at the configured speed are the properties without it (``entrainment_velocity``,
    ``sliding_velocity``, ``pinion_surface_velocity``, ...), and :meth:`at_speed` rescales.

    Attributes
    ----------
    pinion_angle : (n,) pinion rotation angle [rad]
    face_gear_angle : (n,) face-gear rotation angle [rad]
    transmission_error : (n,) ``face_gear_angle - (N_p/N_g) pinion_angle`` [rad]
    contact_point : (n, 3) contact point in the fixed frame [m]
    pinion_radius : (n,) distance of the point from the pinion axis [m]
    pinion_axial_position : (n,) position along the pinion axis [m]
    face_gear_radius : (n,) distance from the face-gear axis (position across the face width) [m]
    normal : (n, 3) unit normal, outward from the pinion [-]
    pinion_curvatures, face_gear_curvatures : (n, 2) principal curvatures k1 >= k2 [1/m]
    pinion_principal_directions, face_gear_principal_directions : (n, 2, 3) unit directions [-]
    minor_axis, major_axis : (n, 3) ellipse axes a and b [-]
    ellipse_angle : (n,) angle of the minor-axis line from the pinion profile tangent about the
        normal, in [-pi/2, pi/2) [rad]
    radius_a, radius_b : (n,) equivalent radii along axes a and b (Eq. 9) [m]
    pinion_surface_velocity_per_unit_speed, face_gear_surface_velocity_per_unit_speed : (n, 3)
        velocities of the contact point on each body (Eq. 11) [m/s per rad/s]
    pinion_rolling_velocity_per_unit_speed, face_gear_rolling_velocity_per_unit_speed : (n, 2)
        tangential velocities projected on axes (a, b) (Eq. 12-13) [m/s per rad/s]
    entrainment_velocity_per_unit_speed, sliding_velocity_per_unit_speed : (n, 2)
        ``(u_p + u_g)/2`` and ``u_p - u_g`` along (a, b) (Eq. 14) [m/s per rad/s]
    slide_to_roll : (n, 2) ``2 (u_p - u_g)/(u_p + u_g)`` along (a, b) (Eq. 14 fixed); NaN where the
        entrainment component vanishes [-]
    pinion_normal_arm, face_gear_normal_arm : (n,) ``(r x normal) . axis`` about each axis [m]
    pinion_friction_arm, face_gear_friction_arm : (n,) ``(r x a) . axis`` about each axis [m]
    friction_direction : (n, 3) direction of the friction force on the pinion,
        ``-sliding_sign * minor_axis`` [-]
    sliding_sign : (n,) sign of the sliding velocity along a (+1 pinion faster) [-]
    solution : (n, 6) Newton unknowns (t_p, l_p, t_s, l_s, phi_s, phi_g) [-, m, -, m, rad, rad]
    residual : (n,) scaled residual of Eq. 8 at the solution [-]
    iterations : (n,) Newton iterations [-]
    converged : bool, all angles converged
    pinion_speed : configured pinion speed [rad/s]
    contact_ratio : engagement span over the angular pitch [-]
    angular_pitch : 2 pi / N_p [rad]
    engagement_start, engagement_end : pinion angles bounding the engagement [rad]
    pitch_angle : pinion angle of the pitch point (zero sliding) [rad]
    pitch_index : index of the sample nearest to the pitch point
    pitch_entrainment_velocity_per_unit_speed : magnitude of the entrainment velocity at the pitch
        point, where it is ``r_p sin(alpha)`` for pure rolling [m/s per rad/s]
    inner_radius_limit, outer_radius_limit : Litvin's limits of the design [m]
    """

    pinion_angle: np.ndarray
    face_gear_angle: np.ndarray
    transmission_error: np.ndarray
    contact_point: np.ndarray
    pinion_radius: np.ndarray
    pinion_axial_position: np.ndarray
    face_gear_radius: np.ndarray
    normal: np.ndarray
    pinion_curvatures: np.ndarray
    face_gear_curvatures: np.ndarray
    pinion_principal_directions: np.ndarray
    face_gear_principal_directions: np.ndarray
    minor_axis: np.ndarray
    major_axis: np.ndarray
    ellipse_angle: np.ndarray
    radius_a: np.ndarray
    radius_b: np.ndarray
    pinion_surface_velocity_per_unit_speed: np.ndarray
    face_gear_surface_velocity_per_unit_speed: np.ndarray
    pinion_rolling_velocity_per_unit_speed: np.ndarray
    face_gear_rolling_velocity_per_unit_speed: np.ndarray
    entrainment_velocity_per_unit_speed: np.ndarray
    sliding_velocity_per_unit_speed: np.ndarray
    slide_to_roll: np.ndarray
    pinion_normal_arm: np.ndarray
    face_gear_normal_arm: np.ndarray
    pinion_friction_arm: np.ndarray
    face_gear_friction_arm: np.ndarray
    friction_direction: np.ndarray
    sliding_sign: np.ndarray
    solution: np.ndarray
    residual: np.ndarray
    iterations: np.ndarray
    converged: bool
    pinion_speed: float
    contact_ratio: float
    angular_pitch: float
    engagement_start: float
    engagement_end: float
    pitch_angle: float
    pitch_index: int
    pitch_entrainment_velocity_per_unit_speed: float
    inner_radius_limit: float
    outer_radius_limit: float

    # -- velocities at the configured speed ---------------------------------------------------
    @property
    def pinion_surface_velocity(self) -> np.ndarray:
        """Pinion surface velocity at the configured speed (n, 3) [m/s]."""
        return self.pinion_speed * self.pinion_surface_velocity_per_unit_speed

    @property
    def face_gear_surface_velocity(self) -> np.ndarray:
        """Face-gear surface velocity at the configured speed (n, 3) [m/s]."""
        return self.pinion_speed * self.face_gear_surface_velocity_per_unit_speed

    @property
    def pinion_rolling_velocity(self) -> np.ndarray:
        """Pinion tangential velocity along (a, b) at the configured speed (n, 2) [m/s]."""
        return self.pinion_speed * self.pinion_rolling_velocity_per_unit_speed

    @property
    def face_gear_rolling_velocity(self) -> np.ndarray:
        """Face-gear tangential velocity along (a, b) at the configured speed (n, 2) [m/s]."""
        return self.pinion_speed * self.face_gear_rolling_velocity_per_unit_speed

    @property
    def entrainment_velocity(self) -> np.ndarray:
        """Entrainment velocity along (a, b) at the configured speed (n, 2) [m/s] (Eq. 14)."""
        return self.pinion_speed * self.entrainment_velocity_per_unit_speed

    @property
    def sliding_velocity(self) -> np.ndarray:
        """Sliding velocity pinion minus face gear along (a, b) at the speed (n, 2) [m/s]."""
        return self.pinion_speed * self.sliding_velocity_per_unit_speed

    @property
    def pitch_entrainment_velocity(self) -> float:
        """Magnitude of the entrainment velocity at the pitch point at the speed [m/s]."""
        return self.pinion_speed * self.pitch_entrainment_velocity_per_unit_speed

    @property
    def max_transmission_error(self) -> float:
        """Largest absolute transmission error along the path [rad]."""
        return float(np.max(np.abs(self.transmission_error)))

    # -- helpers for the LTCA -------------------------------------------------------------------
    def at_speed(self, pinion_speed: float) -> ContactPath:
        """Return the same path at another pinion speed [rad/s] (no recomputation)."""
        return replace(self, pinion_speed=float(pinion_speed))

    def pairs_in_contact(self, phase: float) -> np.ndarray:
        """Engagement positions (pinion angles on this path) of the pairs in contact [rad].

        Parameters
        ----------
        phase : float
            Mesh phase: pinion rotation since the engagement start, modulo the angular pitch [rad].
        """
        first = self.engagement_start + math.fmod(phase, self.angular_pitch)
        if first < self.engagement_start:
            first += self.angular_pitch
        count = int(math.floor((self.engagement_end - first) / self.angular_pitch + 1e-12)) + 1
        return first + self.angular_pitch * np.arange(max(count, 0))

    def interpolate(self, name: str, angles: np.ndarray) -> np.ndarray:
        """Interpolate an array attribute linearly at pinion angles on the path.

        Parameters
        ----------
        name : str
            Attribute name, e.g. ``"radius_a"`` or ``"entrainment_velocity"``.
        angles : array_like
            Pinion angles within ``[engagement_start, engagement_end]`` [rad].

        Notes
        -----
        ``sliding_sign`` and ``friction_direction`` jump at the pitch point; interpolate
        ``sliding_velocity`` and take its sign instead.
        """
        values = np.asarray(getattr(self, name), dtype=np.float64)
        angles = np.asarray(angles, dtype=np.float64)
        flat = values.reshape(values.shape[0], -1)
        out = np.empty((angles.size, flat.shape[1]))
        for j in range(flat.shape[1]):
            out[:, j] = np.interp(angles.ravel(), self.pinion_angle, flat[:, j])
        return out.reshape(angles.shape + values.shape[1:])

    def axial_section(self, angles: np.ndarray) -> dict:
        """The contact at pinion angles on the path, seen on the face-gear tooth.

        Each point and the two ellipse axes are expressed in the face gear's axial section at
        the point: ``radius`` and ``height`` (distance from the face-gear axis z and the
        coordinate along it, [m]), and the components (radial, axial) of the unit axes,
        ``major_axis`` and ``minor_axis`` (..., 2). All are invariant under the face gear's
        rotation about z, so they place the contact on the tooth itself: the path of contact
        and, with the loaded semi-axes, the bearing contact (paper Fig. 2). An ellipse of
        semi-axes a, b projects onto the section as ``centre + b cos t * major_axis + a sin t *
        minor_axis`` (the projection of its two conjugate semi-diameters).
        """
        point = self.interpolate("contact_point", angles)
        radius = np.hypot(point[..., 0], point[..., 1])
        radial = point[..., :2] / radius[..., None]

        def section(axis):
            vector = self.interpolate(axis, angles)
            out = np.stack([np.sum(vector[..., :2] * radial, axis=-1), vector[..., 2]], axis=-1)
            return out / np.linalg.norm(vector, axis=-1)[..., None]

        return {
            "radius": radius,
            "height": point[..., 2],
            "major_axis": section("major_axis"),
            "minor_axis": section("minor_axis"),
        }

    def to_summary(self) -> dict:
        """Return the ``facegear tca --json`` dictionary (DESIGN.md §5).

        ``slide_to_roll_range`` is taken along the rolling direction (the ellipse's minor axis a,
        column 0): the slide-to-roll ratio that sets the EHL traction. Along the major axis b the
        entrainment nearly vanishes near the ends of the path, so its ratio (column 1 of
        ``slide_to_roll``, in the HDF5 file) is large and not a traction measure.
        """
        s = self.slide_to_roll[:, 0]
        return {
            "contact_ratio": float(self.contact_ratio),
            "inner_radius_limit_mm": float(self.inner_radius_limit * 1e3),
            "outer_radius_limit_mm": float(self.outer_radius_limit * 1e3),
            "max_transmission_error_rad": self.max_transmission_error,
            "slide_to_roll_range": [float(np.nanmin(s)), float(np.nanmax(s))],
            "radius_a_mm_range": [
                float(self.radius_a.min() * 1e3),
                float(self.radius_a.max() * 1e3),
            ],
            "radius_b_mm_range": [
                float(self.radius_b.min() * 1e3),
                float(self.radius_b.max() * 1e3),
            ],
            "pitch_entrainment_velocity_m_s": float(self.pitch_entrainment_velocity),
        }

    def array_fields(self) -> list[str]:
        """Names of the per-angle array attributes."""
        return [f.name for f in fields(self) if isinstance(getattr(self, f.name), np.ndarray)]


# -----------------------------------------------------------------------------------------------
def _args(design: FaceGearDesign, sigma: float) -> tuple:
    return (
        design.pinion_base_radius,
        design.pinion_half_base_angle,
        design.shaper_base_radius,
        design.shaper_half_base_angle,
        sigma,
        design.shaper_offset,
        design.kappa,
    )


def _initial_guess(design: FaceGearDesign, phi_p: float, sigma: float) -> np.ndarray:
    """Starting point for Newton from the nominal kinematics (Newton does the rest).

    Shaper and face gear at the nominal ratios, both contact points on the line of action
    through the pitch point (normal angle ``beta = -sigma alpha``), on the pitch section.
    """
    alpha = design.pressure_angle
    phi_s = phi_p * design.pinion_teeth / design.shaper_teeth
    return np.array(
        [
            alpha + design.pinion_half_base_angle + sigma * phi_p,
            design.pitch_line_radius,
            alpha + design.shaper_half_base_angle + sigma * phi_s,
            design.pitch_line_radius,
            phi_s,
            phi_p * design.gear_ratio,
        ]
    )


def _solve(design: FaceGearDesign, phis: np.ndarray, x0: np.ndarray, sigma: float):
    phis = np.ascontiguousarray(phis, dtype=np.float64)
    return K.tca_path(
        phis,
        np.ascontiguousarray(x0, dtype=np.float64),
        *_args(design, sigma),
        design.module,
        _TOL,
        _MAX_ITER,
    )


def _boundaries(
    design: FaceGearDesign, phis: np.ndarray, sols: np.ndarray, sigma: float
) -> np.ndarray:
    """Signed margins (positive inside) of every tooth boundary at TCA solutions, in modules."""
    m = design.module
    rbp, rbs = design.pinion_base_radius, design.shaper_base_radius
    t_p, l_p, t_s, l_s, phi_s, phi_g = sols.T
    r_p = rbp * np.sqrt(1.0 + t_p**2)
    r_s = rbs * np.sqrt(1.0 + t_s**2)
    # contact point in the fixed frame from the pinion side
    beta = sigma * (design.pinion_half_base_angle - t_p) + phis
    y = rbp * (np.sin(beta) + sigma * t_p * np.cos(beta))
    z = rbp * (-np.cos(beta) + sigma * t_p * np.sin(beta))
    radius_g = np.hypot(l_p, y)
    sing = np.array(
        [
            K.singularity_function(
                rbs, design.shaper_half_base_angle, sigma, a, b, design.shaper_offset, design.kappa
            )
            for a, b in zip(t_s, l_s, strict=True)
        ]
    )
    sing_ref = K.singularity_function(
        rbs,
        design.shaper_half_base_angle,
        sigma,
        math.tan(design.pressure_angle),
        design.pitch_line_radius,
        design.shaper_offset,
        design.kappa,
    )
    return np.stack(
        [
            (design.pinion_tip_radius - r_p) / m,  # pinion tip
            (r_p - design.pinion_form_radius) / m,  # pinion form circle
            (design.face_gear_tip_height - z) / m,  # face-gear top land
            (design.shaper_tip_radius - r_s) / m,  # face-gear fillet (shaper tip)
            (radius_g - design.inner_radius) / m,  # face-gear inner edge
            (design.outer_radius - radius_g) / m,  # face-gear outer edge
            np.sign(sing_ref) * sing / m**2,  # regular (not undercut) surface
            rbp * t_p / m,  # pinion involute branch (t > 0)
            rbs * t_s / m,  # shaper involute branch (t > 0)
        ]
    )


def _margin(design: FaceGearDesign, phi: float, x0: np.ndarray, sigma: float) -> float:
    sols, iters, _ = _solve(design, np.array([phi]), x0, sigma)
    if iters[0] < 0:
        raise RuntimeError(f"TCA did not converge at pinion angle {phi:.6g} rad")
    return float(_boundaries(design, np.array([phi]), sols, sigma).min())


def _engagement(design: FaceGearDesign, sigma: float):
    """Find the engagement interval around the pitch point from the TCA.

    Returns start and end angles, the solution at the pitch point and a continuation solution
    just inside the start (a safe Newton start on the right branch).
    """
    pitch = design.pinion_angular_pitch
    phi0 = -sigma * math.pi / (2 * design.pinion_teeth)  # flank through the pitch point
    x_pitch, ok, _, _ = K.tca_newton(
        _initial_guess(design, phi0, sigma),
        phi0,
        *_args(design, sigma),
        design.module,
        _TOL,
        _MAX_ITER,
    )
    if not ok:
        raise RuntimeError("TCA did not converge at the pitch point")
    if _boundaries(design, np.array([phi0]), x_pitch[None, :], sigma).min() <= 0.0:
        raise ValueError("the pitch point lies outside the tooth boundaries of this design")
    ends = []
    inside = []
    for direction in (-1.0, 1.0):
        grid = phi0 + direction * np.linspace(0.0, 3.0 * pitch, 61)
        sols, iters, _ = _solve(design, grid, x_pitch, sigma)
        margins = _boundaries(design, grid, sols, sigma).min(axis=0)
        bad = np.nonzero((margins <= 0.0) | (iters < 0))[0]
        if bad.size == 0:
            raise ValueError("no end of engagement within three angular pitches")
        k = int(bad[0])
        a, b = grid[k - 1], grid[k]
        x_near = sols[k - 1]
        inside.append(x_near)
        ends.append(
            brentq(lambda p, x=x_near: _margin(design, p, x, sigma), a, b, xtol=1e-13, rtol=1e-13)
        )
    return ends[0], ends[1], x_pitch, inside[0]


def _evaluate(design: FaceGearDesign, phis: np.ndarray, sols: np.ndarray, sigma: float) -> dict:
    """Derived contact quantities (Eq. 9-14) at TCA solutions."""
    raw = K.contact_geometry_path(
        np.ascontiguousarray(sols), np.ascontiguousarray(phis), *_args(design, sigma)
    )
    x = raw[:, 0:3]
    n = raw[:, 3:6]
    e1 = raw[:, 6:9]
    e2 = raw[:, 9:12]
    s_p = raw[:, 12:15]
    s_g = raw[:, 15:18]
    v_p = raw[:, 19:22]
    v_g = raw[:, 22:25]

    def principal(s):
        mean = 0.5 * (s[:, 0] + s[:, 2])
        half = 0.5 * (s[:, 0] - s[:, 2])
        rad = np.hypot(half, s[:, 1])
        theta = 0.5 * np.arctan2(2.0 * s[:, 1], s[:, 0] - s[:, 2])
        return np.stack([mean + rad, mean - rad], axis=1), theta

    k_p, th_p = principal(s_p)
    k_g, th_g = principal(s_g)
    k_sum, th_a = principal(s_p + s_g)

    def direction(theta):
        return np.cos(theta)[:, None] * e1 + np.sin(theta)[:, None] * e2

    a_axis = direction(th_a)
    # tangential velocities (Eq. 12)
    vt_p = v_p - np.sum(v_p * n, axis=1)[:, None] * n
    vt_g = v_g - np.sum(v_g * n, axis=1)[:, None] * n
    flip = np.where(np.sum(vt_p * a_axis, axis=1) < 0.0, -1.0, 1.0)
    a_axis = a_axis * flip[:, None]
    th_a = np.where(flip < 0.0, th_a + np.pi, th_a)
    b_axis = np.cross(n, a_axis)
    # Eq. (9): angles between each body's first principal direction and the minor axis
    al_p = th_p - th_a
    al_g = th_g - th_a
    c_p, s_p2 = np.cos(al_p) ** 2, np.sin(al_p) ** 2
    c_g, s_g2 = np.cos(al_g) ** 2, np.sin(al_g) ** 2
    radius_a = 1.0 / (k_p[:, 0] * c_p + k_p[:, 1] * s_p2 + k_g[:, 0] * c_g + k_g[:, 1] * s_g2)
    radius_b = 1.0 / (k_p[:, 0] * s_p2 + k_p[:, 1] * c_p + k_g[:, 0] * s_g2 + k_g[:, 1] * c_g)
    # Eq. (13)-(14)
    roll_p = np.stack([np.sum(vt_p * a_axis, 1), np.sum(vt_p * b_axis, 1)], axis=1)
    roll_g = np.stack([np.sum(vt_g * a_axis, 1), np.sum(vt_g * b_axis, 1)], axis=1)
    entrain = 0.5 * (roll_p + roll_g)
    sliding = roll_p - roll_g
    scale = np.abs(roll_p[:, :1]) + np.abs(roll_g[:, :1])
    with np.errstate(invalid="ignore", divide="ignore"):
        s2r = np.where(np.abs(entrain) > 1e-12 * scale, sliding / entrain, np.nan)
    ex = np.array([1.0, 0.0, 0.0])
    ez = np.array([0.0, 0.0, 1.0])
    sliding_sign = np.sign(sliding[:, 0])
    return {
        "contact_point": x,
        "normal": n,
        "pinion_radius": np.hypot(x[:, 1], x[:, 2]),
        "pinion_axial_position": x[:, 0].copy(),
        "face_gear_radius": np.hypot(x[:, 0], x[:, 1]),
        "pinion_curvatures": k_p,
        "face_gear_curvatures": k_g,
        "pinion_principal_directions": np.stack(
            [direction(th_p), direction(th_p + np.pi / 2)], axis=1
        ),
        "face_gear_principal_directions": np.stack(
            [direction(th_g), direction(th_g + np.pi / 2)], axis=1
        ),
        "minor_axis": a_axis,
        "major_axis": b_axis,
        "ellipse_angle": np.mod(th_a + 0.5 * np.pi, np.pi) - 0.5 * np.pi,
        "radius_a": radius_a,
        "radius_b": radius_b,
        "relative_curvatures": k_sum,
        "face_gear_shape_asymmetry": raw[:, 18],
        "pinion_surface_velocity_per_unit_speed": v_p,
        "face_gear_surface_velocity_per_unit_speed": v_g,
        "pinion_rolling_velocity_per_unit_speed": roll_p,
        "face_gear_rolling_velocity_per_unit_speed": roll_g,
        "entrainment_velocity_per_unit_speed": entrain,
        "sliding_velocity_per_unit_speed": sliding,
        "slide_to_roll": s2r,
        "pinion_normal_arm": np.cross(x, n) @ ex,
        "face_gear_normal_arm": np.cross(x, n) @ ez,
        "pinion_friction_arm": np.cross(x, a_axis) @ ex,
        "face_gear_friction_arm": np.cross(x, a_axis) @ ez,
        "friction_direction": -sliding_sign[:, None] * a_axis,
        "sliding_sign": sliding_sign,
    }


def _sigma(flank: str) -> float:
    try:
        return _FLANKS[flank]
    except KeyError:
        raise ValueError(f"flank = {flank!r} must be 'drive' or 'coast'") from None


def contact_at(
    design: FaceGearDesign, pinion_angles, x0: np.ndarray | None = None, *, flank: str = "drive"
) -> dict:
    """Solve Eq. (8) and evaluate Eq. (9)-(14) at given pinion angles (no engagement search).

    Returns a dict with the same per-angle keys as :class:`ContactPath` plus ``solution``,
    ``iterations`` and ``residual`` (velocities per unit pinion speed).
    """
    check_basic(design)
    sigma = _sigma(flank)
    phis = np.atleast_1d(np.asarray(pinion_angles, dtype=np.float64))
    if x0 is None:
        x0 = _initial_guess(design, float(phis[0]), sigma)
    sols, iters, resid = _solve(design, phis, x0, sigma)
    out = _evaluate(design, phis, sols, sigma)
    out.update(
        solution=sols,
        iterations=iters,
        residual=resid,
        pinion_angle=phis,
        face_gear_angle=sols[:, 5].copy(),
        transmission_error=sols[:, 5] - design.gear_ratio * phis,
    )
    return out


def tca(
    design: FaceGearDesign, *, pinion_speed: float, n_angles: int = 200, flank: str = "drive"
) -> ContactPath:
    """Run the unloaded tooth contact analysis over one full tooth engagement.

    Parameters
    ----------
    design : FaceGearDesign
        Drive geometry.
    pinion_speed : float
        Configured pinion speed [rad/s] (velocities are also kept per unit speed).
    n_angles : int
        Number of pinion angles from engagement start to end (inclusive).
    flank : {"drive", "coast"}
        Pinion flank in contact: ``drive`` (pinion drives, contact from pinion root to tip) or
        ``coast`` (the mirror flank; with the pinion still turning positively the contact runs
        from pinion tip to root, as when the face gear drives).

    Returns
    -------
    ContactPath
        Contact path over the engagement (paper Eq. 8-14).
    """
    if n_angles < 3:
        raise ValueError(f"n_angles = {n_angles} must be at least 3")
    check_basic(design)
    sigma = _sigma(flank)
    limits = face_width_limits(design)
    start, end, x_pitch, x_inside = _engagement(design, sigma)
    phis = np.linspace(start, end, n_angles)
    # the continuation of the engagement search ends one small step inside the start
    x_start, _, _, _ = K.tca_newton(
        x_inside, start, *_args(design, sigma), design.module, _TOL, _MAX_ITER
    )
    data = contact_at(design, phis, x_start, flank=flank)
    converged = bool(np.all(data["iterations"] >= 0))
    if not converged:
        log.warning(
            "TCA did not converge at %d of %d angles", int(np.sum(data["iterations"] < 0)), n_angles
        )

    # pitch point: zero sliding along the rolling direction, bracketed on the path
    sliding = data["sliding_velocity_per_unit_speed"][:, 0]
    negative = sliding < 0.0
    change = np.nonzero(negative[:-1] != negative[1:])[0]
    if change.size != 1:
        raise RuntimeError(f"sliding changes sign {change.size} times along the path, not once")
    k = int(change[0])
    x_near = data["solution"][k]

    def sliding_at(phi: float) -> float:
        point = contact_at(design, [phi], x_near, flank=flank)
        return float(point["sliding_velocity_per_unit_speed"][0, 0])

    pitch_angle = brentq(sliding_at, phis[k], phis[k + 1], xtol=1e-15, rtol=1e-15)
    at_pitch = contact_at(design, [pitch_angle], x_near, flank=flank)
    pitch_index = int(np.argmin(np.abs(phis - pitch_angle)))
    data.pop("relative_curvatures")
    data.pop("face_gear_shape_asymmetry")
    return ContactPath(
        **data,
        converged=converged,
        pinion_speed=float(pinion_speed),
        contact_ratio=float((end - start) / design.pinion_angular_pitch),
        angular_pitch=design.pinion_angular_pitch,
        engagement_start=float(start),
        engagement_end=float(end),
        pitch_angle=float(pitch_angle),
        pitch_index=pitch_index,
        pitch_entrainment_velocity_per_unit_speed=float(
            np.hypot(*at_pitch["entrainment_velocity_per_unit_speed"][0])
        ),
        inner_radius_limit=limits.inner_radius_limit,
        outer_radius_limit=limits.outer_radius_limit,
    )


@lru_cache(maxsize=32)
def unit_speed_path(design: FaceGearDesign) -> ContactPath:
    """:func:`tca` of ``design`` at unit pinion speed, once per design and process.

    The one TCA the configuration check, the analytic cycle's contact ratio and the LTCA share
    (each took its own cached copy); a path at another speed is ``.at_speed(omega)``.
    """
    return tca(design, pinion_speed=1.0)


__all__ = ["ContactPath", "tca", "contact_at", "unit_speed_path"]
