"""scripts/bench_sweep.py and scripts/compare_local_contact.py on tiny analytic sweeps.

Kind 4 (contracts): the benchmark prints one JSON line with its figures; the comparison report
has the regime, difference and mesh tables of every model pair.
"""

import json

import pytest

from tests.scripts.test_calibrate_paper import TINY, _load
from tests.sweep.conftest import CONFIGS
from tests.sweep.conftest import TINY as TINY_SWEEP


@pytest.mark.slow
def test_bench_sweep_prints_one_json_line(capsys):
    bench = _load("bench_sweep")
    args = ["--points", "2", "--config", str(CONFIGS / "speed.yaml")]
    assert bench.main(args + [f"--set={s}" for s in TINY]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == 1
    out = json.loads(lines[0])
    for key in (
        "warm_sweep_s",
        "speedup_2_workers",
        "fig11_estimate_2_workers_s",
        "median_coupling_iterations_period_1",
        "peak_rss_worker_mib",
        "machine",
    ):
        assert key in out, key
    assert out["mesh_source"] == "analytic"
    assert all(v > 0 for v in out["peak_rss_worker_mib"].values())


@pytest.mark.slow
def test_bench_sweep_times_the_maps_the_sweep_uses(capsys, tmp_path):
    # the cold build is of the sweep's own maps (over its speed range): the timed sweeps then
    # only read them, so this process builds exactly the maps the build reported
    from tests.sweep.test_coupled_ltca import LTCA

    bench = _load("bench_sweep")
    args = ["--points", "2", "--skip-one-worker", "--cache", str(tmp_path / "cache")]
    args += ["--config", str(CONFIGS / "speed.yaml")]
    assert bench.main(args + [f"--set={s}" for s in LTCA]) == 0
    out = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert out["mesh_source"] == "ltca"
    assert out["maps"] == ["built"]
    assert out["map_builds_in_this_process"] == 1
    assert out["cold_map_build_s"] > 0


def test_compare_report_has_every_table(tmp_path):
    from facegear_cli.config import load_config
    from facegear_cli.sweep.runner import plan_sweep, run_sweep

    compare = _load("compare_local_contact")
    tiny_config = tmp_path / "tiny.yaml"
    tiny_config.write_text(TINY_SWEEP.format(base=CONFIGS / "paper_table1.yaml", points=3))
    files = {}
    for name, te in (("smooth", 5), ("rough", 40)):
        config = load_config(tiny_config, [f"dynamics.transmission_error_um={te}"])
        files[name] = tmp_path / f"{name}.h5"
        run_sweep(plan_sweep(config), files[name], jobs=1)
    text = "\n".join(compare.report(files, {"smooth": 1.0, "rough": 2.0}, []))
    assert "### `smooth` (agreement with the paper" in text
    assert "### `smooth` (a) vs `rough` (b)" in text
    assert "| model | speed [rpm] | mean k_m [N/m]" in text
