"""The coupled loop on the real LTCA in sweeps, and the EHL maps across a sweep (issue 13).

Kind 4 (contracts), on the dry (hertz) local model with small maps: a coupled sweep records
its iterations and per-pair loads, a re-run that changes only dynamics and support keys builds
no map (the cache's counts, not timings), a process reads a map file once however many points
it runs, and two shards started together on an empty shared cache both build the missing map
safely and merge to the unsharded run.
"""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

from facegear_cli.config import load_config
from facegear_cli.io.sweep_file import merge_sweeps, read_sweep
from facegear_cli.ltca import cache
from facegear_cli.sweep import build
from facegear_cli.sweep.coupling import relative_change
from facegear_cli.sweep.runner import plan_sweep, run_sweep

LTCA = [
    "mesh.source=ltca",
    "mesh.local_contact=hertz",
    "mesh.map_positions=8",
    "mesh.map_loads=5",
    "mesh.map_speeds=2",
    "mesh.phase_points=32",
    "numerics.ehl_grid=33",
    "dynamics.steps_per_period=64",
    "dynamics.samples_per_period=8",
    "dynamics.transient_periods=100",
    "dynamics.recorded_periods=32",
    "numerics.lyapunov=false",
]


@pytest.fixture
def fresh_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("FACEGEAR_CACHE", str(tmp_path / "cache"))
    monkeypatch.setattr(cache, "_LOADED", {})
    monkeypatch.setattr(cache, "STATS", cache.collections.Counter())
    # the LTCA problems a process keeps (an earlier test's equal problem skipped the map reads)
    monkeypatch.setattr(build, "_LTCA_PROBLEMS", {})
    return tmp_path / "cache" / "ehl-maps"


def _maps(directory):
    return {p.name: p.stat().st_mtime_ns for p in directory.iterdir() if p.suffix == ".h5"}


def test_coupled_sweep_reuses_maps_when_only_dynamics_change(tiny_config, tmp_path, fresh_cache):
    config = load_config(tiny_config, [*LTCA, "sweep.points=2"])
    first = run_sweep(plan_sweep(config), tmp_path / "a.h5", jobs=1)
    assert first.statuses.get("error", 0) == 0
    assert cache.STATS["built"] == 1
    maps = _maps(fresh_cache)
    assert len(maps) == 1
    data = read_sweep(tmp_path / "a.h5")
    assert np.all(data["coupling_iterations"] >= 2)  # the force-dependent mesh iterated
    assert data["mesh_cycle/pair_load_n"].shape == (2, 32, 2)

    cache._LOADED.clear()  # as a new process would start
    build._LTCA_PROBLEMS.clear()
    changed = load_config(
        tiny_config,
        [
            *LTCA,
            "sweep.points=2",
            "dynamics.mesh_damping_ratio=0.04",
            "dynamics.half_backlash_um=70",
            "supports.face_gear.stiffness_n_per_m=2e9",
            "numerics.max_coupling_iterations=3",
        ],
    )
    run_sweep(plan_sweep(changed), tmp_path / "b.h5", jobs=1)
    assert cache.STATS["built"] == 1  # no new map
    assert cache.STATS["hit"] == 1  # the file read once by this process ...
    assert cache.STATS["memo"] >= 2  # ... and reused for the plan and every point
    assert _maps(fresh_cache) == maps  # not rewritten


def test_converged_sweep_point_is_self_consistent(tiny_config, tmp_path, fresh_cache):
    """An LTCA at the stored dynamic force reproduces the stored cycle within the tolerance."""
    from facegear_cli.sweep import build

    config = load_config(tiny_config, [*LTCA, "sweep.points=1", "sweep.stop=1500"])
    run_sweep(plan_sweep(config), tmp_path / "one.h5", jobs=1)
    data = read_sweep(tmp_path / "one.h5")
    assert data["status"][0] == "ok", data["coupling_residual"]
    point = plan_sweep(config).points[0]
    again = build.ltca_problem(point).solve(np.maximum(data["mesh_cycle/mesh_force_n"][0], 0))
    tol = config.numerics.coupling_tolerance
    assert relative_change(again.cycle.stiffness, data["mesh_cycle/stiffness_n_per_m"][0]) <= tol
    assert relative_change(again.pair_load, data["mesh_cycle/pair_load_n"][0]) <= tol


@pytest.mark.slow
def test_concurrent_shards_build_the_missing_map_safely(tiny_config, tmp_path, fresh_cache):
    env = dict(os.environ, FACEGEAR_CACHE=str(fresh_cache.parent))
    sets = [a for s in [*LTCA, "sweep.points=4"] for a in ("--set", s)]
    command = [sys.executable, "-m", "facegear_cli", "sweep", str(tiny_config), "--quiet", *sets]
    shards = [tmp_path / f"s{k}.h5" for k in (1, 2)]
    procs = [
        subprocess.Popen([*command, "--shard", f"{k}/2", "-o", str(out)], env=env)
        for k, out in zip((1, 2), shards, strict=True)
    ]
    assert [p.wait(timeout=600) for p in procs] == [0, 0]
    assert len(_maps(fresh_cache)) == 1  # both built it; one complete file stays
    assert not [p for p in fresh_cache.iterdir() if p.suffix == ".tmp"]
    merge_sweeps(shards, tmp_path / "merged.h5")
    whole = subprocess.run([*command, "-o", str(tmp_path / "whole.h5")], env=env)
    assert whole.returncode == 0
    a, b = read_sweep(tmp_path / "merged.h5"), read_sweep(tmp_path / "whole.h5")
    for name in a:
        if name not in ("attrs", "units"):
            np.testing.assert_array_equal(a[name], b[name], err_msg=name)
