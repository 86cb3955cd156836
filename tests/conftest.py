"""Shared fixtures, and how the suite shares the machine.

``make test`` runs the suite in one pytest-xdist worker per core, whole modules to a worker
(``--dist loadfile``), so that a module's run fixtures run once. Each worker runs its solvers on
one numba thread and one BLAS thread: more threads than cores stall numba's OpenMP pool at its
barriers (solver/library_threads.py: a two-thread run beside a one-thread one took a 105 s loop
when the threads spun, 1.6 s when they slept). Tests of the threaded code ask for their thread
counts explicitly (test_reliability, test_cli)."""

import os

from solver.library_threads import LIBRARY_THREAD_VARIABLES  # loads neither numpy nor numba

if os.environ.get("PYTEST_XDIST_WORKER"):  # before numpy and numba load: they size their pools then
    for _name in ("NUMBA_NUM_THREADS", *LIBRARY_THREAD_VARIABLES):
        os.environ.setdefault(_name, "1")

import pytest
import xarray as xr

from solver.cli import main


def run_cli(*args) -> int:
    return main([str(a) for a in args])


@pytest.fixture
def run_scene(tmp_path):
    """Run a scene through the real CLI in-process; return the opened output dataset."""

    def _run(scene, *overrides, name="run.nc", expect=0):
        out = tmp_path / name
        argv = ["run", scene, "-o", out, "--no-progress"]
        for o in overrides:
            argv += ["--set", o]
        assert run_cli(*argv) == expect
        return xr.load_dataset(out)

    return _run


# Modules whose run fixtures take minutes (about 400 s and 200 s on one thread), longest first:
# pytest-xdist hands out modules in collection order, two to each worker at the start, so these
# start at once on different workers and the short modules fill in around them.
LONG_MODULES = ("test_wave_tank.py", "test_sway_section.py")


def pytest_collection_modifyitems(items):
    rank = {name: i for i, name in enumerate(LONG_MODULES)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))  # stable: the rest keep their order
