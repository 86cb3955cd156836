"""Failures are written and marked, interrupts too, bad documents never give a traceback, and a
run is reproducible."""

import math
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import xarray as xr
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from solver.config import ConfigError
from solver.scenes import load_config


def test_blow_up_is_written_and_marked(tmp_path):
    # c0 = 3 sqrt(g d) with CFL 1 and no viscosity or diffusion: the dam break goes unstable
    out = tmp_path / "blow.nc"
    proc = subprocess.run(
        [sys.executable, "-m", "solver", "run", "dam_break", "-o", str(out), "--no-progress",
         "--set", "wcsph.sound_speed_factor=3", "--set", "time.cfl=1.0", "--set", "fluid.viscosity=none",
         "--set", "wcsph.density_diffusion=none", "--set", "time.end=2.0"],
        capture_output=True, text=True,
    )
    assert proc.returncode == 3, proc.stderr
    ds = xr.load_dataset(out)
    assert ds.attrs["status"].startswith("failed: ") and " at t = " in ds.attrs["status"]
    assert ds.sizes["time"] >= 2  # everything computed before the failure is kept
    assert [p.name for p in tmp_path.iterdir()] == ["blow.nc"]  # no temporary file left


def test_interrupt_writes_what_exists(tmp_path):
    out = tmp_path / "int.nc"
    # A shell without job control starts background jobs with SIGINT ignored, and Python keeps an
    # ignored SIGINT ignored: restore the default so the test means the same when CI itself runs
    # in the background (measured: the run went on for 120 s after the signal otherwise).
    proc = subprocess.Popen([sys.executable, "-m", "solver", "run", "standing_wave", "-o", str(out), "--progress", "--set", "time.end=100"], stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    _assert_stops_as_interrupted(proc, signal.SIGINT, out)


def _assert_stops_as_interrupted(proc, signum, out):
    """Send ``signum`` once the time loop runs (its progress line is out, however loaded the
    machine is); the run must exit 130 with its file written, marked and alone in its folder."""
    seen = ""
    deadline = time.time() + 300
    while time.time() < deadline and "steps/s" not in seen:
        seen += proc.stderr.read(1)
    time.sleep(0.5)
    proc.send_signal(signum)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    ds = xr.load_dataset(out)
    assert ds.attrs["status"] == "interrupted"
    assert ds.sizes["time"] >= 1 and float(ds.time[-1]) < 100
    assert [p.name for p in out.parent.iterdir()] == [out.name]


def test_sigterm_writes_what_exists_like_an_interrupt(tmp_path):
    """A batch scheduler ends a job at its time limit with SIGTERM: the run must stop as on Ctrl-C,
    its file written and marked, not die leaving only its temporary file."""
    out = tmp_path / "term.nc"
    proc = subprocess.Popen([sys.executable, "-m", "solver", "run", "standing_wave", "-o", str(out), "--progress", "--set", "time.end=100"], stderr=subprocess.PIPE, text=True)
    _assert_stops_as_interrupted(proc, signal.SIGTERM, out)


def test_interrupt_while_compiling_is_marked(tmp_path, monkeypatch):
    """Ctrl-C before the time loop (numba compiling) ends the run as interrupted, not a traceback."""
    from solver import timeloop
    from solver.scenes import build_scene

    def interrupted(scene):
        raise KeyboardInterrupt

    monkeypatch.setattr(timeloop, "warm_up", interrupted)
    summary = timeloop.run(build_scene(load_config("still_water")), writer=None)
    assert summary.status == "interrupted" and summary.steps == 0


def test_collapsing_time_step_fails_the_run(monkeypatch):
    """A run whose step shrinks below DT_COLLAPSE_FRACTION of its first one stops as failed."""
    from solver import timeloop
    from solver.scenes import build_scene

    real = timeloop.make_integrator

    class Stalling:
        def __init__(self, inner):
            self.inner, self.steps = inner, 0

        def __getattr__(self, name):
            return getattr(self.inner, name)

        def step(self, t, t_end):
            self.steps += 1
            # from the fourth step on, steps of 5e-4 of the first (about 6e-4 was measured in a stall)
            return self.inner.step(t, t_end if self.steps < 4 else t + 5e-4 * self.first)

        @property
        def first(self):
            return self.inner.time_step()

    class NoWriter:
        path = None

        def sample(self, *args):
            pass

        def snapshot(self, *args):
            pass

    monkeypatch.setattr(timeloop, "make_integrator", lambda scene: Stalling(real(scene)))
    summary = timeloop.run(build_scene(load_config("still_water", ["time.probe_interval=1.0"])), NoWriter())
    assert summary.status.startswith("failed: time step collapsed"), summary.status
    assert summary.steps == 4


def test_same_scene_same_numbers_with_one_thread(tmp_path):
    runs = []
    for name in ("a.nc", "b.nc"):
        out = tmp_path / name
        subprocess.run([sys.executable, "-m", "solver", "run", "standing_wave", "-o", str(out), "--no-progress", "--threads", "1", "--set", "time.end=0.3"], check=True, capture_output=True)
        runs.append(xr.load_dataset(out))
    a, b = runs
    for name in a.data_vars:
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)
    timing = {"created", "wall_time_loop_s", "compile_time_s", "particle_steps_per_s", "command"}
    assert {k: v for k, v in a.attrs.items() if k not in timing} == {k: v for k, v in b.attrs.items() if k not in timing}


@pytest.mark.parametrize("scene, extra", [
    ("standing_wave", []),
    ("wave_tank", ["--set", "solver=isph", "--set", "resolution.dx=0.05"]),
], ids=["wcsph", "isph"])
def test_two_threads_give_the_one_thread_run(tmp_path, scene, extra):
    """The kernels' prange loops run over destination particles, each particle's sums in one
    thread: two threads must give the one-thread particles and probes bit for bit. Only the
    scalar diagnostics that are prange reductions (the damping layers' energy) may add up in
    another order, so they agree to round-off (measured: 1e-19 J/m). The suite's workers run one
    thread each (conftest), so this is where the threaded code is checked."""
    import os

    env = {**os.environ, "NUMBA_NUM_THREADS": "2"}
    runs = {}
    for threads in (1, 2):
        out = tmp_path / f"t{threads}.nc"
        done = subprocess.run([sys.executable, "-m", "solver", "run", scene, "-o", str(out), "--no-progress", "--threads", str(threads),
                               "--set", "time.end=0.3", "--set", "output.snapshot_interval=0.1", *extra], env=env, capture_output=True, text=True)
        assert done.returncode == 0, done.stderr[-2000:]
        runs[threads] = xr.load_dataset(out)
    one, two = runs[1], runs[2]
    assert (one.attrs["numba_threads"], two.attrs["numba_threads"]) == (1, 2)
    assert one.sizes["time"] > 10 and one.sizes.get("snapshot", 0) >= 1
    for name in one.data_vars:
        a, b = one[name].values, two[name].values
        if name.startswith("energy_"):
            np.testing.assert_allclose(b, a, rtol=1e-12, atol=1e-12 * np.nanmax(np.abs(a)), err_msg=name)
        else:
            np.testing.assert_array_equal(b, a, err_msg=name)


def test_same_scene_same_bytes_with_one_thread_apart_from_timestamps(tmp_path):
    """Issue #5: identical output bytes apart from provenance timestamps. The volatile attributes
    (creation time, wall and compile times, throughput, and the command line, which names the
    output file) are overwritten in place with equal placeholders of the same length; HDF5 then
    recomputes its header checksums, and what remains must be the same file byte for byte."""
    import netCDF4

    paths = []
    for name in ("a.nc", "b.nc"):
        out = tmp_path / name
        subprocess.run([sys.executable, "-m", "solver", "run", "wave_tank", "-o", str(out), "--no-progress", "--threads", "1", "--set", "resolution.dx=0.05", "--set", "time.end=0.2"], check=True, capture_output=True)
        paths.append(out)
    assert paths[0].read_bytes() != paths[1].read_bytes()  # the timestamps do differ
    for path in paths:
        with netCDF4.Dataset(path, "a") as ds:
            for key in ("wall_time_loop_s", "compile_time_s", "particle_steps_per_s"):
                setattr(ds, key, 0.0)
            ds.created = "x" * len(ds.created)
            ds.command = "x" * len(ds.command)
    assert paths[0].read_bytes() == paths[1].read_bytes()


documents = st.recursive(
    st.none() | st.booleans() | st.integers(-10, 10) | st.floats(allow_nan=True) | st.text(max_size=8),
    lambda children: st.lists(children, max_size=3) | st.dictionaries(
        st.sampled_from(["scene", "solver", "resolution", "dx", "tank", "depth", "probes", "gauges", "x", "time", "end", "name", "junk"]) | st.text(max_size=5),
        children, max_size=4),
    max_leaves=12,
)


@settings(max_examples=200, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(doc=documents, scene=st.sampled_from(["still_water", "standing_wave", "dam_break", "wave_tank", None]))
def test_any_document_loads_or_fails_with_one_line(tmp_path, doc, scene):
    if scene is not None and isinstance(doc, dict):
        doc = {**doc, "scene": scene}
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(doc))
    try:
        cfg = load_config(str(path))
    except ConfigError as exc:
        message = str(exc)
        assert message and "\n" not in message
    else:
        assert cfg.scene in ("still_water", "standing_wave", "dam_break", "wave_tank")


@settings(max_examples=150, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(key=st.sampled_from(["resolution.dx", "tank.depth", "tank.length", "tank.height", "time.end", "time.cfl", "resolution.h_over_dx", "wcsph.sound_speed_factor"]),
       value=st.floats(allow_nan=True, allow_infinity=True) | st.integers(-5, 5) | st.text(max_size=4))
def test_any_override_builds_or_fails_with_one_line(key, value):
    from solver.scenes import build_scene

    try:
        build_scene(load_config("still_water", [f"{key}={value!r}" if isinstance(value, str) else f"{key}={value}"]))
    except ConfigError as exc:
        assert "\n" not in str(exc)
    else:  # what builds must at least be a number: no length, time or factor is NaN or infinite
        assert not (isinstance(value, float) and not math.isfinite(value)), f"{key} = {value} built a scene"


HOUR = 3600.0


@pytest.mark.parametrize("scene, extra", [
    ("still_water", []),
    # a moving paddle and a damping layer: their state is the time alone, but the energy the layer
    # has taken (solver.energy_budget) is a running sum the checkpoint must carry
    ("wave_tank", ["--set", "resolution.dx=0.05", "--set", "stations.gauges_wavelengths=[0.5]"]),
])
def test_killed_and_resumed_run_equals_uninterrupted(tmp_path, scene, extra):
    """SIGKILL after a checkpoint, then --resume: identical data, bit for bit, with one thread."""
    common = [scene, "--threads", "1", "--no-progress", "--set", "time.end=0.8", "--set", "output.snapshot_interval=0.2", *extra]

    def cmd(out, *extra):
        return [sys.executable, "-m", "solver", "run", common[0], "-o", str(out), *common[1:], *extra]

    subprocess.run(cmd(tmp_path / "ref.nc"), check=True, capture_output=True)
    out = tmp_path / "run.nc"
    proc = subprocess.Popen(cmd(out, "--checkpoint-every", "0.1"), stderr=subprocess.DEVNULL)
    state = tmp_path / "run.nc.checkpoint.npz"
    deadline = time.time() + 120
    while time.time() < deadline:
        if state.exists():
            try:
                if float(np.load(state)["loop_t"]) >= 0.3:
                    break
            except (OSError, ValueError, KeyError):
                pass  # being replaced right now
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=60)
    assert not out.exists()
    # the resumed run's loop time must include the checkpoint's: mark it by adding a known hour,
    # which a total timed from the resume alone would miss
    with np.load(state) as npz:
        saved = {k: npz[k] for k in npz.files}
    earlier = float(saved["loop_wall"])
    assert earlier > 0.0
    saved["loop_wall"] = np.asarray(earlier + HOUR)
    np.savez(state, **saved)
    resumed = subprocess.run(cmd(out, "--checkpoint-every", "0.1", "--resume"), capture_output=True, text=True)
    assert resumed.returncode == 0, resumed.stderr
    a, b = xr.load_dataset(tmp_path / "ref.nc"), xr.load_dataset(out)
    assert a.sizes == b.sizes
    for name in a.data_vars:
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)
    assert b.attrs["status"] == "ok" and "resumed_at" in b.attrs and b.attrs["resumed_by"].endswith("--resume")
    assert b.attrs["n_steps"] == a.attrs["n_steps"]
    if "correction_matrix_builds" in a.attrs:  # WCSPH's kept L travels in the checkpoint
        assert b.attrs["correction_matrix_builds"] == a.attrs["correction_matrix_builds"] < 2 * a.attrs["n_steps"]
    # the resumed segment took less than the whole uninterrupted loop plus a minute's slack
    assert earlier + HOUR < b.attrs["wall_time_loop_s"] < earlier + HOUR + a.attrs["wall_time_loop_s"] + 60.0
    assert b.attrs["particle_steps_per_s"] == pytest.approx(b.attrs["n_particles"] * b.attrs["n_steps"] / b.attrs["wall_time_loop_s"], rel=1e-9)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ref.nc", "run.nc"]  # checkpoint and temp files gone


def test_resume_without_checkpoint_is_bad_input(tmp_path, capsys):
    from solver.cli import main

    assert main(["run", "still_water", "-o", str(tmp_path / "x.nc"), "--resume"]) == 2
    assert "no checkpoint" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_health_check_catches_density_out_of_bounds():
    from solver.errors import HealthError
    from solver.scenes import build_scene
    from solver.timeloop import check_health

    scene = build_scene(load_config("still_water"))
    p = scene.particles
    check_health(p, scene.bounds, 0.0, scene.rho0)  # the initial state is healthy
    p.rho[0] = 1.3 * scene.rho0
    with pytest.raises(HealthError, match="density"):
        check_health(p, scene.bounds, 0.0, scene.rho0)
    p.rho[0] = scene.rho0
    p.x[np.flatnonzero(p.kind == 0)[0]] = 1e3
    with pytest.raises(HealthError, match="escaped"):
        check_health(p, scene.bounds, 0.0, scene.rho0)
    p.x[np.flatnonzero(p.kind == 0)[0]] = 0.5
    check_health(p, scene.bounds, 0.0, scene.rho0)
    # a NaN passes every comparison above (each is False): only the finiteness check sees it
    for field in ("x", "u", "rho", "p"):
        value = getattr(p, field)[3]
        getattr(p, field)[3] = np.nan
        with pytest.raises(HealthError, match="non-finite"):
            check_health(p, scene.bounds, 0.0, scene.rho0)
        getattr(p, field)[3] = value


@pytest.mark.parametrize("t, interval, expected", [(0.0, 0.1, 0.1), (0.3, 0.1, 0.4), (0.29999999999, 0.1, 0.4), (0.2999, 0.1, 0.3), (7.0, 1.0, 8.0)])
def test_next_time_on_grid_never_repeats_a_sample_time(t, interval, expected):
    # 0.3 / 0.1 is 2.9999999999999996 in floating point: without the tolerance the loop would
    # take a second sample at 0.30000000000000004, a step of 4e-17 s later
    from solver.timeloop import next_time_on_grid

    assert next_time_on_grid(t, interval) == pytest.approx(expected, abs=1e-15)


def test_progress_line_of_a_resumed_run_counts_only_its_own_steps(monkeypatch):
    """Steps per second and ETA from the steps and time done since the resume: a run resumed at
    t = 5 s after 28,000 steps that then does 100 steps and 0.1 s in 10 s runs at 10 steps/s with
    (10 - 5.1) / 0.1 x 10 s = 490 s left, not at 2,810 steps/s with 9.6 s left."""
    import io

    from solver import timeloop

    readings = iter([0.0, 1000.0, 1010.0])  # the constructor's start, the resume's, the update's
    monkeypatch.setattr(timeloop.time, "perf_counter", lambda: next(readings))
    stream = io.StringIO()
    progress = timeloop.Progress(10.0, stream=stream)
    progress.start(5.0, 28_000)
    progress.update(5.1, 28_100, force=True)
    line = stream.getvalue()
    assert "      10 steps/s" in line and "ETA 00:08:10" in line, line


def test_a_checkpoint_copy_holds_the_snapshot_written_since_the_last_flush(tmp_path):
    """The checkpoint copies the output file after ``flush``; a snapshot written when the sample
    buffer was empty (just flushed by its own size) must be in that copy, or a resumed run's file
    lacks a snapshot its state counts."""
    import shutil

    from solver.output import RunWriter
    from solver.scenes import build_scene

    scene = build_scene(load_config("still_water", ["resolution.dx=0.05"]))
    writer = RunWriter(tmp_path / "run.nc", scene, {})
    try:
        writer.flush()  # nothing buffered
        writer.snapshot(0.25, scene.particles)
        writer.flush()
        shutil.copyfile(writer.tmp, tmp_path / "copy.nc")
    finally:
        writer.ds.close()
    with xr.open_dataset(tmp_path / "copy.nc") as copy:
        assert copy.sizes["snapshot"] == 1 and float(copy["snapshot_time"][0]) == 0.25
        np.testing.assert_array_equal(copy["particle_x"].values[0], scene.particles.in_creation_order(scene.particles.x).astype(np.float32))
