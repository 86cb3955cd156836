"""The stability grid: its scene files, and the table that says which runs completed and how near
they came to failing."""

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml

from analysis import stability
from solver.scenes import load_config

ROOT = Path(__file__).resolve().parents[1]


def scene_script():
    spec = importlib.util.spec_from_file_location("stability_scene", ROOT / "workflow/scripts/stability_scene.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def study_settings(config="quick.yaml"):
    return yaml.safe_load((ROOT / "workflow/config" / config).read_text())["stability"]


@pytest.mark.parametrize("config", ["quick.yaml", "full.yaml"])
def test_every_grid_point_writes_a_scene_that_loads(tmp_path, config):
    module, settings = scene_script(), study_settings(config)
    count = 0
    for case, spec in settings["cases"].items():
        (key, values), = spec["sweep"].items()
        for solver in spec["solvers"]:
            for value in values:
                out = tmp_path / f"{case}_{solver}_{module.value_label(value)}.yaml"
                assert module.main(["--case", case, "--solver", solver, "--value", module.value_label(value), "--settings", json.dumps(settings), "-o", str(out)]) == 0
                cfg = load_config(str(out))
                assert cfg.solver == solver and cfg.scene == spec["scene"]
                node = cfg
                for part in key.split("."):
                    node = getattr(node, part)
                assert node == pytest.approx(value)
                count += 1
    assert count >= 10


@pytest.mark.parametrize(
    "case, value, message",
    [
        ({"scene": "dam_break", "solvers": ["wcsph"]}, "0.2", "needs scene, solvers and sweep"),
        ({"scene": "dam_break", "solvers": ["sph"], "sweep": {"time.cfl": [0.2]}}, "0.2", "solvers must be a list of distinct solvers"),
        ({"scene": "dam_break", "solvers": ["wcsph"], "sweep": {"time.cfl": [0.2], "time.end": [1.0]}}, "0.2", "exactly one dotted scene key"),
        ({"scene": "dam_break", "solvers": ["wcsph"], "sweep": {"time.cfl": [0.2, 0.2]}}, "0.2", "distinct values"),
        ({"scene": "dam_break", "solvers": ["wcsph"], "sweep": {"time.cfl": ["fast"]}}, "0.2", "must be numbers"),
        ({"scene": "dam_break", "solvers": ["wcsph"], "sweep": {"time.cfl": [0.2]}}, "0.3", "has no value 0.3"),
        ({"scene": "dam_break", "solvers": ["wcsph"], "sweep": {"time.cfll": [0.2]}}, "0.2", "scene field 'time.cfll'"),
        ({"scene": "dam_break", "solvers": ["wcsph"], "sweep": {"time.cfl": [2.0]}}, "2", "scene field 'time.cfl'"),
        ({"scene": "dam_break", "solvers": ["wcsph"], "set": {"column.width": -1}, "sweep": {"time.cfl": [0.2]}}, "0.2", "scene field 'column.width'"),
        # valid for the schema, but the wave overtops the walls: found by building the scene
        ({"scene": "wave_tank", "solvers": ["wcsph"], "set": {"resolution.dx": 0.05}, "sweep": {"wave.steepness": [0.1]}}, "0.1", "scene field 'tank.height'"),
    ],
)
def test_a_malformed_case_is_one_line_naming_it(tmp_path, case, value, message):
    module = scene_script()
    settings = {"cases": {"bad": case}}
    out = tmp_path / "bad.yaml"
    with pytest.raises(SystemExit) as exc:
        module.main(["--case", "bad", "--solver", "wcsph", "--value", value, "--settings", json.dumps(settings), "-o", str(out)])
    text = str(exc.value)
    assert text.startswith("error: stability.cases.bad") and message in text and "\n" not in text
    assert not out.exists()


def test_the_dam_break_bound_is_the_column_s_releasable_potential_energy():
    scene = {"scene": "dam_break", "column": {"width": 0.25, "height": 0.5}, "box": {"length": 1.25}, "fluid": {"density": 1000.0, "gravity": 9.81}}
    # spread over 1.25 m the 0.125 m^2 column is 0.1 m deep: its centre falls from 0.25 m to 0.05 m
    assert stability.energy_bound(scene) == pytest.approx(1000.0 * 9.81 * 0.125 * (0.25 - 0.05))
    assert np.isnan(stability.energy_bound({"scene": "wave_tank"}))


def test_a_run_is_matched_to_its_case_by_the_longest_name():
    cases = ["wave", "wave_steep"]
    assert stability.case_of("wave_steep_isph_0.1", "isph", cases) == "wave_steep"
    assert stability.case_of("wave_isph_0.1", "isph", cases) == "wave"
    with pytest.raises(ValueError, match="not named <case>_<solver>_<value>"):
        stability.case_of("other_isph_0.1", "isph", cases)


@pytest.fixture(scope="module")
def dam_break_pair(tmp_path_factory):
    """A coarse dam break that completes, and the same one made to blow up (sound speed 3 sqrt(g H),
    Courant number 1, no viscosity or density diffusion: test_reliability's unstable run)."""
    from solver.cli import main

    folder = tmp_path_factory.mktemp("stability")
    common = ["--no-progress", "--threads", "1", "--set", "resolution.dx=0.025", "--set", "time.end=0.35"]
    healthy = folder / "impact_wcsph_0.2.nc"
    assert main(["run", "dam_break", "-o", str(healthy), *common]) == 0
    blown = folder / "impact_wcsph_1.nc"
    # 0.6 s: with the dry walls at rho0 (since 2026-12-23) it goes unstable after 0.35 s (at 0.405 s
    # with the default gradient correction, 0.425 s plain)
    assert main(["run", "dam_break", "-o", str(blown), *common, "--set", "time.end=0.6", "--set", "time.cfl=1.0", "--set", "wcsph.sound_speed_factor=3", "--set", "fluid.viscosity=none", "--set", "wcsph.density_diffusion=none"]) == 3
    return healthy, blown


def test_the_table_says_which_run_completed_and_how_near_it_came(dam_break_pair, tmp_path):
    healthy, blown = dam_break_pair
    settings = {"cases": {"impact": {"scene": "dam_break", "solvers": ["wcsph"], "sweep": {"time.cfl": [0.2, 1.0]}}}}
    out = tmp_path / "stability.csv"
    assert stability.main([str(blown), str(healthy), "--settings", json.dumps(settings), "-o", str(out)]) == 0
    table = stability.stability_table([healthy, blown], settings).set_index("value")
    ok, failed = table.loc[0.2], table.loc[1.0]
    assert ok.completed and ok.stable and ok.failure == "" and ok.t_reached == pytest.approx(0.35)
    assert not failed.completed and not failed.stable and failed.t_reached < 0.6
    assert " at t = " in failed.failure
    # a healthy surge turns most of the column's releasable energy into motion and never more
    # than all of it (measured: 0.64 of it by t sqrt(2g/a) = 3.1, 0.62 plain; the blown-up run
    # reached 0.97 before the density check stopped it at t = 0.405 s)
    assert 0.4 < ok.kinetic_energy_over_bound < 1.0
    # the mechanical energy may only fall: the healthy run releases its compression (measured
    # +0.12% of the bound, +0.11% plain); the blown-up one made 7.7% (plain 4.3%) before the
    # density check stopped it
    assert 0.0 < ok.energy_gain_over_bound < 5e-3
    assert failed.energy_gain_over_bound > 0.01
    # c0 = 20 sqrt(g H): the static compression at the bottom is g H / c0^2 = 0.25%, the surge adds
    # its dynamic pressure (measured: 0.62% at most, 0.58% plain); the health check allows 20%
    assert 0.0025 < ok.density_deviation_max < 0.02
    assert failed.density_deviation_max > 0.19  # it failed on density: 0.193 at the last sample (0.199 plain)
    assert np.isnan(ok.ppe_iterations_max)
    assert ok.case == "impact" and ok.parameter == "time.cfl" and ok.solver == "wcsph"


def test_a_completed_run_that_makes_energy_is_not_stable(dam_break_pair, tmp_path):
    """The verdict's energy criterion on its own: the healthy run's file with 20% of the
    releasable energy added to its potential energy after the first sample still completed, but a
    closed box cannot gain energy."""
    healthy, _ = dam_break_pair
    ds = xr.load_dataset(healthy)
    bound = stability.energy_bound(json.loads(ds.attrs["scene_json"]))
    energy = ds.potential_energy.values.copy()
    energy[1:] += 0.2 * bound
    ds["potential_energy"] = (ds.potential_energy.dims, energy, ds.potential_energy.attrs)
    gaining = tmp_path / "impact_wcsph_0.2.nc"
    ds.to_netcdf(gaining)
    settings = {"cases": {"impact": {"scene": "dam_break", "solvers": ["wcsph"], "sweep": {"time.cfl": [0.2]}}}}
    row = stability.stability_table([gaining], settings).iloc[0]
    assert row.completed and not row.stable
    mechanical = ds.kinetic_energy.values + ds.potential_energy.values
    assert row.energy_gain_over_bound == pytest.approx((mechanical - mechanical[0]).max() / bound, rel=1e-9)
    assert row.energy_gain_over_bound > stability.ENERGY_GAIN_TOLERANCE


def test_a_margin_that_applies_but_cannot_be_computed_is_not_a_pass(dam_break_pair, tmp_path):
    """The healthy run's file without its potential energy (the mechanical-energy gain cannot be
    formed), and with a body whose recorded work on the fluid never becomes positive (the
    kinetic energy cannot be set against it): each completed, neither is stable, and the table
    names the margin it could not judge."""
    healthy, _ = dam_break_pair
    settings = {"cases": {"impact": {"scene": "dam_break", "solvers": ["wcsph"], "sweep": {"time.cfl": [0.2]}}}}
    ds = xr.load_dataset(healthy)
    no_energy = tmp_path / "a" / "impact_wcsph_0.2.nc"
    no_energy.parent.mkdir()
    ds.drop_vars("potential_energy").to_netcdf(no_energy)
    row = stability.stability_table([no_energy], settings).iloc[0]
    assert row.completed and not row.stable and row.unjudged_margins == "energy_gain_over_bound"
    pulled = tmp_path / "b" / "impact_wcsph_0.2.nc"
    pulled.parent.mkdir()
    n = ds.sizes["time"]
    ds.assign(force_x_section=("time", np.full(n, 1.0)), sway_displacement=("time", np.linspace(0.0, 0.01, n))).to_netcdf(pulled)
    row = stability.stability_table([pulled], settings).iloc[0]
    assert row.completed and not row.stable and row.unjudged_margins == "kinetic_energy_excess_over_work"
    row = stability.stability_table([healthy], settings).iloc[0]
    assert row.stable and row.unjudged_margins == ""
