"""Numba kernels of the LTCA: piecewise-cubic curves, pair deflections, load sharing, and the
half-space displacement below a contact.

Why one module: numba compiles and caches per module; a jitted callee edited in another file is
not noticed by the cache of its caller (ROSS keeps its kernels together for the same reason).
Kernels take and return float64 arrays and scalars only; the wrappers in ``sharing.py`` and
``maps.py`` coerce inputs and own the allocation. No pydantic, h5py, typer, joblib or rich here.

Curves
------
A *curve* is a cubic spline in ``x = ln F`` given by scipy's piecewise-polynomial coefficients
``c[k, i, j]`` (``k`` = power from 3 down to 0 of ``x - x_i``, interval ``i``, curve ``j``; the
breakpoints ``x`` are shared by all curves). Outside ``[x_0, x_n]`` a curve leaves its end with
its end slope and flattens within ``TAIL`` (:func:`cubic_value`): value and slope are continuous,
so are the pair deflection's slope and the tangent stiffness the LTCA takes from it (the
continuation of the smart variables of :mod:`facegear_cli.ltca.sharing`).

Pair deflection (paper Eq. 24-28), with the smart variables of the response maps::

    D(F) = F g(x) + F^(2/3) e(x) - exp(l(x)) + F^(1/2) t(x) + s

``g`` the global compliance of both teeth [m/N], ``e`` the local elastic approach over F^(2/3),
``l`` the log of the central film [ln m], ``t`` the thermal profile deformation over F^(1/2)
(the flash temperature grows about as the square root of the load) and ``s`` the unloaded
separation [m]. ``D`` increases with ``F`` and ``D(0) = s - exp(l(-inf))``, the film of the
continuation at vanishing load.
"""

from __future__ import annotations

import math

from facegear_cli._jit import njit

# sharing status codes (per phase)
CONVERGED = 0
NOT_CONVERGED = 1
NO_PAIR = 2


@njit
def _interval(xb, x):
    """Index i of the interval [xb[i], xb[i+1]] holding x (x >= xb[0]; n - 1 for x >= xb[n])."""
    n = xb.size - 1
    lo = 0
    hi = n
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if x >= xb[mid]:
            lo = mid
        else:
            hi = mid
    return lo


TAIL = 1.0
"""Length in ``ln F`` over which a curve's continuation outside the map keeps its end slope."""


@njit
def cubic_value(xb, coef, j, x):
    """Value and x-slope of curve ``j`` at ``x``, continued C1 outside ``[xb[0], xb[-1]]``.

    Outside, the curve leaves its end with its end slope ``s`` and flattens over ``TAIL``:
    ``v(x) = v_end + s TAIL tanh((x - x_end) / TAIL)``, so value and slope are continuous and the
    curve tends to ``v_end +- s TAIL`` far away.
    """
    n = xb.size - 1
    if x < xb[0]:
        return _tail(coef[3, 0, j], coef[2, 0, j], x - xb[0])
    i = _interval(xb, x)  # n - 1 at and beyond the last breakpoint
    d = min(x, xb[n]) - xb[i]
    c = coef[:, i, j]
    value = ((c[0] * d + c[1]) * d + c[2]) * d + c[3]
    slope = (3.0 * c[0] * d + 2.0 * c[1]) * d + c[2]
    if x > xb[n]:
        return _tail(value, slope, x - xb[n])
    return value, slope


@njit
def _tail(value, slope, distance):
    """The continuation ``value + slope TAIL tanh(distance / TAIL)`` and its slope."""
    t = math.tanh(distance / TAIL)
    return value + slope * TAIL * t, slope * (1.0 - t * t)


@njit
def evaluate_curves(xb, coef, x, value, slope):
    """Fill ``value[j]``, ``slope[j]`` of every curve j at its own abscissa ``x[j]``."""
    for j in range(x.size):
        v, s = cubic_value(xb, coef, j, x[j])
        value[j] = v
        slope[j] = s


@njit
def pair_deflection(xb, cg, ce, cl, ct, j, separation, force):
    """Deflection D(F) of the pair of curve ``j`` and its derivative dD/dF [m, m/N]."""
    f = max(force, 1e-300)
    x = math.log(f)
    g, gs = cubic_value(xb, cg, j, x)
    e, es = cubic_value(xb, ce, j, x)
    lf, ls = cubic_value(xb, cl, j, x)
    t, ts = cubic_value(xb, ct, j, x)
    f23 = f ** (2.0 / 3.0)
    root = math.sqrt(f)
    film = math.exp(lf)
    d = f * g + f23 * e - film + root * t + separation
    dd = g + gs + (2.0 * e + 3.0 * es) / (3.0 * f23**0.5) - film * ls / f + (0.5 * t + ts) / root
    return d, dd


@njit
def zero_load_deflection(xb, cl, j, separation):
    """D(0) of the pair of curve ``j``: its separation less the film at vanishing load."""
    lf, _ = cubic_value(xb, cl, j, -math.inf)
    return separation - math.exp(lf)


@njit
def _invert(xb, cg, ce, cl, ct, j, separation, target, guess, f_scale, tol, max_iter):
    """Load F >= 0 with D(F) = target (0 where D(0) >= target), and dD/dF there."""
    d0 = zero_load_deflection(xb, cl, j, separation)
    if target <= d0:
        return 0.0, 0.0, True
    lo = 0.0
    hi = max(2.0 * guess, f_scale)
    d_hi, _ = pair_deflection(xb, cg, ce, cl, ct, j, separation, hi)
    k = 0
    while d_hi < target and k < 200:
        lo = hi
        hi *= 2.0
        d_hi, _ = pair_deflection(xb, cg, ce, cl, ct, j, separation, hi)
        k += 1
    f = guess if lo < guess < hi else 0.5 * (lo + hi)
    for _ in range(max_iter):
        d, dd = pair_deflection(xb, cg, ce, cl, ct, j, separation, f)
        r = d - target
        if r > 0.0:
            hi = f
        else:
            lo = f
        if hi - lo <= tol * max(hi, 1e-30):
            return f, dd, True
        step = f - r / dd if dd > 0.0 else -1.0
        if not (lo < step < hi):
            step = 0.5 * (lo + hi)
        if abs(step - f) <= tol * max(f, 1e-30):
            d, dd = pair_deflection(xb, cg, ce, cl, ct, j, separation, step)
            return step, dd, True
        f = step
    d, dd = pair_deflection(xb, cg, ce, cl, ct, j, separation, f)
    return f, dd, False


@njit
def share_loads(
    force,
    active,
    separation,
    xb,
    cg,
    ce,
    cl,
    ct,
    start_deflection,
    start_load,
    tol,
    max_iter,
    load,
    deflection,
    iterations,
    status,
):
    """Solve the load sharing of paper Eq. 28-29 at every mesh phase.

    For each phase p the common deflection C with sum_n F_n(C) = force[p] is found by a
    safeguarded Newton iteration (Newton steps with dsum/dC = sum 1/D_n'(F_n), bisection when a
    step leaves the bracket), each F_n(C) by inverting the pair's D_n (same safeguard); pairs
    with D_n(0) >= C carry nothing.

    Parameters
    ----------
    force : (n_phase,) mesh force [N], > 0
    active : (n_phase, n_pairs) 1.0 for a pair geometrically in contact, else 0.0
    separation : (n_phase, n_pairs) unloaded separation s [m]
    xb : (n_load,) breakpoints ln F of the curves
    cg, ce, cl, ct : (4, n_load - 1, n_phase * n_pairs) curve coefficients (module docstring),
        curve j = p * n_pairs + n
    start_deflection : (n_phase,) start value of C [m] (NaN: none)
    start_load : (n_phase, n_pairs) start loads of the pair inversions [N]
    tol : relative tolerance on the load balance and the loads [-]
    max_iter : iterations of each Newton loop
    load : (n_phase, n_pairs) out, pair loads F_n [N]
    deflection : (n_phase,) out, C [m]
    iterations : (n_phase,) out, outer iterations
    status : (n_phase,) out, CONVERGED, NOT_CONVERGED or NO_PAIR
    """
    n_phase, n_pairs = active.shape
    for p in range(n_phase):
        fm = force[p]
        lo = math.inf
        hi = -math.inf
        count = 0
        for n in range(n_pairs):
            load[p, n] = 0.0
            if active[p, n] > 0.5:
                j = p * n_pairs + n
                count += 1
                d0 = zero_load_deflection(xb, cl, j, separation[p, n])
                lo = min(lo, d0)
                d_all, _ = pair_deflection(xb, cg, ce, cl, ct, j, separation[p, n], fm)
                hi = max(hi, d_all)
        if count == 0:
            status[p] = NO_PAIR
            deflection[p] = math.nan
            iterations[p] = 0
            continue
        c = start_deflection[p]
        if not (lo < c < hi):
            c = 0.5 * (lo + hi)
        ok = False
        done = 0
        for it in range(1, max_iter + 1):
            done = it
            total = 0.0
            dsum = 0.0
            inner_ok = True
            for n in range(n_pairs):
                if active[p, n] > 0.5:
                    j = p * n_pairs + n
                    guess = start_load[p, n] if load[p, n] <= 0.0 else load[p, n]
                    f, dd, good = _invert(
                        xb, cg, ce, cl, ct, j, separation[p, n], c, guess, fm, 0.1 * tol, max_iter
                    )
                    inner_ok = inner_ok and good
                    load[p, n] = f
                    total += f
                    if f > 0.0 and dd > 0.0:
                        dsum += 1.0 / dd
            residual = total - fm
            if residual > 0.0:
                hi = c
            else:
                lo = c
            if abs(residual) <= tol * fm and inner_ok:
                ok = True
                break
            step = c - residual / dsum if dsum > 0.0 else math.nan
            if not (lo < step < hi):
                step = 0.5 * (lo + hi)
            if hi - lo <= 1e-15 * max(abs(hi), abs(lo), 1e-12):
                ok = abs(residual) <= 1e3 * tol * fm and inner_ok
                break
            c = step
        deflection[p] = c
        iterations[p] = done
        status[p] = CONVERGED if ok else NOT_CONVERGED


@njit
def mesh_compliance(load, active, separation, xb, cg, ce, cl, ct, out):
    """dC/dF_m per phase, 1 / sum_n (1 / D_n'(F_n)) over the loaded pairs [m/N] (the inverse
    of the tangent mesh stiffness)."""
    n_phase, n_pairs = active.shape
    for p in range(n_phase):
        acc = 0.0
        for n in range(n_pairs):
            if active[p, n] > 0.5 and load[p, n] > 0.0:
                j = p * n_pairs + n
                _, dd = pair_deflection(xb, cg, ce, cl, ct, j, separation[p, n], load[p, n])
                if dd > 0.0:
                    acc += 1.0 / dd
        out[p] = 1.0 / acc if acc > 0.0 else math.inf


@njit
def centreline_displacement(x, y, pressure, depths, youngs_modulus, poisson_ratio, out):
    """Normal displacement of half-space points at depths ``depths`` below the contact centre.

    Boussinesq's point-load solution (Johnson 1985, Eq. 3.22a) summed over the nodal pressures
    (piecewise constant on the cells dx x dy)::

        u_z(0, 0, d) = (1 + nu) / (2 pi E) sum_k p_k [d^2 / rho_k^3 + 2 (1 - nu) / rho_k] dA,
        rho_k = sqrt(x_k^2 + y_k^2 + d^2)

    Parameters
    ----------
    x, y : (nx,), (ny,) node coordinates, contact centre at (0, 0) [m]
    pressure : (ny, nx) [Pa]
    depths : (n_depth,) depths d > 0 [m]
    youngs_modulus, poisson_ratio : of the body [Pa], [-]
    out : (n_depth,) displacement towards the body's interior [m]
    """
    dx = x[1] - x[0]
    dy = y[1] - y[0]
    scale = (1.0 + poisson_ratio) / (2.0 * math.pi * youngs_modulus) * dx * dy
    two_nu = 2.0 * (1.0 - poisson_ratio)
    for k in range(depths.size):
        d = depths[k]
        d2 = d * d
        acc = 0.0
        for i in range(y.size):
            yy = y[i] * y[i] + d2
            for m in range(x.size):
                p = pressure[i, m]
                if p > 0.0:
                    r2 = x[m] * x[m] + yy
                    r = math.sqrt(r2)
                    acc += p * (d2 / (r2 * r) + two_nu / r)
        out[k] = scale * acc
