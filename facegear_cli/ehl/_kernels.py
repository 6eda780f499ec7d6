"""Numba kernels of the EHL solver (all jitted leaves of the subpackage live here).

One module so that numba compiles (and caches) them together: numba's on-disk cache does not
notice edits to a jitted callee defined in another file. Kernels take and return float64 arrays
and scalars only; the wrappers in ``solver.py``/``rheology.py`` coerce and allocate.

Discrete Reynolds operator in Hertzian units (X = x/a, Y = y/b, P = p/p_H, H = h R_x/a^2),
after mirroring so that both entrainment components are >= 0:

    L_ij = [eps_{i-1/2}(P_{i-1}-P_i) + eps_{i+1/2}(P_{i+1}-P_i)]/hx^2
         + kappa^2 [eps_{j-1/2}(P_{j-1}-P_j) + eps_{j+1/2}(P_{j+1}-P_j)]/hy^2
         - Dx(qx H)/hx - kappa Dy(qy H)/hy  =  rhs_ij

with kappa = a/b, Dx, Dy upwind differences (second order, first order next to the inflow
boundary), eps = (rho/eta)_e H^3 / lambda and qx, qy the Yang-Wen flux coefficients.

.. [1] C. H. Venner, A. A. Lubrecht, Multilevel Methods in Lubrication, Elsevier 2000, ch. 8-9.
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import njit


@njit(error_model="numpy")
def _upwind_coefficients(order):
    if order == 2:
        return 1.5, -2.0, 0.5
    return 1.0, -1.0, 0.0


@njit(error_model="numpy")
def _reynolds_operator(P, H, eps, qx, qy, j, i, hx, hy, kappa, ihx2, ihy2, c0, c1, c2):
    """Discrete Reynolds operator at interior node (j, i): Poiseuille minus wedge terms.

    Central differences of eps dP/dx with face-averaged eps; the wedge terms d(q H)/dx and
    d(q H)/dy with the upwind coefficients c0..c2 (first order next to the inlet boundary).
    """
    exm = 0.5 * (eps[j, i - 1] + eps[j, i])
    exp_ = 0.5 * (eps[j, i + 1] + eps[j, i])
    eym = 0.5 * (eps[j - 1, i] + eps[j, i])
    eyp = 0.5 * (eps[j + 1, i] + eps[j, i])
    pois = ihx2 * (exm * (P[j, i - 1] - P[j, i]) + exp_ * (P[j, i + 1] - P[j, i]))
    pois += ihy2 * (eym * (P[j - 1, i] - P[j, i]) + eyp * (P[j + 1, i] - P[j, i]))
    if i >= 2:
        wx = (
            c0 * qx[j, i] * H[j, i]
            + c1 * qx[j, i - 1] * H[j, i - 1]
            + c2 * qx[j, i - 2] * H[j, i - 2]
        ) / hx
    else:
        wx = (qx[j, i] * H[j, i] - qx[j, i - 1] * H[j, i - 1]) / hx
    if j >= 2:
        wy = (
            c0 * qy[j, i] * H[j, i]
            + c1 * qy[j - 1, i] * H[j - 1, i]
            + c2 * qy[j - 2, i] * H[j - 2, i]
        ) / hy
    else:
        wy = (qy[j, i] * H[j, i] - qy[j - 1, i] * H[j - 1, i]) / hy
    return pois - wx - kappa * wy


@njit(error_model="numpy")
def reynolds_residual(P, H, eps, qx, qy, rhs, hx, hy, kappa, order, out):
    """Fill ``out`` with L(P) - rhs at interior nodes (zero on the boundary)."""
    ny, nx = P.shape
    c0, c1, c2 = _upwind_coefficients(order)
    ihx2 = 1.0 / (hx * hx)
    ihy2 = kappa * kappa / (hy * hy)
    out[:, :] = 0.0
    for j in range(1, ny - 1):
        for i in range(1, nx - 1):
            op = _reynolds_operator(P, H, eps, qx, qy, j, i, hx, hy, kappa, ihx2, ihy2, c0, c1, c2)
            out[j, i] = op - rhs[j, i]


@njit(error_model="numpy")
def _band_solve(A, b, lo, hi, m):
    """Solve the banded system rows lo..hi (half-width m, storage A[i, m + c - i]) in place.

    Gaussian elimination without pivoting (the line matrices are diagonally dominant in the
    Gauss-Seidel zone and nearly diagonal in the Jacobi zone); tiny pivots are guarded.
    """
    for i in range(lo, hi + 1):
        piv = A[i, m]
        if abs(piv) < 1e-300:
            piv = -1e-300
            A[i, m] = piv
        for r in range(1, m + 1):
            row = i + r
            if row > hi:
                break
            f = A[row, m - r] / piv
            if f != 0.0:
                for c in range(0, m + 1):
                    A[row, m - r + c] -= f * A[i, m + c]
                b[row] -= f * b[i]
    for i in range(hi, lo - 1, -1):
        s = b[i]
        for c in range(1, m + 1):
            col = i + c
            if col > hi:
                break
            s -= A[i, m + c] * b[col]
        b[i] = s / A[i, m]


@njit(error_model="numpy")
def relax_lines(
    P,
    H,
    eps,
    qx,
    qy,
    rhs,
    kg,
    kj,
    hx,
    hy,
    kappa,
    omega_gs,
    omega_ja,
    switch,
    order,
    dja,
    types,
    dmax,
):
    """One sweep of x-line relaxation with the Gauss-Seidel/Jacobi switch of Venner & Lubrecht.

    Nodes where the Poiseuille coefficient is small against the wedge term's elastic diagonal
    (eps/hx^2 < switch * q K_00/hx) take a distributive Jacobi change (delta at the node, -delta/4
    at its four neighbours, applied after the sweep with ``omega_ja``); the others a Gauss-Seidel
    change with ``omega_gs``. Each line system holds the Poiseuille stencil and the elastic
    influence of the line's own changes on the wedge term within the band of ``kg``/``kj``
    (influence coefficients K(m, l), l = 0..2, of a point change and of a distributive change).
    Cavitated nodes (P = 0) whose equation asks for a negative pressure are held at zero in the
    line system; all others are projected onto P >= 0 after the solve (cavitation).
    ``types`` receives 1 at Jacobi nodes.
    """
    ny, nx = P.shape
    mo = (kg.shape[1] - 1) // 2
    m = mo - 2
    nb = 2 * m + 1
    c0, c1, c2 = _upwind_coefficients(order)
    ihx2 = 1.0 / (hx * hx)
    ihy2 = kappa * kappa / (hy * hy)
    A = np.zeros((nx, nb))
    b = np.zeros(nx)
    exm = np.zeros(nx)
    exp_ = np.zeros(nx)
    eys = np.zeros(nx)
    fixed = np.zeros(nx, dtype=np.bool_)
    dja[:, :] = 0.0
    types[:, :] = 0.0
    for j in range(1, ny - 1):
        for i in range(1, nx - 1):
            exm[i] = 0.5 * (eps[j, i - 1] + eps[j, i])
            exp_[i] = 0.5 * (eps[j, i + 1] + eps[j, i])
            eys[i] = 0.5 * (eps[j - 1, i] + eps[j + 1, i]) + eps[j, i]
            op = _reynolds_operator(P, H, eps, qx, qy, j, i, hx, hy, kappa, ihx2, ihy2, c0, c1, c2)
            b[i] = -(op - rhs[j, i])
            fixed[i] = P[j, i] <= 0.0 and b[i] >= 0.0
            diag_w = (c0 * qx[j, i] / hx + kappa * c0 * qy[j, i] / hy) * kg[0, mo]
            if (exm[i] + exp_[i]) * ihx2 + eys[i] * ihy2 < switch * diag_w:
                types[j, i] = 1.0
        for i in range(1, nx - 1):
            if i >= 2:
                a0, a1, a2 = c0, c1, c2
            else:
                a0, a1, a2 = 1.0, -1.0, 0.0
            if j >= 2:
                b0, b1, b2 = c0, c1, c2
            else:
                b0, b1, b2 = 1.0, -1.0, 0.0
            if fixed[i]:
                for kk in range(nb):
                    A[i, kk] = 0.0
                A[i, m] = 1.0
                b[i] = 0.0
                continue
            # wedge term: elastic influence of every change on the line within the band
            ax0 = a0 * qx[j, i] / hx
            ax1 = a1 * qx[j, i - 1] / hx
            ax2 = a2 * qx[j, i - 2] / hx if a2 != 0.0 else 0.0
            by0 = kappa * b0 * qy[j, i] / hy
            by1 = kappa * b1 * qy[j - 1, i] / hy
            by2 = kappa * b2 * qy[j - 2, i] / hy if b2 != 0.0 else 0.0
            for kk in range(-m, m + 1):
                k = i + kk
                if k < 1 or k > nx - 2 or fixed[k]:
                    A[i, kk + m] = 0.0
                    continue
                kt = kj if types[j, k] > 0.5 else kg
                c = mo - kk  # kernel column of the offset mm = i - k = -kk
                A[i, kk + m] = -(
                    (ax0 + by0) * kt[0, c]
                    + ax1 * kt[0, c - 1]
                    + ax2 * kt[0, c - 2]
                    + by1 * kt[1, c]
                    + by2 * kt[2, c]
                )
            # Poiseuille term: the five-point stencil (distributive at Jacobi nodes)
            for kk in range(-2, 3):
                k = i + kk
                if k < 1 or k > nx - 2 or fixed[k]:
                    continue
                mm = -kk
                dp = 0.0
                if types[j, k] > 0.5:
                    if mm == 0:
                        dp = -1.25 * ((exm[i] + exp_[i]) * ihx2 + eys[i] * ihy2)
                    elif mm == 1:
                        dp = (1.25 * exm[i] + 0.25 * exp_[i]) * ihx2 + 0.25 * eys[i] * ihy2
                    elif mm == -1:
                        dp = (1.25 * exp_[i] + 0.25 * exm[i]) * ihx2 + 0.25 * eys[i] * ihy2
                    elif mm == 2:
                        dp = -0.25 * exm[i] * ihx2
                    else:
                        dp = -0.25 * exp_[i] * ihx2
                else:
                    if mm == 0:
                        dp = -(exm[i] + exp_[i]) * ihx2 - eys[i] * ihy2
                    elif mm == 1:
                        dp = exm[i] * ihx2
                    elif mm == -1:
                        dp = exp_[i] * ihx2
                A[i, kk + m] += dp
        _band_solve(A, b, 1, nx - 2, m)
        for i in range(1, nx - 1):
            # a change larger than the Hertzian pressure itself only comes from a near-singular
            # line system; limit it (keeps severe cases from running away)
            if not (b[i] <= dmax):
                b[i] = dmax if b[i] > dmax else 0.0
            elif b[i] < -dmax:
                b[i] = -dmax
            if types[j, i] > 0.5:
                dja[j, i] = b[i]
            else:
                v = P[j, i] + omega_gs * b[i]
                P[j, i] = v if v > 0.0 else 0.0
    for j in range(1, ny - 1):
        for i in range(1, nx - 1):
            if dja[j, i] == 0.0 and P[j, i] <= 0.0:
                # a cavitated node keeps P = 0: the -delta/4 spill-over of neighbouring
                # distributive changes would otherwise re-pressurize it every sweep
                continue
            d = dja[j, i] - 0.25 * (dja[j, i - 1] + dja[j, i + 1] + dja[j - 1, i] + dja[j + 1, i])
            if d != 0.0:
                v = P[j, i] + omega_ja * d
                P[j, i] = v if v > 0.0 else 0.0


EYRING_LINEAR = 1e-3  # tau_e/tau0 below which the Ree-Eyring law is Newtonian to 2e-7

# The per-node Newton solve of the Ree-Eyring surface stress stops once its step is below
# EYRING_STEP of the stress: it converges quadratically, so the stress is then exact to ~1e-16,
# while 1/eta* and its derivative (evaluated before that step) are off by about the step, and
# the Yang-Wen coefficients by less (measured on thermal Table 1 contacts: rho/eta_e 3e-8,
# q* 1e-11 relative at 1e-8). A step bound of 1e-11 cost one more Newton iteration at most
# nodes (the kernel ~30% longer) for coefficients that differ by those amounts.
EYRING_STEP = 1e-8


@njit(error_model="numpy")
def _g_of(eta, s, tau0):
    """Return 1/eta* and (d(1/eta*)/dtau_e)/tau_e of the Ree-Eyring law at s = tau_e/tau0."""
    if s < 1e-4:
        return (1.0 + s * s / 6.0) / eta, (1.0 / 3.0 + s * s / 30.0) / (eta * tau0 * tau0)
    if s > 700.0:
        s = 700.0
    e = math.exp(s)  # one exponential for both sinh and cosh
    sh = 0.5 * (e - 1.0 / e)
    ch = 0.5 * (e + 1.0 / e)
    return sh / (eta * s), (s * ch - sh) / (s * s * s) / (eta * tau0 * tau0)


@njit(error_model="numpy")
def _layer_stress(eta_k, z, tx, ty, px, py, tz):
    """Shear stress (sx, sy) = tau_1 + z grad p at height z, and _g_of at its magnitude."""
    sx = tx + z * px
    sy = ty + z * py
    gk, dk = _g_of(eta_k, math.sqrt(sx * sx + sy * sy) / tz, tz)
    return sx, sy, gk, dk


@njit(error_model="numpy")
def simpson_weights(nz):
    """Composite Simpson weights 1, 4, 2, ..., 4, 1 of nz (odd) equally spaced layers."""
    w = np.empty(nz)
    for k in range(nz):
        if k == 0 or k == nz - 1:
            w[k] = 1.0
        elif k % 2 == 1:
            w[k] = 4.0
        else:
            w[k] = 2.0
    return w


@njit(error_model="numpy")
def _solve_2x2(jxx, jxy, jyy, bx, by):
    """Return (x, y) solving [[jxx, jxy], [jxy, jyy]] (x, y) = -(bx, by) (the symmetric
    Jacobian of the surface-stress constraint: Newton step and implicit derivative)."""
    det = jxx * jyy - jxy * jxy
    return -(jyy * bx - jxy * by) / det, -(jxx * by - jxy * bx) / det


@njit(error_model="numpy")
def _eyring_node(eta, rho, hh, px, py, u1, v1, du, dv, tau0, newtonian, zq, wq, g, dg, cum, tx, ty):
    """Solve one node: surface-1 stress (tx, ty) and the Yang-Wen coefficients.

    ``eta``/``rho`` are the values at the nz quadrature points ``zq`` (fractions of the film,
    weights ``wq`` summing to 1, see :func:`film_quadrature`). Leaves 1/eta* and its stress
    derivative (``_g_of``) in ``g``/``dg`` and the density integrated from z to h in ``cum``,
    all at the solved stress (to the Newton tolerance), for :func:`eyring_flux_slope`.
    Returns (rho_eta, qx, qy, tx, ty).
    """
    nz = eta.shape[0]
    tz = tau0 if not newtonian else 1.0
    if newtonian:
        f0 = 0.0
        f1 = 0.0
        for k in range(nz):
            g[k] = 1.0 / eta[k]
            dg[k] = 0.0
            f0 += wq[k] * g[k]
            f1 += wq[k] * zq[k] * g[k]
        f0 *= hh
        f1 *= hh * hh
        tx = (du - px * f1) / f0
        ty = (dv - py * f1) / f0
    else:
        for _ in range(80):
            rx = -du
            ry = -dv
            jxx = 0.0
            jxy = 0.0
            jyy = 0.0
            for k in range(nz):
                sx, sy, gk, dk = _layer_stress(eta[k], zq[k] * hh, tx, ty, px, py, tz)
                g[k] = gk
                dg[k] = dk
                wk = wq[k] * hh
                rx += wk * sx * gk
                ry += wk * sy * gk
                jxx += wk * (gk + dk * sx * sx)
                jxy += wk * dk * sx * sy
                jyy += wk * (gk + dk * sy * sy)
            if not (jxx * jyy - jxy * jxy > 0.0):
                break
            stx, sty = _solve_2x2(jxx, jxy, jyy, rx, ry)
            smax = max(abs(stx), abs(sty))
            lim = 2.0 * tz
            if smax > lim:
                stx *= lim / smax
                sty *= lim / smax
            tx += stx
            ty += sty
            if smax <= EYRING_STEP * (abs(tx) + abs(ty)) + 1e-13 * tz:
                break  # g, dg are those of the previous iterate (see EYRING_STEP)
    # density integrated from z_k to h (trapezoid; exact for a density uniform across the film)
    cum[nz - 1] = rho[nz - 1] * (1.0 - zq[nz - 1]) * hh
    for k in range(nz - 2, -1, -1):
        cum[k] = cum[k + 1] + 0.5 * (zq[k + 1] - zq[k]) * hh * (rho[k] + rho[k + 1])
    f0 = 0.0
    f1 = 0.0
    igr = 0.0
    izgr = 0.0
    irho = 0.0
    for k in range(nz):
        z = zq[k] * hh
        wk = wq[k] * hh
        f0 += wk * g[k]
        f1 += wk * z * g[k]
        igr += wk * g[k] * cum[k]
        izgr += wk * z * g[k] * cum[k]
        irho += wk * rho[k]
    rho_eta = 12.0 / (hh * hh * hh) * (f1 * igr / f0 - izgr)
    qx = (irho * u1 + du * igr / f0) / hh
    qy = (irho * v1 + dv * igr / f0) / hh
    return rho_eta, qx, qy, tx, ty


@njit(error_model="numpy")
def eyring_flux_slope(hh, px, py, tx, ty, zq, wq, g, dg, cum):
    """Return d q_x / d(dp/dx) of a Ree-Eyring film node at its solved surface stress [m^3 s].

    q_x = int rho u dz = irho u1 + int (tx + z px) g cum dz (``g``, ``dg`` and ``cum`` as left
    by :func:`_eyring_node`), with g = 1/eta*(tau_e); the surface stress moves with dp/dx so
    that the velocity constraint int tau g dz = u2 - u1 keeps holding:
    J (dtx, dty) = -d/dpx int tau g dz (implicit function theorem, J the Newton Jacobian).
    Replaces a finite difference that solved the node a second time.
    """
    nz = zq.shape[0]
    jxx = 0.0
    jxy = 0.0
    jyy = 0.0
    bx = 0.0
    by = 0.0
    sxx = 0.0
    sxy = 0.0
    sz = 0.0
    for k in range(nz):
        z = zq[k] * hh
        sx = tx + z * px
        sy = ty + z * py
        gk = g[k]
        dk = dg[k]
        wk = wq[k] * hh
        axx = gk + dk * sx * sx  # d(sx g)/d sx
        axy = dk * sx * sy  # d(sx g)/d sy = d(sy g)/d sx
        jxx += wk * axx
        jxy += wk * axy
        jyy += wk * (gk + dk * sy * sy)
        bx += wk * axx * z
        by += wk * axy * z
        sxx += wk * axx * cum[k]
        sxy += wk * axy * cum[k]
        sz += wk * axx * z * cum[k]
    dtx, dty = _solve_2x2(jxx, jxy, jyy, bx, by)
    return sxx * dtx + sxy * dty + sz


@njit(error_model="numpy")
def eyring_coefficients(
    eta, rho, h, gx, gy, u1, v1, u2, v2, tau0, zq, wq, tau, rho_eta, qx, qy, tangent
):
    """Yang-Wen equivalent coefficients of a Ree-Eyring film, node by node.

    ``eta``/``rho`` hold the values at nz quadrature points ``zq`` across the film (fractions
    of h, weights ``wq`` summing to 1; see :func:`film_quadrature`). ``tau`` (2, ny, nx)
    holds the surface-1 shear stress: read as the Newton start where finite, written on exit.
    With tau0 = inf the law is Newtonian. Outputs (rho/eta)_e, q*_x, q*_y (see rheology.py).

    With ``tangent`` true the flux q = q* h - (rho/eta)_e h^3/12 grad p is kept exactly but split
    with a larger Poiseuille coefficient: the geometric mean of the secant (rho/eta)_e and the
    tangent -12/h^3 dq_x/d(dp/dx) (``eyring_flux_slope``). The Reynolds equation is unchanged; its
    linearization (used by the relaxation) then carries part of the shear-thinning pressure
    flow (the full tangent over-corrects at the outlet of sliding contacts, the secant alone
    lets lightly loaded sliding contacts diverge).
    """
    nz = eta.shape[0]
    ny, nx = h.shape
    du = u2 - u1
    dv = v2 - v1
    newtonian = not (tau0 < 1e300)
    g = np.empty(nz)
    dg = np.empty(nz)
    cum = np.empty(nz)
    ecol = np.empty(nz)
    rcol = np.empty(nz)
    for j in range(ny):
        for i in range(nx):
            hh = h[j, i]
            px = gx[j, i]
            py = gy[j, i]
            eta_m = 0.0
            for k in range(nz):
                ecol[k] = eta[k, j, i]
                rcol[k] = rho[k, j, i]
                eta_m += wq[k] * ecol[k]
            tx = tau[0, j, i]
            ty = tau[1, j, i]
            if not (math.isfinite(tx) and math.isfinite(ty)):
                cx = eta_m * du / hh
                cy = eta_m * dv / hh
                if not newtonian:
                    cx = tau0 * math.asinh(cx / tau0)
                    cy = tau0 * math.asinh(cy / tau0)
                tx = cx - 0.5 * hh * px
                ty = cy - 0.5 * hh * py
            linear = newtonian
            s_start = (math.hypot(tx, ty) + hh * math.hypot(px, py)) / tau0
            if newtonian or s_start < 10.0 * EYRING_LINEAR:
                # a node whose shear stays far below tau0 is Newtonian to O(s^2/6): solve it
                # directly, then check the stresses it gives (else the Eyring Newton solve)
                re, ax, ay, nx_, ny_ = _eyring_node(
                    ecol, rcol, hh, px, py, u1, v1, du, dv, tau0, True, zq, wq, g, dg, cum, tx, ty
                )
                smax = (math.hypot(nx_, ny_) + hh * math.hypot(px, py)) / tau0
                if newtonian or smax < EYRING_LINEAR:
                    linear = True
                    tx, ty = nx_, ny_
            if not linear:
                re, ax, ay, tx, ty = _eyring_node(
                    ecol, rcol, hh, px, py, u1, v1, du, dv, tau0, False, zq, wq, g, dg, cum, tx, ty
                )
            tau[0, j, i] = tx
            tau[1, j, i] = ty
            if tangent and not linear:
                h3 = hh * hh * hh / 12.0
                fx = ax * hh - re * h3 * px
                fy = ay * hh - re * h3 * py
                et = -eyring_flux_slope(hh, px, py, tx, ty, zq, wq, g, dg, cum) / h3
                if et > re and math.isfinite(et):
                    re = math.sqrt(re * et)
                    ax = (fx + re * h3 * px) / hh
                    ay = (fy + re * h3 * py) / hh
            rho_eta[j, i] = re
            qx[j, i] = ax
            qy[j, i] = ay


@njit(error_model="numpy")
def _upstream(T, c, j, i, vel, step, n, axis, t0, order, march):
    """Upwind difference coefficients along one axis: returns (diag, rhs) of vel * dT/ds.

    First- or second-order upwind; a neighbour outside the domain is at the ambient t0
    (inflow boundary). ``axis`` 0 is x (index i), 1 is y (index j). Second order is used only
    where the flow runs with the sweep direction ``march`` (+1/-1): its upstream values are
    then already updated; against the sweep (back-flow) the scheme stays first order.
    """
    if vel == 0.0:
        return 0.0, 0.0
    sgn = 1 if vel > 0.0 else -1
    av = abs(vel)
    k1 = (i if axis == 0 else j) - sgn
    k2 = k1 - sgn
    inside1 = 0 <= k1 < n
    inside2 = 0 <= k2 < n
    if axis == 0:
        t1 = T[c, j, k1] if inside1 else t0
        t2 = T[c, j, k2] if inside2 else t0
    else:
        t1 = T[c, k1, i] if inside1 else t0
        t2 = T[c, k2, i] if inside2 else t0
    if order == 2 and inside1 and inside2 and sgn == march:
        return 1.5 * av / step, av * (2.0 * t1 - 0.5 * t2) / step
    return av / step, av * t1 / step


@njit(error_model="numpy")
def temperature_sweep(
    T,
    h,
    rho,
    u,
    v,
    wm,
    heat,
    dheat,
    comp,
    z1,
    z2,
    us1,
    vs1,
    us2,
    vs2,
    rc1,
    k1,
    rc2,
    k2,
    cf,
    kf,
    dx,
    dy,
    t0,
    order,
    rev_x,
    rev_y,
):
    """One Gauss-Seidel sweep of the film and solid energy equations (paper Eq. 21-22).

    ``T`` (ncol, ny, nx) holds each node's column from the deepest node of solid 1 (index 0)
    through its surface (= film layer 0), the nz film layers, the surface of solid 2 (= film
    layer nz-1) to the deepest node of solid 2 (index ncol-1); the deepest nodes stay at t0.
    Per node the column is solved as one tridiagonal system (conduction across film and solids,
    flux continuity at the surfaces by half cells, vertical film convection upwind); the
    convection along x and y is upwind with the upstream neighbours taken from the current
    iterate (marching in the entrainment direction makes one sweep nearly exact).

    Film arrays ``rho``, ``u``, ``v``, ``wm`` (rho w), ``heat`` and ``dheat`` (shear heating
    linearized in the layer temperature, heat - dheat * T [W/m^3], dheat >= 0 [W/(m^3 K)]) and
    ``comp`` (compression coefficient [W/(m^3 K)], heating = comp * T) are (nz, ny, nx).
    ``z1``/``z2`` are solid node depths from the surface (0) to the Dirichlet depth.
    Returns the largest temperature change of the sweep [K].
    """
    ncol, ny, nx = T.shape
    nz = rho.shape[0]
    ns1 = z1.shape[0]
    ns2 = z2.shape[0]
    s1 = ns1 - 1  # column index of surface 1
    s2 = ns1 - 1 + nz - 1  # column index of surface 2
    a = np.zeros(ncol)
    b = np.ones(ncol)
    c = np.zeros(ncol)
    d = np.zeros(ncol)
    change = 0.0
    mx = -1 if rev_x else 1
    my = -1 if rev_y else 1
    for jj in range(ny):
        j = ny - 1 - jj if rev_y else jj
        for ii in range(nx):
            i = nx - 1 - ii if rev_x else ii
            hh = h[j, i]
            dz = hh / (nz - 1)
            a[0] = 0.0
            b[0] = 1.0
            c[0] = 0.0
            d[0] = t0
            a[ncol - 1] = 0.0
            b[ncol - 1] = 1.0
            c[ncol - 1] = 0.0
            d[ncol - 1] = t0
            # solid 1 interior: column index cc = s1 - s, s = depth index
            for s in range(1, ns1 - 1):
                cc = s1 - s
                dm = z1[s] - z1[s - 1]
                dp = z1[s + 1] - z1[s]
                gm = 2.0 * k1 / ((dm + dp) * dm)
                gp = 2.0 * k1 / ((dm + dp) * dp)
                ex, rx = _upstream(T, cc, j, i, us1, dx, nx, 0, t0, order, mx)
                ey, ry = _upstream(T, cc, j, i, vs1, dy, ny, 1, t0, order, my)
                b[cc] = rc1 * (ex + ey) + gm + gp
                c[cc] = -gm  # towards the surface (cc + 1)
                a[cc] = -gp  # deeper (cc - 1)
                d[cc] = rc1 * (rx + ry)
            for s in range(1, ns2 - 1):
                cc = s2 + s
                dm = z2[s] - z2[s - 1]
                dp = z2[s + 1] - z2[s]
                gm = 2.0 * k2 / ((dm + dp) * dm)
                gp = 2.0 * k2 / ((dm + dp) * dp)
                ex, rx = _upstream(T, cc, j, i, us2, dx, nx, 0, t0, order, mx)
                ey, ry = _upstream(T, cc, j, i, vs2, dy, ny, 1, t0, order, my)
                b[cc] = rc2 * (ex + ey) + gm + gp
                a[cc] = -gm  # towards the surface (cc - 1)
                c[cc] = -gp
                d[cc] = rc2 * (rx + ry)
            # film interior layers
            gf = kf / (dz * dz)
            for k in range(1, nz - 1):
                cc = s1 + k
                m = rho[k, j, i] * cf
                ex, rx = _upstream(T, cc, j, i, u[k, j, i], dx, nx, 0, t0, order, mx)
                ey, ry = _upstream(T, cc, j, i, v[k, j, i], dy, ny, 1, t0, order, my)
                w = cf * wm[k, j, i] / dz
                wp = w if w > 0.0 else 0.0
                wn = -w if w < 0.0 else 0.0
                cp = comp[k, j, i]
                b[cc] = m * (ex + ey) + 2.0 * gf + wp + wn + dheat[k, j, i]
                a[cc] = -(gf + wp)
                c[cc] = -(gf + wn)
                d[cc] = m * (rx + ry) + heat[k, j, i]
                if cp < 0.0:
                    b[cc] -= cp
                else:
                    d[cc] += cp * T[cc, j, i]
            # surface 1: half cells of film (dz/2) and solid (z1[1]/2), no-slip velocity
            hs = z1[1]
            m = 0.5 * (rho[0, j, i] * cf * dz + rc1 * hs)
            ex, rx = _upstream(T, s1, j, i, us1, dx, nx, 0, t0, order, mx)
            ey, ry = _upstream(T, s1, j, i, vs1, dy, ny, 1, t0, order, my)
            b[s1] = m * (ex + ey) + kf / dz + k1 / hs + 0.5 * dz * dheat[0, j, i]
            c[s1] = -kf / dz
            a[s1] = -k1 / hs
            d[s1] = m * (rx + ry) + 0.5 * dz * heat[0, j, i]
            cp = 0.5 * dz * comp[0, j, i]
            if cp < 0.0:
                b[s1] -= cp
            else:
                d[s1] += cp * T[s1, j, i]
            hs = z2[1]
            m = 0.5 * (rho[nz - 1, j, i] * cf * dz + rc2 * hs)
            ex, rx = _upstream(T, s2, j, i, us2, dx, nx, 0, t0, order, mx)
            ey, ry = _upstream(T, s2, j, i, vs2, dy, ny, 1, t0, order, my)
            b[s2] = m * (ex + ey) + kf / dz + k2 / hs + 0.5 * dz * dheat[nz - 1, j, i]
            a[s2] = -kf / dz
            c[s2] = -k2 / hs
            d[s2] = m * (rx + ry) + 0.5 * dz * heat[nz - 1, j, i]
            cp = 0.5 * dz * comp[nz - 1, j, i]
            if cp < 0.0:
                b[s2] -= cp
            else:
                d[s2] += cp * T[s2, j, i]
            # Thomas algorithm
            for r in range(1, ncol):
                f = a[r] / b[r - 1]
                b[r] -= f * c[r - 1]
                d[r] -= f * d[r - 1]
            d[ncol - 1] /= b[ncol - 1]
            for r in range(ncol - 2, -1, -1):
                d[r] = (d[r] - c[r] * d[r + 1]) / b[r]
            for r in range(ncol):
                dt = abs(d[r] - T[r, j, i])
                if dt > change:
                    change = dt
                T[r, j, i] = d[r]
    return change
