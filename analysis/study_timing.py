"""Where a study's time goes: one row per run, from the run's own provenance and its job's
Snakemake benchmark.

A run file carries the solver's time-loop wall time, compile time, particle count and steps; the
job's benchmark (``results/benchmarks/<case>/<run>.tsv``, next to ``results/runs/<case>/<run>.nc``)
adds the whole job's wall and CPU time and its peak memory, which include start-up, scene
building and output. The two together size a grid for a cluster profile (time and memory per
job) and show which runs dominate the default study. The totals per case are printed.

Throughput is reported as the solver reports it (particle-steps per second of the time loop),
on the thread count the run used: runs that shared the cores with other jobs are slower, so
these are costs of this study on this machine, not benchmarks (``python -m solver bench``).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import netCDF4
import numpy as np
import pandas as pd

from .outputs import write_csv

#: run-file attributes carried into the table (missing ones, e.g. a failed run's steps, are NaN)
RUN_ATTRIBUTES = ["scene", "solver", "status", "n_particles", "n_steps", "numba_threads", "t_final", "wall_time_loop_s", "compile_time_s", "particle_steps_per_s"]
#: the benchmark's columns kept, renamed: Snakemake writes seconds and MiB
BENCHMARK_COLUMNS = {"s": "job_wall_s", "cpu_time": "job_cpu_s", "max_rss": "job_max_rss_mib"}


def benchmark_path(run: Path) -> Path:
    """``.../runs/<case>/<name>.nc`` -> ``.../benchmarks/<case>/<name>.tsv``, the Snakefile's layout."""
    parts = list(run.parts)
    if "runs" not in parts:
        raise ValueError(f"{run}: not under a 'runs' folder, so its benchmark cannot be found; pass a path like results/runs/<case>/<name>.nc")
    index = len(parts) - 1 - parts[::-1].index("runs")
    parts[index] = "benchmarks"
    return Path(*parts).with_suffix(".tsv")


def read_benchmark(path: Path) -> dict:
    """The job's wall, CPU and memory from a Snakemake benchmark file; NaN where there is none
    (a run made by hand)."""
    if not path.exists():
        return {name: np.nan for name in BENCHMARK_COLUMNS.values()}
    table = pd.read_csv(path, sep="\t")
    missing = [c for c in BENCHMARK_COLUMNS if c not in table]
    if missing or table.empty:
        raise ValueError(f"{path}: not a Snakemake benchmark file (needs a row with columns {', '.join(BENCHMARK_COLUMNS)}); delete it and rerun the job")
    # a benchmark with repeats has one row per repeat: the mean is the job's cost
    return {new: float(pd.to_numeric(table[old], errors="coerce").mean()) for old, new in BENCHMARK_COLUMNS.items()}


def run_timing(run: Path) -> dict:
    """One row: the run's case (its folder under ``runs``, or ``foundation`` for the top-level
    scene runs), name, provenance attributes and its job's benchmark."""
    run = Path(run)
    if not run.exists():
        raise FileNotFoundError(f"{run}: no such run file; run the study (snakemake) first or check the path")
    with netCDF4.Dataset(run) as ds:
        attributes = {name: ds.getncattr(name) if name in ds.ncattrs() else np.nan for name in RUN_ATTRIBUTES}
    case = run.parent.name if run.parent.name != "runs" else "foundation"
    row = dict(case=case, run=run.stem, **attributes)
    row.update(read_benchmark(benchmark_path(run)))
    return row


def timing_table(runs) -> pd.DataFrame:
    return pd.DataFrame([run_timing(Path(r)) for r in runs])


def case_totals(table: pd.DataFrame) -> pd.DataFrame:
    """Per case: runs, failed runs, summed loop, job wall and CPU seconds, the longest job, and the
    largest peak memory."""
    grouped = table.groupby("case", sort=True)
    return pd.DataFrame(
        dict(
            runs=grouped.size(),
            failed=grouped.status.apply(lambda s: int((s != "ok").sum())),
            loop_s=grouped.wall_time_loop_s.sum(min_count=1),
            job_wall_s=grouped.job_wall_s.sum(min_count=1),
            job_cpu_s=grouped.job_cpu_s.sum(min_count=1),
            longest_job_s=grouped.job_wall_s.max(),
            max_rss_mib=grouped.job_max_rss_mib.max(),
        )
    ).reset_index()


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m analysis.study_timing", description="Time and memory of each run of a study (run-file provenance plus the job's Snakemake benchmark): one CSV row per run; totals per case printed.")
    parser.add_argument("runs", nargs="+", type=Path, help="run netCDF files under results/runs/")
    parser.add_argument("-o", "--output", type=Path, required=True, help="CSV table to write")
    args = parser.parse_args(argv)
    try:
        table = timing_table(args.runs)
    except (ValueError, FileNotFoundError, OSError) as exc:
        raise SystemExit(f"error: {exc}")
    write_csv(table.sort_values(["case", "run"], ignore_index=True), args.output)
    with pd.option_context("display.width", 160, "display.max_columns", 20):
        print(case_totals(table).to_string(index=False, float_format=lambda v: f"{v:.0f}"))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
