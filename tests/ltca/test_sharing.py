"""Load sharing of Eq. 28-29 on synthetic deflection laws.

Kind 1/2 (reference solutions and invariants): linear springs and Hertz laws with closed-form
sharing, pairs held open by an unloaded separation, the continuation outside the map's loads
(C1, levelling off), and the Newton start. The laws are built from their parts exactly as the
LTCA builds them (:func:`facegear_cli.ltca.sharing.deflection_curves`).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from facegear_cli.ltca.problem import unloaded_separation
from facegear_cli.ltca.sharing import deflection_curves, share_load

LOADS = 9600.0 * np.geomspace(0.05, 3.0, 12)
N_PHASE = 16


def _curves(global_c=(2e-9, 3e-9), hertz=(0.0, 0.0), film=(0.0, 0.0), separation=(0.0, 0.0),
            thermal=(0.0, 0.0), active_second=None, film_power=0.0):  # fmt: skip
    """Two pairs: D_n = g_n F + e_n F^(2/3) - h_n F^film_power + t_n F^(1/2) + s_n at every
    phase."""
    shape = (N_PHASE, 2, LOADS.size)

    def part(values, power):
        out = np.empty(shape)
        for n in range(2):
            out[:, n, :] = values[n] * LOADS**power
        return out

    active = np.ones((N_PHASE, 2), dtype=bool)
    if active_second is not None:
        active[:, 1] = active_second
    return deflection_curves(
        LOADS,
        global_compliance=part(global_c, 0.0),
        elastic=part(hertz, 2.0 / 3.0),
        film=part(film, film_power),
        thermal=part(thermal, 0.5),
        separation=np.tile(np.asarray(separation, dtype=float), (N_PHASE, 1)),
        active=active,
    )


def test_linear_springs_share_by_stiffness():
    # C = g1 F1 = g2 F2, F1 + F2 = F: F1 = F g2 / (g1 + g2); the mesh compliance g1 g2/(g1+g2)
    sol = share_load(9600.0, _curves())
    f1 = 9600.0 * 3e-9 / 5e-9
    np.testing.assert_allclose(sol.load[:, 0], f1, rtol=1e-9)
    np.testing.assert_allclose(sol.load.sum(axis=1), 9600.0, rtol=1e-10)
    np.testing.assert_allclose(sol.deflection, 2e-9 * f1, rtol=1e-9)
    np.testing.assert_allclose(sol.slope, 2e-9 * 3e-9 / 5e-9, rtol=1e-9)
    assert sol.converged.all()


def test_hertz_laws_share_by_the_three_halves_power():
    # C = e_n F_n^(2/3) for both: F1 / F2 = (e2 / e1)^(3/2)
    sol = share_load(9600.0, _curves(global_c=(0.0, 0.0), hertz=(1e-8, 2e-8)))
    np.testing.assert_allclose(sol.load[:, 0] / sol.load[:, 1], 2.0**1.5, rtol=1e-8)
    np.testing.assert_allclose(sol.load.sum(axis=1), 9600.0, rtol=1e-10)


def test_separation_delays_a_pair():
    # pair 2 open by s: F2 = (C - s)/g2 once C > s, zero below (Eq. 28 with the TCA gap)
    s = 5e-6
    sol = share_load(9600.0, _curves(separation=(0.0, s)))
    f2 = (9600.0 * 2e-9 - s) / 5e-9
    np.testing.assert_allclose(sol.load[:, 1], f2, rtol=1e-9)
    light = share_load(1000.0, _curves(separation=(0.0, s)))  # C = 2 um < s: pair 2 idle
    np.testing.assert_allclose(light.load[:, 1], 0.0, atol=0.0)
    np.testing.assert_allclose(light.load[:, 0], 1000.0, rtol=1e-10)


def test_single_pair_carries_everything():
    sol = share_load(9600.0, _curves(active_second=False))
    np.testing.assert_allclose(sol.load[:, 0], 9600.0, rtol=1e-12)
    np.testing.assert_allclose(sol.load[:, 1], 0.0)
    np.testing.assert_allclose(sol.deflection, 2e-9 * 9600.0, rtol=1e-9)


def test_film_offsets_the_zero_load_deflection():
    # with a film h the pair starts to carry at C = s - h; below the lightest map load the
    # local law continues as F^(2/3) with the film held (module docstring of sharing)
    h = 1e-6
    curves = _curves(global_c=(0.0, 0.0), hertz=(1e-8, 1e-8), film=(h, h))
    tiny = share_load(1.0, curves)  # 1 N << 0.05 F_s
    np.testing.assert_allclose(tiny.load.sum(axis=1), 1.0, rtol=1e-9)
    np.testing.assert_allclose(tiny.deflection, 1e-8 * 0.5 ** (2 / 3) - h, rtol=1e-6)


def test_thermal_growth_lowers_the_deflection():
    # delta_T = t F^(1/2) with t < 0 (the heated teeth thicken): C = g F + t F^(1/2), one pair
    curves = _curves(thermal=(-1e-8, -1e-8), active_second=False)
    sol = share_load(9600.0, curves)
    np.testing.assert_allclose(sol.deflection, 2e-9 * 9600.0 - 1e-8 * 9600.0**0.5, rtol=1e-9)


@settings(max_examples=30, deadline=None)
@given(
    force=st.floats(100.0, 30000.0),
    g=st.tuples(st.floats(5e-10, 5e-9), st.floats(5e-10, 5e-9)),
    e=st.tuples(st.floats(0.0, 5e-8), st.floats(0.0, 5e-8)),
    s=st.floats(0.0, 2e-5),
)
def test_equilibrium_and_compatibility_hold(force, g, e, s):
    # Eq. 29: loads sum to F_m; Eq. 28: every loaded pair has deflection C, an idle pair's
    # zero-load deflection is at least C
    curves = _curves(global_c=g, hertz=e, separation=(0.0, s))
    sol = share_load(force, curves)
    assert sol.converged.all()
    np.testing.assert_allclose(sol.load.sum(axis=1), force, rtol=1e-9)
    f = sol.load[0]
    deflection = [g[n] * f[n] + e[n] * f[n] ** (2 / 3) + (s if n else 0.0) for n in range(2)]
    for n in range(2):
        if f[n] > 0:
            assert deflection[n] == pytest.approx(sol.deflection[0], rel=1e-7, abs=1e-15)
        else:
            assert (s if n else 0.0) >= sol.deflection[0] * (1 - 1e-9)


def test_start_from_the_dry_solution_gives_the_same_answer():
    wet = _curves(global_c=(2e-9, 2.5e-9), hertz=(1e-8, 1.5e-8), film=(5e-7, 8e-7))
    dry = _curves(global_c=(2e-9, 2.5e-9), hertz=(1e-8, 1.5e-8))
    start = share_load(9600.0, dry)
    a = share_load(9600.0, wet, start=start)
    b = share_load(9600.0, wet)
    np.testing.assert_allclose(a.load, b.load, rtol=1e-8)
    assert a.iterations.sum() <= b.iterations.sum()


def test_unloaded_separation_from_transmission_error():
    # the leading pair (largest TE) touches; the other is open by dTE x its normal arm
    te = np.array([[1e-5, 0.0], [0.0, 2e-5], [3e-6, 0.0]])
    arm = np.full((3, 2), 0.156)
    active = np.array([[True, True], [True, True], [True, False]])
    s = unloaded_separation(te, arm, active)
    np.testing.assert_allclose(s, [[0.0, 1e-5 * 0.156], [2e-5 * 0.156, 0.0], [0.0, 0.0]])
    zero = unloaded_separation(np.zeros((3, 2)), arm, active)
    np.testing.assert_array_equal(zero, 0.0)


def test_the_laws_continue_smoothly_outside_the_map():
    # _kernels.cubic_value: outside the map's loads a smart variable leaves with its end slope and
    # levels off within TAIL, so dD/dF (the LTCA's tangent stiffness) is continuous where a pair
    # load crosses the lightest or the heaviest map load. An EHL film h ~ F^-0.07
    # (Hamrock-Dowson's load exponent -0.067) has ln h of slope -0.07: with a constant
    # continuation dD/dF jumped by -h (-0.07) / F at the ends.
    from facegear_cli.ltca._kernels import TAIL

    h0 = 1e-6  # the film at the lightest map load
    curves = _curves(global_c=(2e-9, 2e-9), hertz=(1e-8, 1e-8), film=(h0 * LOADS[0] ** 0.07,) * 2,
                     film_power=-0.07, active_second=False)  # fmt: skip
    for end in (LOADS[0], LOADS[-1]):
        below, above = share_load(end * (1 - 1e-7), curves), share_load(end * (1 + 1e-7), curves)
        np.testing.assert_allclose(below.slope, above.slope, rtol=1e-5)
        np.testing.assert_allclose(below.deflection, above.deflection, rtol=1e-5)
    # far below the map the film levels off at h0 exp(0.07 TAIL): D(F -> 0) = -that
    tiny = share_load(1e-6 * LOADS[0], curves)
    np.testing.assert_allclose(tiny.deflection, -h0 * np.exp(0.07 * TAIL), rtol=1e-4)
