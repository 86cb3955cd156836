"""The study's timing table: run provenance joined to the job's Snakemake benchmark."""

from pathlib import Path

import netCDF4
import numpy as np
import pandas as pd
import pytest

from analysis import study_timing

BENCHMARK_HEADER = "s\th:m:s\tmax_rss\tmax_vms\tmax_uss\tmax_pss\tio_in\tio_out\tmean_load\tcpu_time\n"


def write_run(path: Path, **attributes) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    with netCDF4.Dataset(path, "w") as ds:
        for name, value in attributes.items():
            ds.setncattr(name, value)
    return path


def write_benchmark(path: Path, wall: float, cpu: float, rss: float) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(BENCHMARK_HEADER + f"{wall}\t0:00:00\t{rss}\t1\t1\t1\t0\t0\t90\t{cpu}\n")


@pytest.fixture
def study(tmp_path):
    results = tmp_path / "results"
    attrs = dict(scene="wave_tank", solver="wcsph", status="ok", numba_threads=1, t_final=10.0, compile_time_s=2.0)
    wave_a = write_run(results / "runs/wave_tank/wcsph_kd1_r10.nc", n_particles=1000, n_steps=500, wall_time_loop_s=50.0, particle_steps_per_s=1e4, **attrs)
    wave_b = write_run(results / "runs/wave_tank/isph_kd1_r10.nc", n_particles=1000, n_steps=100, wall_time_loop_s=30.0, particle_steps_per_s=3.3e3, **{**attrs, "solver": "isph", "status": "failed: NaN"})
    still = write_run(results / "runs/still_water_wcsph.nc", n_particles=400, n_steps=50, wall_time_loop_s=5.0, particle_steps_per_s=4e3, **{**attrs, "scene": "still_water"})
    write_benchmark(results / "benchmarks/wave_tank/wcsph_kd1_r10.tsv", 61.5, 58.0, 300.0)
    write_benchmark(results / "benchmarks/wave_tank/isph_kd1_r10.tsv", 40.0, 70.0, 500.0)
    # the foundation run has no benchmark: a run made by hand
    return results, [wave_a, wave_b, still]


def test_the_benchmark_sits_where_the_snakefile_writes_it():
    assert study_timing.benchmark_path(Path("results/runs/sway/isph_w1_a0.1_r5.nc")) == Path("results/benchmarks/sway/isph_w1_a0.1_r5.tsv")
    assert study_timing.benchmark_path(Path("/x/runs/y/results/runs/still_water_isph.nc")) == Path("/x/runs/y/results/benchmarks/still_water_isph.tsv")
    with pytest.raises(ValueError, match="not under a 'runs' folder"):
        study_timing.benchmark_path(Path("elsewhere/run.nc"))


def test_each_run_row_joins_its_provenance_and_its_job(study):
    _, runs = study
    table = study_timing.timing_table(runs).set_index("run")
    wave = table.loc["wcsph_kd1_r10"]
    assert (wave.case, wave.solver, wave.n_particles, wave.n_steps) == ("wave_tank", "wcsph", 1000, 500)
    assert (wave.wall_time_loop_s, wave.job_wall_s, wave.job_cpu_s, wave.job_max_rss_mib) == (50.0, 61.5, 58.0, 300.0)
    assert table.loc["isph_kd1_r10", "status"] == "failed: NaN"
    still = table.loc["still_water_wcsph"]
    assert still.case == "foundation"
    assert np.isnan(still.job_wall_s) and np.isnan(still.job_max_rss_mib)


def test_case_totals_sum_the_runs_and_count_the_failures(study):
    _, runs = study
    totals = study_timing.case_totals(study_timing.timing_table(runs)).set_index("case")
    wave = totals.loc["wave_tank"]
    assert (wave.runs, wave.failed) == (2, 1)
    assert (wave.loop_s, wave.job_wall_s, wave.job_cpu_s, wave.longest_job_s, wave.max_rss_mib) == (80.0, 101.5, 128.0, 61.5, 500.0)
    foundation = totals.loc["foundation"]
    assert foundation.loop_s == 5.0 and np.isnan(foundation.job_wall_s)


def test_the_command_writes_the_table_and_prints_the_totals(study, capsys):
    results, runs = study
    out = results / "tables/study_timing.csv"
    assert study_timing.main([*map(str, runs), "-o", str(out)]) == 0
    table = pd.read_csv(out)
    assert list(table.run) == ["still_water_wcsph", "isph_kd1_r10", "wcsph_kd1_r10"]
    printed = capsys.readouterr().out
    assert "wave_tank" in printed and "foundation" in printed


def test_a_malformed_benchmark_is_one_line_naming_the_file_and_writes_nothing(study):
    results, runs = study
    bad = results / "benchmarks/wave_tank/wcsph_kd1_r10.tsv"
    bad.write_text("not\ta benchmark\n")
    out = results / "tables/study_timing.csv"
    with pytest.raises(SystemExit) as exc:
        study_timing.main([*map(str, runs), "-o", str(out)])
    message = str(exc.value)
    assert message.startswith("error:") and str(bad) in message and "\n" not in message
    assert not out.exists()


def test_a_missing_run_file_names_it(tmp_path):
    missing = tmp_path / "results/runs/wave_tank/none.nc"
    with pytest.raises(SystemExit, match="none.nc: no such run file"):
        study_timing.main([str(missing), "-o", str(tmp_path / "t.csv")])
