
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
