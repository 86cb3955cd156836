import subprocess
import sys

import pytest

from solver.cli import main
from solver.library_threads import LIBRARY_THREAD_VARIABLES
from solver.scenes import SCENES


def test_help_and_scene_listing(capsys):
    proc = subprocess.run([sys.executable, "-m", "solver", "--help"], capture_output=True, text=True)
    assert proc.returncode == 0 and "run" in proc.stdout and "bench" in proc.stdout
    assert main(["scenes"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert [ln.split()[0] for ln in lines] == list(SCENES)
    assert main(["scenes", "--show", "dam_break"]) == 0
    assert "column:" in capsys.readouterr().out
    assert main(["scenes", "--show", "nope"]) == 2


def test_bench_variants_are_the_benchmarks():
    from solver.bench import VARIANTS
    from solver.cli import BENCH_VARIANTS

    assert tuple(VARIANTS) == BENCH_VARIANTS


def test_threads_cap_the_numerical_libraries_pools_unless_the_environment_sets_them():
    """``--threads`` caps OpenBLAS, MKL and OpenMP where nothing is set, before numpy loads; a
    value in the environment wins, and once numpy is loaded its pools are fixed, so nothing is
    touched (the variables would claim a cap that does not hold)."""
    import os

    probe = (
        "import os, sys\n"
        "from solver.library_threads import cap_library_threads, LIBRARY_THREAD_VARIABLES\n"
        "if sys.argv[1] == 'loaded':\n"
        "    import numpy\n"
        "cap_library_threads(1)\n"
        "print(' '.join(os.environ.get(n, '-') for n in LIBRARY_THREAD_VARIABLES))\n"
    )
    env = {k: v for k, v in os.environ.items() if k not in LIBRARY_THREAD_VARIABLES}

    def pools(mode, **extra):
        done = subprocess.run([sys.executable, "-c", probe, mode], env={**env, **extra}, capture_output=True, text=True, check=True)
        return done.stdout.split()

    assert pools("fresh") == ["1", "1", "1"]
    assert pools("fresh", OPENBLAS_NUM_THREADS="2") == ["1", "2", "1"]
    assert pools("loaded") == ["-", "-", "-"]


def test_run_with_threads_caps_the_pools_before_the_scene_modules_load_numpy(tmp_path):
    """Through the command line itself: ``solver run --threads 1`` with no pool variable set runs
    under a cap of 1 and records it. Until 2026-12-24 the cap came after the scene modules had
    loaded numpy, so it capped nothing, and a hand run with ``--threads 1`` was another
    round-off realisation than the test suite's (whose workers cap the pools): the R/dx = 10
    semicircle failed in one and completed in the other."""
    import os

    import xarray as xr

    from solver.library_threads import LIBRARY_THREAD_VARIABLES

    env = {k: v for k, v in os.environ.items() if k not in LIBRARY_THREAD_VARIABLES}
    out = {}
    for threads in ("1", None):
        out[threads] = tmp_path / f"run_{threads}.nc"
        argv = [sys.executable, "-m", "solver", "run", "still_water", "-o", str(out[threads]), "--no-progress", "--set", "time.end=0.01"]
        done = subprocess.run(argv + (["--threads", threads] if threads else []), env=env, capture_output=True, text=True, timeout=600)
        assert done.returncode == 0, done.stderr[-2000:]
    assert xr.load_dataset(out["1"]).attrs["library_threads"] == 1
    assert xr.load_dataset(out[None]).attrs["library_threads"] == "uncapped"


def test_bench_measures_each_thread_count_on_library_pools_of_that_size():
    """A library pool is sized when numpy loads, so the benchmark runs each thread count in a
    process of its own whose OpenBLAS / OpenMP pools are capped at it: otherwise its one-thread
    ISPH figure ran its pressure solve on every core. Every row records the cap it ran under."""
    import json
    import os

    counts = [1, 2]  # the suite's workers run one numba thread (conftest): the bench is given two
    env = {k: v for k, v in os.environ.items() if k not in LIBRARY_THREAD_VARIABLES}
    env["NUMBA_NUM_THREADS"] = "2"
    done = subprocess.run([sys.executable, "-m", "solver", "bench", "--json", "--sizes", "1500", "--steps", "2",
                           "--threads", *map(str, counts), "--solvers", "wcsph"], env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    rows = [json.loads(line) for line in done.stdout.splitlines()]
    assert [(r["threads"], r["library_threads"]) for r in rows] == [(n, n) for n in counts]
    assert all(r["particle_steps_per_s"] > 0 and r["evaluations_per_step"] == 2 for r in rows)
    # the rate is the fastest of the repeats, all of which are on record
    assert all(r["repeats"] == 3 and len(r["wall_s_repeats"]) == 3 and r["wall_s"] == min(r["wall_s_repeats"]) for r in rows)
    assert all(r["particle_steps_per_s"] == pytest.approx(r["n_particles"] * r["steps"] / r["wall_s"]) for r in rows)
    assert all(0.0 <= r["correction_builds_per_evaluation"] <= 1.0 for r in rows)  # the default wcsph keeps L
    assert main(["bench", "--threads", "0"]) == 2
    assert main(["bench", "--repeats", "0"]) == 2
    assert main(["bench", "--steps", "0"]) == 2


@pytest.mark.parametrize("policy, libgomp_reads", [(None, "PASSIVE"), ("active", "ACTIVE")])
def test_openmp_threads_sleep_at_barriers_unless_the_environment_says_otherwise(tmp_path, policy, libgomp_reads):
    """A run sets OMP_WAIT_POLICY=PASSIVE where the environment sets none, before numba's OpenMP
    pool loads: libgomp's own report of its settings (OMP_DISPLAY_ENV) must show it, and the run
    file records it. A policy set by the caller is kept."""
    import os

    import xarray as xr

    env = {k: v for k, v in os.environ.items() if k != "OMP_WAIT_POLICY"}
    env["OMP_DISPLAY_ENV"] = "TRUE"
    if policy is not None:
        env["OMP_WAIT_POLICY"] = policy
    out = tmp_path / "run.nc"
    done = subprocess.run([sys.executable, "-m", "solver", "run", "standing_wave", "-o", str(out), "--no-progress", "--threads", "1",
                           "--set", "time.end=0.01"], env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    assert f"OMP_WAIT_POLICY = '{libgomp_reads}'" in done.stderr
    assert xr.load_dataset(out).attrs["openmp_wait_policy"] == (policy or "PASSIVE")


def test_the_recorded_command_runs_again_as_written(tmp_path):
    """A --set value with spaces (a YAML list of probes) must come back whole from the run file's
    ``command`` attribute: it is shell-quoted, not joined with spaces."""
    import shlex
    import subprocess
    import sys

    import xarray as xr

    probe = "probes.pressure=[{name: deep, x: 0.5, z: -0.25}]"
    out = tmp_path / "run.nc"
    argv = ["run", "still_water", "-o", str(out), "--no-progress", "--threads", "1", "--set", "time.end=0.01", "--set", probe]
    subprocess.run([sys.executable, "-m", "solver", *argv], check=True, capture_output=True)
    with xr.open_dataset(out) as ds:
        recorded = shlex.split(ds.attrs["command"])
    assert recorded == ["python", "-m", "solver", *argv]
