"""The Python module against the command line and the C++ library's contracts."""
import json
import os
import subprocess

import numpy as np
import pytest

import soilpen

SOIL = "data/soils/dry_loose_sand.toml"
IMITATOR = "data/imitators/trainer.toml"


@pytest.fixture(scope="module")
def model(source):
    os.chdir(source)
    soil = soilpen.Soil.from_file(SOIL)
    imitator = soilpen.Imitator.from_file(IMITATOR)
    return soilpen.Model(imitator, soil.law())


def cli_json(cli, source, *args):
    env = dict(os.environ, SOILPEN_LAW_CACHE="off")
    out = subprocess.run([cli, *args, "--format", "json"], cwd=source, env=env,
                         capture_output=True, text=True, check=True).stdout
    return json.loads(out)


@pytest.mark.parametrize("cap", [True, False])
def test_solve_equals_the_cli_bit_for_bit(cli, source, model, cap):
    # The same fields with the same doubles as `soilpen simulate --format json` (JSON
    # doubles round-trip exactly), with and without the cap, at three speeds.
    args = ["simulate", "--velocity", "35,45,57", "--angle", "80", "--soil", SOIL,
            "--imitator", IMITATOR] + ([] if cap else ["--no-cap"])
    records = cli_json(cli, source, *args)
    assert len(records) == 3
    for record in records:
        ours = model.solve(record["impact_velocity_mps"], 80.0, cap=cap)
        assert ours == record


def test_depths_equal_single_solves_for_any_thread_count(model):
    velocities = np.array([20.0, 35.0, 45.0, 57.0, 80.0])
    angles = np.array([[30.0], [60.0], [90.0]])
    one = model.depths(velocities, angles, threads=1, cap=False)
    three = model.depths(velocities, angles, threads=3, cap=False)
    assert one.shape == (3, 5)
    assert np.array_equal(one, three)
    for i, a in enumerate(angles[:, 0]):
        for j, v in enumerate(velocities):
            assert one[i, j] == model.solve(v, a, cap=False)["depth_m"]


def test_law_of_a_soil_equals_the_cli(cli, source):
    soil = soilpen.Soil.from_file(SOIL)
    law = cli_json(cli, source, "law", "--soil", SOIL)
    ours = soil.law()
    for key in ("static_Pa", "inertial_B", "linear_Pa_s_per_m", "density_kg_m3"):
        assert getattr(ours, key) == law["law"][key] if "law" in law else law[key]


def test_bad_input_raises_input_error_naming_file_and_key(tmp_path):
    source = soilpen.Soil.from_file(SOIL).file
    text = open(source, encoding="utf-8").read()
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace("density_kg_m3", "density_kg_m3_typo", 1))
    with pytest.raises(soilpen.InputError) as error:
        soilpen.Soil.from_file(str(bad))
    assert error.value.file == str(bad)
    assert "density_kg_m3" in error.value.key
    assert isinstance(error.value, ValueError)


def test_out_of_range_arguments_raise_value_error(model):
    with pytest.raises(ValueError):
        model.solve(-1.0, 80.0)
    with pytest.raises(ValueError):
        model.solve(45.0, 95.0)
    with pytest.raises(ValueError):
        model.depths([45.0], [80.0], threads=0)


def test_table_rows_match_the_cli(cli, source):
    rows = soilpen.table("data/charges.toml", [45.0, 60.0, 80.0], [soilpen.Soil.from_file(SOIL)],
                         soilpen.Imitator.from_file(IMITATOR))
    cli_rows = cli_json(cli, source, "table", "--soil", SOIL, "--imitator", IMITATOR)
    cli_rows = cli_rows["rows"] if isinstance(cli_rows, dict) else cli_rows
    assert len(rows) == len(cli_rows) == 12
    for ours, theirs in zip(rows, cli_rows):
        assert ours == theirs


def test_monte_carlo_of_a_python_limit_state_matches_the_closed_form():
    # g(u) = 2 - u1: P_f = Phi(-2) = 0.0227501; 20000 samples give a 95 % interval of about
    # +-0.002, which must contain the exact value.
    g = soilpen.function_limit_state(lambda u: 2.0 - u[0], 2)
    result = soilpen.monte_carlo(g, samples=20000, seed=7)
    assert result["ci_low"] <= 0.0227501 <= result["ci_high"]
    form = soilpen.form(g, local=True)
    assert abs(form["beta"] - 2.0) < 1e-6
