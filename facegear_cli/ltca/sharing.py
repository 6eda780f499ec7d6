"""Load sharing of the pairs in contact (paper Eq. 28-29) on per-pair deflection curves.

Each pair in contact at a mesh phase has a deflection law (its total deflection, Eq. 24 and 28,
as a function of its own load)::

    D_n(F) = F g_n(x) + F^(2/3) e_n(x) - h_n(x) + F^(1/2) t_n(x) + s_n,   x = ln F

with ``g`` the global compliance of both teeth (linear in load for a given contact ellipse; the
ellipse grows with the load, hence g(x)), ``F^(2/3) e`` the local elastic approach of the
surfaces to the tooth centrelines, ``h`` the central film (Eq. 26), ``F^(1/2) t`` the thermal
profile deformation of both teeth (Eq. 25; the flash temperature grows about as F^(1/2)) and
``s`` the unloaded separation of the pair from the TCA.
The curves are cubic splines in ``x`` through the values at the loads of the EHL maps; beyond
them ``g``, ``e``, ``ln h`` and ``t`` leave the map with their end slopes and level off within
one e-fold of load (``_kernels.TAIL``): below the lightest load the local approach tends to
Hertz's F^(2/3) and the film to a constant, so that ``D_n(0) = s_n - h_n(-inf)`` and a pair
takes up load from that deflection on. The continuation is C1, so ``dD_n/dF`` (the tangent
stiffness, and Newton's slope) has no jump where a load crosses the map's end; a constant
continuation's did, and made the mesh stiffness of the coupled loop jump as a phase force
crossed the LTCA's floor.

Compatibility (Eq. 28): every loaded pair has the same deflection C; equilibrium (Eq. 29): the
loads sum to the mesh force. :func:`share_load` solves both per phase by a safeguarded Newton
iteration on C (``_kernels.share_loads``); pairs whose deflection at zero load reaches C carry
nothing. The iteration starts from the solution with the dry (Hertz) local law, as the paper
starts from Hertz loads (§2.3.2).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from facegear_cli.ltca import _kernels

__all__ = ["DeflectionCurves", "SharingSolution", "deflection_curves", "share_load"]

FILM_FLOOR = 1e-30  # [m] film of a dry contact (ln of it is finite)
CURVES = ("global", "elastic", "log_film", "thermal")


@dataclass(frozen=True)
class DeflectionCurves:
    """Deflection laws of the pairs at each phase, as spline coefficients for the kernels.

    Attributes
    ----------
    log_loads : (n_load,) breakpoints ln F [ln N]
    coefficients : dict name -> (4, n_load - 1, n_phase * n_pairs) for the names of CURVES
    separation : (n_phase, n_pairs) unloaded separation [m]
    active : (n_phase, n_pairs) float, 1 for a pair in contact (geometrically)
    """

    log_loads: np.ndarray
    coefficients: dict
    separation: np.ndarray
    active: np.ndarray

    @property
    def shape(self) -> tuple[int, int]:
        return self.active.shape


def spline_coefficients(log_loads: np.ndarray, table: np.ndarray) -> np.ndarray:
    """Cubic (not-a-knot) spline coefficients in ln F of curves given at the map loads.

    ``table`` (n_curves, n_load) -> (4, n_load - 1, n_curves), contiguous float64.
    """
    spline = CubicSpline(log_loads, np.asarray(table, dtype=np.float64).T, axis=0)
    return np.ascontiguousarray(spline.c, dtype=np.float64)


def deflection_curves(
    loads: np.ndarray,
    *,
    global_compliance: np.ndarray,
    elastic: np.ndarray,
    film: np.ndarray,
    thermal: np.ndarray,
    separation: np.ndarray,
    active: np.ndarray,
) -> DeflectionCurves:
    """Build the deflection laws from their parts at the map loads.

    Parameters
    ----------
    loads : (n_load,) map loads, increasing [N]
    global_compliance : (n_phase, n_pairs, n_load) global compliance of both teeth [m/N]
    elastic : (n_phase, n_pairs, n_load) local elastic approach (to the centrelines) [m]
    film : (n_phase, n_pairs, n_load) central film [m] (0 for a dry contact)
    thermal : (n_phase, n_pairs, n_load) thermal profile deformation of both teeth [m]
    separation : (n_phase, n_pairs) unloaded separation [m]
    active : (n_phase, n_pairs) bool, pair geometrically in contact
    """
    loads = np.asarray(loads, dtype=np.float64)
    x = np.log(loads)
    n_phase, n_pairs = np.shape(active)
    flat = n_phase * n_pairs

    def table(values, power):
        values = np.asarray(values, dtype=np.float64).reshape(flat, loads.size)
        return values / loads[None, :] ** power

    film = np.asarray(film, dtype=np.float64).reshape(flat, loads.size)
    coefficients = {
        "global": spline_coefficients(x, table(global_compliance, 0.0)),
        "elastic": spline_coefficients(x, table(elastic, 2.0 / 3.0)),
        "log_film": spline_coefficients(x, np.log(np.maximum(film, FILM_FLOOR))),
        "thermal": spline_coefficients(x, table(thermal, 0.5)),
    }
    return DeflectionCurves(
        log_loads=np.ascontiguousarray(x),
        coefficients=coefficients,
        separation=np.ascontiguousarray(separation, dtype=np.float64),
        active=np.ascontiguousarray(np.asarray(active, dtype=np.float64)),
    )


@dataclass(frozen=True)
class SharingSolution:
    """Solution of Eq. 28-29 per phase.

    ``load`` (n_phase, n_pairs) [N]; ``deflection`` C (n_phase,) [m]; ``slope`` dC/dF_m
    (n_phase,) [m/N] (the inverse tangent mesh stiffness); ``iterations`` and ``converged``
    per phase.
    """

    load: np.ndarray
    deflection: np.ndarray
    slope: np.ndarray
    iterations: np.ndarray
    converged: np.ndarray


def share_load(
    force,
    curves: DeflectionCurves,
    *,
    start: SharingSolution | None = None,
    tolerance: float = 1e-10,
    max_iterations: int = 100,
) -> SharingSolution:
    """Share the mesh force among the pairs in contact at every phase (Eq. 28-29).

    Parameters
    ----------
    force : float or (n_phase,) array
        Mesh force per phase, > 0 [N].
    curves : DeflectionCurves
    start : SharingSolution, optional
        Start of the Newton iteration (e.g. the dry solution); default the bracket's middle.
    tolerance : float
        Relative tolerance of the load balance [-].
    max_iterations : int

    Returns
    -------
    SharingSolution
    """
    n_phase, n_pairs = curves.shape
    force = np.ascontiguousarray(np.broadcast_to(force, (n_phase,)), dtype=np.float64)
    if not np.all(force > 0.0):
        raise ValueError("share_load: the mesh force must be > 0 at every phase")
    c = curves.coefficients
    start_c = np.full(n_phase, np.nan) if start is None else start.deflection
    start_f = (np.outer(force, np.ones(n_pairs)) / n_pairs if start is None else start.load).astype(
        np.float64
    )
    load = np.zeros((n_phase, n_pairs))
    deflection = np.zeros(n_phase)
    iterations = np.zeros(n_phase)
    status = np.zeros(n_phase)
    _kernels.share_loads(
        force,
        curves.active,
        curves.separation,
        curves.log_loads,
        c["global"],
        c["elastic"],
        c["log_film"],
        c["thermal"],
        np.ascontiguousarray(start_c, dtype=np.float64),
        np.ascontiguousarray(start_f),
        float(tolerance),
        int(max_iterations),
        load,
        deflection,
        iterations,
        status,
    )
    slope = np.empty(n_phase)
    _kernels.mesh_compliance(
        load,
        curves.active,
        curves.separation,
        curves.log_loads,
        c["global"],
        c["elastic"],
        c["log_film"],
        c["thermal"],
        slope,
    )
    return SharingSolution(
        load=load,
        deflection=deflection,
        slope=slope,
        iterations=iterations.astype(int),
        converged=status == _kernels.CONVERGED,
    )
