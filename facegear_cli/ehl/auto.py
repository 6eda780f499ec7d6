"""Automatic numerics of the EHL solver: the domain from the Moes parameters and the
ellipticity, the flow-following grid family the refinement walks, and the warm start of one
grid of that family from the next coarser one.

Everything here is stated in the *flow frame* of :func:`facegear_cli.ehl.solve_contact`: the
contact's own frame, or the one with x and y swapped when the entrainment runs mainly along y
(|v_m| > |u_m|), so that the main flow is along x. ``EhlNumerics.domain`` and a pair
``EhlNumerics.grid`` = (along, across) are given in that frame.

Domain (:func:`auto_domain`). The film is made in the inlet, where the gap between the
deformed surfaces is a few film thicknesses. Outside a Hertz contact the gap grows from the
edge as (a^2/R) (X - 1)^(3/2) (X in semi-axes along the flow), so the inlet zone that has to
lie inside the domain is (X - 1) ~ H^(2/3), H = h_c R / a^2 the central film in Hertzian units
along the flow (the dependence of the fully flooded inlet distance of Hamrock & Dowson 1977 on
the film). The inlet therefore starts at x_in = -(1 + INLET_FACTOR H^(2/3)), clamped to
[INLET_MIN, INLET_MAX]; the side extent grows with it, and the outlet (1.5-1.85) is set so that
the contact centre is a node of every grid level. H is estimated from the Moes parameters
M, L (along the flow) and the ellipticity D = R_along/R_across by the fit of Nijenbanning,
Venner & Moes (1994): a sizing estimate only, never a result (the solver's film is the
result; the refinement checks the chosen inlet against the film it solves,
:func:`inlet_is_long_enough`). INLET_FACTOR = 10 was measured on the solver itself (257^2,
tight tolerance, Barus, circular): at that inlet the central film is within 0.5% of the one
with the longest inlet tried (x_in = -7) at M = 20-100, L = 0-10 and M = 10, L = 2; with the
old fixed inlet of 2.5 semi-axes M = 20, L = 10 lost 5% and M = 10, L = 2 lost 3%.

Grid family (:func:`grid_family`). Rectangular cells that follow the flow: nodes along the flow
65, 129, 257, 513 and across it half as many (33 ... 257) where the flow runs within 30 degrees
of the flow-frame x axis in Hertzian units (it always does for the gear contacts: a long
ellipse turns any entrainment towards its minor axis), square otherwise. A grid of 1025 nodes
along the flow was tried and left out: no case of scripts/validate_ehl_defaults.py ends above
film_accuracy on 513 x 257 (the compact 2.5 GPa ellipse at 45 degrees did, 2.5%, while its
solves left their own frame, solver.CAPPED_ABOVE; now 0.4%), and on that ellipse 1025 x 257
converges only at 90 degrees (at 0 and 45 degrees not in 5 and 40 cycles). The central film is
set by the resolution along the flow, the side lobes by the one across it: measured with a
tight tolerance, halving the nodes across changed the central film by < 0.02% (Table 1
compact contact at 0 degrees, 257 along; Moes M = 1000, L = 0, 257 and 513 along) while
doubling them along changed it by 2-26%.

.. [1] P. Nijenbanning, C. H. Venner, H. Moes, Film thickness in elastohydrodynamically
       lubricated elliptic contacts, Wear 176 (1994) 217-229.
.. [2] B. J. Hamrock, D. Dowson, Isothermal elastohydrodynamic lubrication of point contacts,
       Part IV: Starvation results, ASME J. Lubr. Technol. 99 (1977) 15-23.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from .hertz import hertz_scaling
from .model import Contact, ContactSolution, Lubricant

INLET_FACTOR = 10.0  # inlet length beyond the Hertz edge per H^(2/3) (measured, see above)
INLET_MIN = 2.0  # shortest inlet [semi-axes]: the heavily loaded contacts
INLET_MAX = 8.0  # longest inlet [semi-axes]
OUTLET = 1.5  # shortest outlet [semi-axes]: the film closes within 1.2 semi-axes at any M, L
SIDE_MIN = 2.0  # smallest side extent y_half [semi-axes across]
SIDE_FACTOR = 0.6  # side extent beyond the edge per unit of inlet length beyond it
SIDE_MAX = 4.0
INLET_SLACK = 0.25  # a solved film may ask for this much more inlet before the domain changes
FAMILY = (65, 129, 257, 513)  # nodes along the flow of the automatic grids
SQUARE_ABOVE_DEG = 30.0  # square cells once the flow turns this far off x (Hertzian units)
# what the automatic domain depends on besides the contact (for cache keys of its users)
DOMAIN_RULE = {
    "estimate": "Nijenbanning, Venner & Moes 1994",
    "inlet": [INLET_FACTOR, INLET_MIN, INLET_MAX],
    "outlet": OUTLET,
    "side": [SIDE_MIN, SIDE_FACTOR, SIDE_MAX],
}


@dataclass(frozen=True)
class FlowFrame:
    """The contact in the frame where the main entrainment runs along x (SI units).

    ``transposed``: x and y swapped from the contact's own frame. ``radius_along``/``_across``
    and the Hertz semi-axes ``a`` (along) and ``b`` (across) are those of this frame;
    ``angle`` the entrainment angle off x in Hertzian units (X = x/a, Y = y/b) [rad].
    """

    transposed: bool
    radius_along: float
    radius_across: float
    a: float
    b: float
    angle: float


def flow_frame(contact: Contact) -> FlowFrame:
    """Return the flow frame of ``contact`` (x along the larger entrainment component)."""
    um, vm = contact.entrainment_velocity
    transposed = abs(vm) > abs(um)
    hz = hertz_scaling(contact.load, contact.radius_x, contact.radius_y, contact.reduced_modulus)
    if transposed:
        along, across, a, b, ua, va = contact.radius_y, contact.radius_x, hz.b, hz.a, vm, um
    else:
        along, across, a, b, ua, va = contact.radius_x, contact.radius_y, hz.a, hz.b, um, vm
    angle = math.atan2(abs(va) / b, abs(ua) / a)
    return FlowFrame(transposed, along, across, a, b, angle)


@dataclass(frozen=True)
class MoesParameters:
    """Moes parameters along the main flow: M = W (2U)^-3/4, L = alpha E' (2U)^1/4 with
    U = eta0 u_m / (E' R), W = F / (E' R^2), R the radius along the flow, and the ellipticity
    D = R_along / R_across."""

    M: float
    L: float
    D: float
    two_u: float


def moes_parameters(contact: Contact, lubricant: Lubricant) -> MoesParameters:
    """Return the Moes parameters of ``contact`` along its main entrainment direction."""
    frame = flow_frame(contact)
    e = contact.reduced_modulus
    r = frame.radius_along
    two_u = 2.0 * lubricant.viscosity * contact.entrainment_speed / (e * r)
    w = contact.load / (e * r * r)
    return MoesParameters(
        M=w * two_u**-0.75,
        L=lubricant.pressure_viscosity * e * two_u**0.25,
        D=r / frame.radius_across,
        two_u=two_u,
    )


def _nijenbanning_central(M: float, L: float, D: float) -> float:
    """Central film h_c / (R sqrt(2U)) of the Nijenbanning, Venner & Moes (1994) fit, with the
    elastic-isoviscous asymptote capped at H_00 = 1.8/D (tests/ehl/test_published.py holds an
    independent transcription as the published reference)."""
    c = 1.0 + 0.006 * math.log(D) + 0.63 * D ** (4.0 / 7.0)
    h_ri = 145.0 * (1.0 + 0.796 * D ** (14.0 / 15.0)) ** (-15.0 / 7.0) / D / M**2
    h_ei = 3.18 * c ** (-14.0 / 25.0) * D ** (-1.0 / 15.0) * M ** (-2.0 / 15.0)
    h_00 = 1.8 / D
    s = 1.5 * (1.0 + math.exp(-1.2 * h_ei / h_ri))
    iso = (h_ri**1.5 + (h_ei**-4 + h_00**-4) ** -0.375) ** (2.0 * s / 3.0)
    if L <= 0.0:
        return iso ** (1.0 / s)
    h_rp = 1.29 * (1.0 + 0.691 * D) ** (-2.0 / 3.0) * L ** (2.0 / 3.0)
    h_ep = 1.48 * c ** (-7.0 / 20.0) * D ** (-1.0 / 24.0) * M ** (-1.0 / 12.0) * L**0.75
    piezo = (h_rp**-8 + h_ep**-8) ** (-s / 8.0)
    return (iso + piezo) ** (1.0 / s)


def hertzian_film_estimate(contact: Contact, lubricant: Lubricant) -> float:
    """Estimated central film in Hertzian units along the flow, H = h_c R / a^2 [-] (sizing
    only: the Nijenbanning et al. fit at the contact's Moes parameters)."""
    frame = flow_frame(contact)
    mp = moes_parameters(contact, lubricant)
    h_c = _nijenbanning_central(mp.M, mp.L, mp.D) * frame.radius_along * math.sqrt(mp.two_u)
    return h_c * frame.radius_along / frame.a**2


def domain_for_film(film: float, angle: float = 0.0) -> tuple[float, float, float]:
    """Domain (x_in, x_out, y_half) [semi-axes, flow frame] for a central film ``film`` in
    Hertzian units along the flow and an entrainment ``angle`` off x in Hertzian units [rad]:
    the inlet rule of the module docstring."""
    inlet = 1.0 + INLET_FACTOR * max(film, 0.0) ** (2.0 / 3.0)
    inlet = round(min(max(inlet, INLET_MIN), INLET_MAX), 2)
    side = 1.0 + max(SIDE_FACTOR, abs(math.sin(angle))) * (inlet - 1.0)
    side = round(min(max(side, SIDE_MIN), SIDE_MAX), 2)
    # the contact centre a node of every level down to 17 nodes along x (the central film and
    # the elastic approach are read there): x_out = inlet (16 - k) / k >= OUTLET
    k = math.floor(16.0 * inlet / (inlet + OUTLET))
    return (-float(inlet), float(inlet * (16 - k) / k), float(side))


def auto_domain(contact: Contact, lubricant: Lubricant) -> tuple[float, float, float]:
    """Return the automatic domain (x_in, x_out, y_half) of ``contact`` [semi-axes, flow
    frame] from its Moes parameters and ellipticity (module docstring).

    Examples: circular contacts (Barus) M = 20, L = 10: (-7.2, 1.66, 4.0); M = 100, L = 10:
    (-3.9, 1.59, 2.74); M >= 500: (-2.0, 1.56, 2.0).
    """
    return domain_for_film(hertzian_film_estimate(contact, lubricant), flow_frame(contact).angle)


def wanted_inlet(solution: ContactSolution, contact: Contact) -> float:
    """Inlet length [semi-axes] the ``solution``'s own central film asks for by the rule of
    the module docstring, unclamped."""
    frame = flow_frame(contact)
    film = solution.central_film_thickness * frame.radius_along / frame.a**2
    return 1.0 + INLET_FACTOR * max(film, 0.0) ** (2.0 / 3.0)


def inlet_is_long_enough(domain, solution: ContactSolution, contact: Contact) -> bool:
    """True when the inlet of ``domain`` is within INLET_SLACK semi-axes of the one the
    ``solution``'s own central film asks for (the check of the automatic domain; at most
    INLET_MAX)."""
    return -domain[0] >= min(wanted_inlet(solution, contact), INLET_MAX) - INLET_SLACK


def starved_inlet(solution: ContactSolution, contact: Contact) -> bool:
    """True when ``solution``'s film asks for a longer inlet than its domain has (by more than
    twice INLET_SLACK): on the automatic domain, nearly hydrodynamic contacts whose film is
    several times the Hertzian approach and wants more than INLET_MAX (Moes M = 20 on an
    ellipse of R_y/R_x = 100: film 21% low)."""
    if solution.domain is None:
        return False
    return -solution.domain[0] < wanted_inlet(solution, contact) - 2.0 * INLET_SLACK


def grid_family(contact: Contact) -> list[tuple[int, int]]:
    """Return the automatic grids (along, across) [nodes, flow frame], coarsest first."""
    square = math.degrees(flow_frame(contact).angle) >= SQUARE_ABOVE_DEG
    return [(n, n if square else (n + 1) // 2) for n in FAMILY]


def _resample(field: np.ndarray, old, new, shape: tuple[int, int]) -> np.ndarray:
    """Bilinear interpolation of nodal fields (..., ny, nx) over domain ``old`` onto ``shape``
    = (ny', nx') nodes over domain ``new`` (Hertzian units); beyond the old domain the edge
    values continue."""
    from scipy.interpolate import RegularGridInterpolator

    def axes(domain, ny, nx):
        x_in, x_out, y_half = domain
        return np.linspace(-y_half, y_half, ny), np.linspace(x_in, x_out, nx)

    y0, x0 = axes(old, *field.shape[-2:])
    y1, x1 = axes(new, *shape)
    yy, xx = np.meshgrid(np.clip(y1, y0[0], y0[-1]), np.clip(x1, x0[0], x0[-1]), indexing="ij")
    values = np.moveaxis(np.asarray(field, dtype=np.float64), (-2, -1), (0, 1))
    out = RegularGridInterpolator((y0, x0), values)((yy, xx))
    return np.ascontiguousarray(np.moveaxis(out, (0, 1), (-2, -1)))


def _moved_state(solution: ContactSolution, shape: tuple[int, int], domain) -> dict:
    """Warm-start state on ``shape`` (solver frame) over ``domain`` from ``solution``'s: the
    pressure (P = 0 on the edge) and, where thermal, the temperature columns interpolated
    bilinearly in Hertzian units (:func:`_resample`); H0 and frame kept."""
    st = solution.state
    out = {k: st[k] for k in ("H0", "mirror", "transposed") if k in st}
    pressure = _resample(st["P"], st["domain"], domain, shape)
    pressure[0, :] = pressure[-1, :] = pressure[:, 0] = pressure[:, -1] = 0.0
    out.update(P=pressure, shape=shape, domain=domain)
    column = st.get("temperature_column")
    if column is not None:
        out["temperature_column"] = _resample(column, st["domain"], domain, shape)
    return out


def refined_state(solution: ContactSolution, grid: tuple[int, int]) -> dict:
    """Warm-start state on ``grid`` (along, across; flow frame), the next grid of the family
    after ``solution``'s, over the same domain (:func:`_moved_state`)."""
    st = solution.state
    old = st["grid"] if isinstance(st["grid"], tuple) else (st["grid"], st["grid"])
    # the solution's own frame is the flow frame when its rows run across the flow
    shape = (grid[1], grid[0]) if tuple(st["shape"]) == (old[1], old[0]) else (grid[0], grid[1])
    return _moved_state(solution, shape, st["domain"])


def refined_start(solution: ContactSolution, grid: tuple[int, int]) -> ContactSolution:
    """``solution`` as the warm start of a solve on the finer ``grid`` (along, across; flow
    frame) over its domain (:func:`refined_state`, :func:`warm`)."""
    return warm(solution, refined_state(solution, grid))


def regridded_state(solution: ContactSolution, domain) -> dict:
    """Warm-start state over ``domain`` from ``solution``, solved on the same grid over another
    domain (:func:`_moved_state`; in Hertzian units X = x/a, Y = y/b of each contact a
    neighbouring load's pressure keeps its shape).

    The maps' columns need it: the automatic domain follows the film from load to load
    (:func:`auto_domain`), and a warm start that had to match the domain exactly was lost at
    most loads (the full multigrid start from the coarsest grid took 28% of an isothermal
    map build)."""
    out = _moved_state(solution, tuple(solution.state["shape"]), domain)
    out["grid"] = solution.state["grid"]
    return out


def warm(solution: ContactSolution, state: dict) -> ContactSolution:
    """``solution`` carrying ``state`` as its warm start (the fields are not used)."""
    return replace(solution, state=state)
