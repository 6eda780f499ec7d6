"""Dry frictionless elastic point contact solved numerically (the LTCA's ``hertz`` local model).

The pressure on a grid around the contact and the rigid-body approach follow from the
complementarity of gap and pressure, solved by the conjugate-gradient method of Polonsky & Keer
(1999) with the elastic deformation of paper Eq. 17 by DC-FFT
(:class:`facegear_cli.ehl.deformation.DeformationOperator`, the operator of the EHL solver).
Hertz's closed form sizes the grid only (the box spans ``extent`` Hertz semi-axes each way); the
tests compare the result with it (Johnson 1985, §3.4).

.. [1] I. A. Polonsky, L. M. Keer, A numerical method for solving rough contact problems based on
       the multi-level multi-summation and conjugate gradient techniques, Wear 231 (1999)
       206-219.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from facegear_cli.ehl.deformation import DeformationOperator
from facegear_cli.ehl.hertz import hertz_scaling

__all__ = ["DryContactSolution", "solve_dry_contact"]


@dataclass(frozen=True)
class DryContactSolution:
    """Numerical dry contact: approach, contact size and pressure field (SI).

    ``approach`` is the rigid-body approach of distant points of the two half-spaces [m];
    ``semi_axes`` the half-extents (along x, along y) of the pressurized region, from the
    outermost loaded nodes of the centre lines with p^2 extrapolated linearly in the squared
    coordinate to zero (exact for the semi-elliptical profile) [m]; ``pressure`` (ny, nx) on the
    nodes ``x``, ``y`` [Pa]; ``residual`` the last relative pressure change of the iteration.
    """

    approach: float
    max_pressure: float
    semi_axes: tuple[float, float]
    x: np.ndarray
    y: np.ndarray
    pressure: np.ndarray
    converged: bool
    iterations: int
    residual: float

    def at_load_ratio(self, ratio: float) -> DryContactSolution:
        """The solution of the same contact under ``ratio`` times the load, by similarity.

        Hertz's solution is self-similar in the load: with s = ratio^(1/3) the semi-axes, the
        peak pressure and the coordinates scale with s, the approach with s^2 (Johnson 1985,
        §4.2). The discrete problem of :func:`solve_dry_contact` is self-similar as
        well, since its box spans a fixed number of Hertz semi-axes: the initial pressure
        scales with s, gap and deformation with s^2, and every conjugate-gradient step of
        Polonsky & Keer with them, so a direct solve at the new load repeats the same
        iterates scaled, to rounding (tested). The map build solves one dry contact per
        column of loads and scales it.
        """
        if not ratio > 0.0:
            raise ValueError(f"ratio = {ratio!r}: must be > 0")
        s = ratio ** (1.0 / 3.0)
        return DryContactSolution(
            approach=self.approach * s * s,
            max_pressure=self.max_pressure * s,
            semi_axes=(self.semi_axes[0] * s, self.semi_axes[1] * s),
            x=self.x * s,
            y=self.y * s,
            pressure=self.pressure * s,
            converged=self.converged,
            iterations=self.iterations,
            residual=self.residual,
        )


def _extent(coord: np.ndarray, profile: np.ndarray) -> float:
    """Half-extent of the loaded part of a centre line (p^2 linear in coord^2 at its edge)."""
    loaded = np.flatnonzero(profile > 0.0)
    if loaded.size == 0:
        return 0.0
    extents = []
    for last, inner in ((loaded[-1], loaded[-1] - 1), (loaded[0], loaded[0] + 1)):
        r1, r0 = abs(coord[last]), abs(coord[inner])
        p1, p0 = profile[last] ** 2, profile[inner] ** 2
        if p0 > p1 and r1 > r0:
            extents.append(math.sqrt(r1**2 + p1 * (r1**2 - r0**2) / (p0 - p1)))
        else:
            extents.append(r1)
    return 0.5 * (extents[0] + extents[1])


def solve_dry_contact(
    load: float,
    radius_x: float,
    radius_y: float,
    reduced_modulus: float,
    *,
    grid: int = 65,
    extent: float = 1.25,
    tolerance: float = 1e-8,
    max_iterations: int = 2000,
) -> DryContactSolution:
    """Solve the dry contact of the gap x^2/(2 R_x) + y^2/(2 R_y) under a normal load.

    Parameters
    ----------
    load : float
        Normal load [N].
    radius_x, radius_y : float
        Equivalent radii along x and y (paper Eq. 9) [m].
    reduced_modulus : float
        E' = 2 / ((1 - nu1^2)/E1 + (1 - nu2^2)/E2) (paper Eq. 10) [Pa].
    grid : int
        Nodes per side of the box [-].
    extent : float
        Half-width of the box in Hertz semi-axes [-].
    tolerance : float
        Stop when the relative change of the pressure (sum |dp| / sum p) falls below it [-].
    max_iterations : int
        Conjugate-gradient iterations at most.

    Returns
    -------
    DryContactSolution
    """
    if not (load > 0.0 and radius_x > 0.0 and radius_y > 0.0 and reduced_modulus > 0.0):
        raise ValueError(
            f"load = {load!r}, radii = ({radius_x!r}, {radius_y!r}), modulus = "
            f"{reduced_modulus!r}: all must be > 0"
        )
    size = hertz_scaling(load, radius_x, radius_y, reduced_modulus)
    x = np.linspace(-extent * size.a, extent * size.a, grid)
    y = np.linspace(-extent * size.b, extent * size.b, grid)
    dx, dy = x[1] - x[0], y[1] - y[0]
    area = dx * dy
    operator = DeformationOperator(grid, grid, dx, dy)
    scale = 2.0 / (math.pi * reduced_modulus)
    rigid = x[None, :] ** 2 / (2.0 * radius_x) + y[:, None] ** 2 / (2.0 * radius_y)
    p = np.full((grid, grid), load / (grid * grid * area))
    t = np.zeros_like(p)
    g_norm_old = 1.0
    conjugate = False
    residual = math.inf
    iterations = 0
    converged = False
    for it in range(1, max_iterations + 1):
        iterations = it
        gap = scale * operator(p) + rigid
        contact = p > 0.0
        gap -= gap[contact].mean()
        g_norm = float(np.sum(gap[contact] ** 2))
        t = np.where(contact, gap + (g_norm / g_norm_old if conjugate else 0.0) * t, 0.0)
        g_norm_old = g_norm
        r = scale * operator(t)
        r -= r[contact].mean()
        denominator = float(np.sum(r[contact] * t[contact]))
        if denominator <= 0.0:
            break
        tau = float(np.sum(gap[contact] * t[contact])) / denominator
        previous = p.copy()
        p = np.where(contact, p - tau * t, 0.0)
        p = np.maximum(p, 0.0)
        overlap = (p <= 0.0) & (gap < 0.0)
        if overlap.any():
            conjugate = False
            p[overlap] -= tau * gap[overlap]
        else:
            conjugate = True
        p *= load / (p.sum() * area)
        residual = float(np.sum(np.abs(p - previous)) / np.sum(p))
        if residual < tolerance:
            converged = True
            break
    deformed = scale * operator(p) + rigid
    approach = float(deformed[p > 0.0].mean())
    j, i = grid // 2, grid // 2
    semi_axes = (_extent(x, p[j, :]), _extent(y, p[:, i]))
    return DryContactSolution(
        approach=approach,
        max_pressure=float(p.max()),
        semi_axes=semi_axes,
        x=x,
        y=y,
        pressure=p,
        converged=converged,
        iterations=iterations,
        residual=residual,
    )
