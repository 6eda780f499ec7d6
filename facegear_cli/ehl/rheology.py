"""Lubricant constitutive laws: viscosity (Roelands Eq. 18, Barus), density (Dowson-Higginson
Eq. 19, incompressible) and the Ree-Eyring generalized-Reynolds coefficients of Yang & Wen.

All functions take pressure [Pa] and temperature [K] arrays (any shape, broadcast) and return SI
arrays of the same shape, so a thermal model can call them per node and per film layer.

.. [1] C. J. A. Roelands, Correlational aspects of the viscosity-temperature-pressure
       relationship of lubricating oils, 1966.
.. [2] D. Dowson, G. R. Higginson, Elasto-hydrodynamic lubrication, 1966.
.. [3] P. Yang, S. Wen, A generalized Reynolds equation for non-Newtonian thermal
       elastohydrodynamic lubrication, ASME J. Tribol. 112 (1990) 631-636.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from . import _kernels
from .model import Lubricant

ROELANDS_PRESSURE = 5.1e-9  # A2 of Eq. 18 [1/Pa]
ROELANDS_VISCOSITY = 9.67  # ln(eta) offset of Eq. 18 [-]
ROELANDS_TEMPERATURE = 138.0  # [K]
DH_C1 = 0.6e-9  # Eq. 19 [1/Pa]
DH_C2 = 1.7e-9  # Eq. 19 [1/Pa]
DH_C3 = 0.00065  # Eq. 19 [1/K]


def viscosity(lub: Lubricant, pressure, temperature=None, *, factor=None) -> np.ndarray:
    """Evaluate the viscosity eta(p, T) (paper Eq. 18 for Roelands).

    Parameters
    ----------
    lub : Lubricant
    pressure : array_like
        Pressure [Pa] (negative values are treated as zero).
    temperature : array_like or None
        Temperature [K]; None means the ambient temperature.
    factor : array_like, optional
        :func:`temperature_factor` of the temperature, in place of ``temperature`` (a film
        whose temperature stays fixed while its pressure is solved computes it once).

    Returns
    -------
    numpy.ndarray
        Viscosity [Pa s].
    """
    p = np.maximum(np.asarray(pressure, dtype=np.float64), 0.0)
    if factor is None and temperature is not None:
        factor = temperature_factor(lub, temperature)
    if lub.viscosity_model == "barus":
        eta = lub.viscosity * np.exp(lub.pressure_viscosity * p)
        return eta if factor is None else eta * factor
    a1, z0, _s0 = _roelands_constants(lub)
    term = (1.0 + ROELANDS_PRESSURE * p) ** z0
    if factor is not None:
        term = term * factor
    return lub.viscosity * np.exp(a1 * (term - 1.0))


def temperature_factor(lub: Lubricant, temperature) -> np.ndarray:
    """The temperature's part of Eq. 18, which multiplies its pressure part [-].

    Roelands: ln(eta/eta0) = A1 [-1 + (1 + A2 p)^z0 F], F = ((T - 138)/(T0 - 138))^-S0;
    Barus: eta = eta0 exp(alpha p) F, F = exp(-beta (T - T0)). 1 at the ambient temperature.
    """
    t = np.asarray(temperature, dtype=np.float64)
    t0 = lub.ambient_temperature
    if lub.viscosity_model == "barus":
        return np.exp(-lub.temperature_viscosity * (t - t0))
    _a1, _z0, s0 = _roelands_constants(lub)
    return ((t - ROELANDS_TEMPERATURE) / (t0 - ROELANDS_TEMPERATURE)) ** (-s0)


def _roelands_constants(lub: Lubricant) -> tuple[float, float, float]:
    """A1, z0 and S0 of Eq. 18 from eta0, alpha and beta at the ambient temperature."""
    a1 = math.log(lub.viscosity) + ROELANDS_VISCOSITY
    z0 = lub.pressure_viscosity / (ROELANDS_PRESSURE * a1)
    s0 = lub.temperature_viscosity * (lub.ambient_temperature - ROELANDS_TEMPERATURE) / a1
    return a1, z0, s0


def viscosity_temperature_slope(lub: Lubricant, pressure, temperature, eta=None) -> np.ndarray:
    """Return -d ln(eta)/dT at (p, T) [1/K] (>= 0; Eq. 18 for Roelands, beta for Barus).

    Roelands: ln eta = ln eta0 + A1 [-1 + (1 + A2 p)^z0 ((T - 138)/(T0 - 138))^-S0], so
    -d ln eta/dT = S0 (ln(eta/eta0) + A1) / (T - 138).

    Parameters
    ----------
    lub : Lubricant
    pressure, temperature : array_like
        Pressure [Pa] (negative values are treated as zero) and temperature [K].
    eta : array_like, optional
        The viscosity at (p, T) when the caller has it (:func:`viscosity`).
    """
    t = np.asarray(temperature, dtype=np.float64)
    if lub.viscosity_model == "barus":
        return np.broadcast_to(lub.temperature_viscosity, np.broadcast(pressure, t).shape)
    a1, _z0, s0 = _roelands_constants(lub)
    if eta is None:
        eta = viscosity(lub, pressure, t)
    ln_ratio = np.log(eta / lub.viscosity)
    return s0 * (ln_ratio + a1) / (t - ROELANDS_TEMPERATURE)


def density(lub: Lubricant, pressure, temperature=None) -> np.ndarray:
    """Evaluate the density rho(p, T) (paper Eq. 19 for Dowson-Higginson).

    Parameters
    ----------
    lub : Lubricant
    pressure : array_like
        Pressure [Pa] (negative values are treated as zero).
    temperature : array_like or None
        Temperature [K]; None means the ambient temperature.

    Returns
    -------
    numpy.ndarray
        Density [kg/m^3].
    """
    p = np.maximum(np.asarray(pressure, dtype=np.float64), 0.0)
    if lub.density_model == "incompressible":
        return np.full_like(p, lub.density)
    rho = 1.0 + DH_C1 * p / (1.0 + DH_C2 * p)
    if temperature is not None:
        rho = rho - DH_C3 * (np.asarray(temperature, dtype=np.float64) - lub.ambient_temperature)
    return lub.density * rho


@functools.lru_cache(maxsize=32)
def film_quadrature(kind: str, points: int):
    """Return the points z/h across the film and their weights (summing to 1).

    ``"simpson"``: ``points`` equally spaced layers from surface 1 (z = 0) to surface 2
    (z = h), composite Simpson weights (``points`` odd), as the thermal film's temperature
    layers. ``"gauss"``: Gauss-Legendre points (``numpy.polynomial.legendre.leggauss``), exact
    for polynomials of degree 2 ``points`` - 1; for a film whose viscosity and density do not
    vary across it (isothermal), where the Ree-Eyring integrands are smooth in z.
    """
    if kind == "simpson":
        z = np.linspace(0.0, 1.0, points)
        w = _kernels.simpson_weights(points) / (3.0 * (points - 1))
    elif kind == "gauss":
        x, w = np.polynomial.legendre.leggauss(points)
        z, w = 0.5 * (x + 1.0), 0.5 * w
    else:
        raise ValueError(f"quadrature = {kind!r}: must be 'simpson' or 'gauss'")
    z.flags.writeable = False  # cached: shared by every call
    w.flags.writeable = False
    return z, w


def eyring_film_coefficients(
    viscosity_layers,
    density_layers,
    film,
    grad_x,
    grad_y,
    velocity_1,
    velocity_2,
    eyring_stress: float,
    shear_guess=None,
    tangent: bool = False,
    quadrature: str = "simpson",
):
    """Compute the Yang-Wen equivalent coefficients of a Ree-Eyring film.

    With tau(z) = tau_1 + z grad p (tau_1 the shear stress on surface 1 at z = 0) and the
    effective viscosity eta* = eta (tau_e/tau_0) / sinh(tau_e/tau_0), tau_e = |tau|, the surface
    stress tau_1 satisfies u_2 - u_1 = int_0^h tau/eta* dz per direction. Then the flux is
    q = -(rho/eta)_e h^3/12 grad p + q* h with (rho/eta)_e = 12 (eta_e rho'_e/eta'_e - rho''_e)
    and q* = rho_e u_1 + (u_2 - u_1) eta_e rho'_e (Yang & Wen [3]; q* = rho* u of paper Eq. 15).

    Parameters
    ----------
    viscosity_layers, density_layers : numpy.ndarray
        Low-shear viscosity [Pa s] and density [kg/m^3] at the nz points of ``quadrature``
        across the film, shape (nz, ny, nx) (point 0 nearest body 1).
    film : numpy.ndarray
        Film thickness h, shape (ny, nx) [m].
    grad_x, grad_y : numpy.ndarray
        Pressure gradient, shape (ny, nx) [Pa/m].
    velocity_1, velocity_2 : tuple of float
        Surface velocities (u, v) of body 1 and body 2 [m/s].
    eyring_stress : float
        tau_0 [Pa]; ``inf`` gives the Newtonian coefficients.
    shear_guess : numpy.ndarray or None
        Starting surface stresses (2, ny, nx) [Pa] (warm start of the per-node Newton solve).
    tangent : bool
        Return the same flux split with a Poiseuille coefficient between the secant Yang-Wen
        (rho/eta)_e and the tangent one (for the solver's linearization; see
        ``_kernels.eyring_coefficients``).
    quadrature : {"simpson", "gauss"}
        Points across the film (:func:`film_quadrature`): equally spaced layers (nz odd) or
        Gauss-Legendre points (only for properties uniform across the film: the density is
        integrated between the points by the trapezoid rule).

    Returns
    -------
    rho_over_eta, flux_x, flux_y : numpy.ndarray
        (rho/eta)_e [kg s/m^4... i.e. (kg/m^3)/(Pa s)], q*_x and q*_y [kg/(m^2 s)].
    shear_1 : numpy.ndarray
        Surface stress on body 1 side of the film, shape (2, ny, nx) [Pa].
    """
    eta = np.ascontiguousarray(viscosity_layers, dtype=np.float64)
    rho = np.ascontiguousarray(density_layers, dtype=np.float64)
    h = np.ascontiguousarray(film, dtype=np.float64)
    gx = np.ascontiguousarray(grad_x, dtype=np.float64)
    gy = np.ascontiguousarray(grad_y, dtype=np.float64)
    shape = h.shape
    rho_eta = np.empty(shape)
    qx = np.empty(shape)
    qy = np.empty(shape)
    if shear_guess is None:
        tau = np.full((2,) + shape, np.nan)
    else:
        tau = np.array(shear_guess, dtype=np.float64, copy=True)
    zq, wq = film_quadrature(quadrature, eta.shape[0])
    _kernels.eyring_coefficients(
        eta,
        rho,
        h,
        gx,
        gy,
        float(velocity_1[0]),
        float(velocity_1[1]),
        float(velocity_2[0]),
        float(velocity_2[1]),
        float(eyring_stress),
        zq,
        wq,
        tau,
        rho_eta,
        qx,
        qy,
        bool(tangent),
    )
    return rho_eta, qx, qy, tau
