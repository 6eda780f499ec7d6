"""Contracts of the YAML configuration (DESIGN.md §4): keys, bounds, includes, overrides.

Kind 4 (contracts): every bad input is a one-line ConfigError naming the key, value and range.
"""

from pathlib import Path

import pytest

from facegear_cli.config import (
    ConfigError,
    FacegearConfig,
    config_digest,
    load_config,
    load_contact_config,
)

CONFIGS = Path(__file__).resolve().parent.parent / "configs"


@pytest.mark.parametrize(
    "name",
    [
        "paper_table1.yaml", "paper_calibrated.yaml", "speed.yaml", "stiffness.yaml",
        "quick.yaml", "speed_analytic.yaml", "map.yaml", "map_coupled.yaml",
    ],
)  # fmt: skip
def test_shipped_drive_configs_load(name):
    config = load_config(CONFIGS / name)
    assert isinstance(config, FacegearConfig)


def test_table1_values_are_carried():
    c = load_config(CONFIGS / "paper_table1.yaml")
    # paper Table 1, value by value
    assert (c.gear.pinion_teeth, c.gear.face_gear_teeth) == (23, 86)
    assert (c.gear.module_mm, c.gear.face_width_mm, c.gear.pressure_angle_deg) == (4, 25, 25)
    assert (c.gear.inner_radius_mm, c.gear.outer_radius_mm) == (164, 189)
    assert c.material.youngs_modulus_pa == 2.1e11 and c.material.poisson_ratio == 0.3
    assert c.material.density_kg_m3 == 7850 and c.material.specific_heat_j_per_kg_k == 470
    assert c.material.thermal_conductivity_w_per_m_k == 46
    lub = c.lubricant
    assert (lub.viscosity_pa_s, lub.pressure_viscosity_1_per_pa, lub.density_kg_m3) == (
        0.04,
        2.2e-8,
        870,
    )
    assert (lub.specific_heat_j_per_kg_k, lub.thermal_conductivity_w_per_m_k) == (2000, 0.14)
    assert (lub.temperature_viscosity_1_per_k, lub.eyring_stress_pa) == (0.0476, 1e7)
    assert lub.ambient_temperature_c == 40
    assert (c.operating.input_torque_nm, c.operating.pinion_speed_rpm) == (400, 3000)


def test_sweep_configs_match_the_paper_figures():
    speed = load_config(CONFIGS / "speed.yaml").sweep
    assert speed.key == "operating.pinion_speed_rpm"
    assert speed.grid()[0] <= 4000 and speed.grid()[-1] >= 8800  # Fig. 11 range
    stiff = load_config(CONFIGS / "stiffness.yaml")
    assert stiff.sweep.key == "supports.pinion.stiffness_n_per_m"
    assert stiff.operating.pinion_speed_rpm == 3000
    assert stiff.sweep.grid()[0] < 9.3e8 and stiff.sweep.grid()[-1] > 1.5e9  # Fig. 12 range


def test_contact_config_loads():
    c = load_contact_config(CONFIGS / "contact.yaml")
    assert c.contact.load_n == 9000 and c.numerics.grid == 129


def test_base_include_and_override(tmp_path):
    (tmp_path / "base.yaml").write_text(
        "operating: {pinion_speed_rpm: 1234.0}\ndynamics: {half_backlash_um: 20.0}\n"
    )
    (tmp_path / "top.yaml").write_text("base: base.yaml\noperating: {input_torque_nm: 300}\n")
    c = load_config(tmp_path / "top.yaml", ["dynamics.half_backlash_um=22.5"])
    assert c.operating.pinion_speed_rpm == 1234.0  # from the base
    assert c.operating.input_torque_nm == 300  # deep merge keeps both
    assert c.dynamics.half_backlash_um == 22.5  # --set wins


def test_include_cycle_is_refused(tmp_path):
    (tmp_path / "a.yaml").write_text("base: b.yaml\n")
    (tmp_path / "b.yaml").write_text("base: a.yaml\n")
    with pytest.raises(ConfigError, match="cycle"):
        load_config(tmp_path / "a.yaml")


@pytest.mark.parametrize(
    ("override", "expected"),
    [
        (
            "supports.pinion.stiffness_n_per_m=-1e9",
            "supports.pinion.stiffness_n_per_m = -1000000000.0: outside the allowed range",
        ),
        ("gear.inner_radius_mm=190", "gear.inner_radius_mm = 190 must be below"),
        ("gear.bogus=1", "unknown key 'gear.bogus'"),
        ("lubricant.rheology=bingham", "lubricant.rheology = 'bingham'"),
        ("dynamics.half_backlash_um=0", "dynamics.half_backlash_um = 0: outside the allowed"),
        ("sweep.key=gear.nothing", "sweep.key = 'gear.nothing' names no key"),
        ("sweep.key=lubricant.rheology", "is not a numeric key"),
        ("sweep.key=dynamics.recorded_periods", "cannot be swept"),
        ("gear.shaper_teeth=20", "gear.shaper_teeth = 20 must exceed"),
    ],
)
def test_bad_values_name_key_value_and_range(override, expected):
    with pytest.raises(ConfigError) as info:
        load_config(CONFIGS / "speed.yaml", [override])
    message = str(info.value)
    assert expected in message
    assert "\n" not in message
    assert message.startswith(str(CONFIGS / "speed.yaml"))


def test_yaml_syntax_error_names_line(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("gear:\n  pinion_teeth: [23\n")
    with pytest.raises(ConfigError, match=r"bad.yaml: line \d+ column \d+: YAML syntax error"):
        load_config(bad)


def test_missing_file(tmp_path):
    with pytest.raises(ConfigError, match="file not found"):
        load_config(tmp_path / "nope.yaml")


def test_bad_override_syntax():
    with pytest.raises(ConfigError, match="expected key=value"):
        load_config(CONFIGS / "speed.yaml", ["sweep.points"])


def test_digest_depends_on_content_only(tmp_path):
    a = load_config(CONFIGS / "quick.yaml")
    b = load_config(CONFIGS / "quick.yaml", ["operating.input_torque_nm=400.0"])
    c = load_config(CONFIGS / "quick.yaml", ["operating.input_torque_nm=401"])
    assert config_digest(a) == config_digest(b) != config_digest(c)


def test_explicit_values_and_log_spacing():
    c = load_config(
        CONFIGS / "quick.yaml",
        ["sweep={key: operating.pinion_speed_rpm, values: [1000, 2000, 5000]}"],
    )
    assert c.sweep.grid() == [1000, 2000, 5000]
    c = load_config(
        CONFIGS / "quick.yaml",
        ["sweep.spacing=log", "sweep.start=100", "sweep.stop=10000", "sweep.points=3"],
    )
    assert c.sweep.grid() == pytest.approx([100, 1000, 10000])


def test_digest_follows_mesh_table_content_not_its_path(tmp_path):
    for folder in ("a", "b"):
        (tmp_path / folder).mkdir()
        (tmp_path / folder / "mesh.csv").write_text("phase,stiffness_n_per_m\n0,5e8\n0.5,4e8\n")
        (tmp_path / folder / "c.yaml").write_text(
            f"base: {CONFIGS / 'quick.yaml'}\nmesh: {{source: file, file: mesh.csv}}\n"
        )
    a = config_digest(load_config(tmp_path / "a" / "c.yaml"))
    b = config_digest(load_config(tmp_path / "b" / "c.yaml"))
    assert a == b  # same table under another mount point: shards still merge
    (tmp_path / "b" / "mesh.csv").write_text("phase,stiffness_n_per_m\n0,5e8\n0.5,3e8\n")
    assert config_digest(load_config(tmp_path / "b" / "c.yaml")) != a  # edited table


@pytest.mark.parametrize("value", ["fine", "12", "2000", "65.5", "true"])
def test_ehl_grid_is_an_integer_or_auto(tmp_path, value):
    from facegear_cli.config import ConfigError, load_config

    with pytest.raises(ConfigError, match=r"numerics\.ehl_grid = .*allowed: an integer 17-1025"):
        load_config(CONFIGS / "paper_table1.yaml", [f"numerics.ehl_grid={value}"])
    assert (
        load_config(CONFIGS / "paper_table1.yaml", ["numerics.ehl_grid=auto"]).numerics.ehl_grid
        == "auto"
    )


def test_coupled_map_shares_the_speed_sweeps_ehl_maps():
    """configs/map_coupled.yaml says its points use the EHL maps of configs/speed.yaml (one
    18-min build for both): every point of the map has the sweep's map key."""
    from facegear_cli.ltca.problem import map_spec
    from facegear_cli.sweep.runner import plan_map, plan_sweep

    sweep = plan_sweep(load_config(CONFIGS / "speed.yaml"))
    coupled = plan_map(load_config(CONFIGS / "map_coupled.yaml"))
    keys = {map_spec(p).key() for p in coupled.points}
    assert keys == {map_spec(sweep.points[0]).key()}
