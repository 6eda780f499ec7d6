"""Benchmark the motion analysis per sweep point against the point's own integration.

For each point of a small parameter sweep of a periodically forced system the script times

* ``integration``: the point's own run, ``transient`` + ``periods`` forcing periods of RK4 with
  one Poincaré section per period (what the sweep does for every point);
* ``lyapunov``: ``largest_lyapunov`` as the sweep calls it (one renormalisation per forcing
  period), continued from the point's final state (no second transient) over
  ``lyapunov_periods`` periods;
* ``zero_one``: ``zero_one_test`` on the first section coordinate;
* ``spectrum`` and ``classify``: spectrum of the sampled first coordinate and the decision.

It prints one JSON line: median seconds per point of each stage, the Lyapunov/integration cost
ratio, the classes found, peak memory (``resource.getrusage``) and platform information. Numba
compilation is done once before timing and reported separately.

Systems live in ``SYSTEMS``; to add one, write a :class:`System` with its jitted
``rhs(t, y, *args)``, a function from the swept parameter to ``args`` and the parameter values,
and register it under a name for ``--system``.

``--system gear`` benchmarks the 6-DOF face-gear model exactly as the sweep runs a point
(:mod:`facegear_cli.sweep.point`): ``integration`` is :func:`facegear_cli.dynamics.simulate`
(event-located RK4, transient + recorded mesh periods), ``lyapunov`` is
:func:`facegear_cli.dynamics.largest_lyapunov_exponent` (Benettin on the event-located period
map) from the final state over ``lyapunov_periods`` mesh periods, ``zero_one`` the 0-1 test of
the Poincaré ``x_mesh`` series, ``spectrum`` that of the sampled ``x_mesh`` and ``classify`` the
decision. Points are pinion speeds of the Table 1 drive (configs/paper_table1.yaml) with a 30 um
transmission error, where the model goes through period-1, chaos, period-2, period-4 and a torus
(docs/reading-results.md); ``--periods``,
``--transient`` and ``--lyapunov-periods`` default to the config's values there. The gear line
also reports ``lyapunov_plain_rk4_*``: ``largest_lyapunov`` on
:func:`facegear_cli.dynamics.lyapunov_system` (plain RK4 on the right-hand side, no event
location), whose exponents of impacting motions are biased (it misses the saltation at contact
onset; the notes show it on the torus at 8800 rpm).

Usage: ``python scripts/bench_analysis.py [--system ueda|duffing|gear] [--points 4]
[--periods 1000]``
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numba
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from facegear_cli.analysis import (  # noqa: E402
    _kernels,
    classify,
    largest_lyapunov,
    spectrum,
    stroboscopic_sections,
    zero_one_test,
)
from facegear_cli.analysis._validate import coerce_args  # noqa: E402
from tests.analysis.models import duffing  # noqa: E402


@dataclass(frozen=True)
class System:
    """A periodically forced system to benchmark on.

    ``args_for(value)`` returns the rhs argument tuple at swept parameter ``value``; ``period`` is
    the forcing period in the rhs's time unit (1 for the nondimensional gear model).
    """

    rhs: Callable
    y0: tuple
    period: float
    steps_per_period: int
    args_for: Callable[[float], tuple]
    values: tuple
    parameter: str


SYSTEMS = {
    # Ueda x'' + 0.05 x' + x^3 = B cos t around the chaotic B = 7.5
    "ueda": System(
        rhs=duffing,
        y0=(2.5, 0.0),
        period=2 * np.pi,
        steps_per_period=100,
        args_for=lambda b: (np.array([0.05, 0.0, 1.0, b, 1.0]),),
        values=(5.0, 6.0, 7.5, 9.0, 10.0, 12.0),
        parameter="B",
    ),
    # double-well Duffing x'' + 0.3 x' - x + x^3 = gamma cos 1.2 t: period 1, 2, 4, 5, chaos
    "duffing": System(
        rhs=duffing,
        y0=(1.0, 0.0),
        period=2 * np.pi / 1.2,
        steps_per_period=100,
        args_for=lambda g: (np.array([0.3, -1.0, 1.0, g, 1.2]),),
        values=(0.20, 0.28, 0.29, 0.37, 0.50, 0.65),
        parameter="gamma",
    ),
}


def run_point(
    system: System, value: float, periods: int, transient: int, lyapunov_periods: int
) -> dict:
    """Analyse one sweep point and return the stage timings [s] and results."""
    args = coerce_args(system.args_for(value))
    spp = system.steps_per_period
    dt = system.period / spp
    y0 = np.array(system.y0, dtype=np.float64)

    t0 = time.perf_counter()
    y_start = _kernels.rk4_integrate(system.rhs, y0, 0.0, dt, transient * spp, args)
    sections = stroboscopic_sections(
        system.rhs,
        y_start,
        steps_per_period=spp,
        n_periods=periods,
        period=system.period,
        t0=transient * system.period,
        args=args,
    )
    t1 = time.perf_counter()
    t_end = (transient + periods) * system.period
    lyap = largest_lyapunov(
        system.rhs,
        sections[-1],
        dt=dt,
        n_steps=lyapunov_periods * spp,
        args=args,
        renormalize_every=spp,
        t0=t_end,
    )
    t2 = time.perf_counter()
    k = zero_one_test(sections[:, 0])
    t3 = time.perf_counter()
    spectrum(sections[:, 0], system.period)
    t4 = time.perf_counter()
    motion = classify(sections, lyapunov=lyap.exponent * system.period, zero_one_k=k)
    t5 = time.perf_counter()
    return {
        "integration": t1 - t0,
        "lyapunov": t2 - t1,
        "zero_one": t3 - t2,
        "spectrum": t4 - t3,
        "classify": t5 - t4,
        "value": value,
        "motion": motion.motion,
        "lyapunov_per_period": lyap.exponent * system.period,
        "zero_one_k": k,
    }


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--system", choices=sorted(SYSTEMS) + ["gear"], default="ueda")
    parser.add_argument("--points", type=int, default=6, help="sweep points (<= values listed)")
    parser.add_argument(
        "--periods",
        type=int,
        default=None,
        help="recorded forcing periods (default 1000; gear: the config's)",
    )
    parser.add_argument(
        "--transient", type=int, default=None, help="transient forcing periods (500; gear: config)"
    )
    parser.add_argument(
        "--lyapunov-periods",
        type=int,
        default=None,
        help="periods averaged by the Lyapunov estimate (300; gear: config)",
    )
    opts = parser.parse_args(argv)
    if opts.system == "gear":
        _gear_main(opts)
        return
    opts.periods = 1000 if opts.periods is None else opts.periods
    opts.transient = 500 if opts.transient is None else opts.transient
    opts.lyapunov_periods = 300 if opts.lyapunov_periods is None else opts.lyapunov_periods
    system = SYSTEMS[opts.system]
    values = system.values[: max(1, opts.points)]

    t0 = time.perf_counter()
    run_point(system, values[0], 20, 2, 10)  # compile (or load from the numba cache)
    compile_time = time.perf_counter() - t0

    points = [
        run_point(system, v, opts.periods, opts.transient, opts.lyapunov_periods) for v in values
    ]
    print(
        json.dumps(_report(opts, system.parameter, system.steps_per_period, compile_time, points))
    )


STAGES = ("integration", "lyapunov", "zero_one", "spectrum", "classify")


def _report(
    opts,
    parameter: str,
    steps_per_period: int,
    compile_time: float,
    points: list[dict],
    extra: dict | None = None,
) -> dict:
    """The JSON report: medians per point of each stage, ratios, classes, memory, platform."""
    stages = STAGES
    median = {s: float(np.median([p[s] for p in points])) for s in stages}
    maxrss_kb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    report = {
        "benchmark": "analysis",
        "system": opts.system,
        "parameter": parameter,
        "points": len(points),
        "periods": opts.periods,
        "transient_periods": opts.transient,
        "lyapunov_periods": opts.lyapunov_periods,
        "steps_per_period": steps_per_period,
        "compile_s": compile_time,
        **{f"{s}_s_per_point": median[s] for s in stages},
        "lyapunov_to_integration": median["lyapunov"] / median["integration"],
        "analysis_to_integration": sum(median[s] for s in stages[1:]) / median["integration"],
        "classes": {str(p["value"]): p["motion"] for p in points},
        "lyapunov_per_period": {
            str(p["value"]): round(p["lyapunov_per_period"], 4) for p in points
        },
        "zero_one_k": {str(p["value"]): round(p["zero_one_k"], 3) for p in points},
        "peak_memory_mb": maxrss_kb / 1024.0 if sys.platform != "darwin" else maxrss_kb / 2**20,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "numba": numba.__version__,
        "machine": platform.machine(),
        "platform": platform.platform(),
        "cpu_count": os.cpu_count(),
    }
    report.update(extra or {})
    return report


# --------------------------------------------------------------------------------------------
# The face-gear model, run as the sweep runs a point

GEAR_CONFIG = os.path.join(
    os.path.dirname(os.path.abspath(__file__)), "..", "configs", "paper_table1.yaml"
)
#: Pinion speeds [rpm] at 30 um transmission error: period-1, chaos, period-2, period-4, torus,
#: chaos (classes as found in docs/reading-results.md).
GEAR_SPEEDS = (3000.0, 7800.0, 8400.0, 8600.0, 8800.0, 7600.0)
GEAR_OVERRIDES = ("dynamics.transmission_error_um=30",)


def _gear_config(speed: float, opts):
    from facegear_cli.config import load_config

    overrides = [*GEAR_OVERRIDES, f"operating.pinion_speed_rpm={speed}"]
    for key, value in (
        ("dynamics.recorded_periods", opts.periods),
        ("dynamics.transient_periods", opts.transient),
        ("numerics.lyapunov_periods", opts.lyapunov_periods),
    ):
        if value is not None:
            overrides.append(f"{key}={value}")
    return load_config(GEAR_CONFIG, overrides)


def run_gear_point(config) -> dict:
    """Time the stages of one gear sweep point as :mod:`facegear_cli.sweep.point` runs them.

    Also times the plain-RK4 Benettin estimate (``largest_lyapunov`` on ``lyapunov_system``,
    what the sweep used before it moved to the event-located map) for comparison.
    """
    from facegear_cli.dynamics import largest_lyapunov_exponent, lyapunov_system, simulate
    from facegear_cli.sweep import build

    cycle = build.mesh_cycle(config)
    model = build.gear_model(config, float(np.mean(cycle.stiffness)))
    run = build.run_settings(config)
    periods = config.numerics.lyapunov_periods
    t0 = time.perf_counter()
    response = simulate(model, cycle, run)
    t1 = time.perf_counter()
    lyap = largest_lyapunov_exponent(model, cycle, run, response.final_state, periods=periods)
    t2 = time.perf_counter()
    sections = np.asarray(response.poincare)
    k = zero_one_test(sections[:, 0])
    t3 = time.perf_counter()
    freq, amp = spectrum(np.asarray(response.mesh_displacement), 1.0 / run.samples_per_period)
    t4 = time.perf_counter()
    motion = classify(sections, lyapunov=lyap.exponent, zero_one_k=k, spectrum=(freq, amp))
    t5 = time.perf_counter()
    rhs, _, args = lyapunov_system(model, cycle, run)
    plain = largest_lyapunov(
        rhs,
        np.asarray(response.final_state, dtype=np.float64),
        dt=1.0 / run.steps_per_period,
        n_steps=periods * run.steps_per_period,
        args=args,
        renormalize_every=run.steps_per_period,
    )
    t6 = time.perf_counter()
    return {
        "integration": t1 - t0,
        "lyapunov": t2 - t1,
        "zero_one": t3 - t2,
        "spectrum": t4 - t3,
        "classify": t5 - t4,
        "lyapunov_plain_rk4": t6 - t5,
        "value": config.operating.pinion_speed_rpm,
        "motion": motion.motion,
        "lyapunov_per_period": lyap.exponent,
        "lyapunov_plain_rk4_per_period": plain.exponent,
        "zero_one_k": k,
    }


def _gear_main(opts) -> None:
    speeds = GEAR_SPEEDS[: max(1, opts.points)]
    t0 = time.perf_counter()
    warm = argparse.Namespace(periods=32, transient=2, lyapunov_periods=10)
    run_gear_point(_gear_config(speeds[0], warm))  # compile (or load from the numba cache)
    compile_time = time.perf_counter() - t0
    configs = [_gear_config(v, opts) for v in speeds]
    points = [run_gear_point(c) for c in configs]
    d = configs[0].dynamics
    opts.periods, opts.transient = d.recorded_periods, d.transient_periods
    opts.lyapunov_periods = configs[0].numerics.lyapunov_periods
    plain = float(np.median([p["lyapunov_plain_rk4"] for p in points]))
    integration = float(np.median([p["integration"] for p in points]))
    extra = {
        "config": "configs/paper_table1.yaml + " + " ".join(GEAR_OVERRIDES),
        "lyapunov_plain_rk4_s_per_point": plain,
        "lyapunov_plain_rk4_to_integration": plain / integration,
        "lyapunov_plain_rk4_per_period": {
            str(p["value"]): round(p["lyapunov_plain_rk4_per_period"], 4) for p in points
        },
        "lyapunov_to_integration_max": max(p["lyapunov"] / p["integration"] for p in points),
    }
    print(
        json.dumps(
            _report(
                opts,
                "operating.pinion_speed_rpm [rpm]",
                d.steps_per_period,
                compile_time,
                points,
                extra,
            )
        )
    )


if __name__ == "__main__":
    main()
