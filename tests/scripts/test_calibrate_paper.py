"""scripts/calibrate_paper.py and scripts/reproduce_paper.py on small cases (issue 13).

Kind 4 (contracts): parameters map onto the config keys within their bounds, coarse sweeps
sample every window of the paper, the memo makes a killed search resume without re-evaluating,
and the calibrated YAML is a loadable config whose calibrated values are commented as such.
"""

import importlib.util
import json
import sys
from pathlib import Path

import numpy as np
import pytest

from facegear_cli.config import load_config
from facegear_cli.sweep.paper import WINDOWS

SCRIPTS = Path(__file__).resolve().parents[2] / "scripts"
TINY = [
    "mesh.source=analytic",  # the search machinery, not the LTCA (tested in tests/sweep)
    "dynamics.steps_per_period=64",
    "dynamics.samples_per_period=8",
    "dynamics.transient_periods=20",
    "dynamics.recorded_periods=24",
    "numerics.lyapunov_periods=10",
]


def _load(name):
    spec = importlib.util.spec_from_file_location(name, SCRIPTS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def cal():
    return _load("calibrate_paper")


def test_parameters_round_trip_and_set_their_keys(cal):
    for p in cal.PARAMETERS:
        assert p.low < p.high and p.why
        for u in (0.0, 0.3, 1.0):
            assert p.unit(p.value(u)) == pytest.approx(u, abs=1e-12)
        assert p.value(0.0) == pytest.approx(p.low) and p.value(1.0) == pytest.approx(p.high)
    values = cal.physical(np.full(len(cal.PARAMETERS), 0.3))
    speed = load_config(cal.CONFIGS["speed"], cal.overrides_for(values, "speed"))
    stiffness = load_config(cal.CONFIGS["stiffness"], cal.overrides_for(values, "stiffness"))
    assert speed.dynamics.transmission_error_harmonics == pytest.approx((1.0, -0.32, -0.2))
    assert speed.dynamics.half_backlash_um == pytest.approx(25.0 + 0.3 * 75.0)
    assert speed.supports.face_gear.damping_ratio == pytest.approx(0.01 + 0.3 * 0.07)
    k_p = values["speed_figure_pinion_support_n_per_m"]
    assert speed.supports.pinion.stiffness_n_per_m == pytest.approx(k_p)
    assert stiffness.supports.pinion.stiffness_n_per_m != pytest.approx(k_p)  # Fig. 12 sweeps it


def test_defaults_are_the_configs_own_values(cal):
    values = cal.physical(cal.defaults([]))
    config = load_config(cal.CONFIGS["speed"])
    assert values["transmission_error_um"] == pytest.approx(config.dynamics.transmission_error_um)
    assert values["te_harmonic_2"] == pytest.approx(0.0)
    assert values["half_backlash_um"] == pytest.approx(config.dynamics.half_backlash_um)


@pytest.mark.parametrize("study", ["speed", "stiffness"])
def test_coarse_sweeps_put_points_in_every_window(cal, study):
    values = cal.window_values(study, 3)
    for w in WINDOWS[study]:
        assert sum(w.contains(v) for v in values) == 3
    config = cal.study_config(study, [], None, 3)
    assert list(config.sweep.grid()) == pytest.approx(values)
    assert config.dynamics.transient_periods == 400


def test_a_generation_is_evaluated_only_when_it_fits_the_budget(cal):
    # 40 evaluations took 400 s: 40 more cost about 400 s, so they fit 800 s and not 799 s
    assert cal.generation_fits(400.0, 40, 40, 800.0)
    assert not cal.generation_fits(400.0, 40, 40, 799.0)
    assert cal.generation_fits(400.0, 40, 0, 100.0)  # a generation replayed from the memo
    assert cal.generation_fits(0.0, 0, 40, 1.0)  # no cost known yet: the first one runs
    assert not cal.generation_fits(5.0, 0, 40, 1.0)


@pytest.mark.slow
def test_search_resumes_from_its_memo_and_writes_the_calibrated_config(cal, tmp_path, capsys):
    args = [
        "--budget-minutes",
        "0.05",
        "--popsize",
        "1",
        "--maxiter",
        "1",
        "--per-window",
        "1",
        "--jobs",
        "1",
        "--no-verify",
        "--workdir",
        str(tmp_path),
        "--write",
        "",
    ]
    args += [f"--set={s}" for s in TINY]
    assert cal.main(args) == 0
    first = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    memo = (tmp_path / "memo.jsonl").read_text().splitlines()
    assert first["evaluations"] == len(memo) >= 1
    assert cal.main(args) == 0  # a second run replays from the memo: nothing new evaluated
    second = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert (tmp_path / "memo.jsonl").read_text().splitlines() == memo
    assert second["values"] == first["values"]
    out = tmp_path / "calibrated.yaml"
    cal.write_calibrated(out, first["values"], {"speed": 0.5, "stiffness": 0.6}, "test")
    text = out.read_text()
    base = SCRIPTS.parent / "configs" / "paper_table1.yaml"
    out.write_text(text.replace("base: paper_table1.yaml", f"base: {base}"))
    config = load_config(out)
    assert config.dynamics.half_backlash_um == pytest.approx(
        first["values"]["half_backlash_um"], rel=1e-3
    )
    for line in text.splitlines():
        if ":" in line and not line.lstrip().startswith("#") and line.rstrip()[-1] != ":":
            if not line.startswith("base"):
                assert "calibrated" in line, line


def test_reproduce_reads_the_calibrated_values(tmp_path):
    rep = _load("reproduce_paper")
    path = tmp_path / "c.yaml"
    path.write_text(
        "base: paper_table1.yaml\ndynamics:\n  transmission_error_um: 12.5\n"
        "  transmission_error_harmonics: [1.0, 0.25]\n"
    )
    sets = rep.calibrated_overrides(path)
    assert sets == [
        "dynamics.transmission_error_um=12.5",
        "dynamics.transmission_error_harmonics=[1.0, 0.25]",
    ]
