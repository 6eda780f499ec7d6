"""Regime maps, two-direction continuation and refinement through the one runner (issue 14).

Kind 4 (contracts, DESIGN.md §4-5): the branch axis and its attribute, the map layout with the
dimension scales parameter_x/parameter_y, refinement_level and the bisection of differing
neighbours, shard merge equality and resume equality for maps, continuations and refined
sweeps, the chain scheduler's order and seeds, info --json keys, the map plot; bad options.
"""

from __future__ import annotations

import json

import h5py
import numpy as np
import pytest

from facegear_cli.cli import main
from facegear_cli.io.sweep_file import PointRecord, read_sweep
from facegear_cli.sweep.runner import Chain, _Inline, _Loky, run_chains
from tests.sweep.conftest import CONFIGS

TINY = """\
base: {base}
dynamics:
  steps_per_period: 64
  samples_per_period: 8
  transient_periods: 30
  recorded_periods: 24
  transmission_error_um: 30
numerics:
  lyapunov_periods: 12
sweep:
  key: operating.pinion_speed_rpm
  start: 6000.0
  stop: 9000.0
  points: {points}
map:
  x: {{key: operating.pinion_speed_rpm, start: 6000.0, stop: 9000.0, points: 4}}
  y: {{key: supports.pinion.stiffness_n_per_m, start: 6.0e8, stop: 1.8e9, points: 3}}
"""


@pytest.fixture
def config(tmp_path):
    def make(points: int = 5):
        path = tmp_path / f"tiny{points}.yaml"
        path.write_text(TINY.format(base=CONFIGS / "paper_table1.yaml", points=points))
        return path

    return make


def _run(capsys, command, config, out, *extra):
    code = main([command, str(config), "-o", str(out), "--quiet", *map(str, extra)])
    _, err = capsys.readouterr()
    assert code == 0, err
    return read_sweep(out)


def _assert_same(a: dict, b: dict) -> None:
    assert set(a) == set(b)
    for name in a:
        if name in ("attrs", "units"):
            continue
        np.testing.assert_array_equal(a[name], b[name], err_msg=name)
    for key in ("config_sha256", "sweep_key", "continuation", "refine_levels"):
        assert a["attrs"].get(key) == b["attrs"].get(key)


def test_both_directions_have_a_branch_axis(tmp_path, capsys, config):
    data = _run(capsys, "sweep", config(5), tmp_path / "b.h5", "--continuation", "both")
    assert data["status"].shape == (2, 5)
    assert data["poincare"].shape == (2, 5, 24, 10)
    assert data["floquet_multipliers"].shape == (2, 5, 10)
    assert data["floquet_multipliers"].dtype == np.complex128
    assert data["final_state"].shape == (2, 5, 10)
    assert data["parameter"].shape == (5,) and data["point_index"].shape == (5,)
    assert list(data["branch"]) == ["up", "down"]
    assert data["attrs"]["continuation"] == "both"
    with h5py.File(tmp_path / "b.h5") as f:
        assert f["status"].attrs["branches"] == "up down"
        assert f["status"].dims[0][0].name == "/branch"
        assert f["status"].dims[1][0].name == "/parameter"
    # NaN multipliers exactly where the motion is not periodic, finite where it is
    periodic = data["period"] > 0
    assert np.all(np.isfinite(data["floquet_multipliers"][periodic]))
    assert np.all(np.isnan(data["floquet_multipliers"][~periodic]))
    # the first point of each direction starts from the static state: both chains agree there
    # with an independent run of that point
    none = _run(capsys, "sweep", config(5), tmp_path / "n.h5")
    np.testing.assert_array_equal(data["poincare"][0, 0], none["poincare"][0])
    np.testing.assert_array_equal(data["poincare"][1, -1], none["poincare"][-1])
    assert main(["info", str(tmp_path / "b.h5"), "--json"]) == 0
    payload = json.loads(capsys.readouterr()[0])
    assert {"regimes", "coexistence", "boundaries", "bifurcations"} <= set(payload)
    assert {r["branch"] for r in payload["regimes"]} == {"up", "down"}
    for entry in payload["coexistence"]:
        assert {"start", "stop", "up", "down"} <= set(entry)
    for entry in payload["bifurcations"]:  # DESIGN.md §5's three types, nothing else
        assert entry["type"] in ("period-doubling", "fold", "neimark-sacker")
        assert len(entry["multiplier"]) == 2
    for entry in payload["grazing_bifurcations"]:
        assert entry["type"] == "grazing" and len(entry["multiplier"]) == 2
    assert main(["info", str(tmp_path / "b.h5")]) == 0  # the table form
    assert "coexisting" in capsys.readouterr()[0] or not payload["coexistence"]


def test_continuation_resume_equals_the_uninterrupted_run(tmp_path, capsys, config):
    # a chain resumed after its 3rd point continues from that point's stored final state
    whole = _run(capsys, "sweep", config(6), tmp_path / "whole.h5", "--continuation", "down")
    cut = tmp_path / "cut.h5"
    cut.write_bytes((tmp_path / "whole.h5").read_bytes())
    with h5py.File(cut, "r+") as f:
        f["status"][:3] = ""  # the down chain ran 5, 4, 3 first: points 0-2 unfinished
    resumed = _run(capsys, "sweep", config(6), cut, "--continuation", "down", "--resume")
    _assert_same(whole, resumed)
    code = main(["sweep", str(config(6)), "-o", str(cut), "--resume", "-q"])
    assert code == 2 and "continuation" in capsys.readouterr()[1]


def test_map_layout_and_shards_merge_to_the_unsharded_map(tmp_path, capsys, config):
    whole = _run(capsys, "map", config(), tmp_path / "m.h5", "--jobs", "2")
    assert whole["status"].shape == (3, 4)
    assert whole["poincare"].shape == (3, 4, 24, 10)
    assert whole["parameter_x"].shape == (4,) and whole["parameter_y"].shape == (3,)
    with h5py.File(tmp_path / "m.h5") as f:
        assert f["parameter_x"].attrs["key"] == "operating.pinion_speed_rpm"
        assert f["parameter_x"].attrs["units"] == "rpm"
        assert f["parameter_y"].attrs["key"] == "supports.pinion.stiffness_n_per_m"
        assert f["parameter_y"].attrs["units"] == "N/m"
        assert f["motion"].dims[0][0].name == "/parameter_y"
        assert f["motion"].dims[1][0].name == "/parameter_x"
    # rows are the map's shards; point I of the map is row I // n_x
    for k in (1, 2):
        _run(capsys, "map", config(), tmp_path / f"s{k}.h5", "--shard", f"{k}/2")
    code = main(
        ["merge", str(tmp_path / "s2.h5"), str(tmp_path / "s1.h5"), "-o", str(tmp_path / "j.h5")]
    )
    capsys.readouterr()
    assert code == 0
    _assert_same(whole, read_sweep(tmp_path / "j.h5"))
    # every point equals the same point run alone in a sweep (one point runner)
    single = _run(
        capsys,
        "sweep",
        config(),
        tmp_path / "one.h5",
        "--set",
        "supports.pinion.stiffness_n_per_m=1.2e9",
        "--set",
        "sweep={key: operating.pinion_speed_rpm, values: [7000.0]}",
    )
    np.testing.assert_array_equal(whole["poincare"][1, 1], single["poincare"][0])
    assert main(["info", str(tmp_path / "m.h5"), "--json"]) == 0
    payload = json.loads(capsys.readouterr()[0])
    assert sum(payload["area_fraction"].values()) == pytest.approx(1.0)
    assert sum(r["cells"] for r in payload["regions"]) == 12
    pytest.importorskip("matplotlib")
    assert main(["plot", str(tmp_path / "m.h5"), "-o", str(tmp_path / "m.png")]) == 0
    assert (tmp_path / "m.png").stat().st_size > 10_000
    assert main(["plot", str(tmp_path / "m.h5"), "--kind", "poincare", "--point", "5",
                 "-o", str(tmp_path / "p.png")]) == 0  # fmt: skip
    capsys.readouterr()


def test_map_continuation_runs_rows_in_parallel_deterministically(tmp_path, capsys, config):
    one = _run(capsys, "map", config(), tmp_path / "one.h5", "--continuation", "both")
    two = _run(
        capsys, "map", config(), tmp_path / "two.h5", "--continuation", "both", "--jobs", "2"
    )
    _assert_same(one, two)
    assert one["status"].shape == (2, 3, 4)
    # each row's up chain starts from the static state at the lowest speed
    alone = _run(capsys, "map", config(), tmp_path / "alone.h5")
    np.testing.assert_array_equal(one["poincare"][0, :, 0], alone["poincare"][:, 0])
    np.testing.assert_array_equal(one["poincare"][1, :, -1], alone["poincare"][:, -1])
    # info of a two-branch map: where the branches differ, as a fraction and as regions
    assert main(["info", str(tmp_path / "one.h5"), "--json"]) == 0
    payload = json.loads(capsys.readouterr()[0])
    assert 0.0 <= payload["coexistence_fraction"] <= 1.0
    cells = sum(r["cells"] for r in payload["coexistence_regions"])
    assert cells == round(payload["coexistence_fraction"] * 12)
    assert main(["info", str(tmp_path / "one.h5")]) == 0
    assert "branches differ on" in capsys.readouterr()[0]
    pytest.importorskip("matplotlib")
    assert main(["plot", str(tmp_path / "one.h5"), "-o", str(tmp_path / "one.png")]) == 0


def test_refinement_bisects_differing_neighbours(tmp_path, capsys, config):
    data = _run(capsys, "sweep", config(5), tmp_path / "r.h5", "--refine", "2")
    base = _run(capsys, "sweep", config(5), tmp_path / "b.h5")
    level = data["refinement_level"]
    assert np.all(level[:5] == 0)
    np.testing.assert_array_equal(data["poincare"][:5], base["poincare"])  # base points kept
    par = data["parameter"]
    step = 750.0
    for k in (1, 2):
        inserted = par[level == k]
        # each inserted point halves an interval whose ends had different classes
        for value in inserted:
            order = np.argsort(par[level < k])
            grid = par[level < k][order]
            classes = data["motion"][level < k][order]
            j = np.searchsorted(grid, value)
            assert grid[j] - grid[j - 1] == pytest.approx(step / 2 ** (k - 1))
            assert value == pytest.approx(0.5 * (grid[j] + grid[j - 1]))
            assert classes[j] != classes[j - 1]
    assert main(["info", str(tmp_path / "r.h5"), "--json"]) == 0
    payload = json.loads(capsys.readouterr()[0])
    for boundary in payload["boundaries"]:
        assert boundary["uncertainty"] == pytest.approx(step / 2**2 / 2)
    if payload["boundaries"]:
        assert (level > 0).any()


def test_refined_shards_and_resume_equal_the_unsharded_run(tmp_path, capsys, config):
    whole = _run(capsys, "sweep", config(5), tmp_path / "w.h5", "--refine", "2")
    assert (whole["refinement_level"] > 0).any()  # the premise: something was refined
    for k in (1, 2):
        _run(capsys, "sweep", config(5), tmp_path / f"s{k}.h5", "--refine", "2",
             "--shard", f"{k}/2")  # fmt: skip
    code = main(
        ["merge", str(tmp_path / "s1.h5"), str(tmp_path / "s2.h5"), "-o", str(tmp_path / "j.h5")]
    )
    capsys.readouterr()
    assert code == 0
    _assert_same(whole, read_sweep(tmp_path / "j.h5"))
    # a run killed after its first refinement level resumes to the same file
    cut = tmp_path / "cut.h5"
    cut.write_bytes((tmp_path / "w.h5").read_bytes())
    with h5py.File(cut, "r+") as f:
        level = f["refinement_level"][...]
        status = f["status"][...]
        status[level == 2] = ""
        status[np.flatnonzero(level == 1)[:1]] = ""
        f["status"][...] = status
    resumed = _run(capsys, "sweep", config(5), cut, "--refine", "2", "--resume")
    _assert_same(whole, resumed)
    pytest.importorskip("matplotlib")
    assert main(["plot", str(cut), "-o", str(tmp_path / "r.png")]) == 0
    capsys.readouterr()


@pytest.mark.slow
def test_map_continuation_on_a_dask_cluster_equals_local(tmp_path, capsys, config):
    distributed = pytest.importorskip("distributed")
    local = _run(capsys, "map", config(), tmp_path / "local.h5", "--continuation", "up")
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, host="127.0.0.1", dashboard_address=None, processes=True
    ) as cluster:
        remote = _run(
            capsys, "map", config(), tmp_path / "dask.h5", "--continuation", "up",
            "--backend", "dask", "--scheduler", cluster.scheduler_address,
        )  # fmt: skip
    _assert_same(local, remote)


# ---------------------------------------------------------------------------------------------
# The chain scheduler on its own
# ---------------------------------------------------------------------------------------------
def _echo(index, config, seed):
    """A point that remembers its seed: final state = [index, seed index or -1, ...]."""
    previous = -1.0 if seed is None or seed.state is None else float(seed.state[0])
    return index, PointRecord(status="ok", final_state=np.array([float(index), previous]))


@pytest.mark.parametrize("pool", ["inline", "loky"])
def test_chains_run_in_order_and_seed_from_their_predecessor(pool):
    executor = _Inline() if pool == "inline" else _Loky(2)
    done = []
    chains = [Chain(0, [0, 1, 2, 3]), Chain(1, [3, 2, 1, 0]), Chain(0, [7], None, False)]
    run_chains(
        chains,
        executor,
        lambda i: None,
        lambda branch, i, record: done.append((branch, i, record.final_state[1])),
        worker=_echo,
    )
    up = [(i, s) for b, i, s in done if b == 0 and i != 7]
    down = [(i, s) for b, i, s in done if b == 1]
    assert up == [(0, -1.0), (1, 0.0), (2, 1.0), (3, 2.0)]
    assert down == [(3, -1.0), (2, 3.0), (1, 2.0), (0, 1.0)]
    assert (0, 7, -1.0) in done


@pytest.mark.parametrize(
    "options, message",
    [
        (["--continuation", "sideways"], "--continuation"),
        (["--continuation", "up", "--shard", "1/2"], "cannot be split"),
        (["--refine", "13"], "--refine"),
    ],
)
def test_bad_options_are_refused(tmp_path, capsys, config, options, message):
    code = main(["sweep", str(config(5)), "-o", str(tmp_path / "x.h5"), "-q", *options])
    _, err = capsys.readouterr()
    assert code == 2 and message in err and "Traceback" not in err
    assert not (tmp_path / "x.h5").exists()


def test_map_needs_a_map_section_and_refuses_refine(tmp_path, capsys, config):
    plain = tmp_path / "plain.yaml"
    plain.write_text(f"base: {CONFIGS / 'paper_table1.yaml'}\n")
    assert main(["map", str(plain), "-o", str(tmp_path / "x.h5"), "-q"]) == 2
    assert "map section" in capsys.readouterr()[1]
    assert main(["map", str(config()), "-o", str(tmp_path / "x.h5"), "-q", "--refine", "1"]) == 2
    assert "refine" in capsys.readouterr()[1]
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        f"base: {CONFIGS / 'paper_table1.yaml'}\n"
        "map: {x: {key: operating.pinion_speed_rpm, start: 1, stop: 2, points: 2},\n"
        "      y: {key: gear.colour, start: 1, stop: 2, points: 2}}\n"
    )
    assert main(["map", str(bad), "-o", str(tmp_path / "x.h5"), "-q"]) == 2
    assert "map.y.key" in capsys.readouterr()[1]
