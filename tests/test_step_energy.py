"""The step-by-step energy record (analysis.step_energy) against the run file of the same scene."""

import numpy as np
import pytest

from analysis.pressure_work import COLUMNS as PRESSURE_WORK_COLUMNS
from analysis.stability import work_on_fluid
from analysis.step_energy import COLUMNS, main, step_energy_record, summary_lines
from solver.scenes import build_scene, load_config

SWAY = ["solver=isph", "resolution.dx=0.02", "section.freeboard=0.16", "motion.amplitude=0.01", "time.end=0.3"]


def test_record_takes_the_runs_own_steps_and_adds_up_to_its_sampled_energy(run_scene):
    """At CFL 0.2 the ISPH sway's step (0.0103 s) exceeds the 0.01 s sample interval, so every
    step ends at a sample: the record must then see the run's steps one for one (bit-identical,
    the pressure solve's preconditioner being seeded) and reproduce the run file's mechanical
    energy, budget terms and body work, which are computed independently of it."""
    ds = run_scene("sway_section", *SWAY)
    scene = build_scene(load_config("sway_section", SWAY))
    record = step_energy_record(scene)
    assert list(record.columns) == [*COLUMNS, "surface_flag_changes", *PRESSURE_WORK_COLUMNS]
    assert len(record) == int(ds["step"].values[-1])
    np.testing.assert_allclose(record["time"].to_numpy(), ds["time"].values[1:], rtol=0, atol=1e-12)
    energy = ds["kinetic_energy"].values + ds["potential_energy"].values
    np.testing.assert_allclose(np.cumsum(record["mechanical_energy_change"]), energy[1:] - energy[0], rtol=0, atol=1e-9 * abs(energy[0]))
    budget = sum(ds[name].values for name in ("energy_damping_layers", "energy_shifting", "energy_collision_control"))
    np.testing.assert_allclose(np.cumsum(record["budget_change"]), budget[1:], rtol=0, atol=1e-9)
    np.testing.assert_allclose(np.cumsum(record["work_on_fluid"]), work_on_fluid(ds)[1:], rtol=0, atol=1e-9)
    excess = record["mechanical_energy_change"] - record["work_on_fluid"] - record["budget_change"]
    np.testing.assert_allclose(record["integration_excess"], excess, rtol=0, atol=1e-12)
    # the first step flags the initial surface (from none); the still start keeps it: measured 126
    # flags set on step 1, then 0 changes over the other 29 steps (bound: fewer than the 30 steps;
    # kept, a physics run whose flags could move with small code changes)
    assert record["surface_flag_changes"].iloc[0] > 0
    assert record["surface_flag_changes"].iloc[1:].sum() < len(record)
    lines = summary_lines(record)
    assert lines[0].startswith(f"{len(record)} steps to t = 0.3 s")
    assert lines[-1].startswith(f"pressure work to the end {record['pressure_work'].sum():+.4g} J/m")


def test_a_wcsph_tank_without_a_body_records_no_work_and_no_surface_flags():
    scene = build_scene(load_config("still_water", ["resolution.dx=0.05", "time.end=0.02"]))
    record = step_energy_record(scene)
    assert list(record.columns) == list(COLUMNS)
    assert (record["work_on_fluid"] == 0.0).all() and (record["budget_change"] == 0.0).all()
    assert record["time"].iloc[-1] == pytest.approx(0.02, abs=1e-12)


@pytest.mark.parametrize("argv, field", [(["--set", "isph.no_such_key=1"], "no_such_key"), (["--until", "-1"], "--until")])
def test_bad_input_is_one_line_naming_the_field_and_writes_nothing(tmp_path, capsys, argv, field):
    out = tmp_path / "record.csv"
    assert main(["sway_section", *argv, "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and field in err
    assert not out.exists()
