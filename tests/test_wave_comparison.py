"""analysis.wave_tank on synthetic runs whose signals are the theory: errors must vanish.

The signals carry the linear piston solution (with evanescent modes) plus the second harmonic,
sampled like a solver output, so the comparison's windows, fits, phase convention, dynamic
pressure and decay estimate are checked end to end against numbers known exactly.
"""

import json
import math

import numpy as np
import pytest
import xarray as xr

from analysis import wavemaker as wm
from analysis.paddle_transient import progressive_elevation
from analysis.wave_tank import N_EVANESCENT, compare
from solver.motion import RampedSine

DEPTH, KD, STEEPNESS, G, RHO = 0.5, 1.0, 0.02, 9.81, 1000.0


def synthetic_run(path, decay_rate=0.0, transient=False):
    """A run whose probes carry the steady theory; with ``transient``, its gauges carry linear
    theory's signal of the ramped paddle instead (analysis.paddle_transient: the progressive
    mode's transient plus the steady evanescent modes), the second harmonic left out."""
    k = KD / DEPTH
    omega = math.sqrt(G * k * math.tanh(KD))
    wavelength = 2 * math.pi / k
    height = STEEPNESS * wavelength
    stroke = float(wm.stroke_for_wave(height, omega, DEPTH))
    period = 2 * math.pi / omega
    t = np.arange(0.0, 30.0, period / 40)
    gx = np.array([0.5, 1.0, 1.5, 2.0]) * wavelength
    pz = np.linspace(-0.45, -0.15, 4)
    px = np.full(4, wavelength)
    rot = np.exp(1j * omega * t)[:, None]

    def field(amplitude, x):
        return np.real(amplitude[None, :] * rot) * np.exp(-decay_rate * x)[None, :]

    e1 = wm.elevation_amplitude(gx, omega, DEPTH, stroke=stroke, n_evanescent=N_EVANESCENT)
    e2 = wm.second_harmonic_amplitude(gx, height, omega, DEPTH)
    elevation = field(e1, gx) + np.real(e2[None, :] * rot**2)
    if transient:
        paddle = RampedSine(amplitude=stroke / 2, omega=omega, ramp=2 * period)
        e1_progressive = wm.elevation_amplitude(gx, omega, DEPTH, stroke=stroke, n_evanescent=0)
        elevation = progressive_elevation(gx, t, paddle, DEPTH, g=G).T + field(e1 - e1_progressive, gx)
    uu, ww = wm.velocity_amplitude(px, pz, omega, DEPTH, stroke=stroke, n_evanescent=N_EVANESCENT)
    pd_ = wm.dynamic_pressure_amplitude(px, pz, omega, DEPTH, stroke=stroke, n_evanescent=N_EVANESCENT)
    scalars = dict(wave_omega=omega, tank_depth=DEPTH, paddle_stroke=stroke, paddle_ramp_duration=2 * period,
                   tank_length=4 * wavelength, gravity=G, density=RHO, wave_number=k, wave_height_target=height)
    names = [f"p{i}" for i in range(4)]
    ds = xr.Dataset(
        {
            **{name: ((), value) for name, value in scalars.items()},
            "gauge_name": (("gauge",), [f"eta_{s:.2f}L" for s in (0.5, 1.0, 1.5, 2.0)]),
            "gauge_x": (("gauge",), gx),
            "elevation": (("time", "gauge"), elevation),
            "velocity_probe_name": (("velocity_probe",), names),
            "velocity_probe_x": (("velocity_probe",), px),
            "velocity_probe_z": (("velocity_probe",), pz),
            "u": (("time", "velocity_probe"), field(uu, px)),
            "w": (("time", "velocity_probe"), field(ww, px)),
            "pressure_probe_name": (("pressure_probe",), names),
            "pressure_probe_x": (("pressure_probe",), px),
            "pressure_probe_z": (("pressure_probe",), pz),
            "pressure": (("time", "pressure_probe"), -RHO * G * pz[None, :] + field(pd_, px)),
        },
        coords={"time": t},
        attrs=dict(scene="wave_tank", solver="isph", dx=0.05, scene_json=json.dumps({"wcsph": {}}), status="ok", wall_time_loop_s=1.0, n_particles=10),
    )
    ds.to_netcdf(path)
    return wavelength


def test_theory_compares_with_zero_error(tmp_path):
    synthetic_run(tmp_path / "exact.nc")
    table = compare(tmp_path / "exact.nc")
    fitted = table[np.isfinite(table.amplitude_error)]
    assert set(fitted.quantity) == {"elevation", "u", "w", "dynamic_pressure"}
    # exact sinusoids sampled 40 times a period: the least-squares fit is exact to round-off
    assert fitted.amplitude_error.abs().max() < 1e-9
    assert fitted.phase_error_deg.abs().max() < 1e-7
    decay = table[table.quantity == "height_decay_per_wavelength"].amplitude.iloc[0]
    # the far field of linear theory does not decay; the evanescent modes have died out by L/2
    assert abs(decay) < 1e-6


def test_a_gauge_that_sees_linear_theorys_transient_has_no_error_against_it(tmp_path):
    """The gauges carry the linear transient of the run's ramped paddle: its error against the
    steady theory is the window's own bias (``linear_window_bias``), and against the transient it
    is zero up to the transient's record interpolation (7.5e-5, see tests/test_paddle_transient.py)."""
    synthetic_run(tmp_path / "transient.nc", transient=True)
    gauges = compare(tmp_path / "transient.nc").query("quantity == 'elevation' and harmonic == 1")
    gauges = gauges[gauges.amplitude_error.notna()]  # 0.5 to 1.5 L: the 2 L gauge has no window
    assert len(gauges) == 3
    assert gauges.amplitude_error_vs_transient.abs().max() < 2e-4
    assert gauges.phase_error_vs_transient_deg.abs().max() < 0.02
    np.testing.assert_allclose(gauges.amplitude_error, gauges.linear_window_bias, atol=2e-4)
    # the test can fail: the far gauge's window starts one period behind the ramped front
    assert gauges.linear_window_bias.abs().max() > 1e-3


def test_decay_per_wavelength_is_measured(tmp_path):
    wavelength = synthetic_run(tmp_path / "decay.nc", decay_rate=0.05)
    table = compare(tmp_path / "decay.nc")
    decay = table[table.quantity == "height_decay_per_wavelength"].amplitude.iloc[0]
    assert decay == pytest.approx(1 - math.exp(-0.05 * wavelength), rel=1e-4)
    h1 = table[(table.quantity == "elevation") & (table.harmonic == 1) & (table.probe == "eta_1.00L")]
    assert h1.amplitude_error.iloc[0] == pytest.approx(math.exp(-0.05 * wavelength) - 1, abs=2e-4)


def test_the_decays_standard_error_comes_from_the_gauges_own():
    """Four gauges at 0.5 to 2 L, each height known to a relative standard error sigma: the
    unweighted slope of ln H over x has variance sigma^2 / sum (x - mean x)^2 = sigma^2 / (1.25
    L^2), so the decay per wavelength (no decay here) is known to sigma / sqrt(1.25). The heights
    follow a theory that still has a near field at the first gauge (2% here): relative to it,
    that is no decay."""
    from analysis.wave_tank import decay_rows

    class Run:
        k = 2.0

    wavelength = math.pi
    sigma = 0.012
    theory = {0.5: 0.0102, 1.0: 0.01, 1.5: 0.01, 2.0: 0.01}
    elevation = [dict(quantity="elevation", harmonic=1, x=f * wavelength, amplitude=a, amplitude_theory=a, amplitude_stderr_correlated=sigma * a) for f, a in theory.items()]
    (row,) = decay_rows(Run(), elevation)
    assert row["amplitude"] == pytest.approx(0.0, abs=1e-12)
    assert row["amplitude_stderr_correlated"] == pytest.approx(sigma / math.sqrt(1.25), rel=1e-12)


def test_fitted_rows_carry_both_standard_errors(tmp_path):
    """Exact sinusoids: both errors vanish (round-off). With noise correlated over a few samples
    on the gauges, the correlated error is the larger (the same noise, more of its covariance)."""
    synthetic_run(tmp_path / "exact.nc")
    table = compare(tmp_path / "exact.nc")
    fitted = table[np.isfinite(table.amplitude_error)]
    assert fitted.amplitude_stderr_correlated.max() < 1e-12 and fitted.phase_stderr_correlated_deg.max() < 1e-9
    ds = xr.open_dataset(tmp_path / "exact.nc").load()
    rng = np.random.default_rng(3)
    noise = rng.normal(0.0, 1e-4, ds.elevation.shape)
    for i in range(1, noise.shape[0]):  # AR(1), rho = 0.9 over one sample
        noise[i] = 0.9 * noise[i - 1] + math.sqrt(1 - 0.81) * noise[i]
    ds["elevation"] = ds.elevation + noise
    ds.to_netcdf(tmp_path / "noisy.nc")
    gauges = compare(tmp_path / "noisy.nc").query("quantity == 'elevation' and harmonic == 1").dropna(subset=["amplitude"])
    assert len(gauges) == 3  # every gauge with a window was fitted (an empty table would pass the next line)
    assert (gauges.amplitude_stderr_correlated > 1.5 * gauges.amplitude_stderr).all(), gauges[["amplitude_stderr", "amplitude_stderr_correlated"]]


def test_probe_without_a_steady_window_is_reported_not_fitted(tmp_path):
    synthetic_run(tmp_path / "short.nc")
    ds = xr.load_dataset(tmp_path / "short.nc")
    ds.isel(time=slice(0, 200)).to_netcdf(tmp_path / "cut.nc")  # 5 periods: the far gauges see no steady wave
    table = compare(tmp_path / "cut.nc")
    far = table[(table.quantity == "elevation") & (table.probe == "eta_2.00L")]
    assert far.amplitude.isna().all() and far.note.str.len().min() > 10


def test_rows_carry_the_ursell_number(tmp_path):
    """H L^2 / d^3 of the run's target wave: at kd = 1, H/L = 0.02 that is
    0.02 (2 pi d)^3 / d^3 = 0.02 (2 pi)^3 = 4.96 (independent of the depth)."""
    synthetic_run(tmp_path / "exact.nc")
    table = compare(tmp_path / "exact.nc")
    assert table.ursell_number.nunique() == 1
    assert table.ursell_number.iloc[0] == pytest.approx(STEEPNESS * (2 * math.pi / KD) ** 3, rel=1e-9)


def test_a_stopped_paddle_ends_each_window_when_its_ramp_down_arrives(tmp_path):
    """With ``paddle_stop_time`` t_s the steady train at x ends at t_s + x / cg (the ramp down
    leaves the paddle at t_s and travels at the group velocity): every fitted window ends by then."""
    synthetic_run(tmp_path / "full.nc")
    ds = xr.load_dataset(tmp_path / "full.nc")
    stop = 10.0  # cuts every window: at L/2 the steady train then lasts 5.9 to 11.0 s, not to 15.6 s
    ds["paddle_stop_time"] = ((), stop)
    ds.to_netcdf(tmp_path / "stopped.nc")
    full, stopped = compare(tmp_path / "full.nc"), compare(tmp_path / "stopped.nc")
    omega = float(ds.wave_omega)
    cg = float(wm.group_velocity(omega, DEPTH))
    rows = stopped[np.isfinite(stopped.window_end)]
    assert len(rows) > 0
    assert (rows.window_end <= stop + rows.x / cg + 1e-9).all()
    # the signals are the theory, so the shorter windows still fit exactly; and they are shorter
    assert rows.amplitude_error.abs().max() < 1e-9
    near = lambda t: t[(t.quantity == "elevation") & (t.probe == "eta_0.50L") & (t.harmonic == 1)].window_end.iloc[0]
    assert near(stopped) < near(full)


def test_method_label_names_every_setting_that_differs_from_the_defaults():
    """Two runs of one solver with different discretisations must not share a label in the
    study's tables and figures; the defaults add nothing."""
    from analysis.wave_tank import method_label

    assert method_label("isph", {}) == "isph"
    assert method_label("wcsph", {"kernel": "wendland_c2", "resolution": {"h_over_dx": 1.7}, "fluid": {"viscosity": "laminar"}}) == "wcsph wendland_c2 h=1.7dx laminar viscosity"
    assert method_label("wcsph", {"fluid": {"viscosity": "artificial"}, "time": {"cfl": 0.2}}) == "wcsph"
    assert method_label("isph", {"time": {"cfl": 0.1}, "isph": {"consistent_operators": False}}) == "isph cfl=0.1 plain operators"
    assert method_label("wcsph", {"wcsph": {"boundary": "extrapolated"}}) == "wcsph extrapolated walls"
    assert method_label("isph", {"wcsph": {"boundary": "extrapolated"}}) == "isph"  # ISPH has no wall choice
    assert method_label("isph", {"isph": {"consistent_operators": True}}) == "isph"
    assert method_label("wcsph", {"wcsph": {"gradient_correction": True}}) == "wcsph"  # the default since 2026-12-23
    assert method_label("wcsph", {"wcsph": {"gradient_correction": False}}) == "wcsph plain gradient"
    assert method_label("isph", {"wcsph": {"gradient_correction": False}}) == "isph"  # ISPH always renormalises
    blended = {"wcsph": {"gradient_correction": True, "correction_min_determinant": 0.5, "correction_blend_width": 0.3}}
    assert method_label("wcsph", blended) == "wcsph det M 0.5-0.8"
    assert method_label("wcsph", {"wcsph": {"correction_min_determinant": 0.4}}) == "wcsph det M 0.4"
    assert method_label("wcsph", {"wcsph": {"gradient_correction": False, "correction_blend_width": 0.3}}) == "wcsph plain gradient"  # no correction, nothing to blend
    assert method_label("wcsph", {"wcsph": {"correction_refresh": 0.0}}) == "wcsph L rebuilt every evaluation"
    assert method_label("wcsph", {"wcsph": {"correction_refresh": 0.05}}) == "wcsph L kept to 0.05h"
    assert method_label("wcsph", {"wcsph": {"gradient_correction": False, "correction_refresh": 0.0}}) == "wcsph plain gradient"  # no L to keep
    assert method_label("wcsph", {"wcsph": {"split_depth": 4.0}}) == "wcsph split over 4h"
    assert method_label("wcsph", {"wcsph": {"pressure_gradient": "symmetric", "split_depth": 4.0}}) == "wcsph symmetric pressure"  # no split to fade in
    assert method_label("isph", {"wcsph": {"split_depth": 4.0}}) == "isph"
    assert method_label("isph", {"isph": {"wall_stabilisation": 0.5}}) == "isph wall stabilisation 0.5"
    assert method_label("wcsph", {"isph": {"wall_stabilisation": 0.5}}) == "wcsph"


def test_every_option_a_study_method_can_set_changes_its_label():
    """The study's wcsph_corrected and wcsph_wendland differ only in the gradient correction; while
    the label left it out, the figure drew the two as one method. Every model option a study
    method may set (workflow/scripts/wave_scene.py's METHOD_FIELDS), set away from its default,
    must change the label of the solver it acts on."""
    import importlib.util
    from pathlib import Path

    from analysis.wave_tank import method_label
    from solver.scenes.common import common_schema

    path = Path(__file__).resolve().parents[1] / "workflow" / "scripts" / "wave_scene.py"
    spec = importlib.util.spec_from_file_location("wave_scene", path)
    wave_scene = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(wave_scene)
    schema = common_schema("wave_tank")
    # options that act only with another one on: the label is asked to change on top of that one
    acts_with = {"correction_min_determinant": {"gradient_correction": True}, "correction_blend_width": {"gradient_correction": True}, "correction_refresh": {"gradient_correction": True}}
    assert wave_scene.METHOD_FIELDS
    for key, (group, field) in wave_scene.METHOD_FIELDS.items():
        spec_ = schema[group][field]
        if spec_.type is bool:
            other = not spec_.default
        elif spec_.choices:
            other = next(c for c in spec_.choices if c != spec_.default)
        else:
            other = 0.5 * spec_.default if spec_.default else 0.25
        base = {group: dict(acts_with.get(key, {}))}
        changed = {group: {**base[group], field: other}}
        solver = "isph" if group == "isph" else "wcsph"  # each option labels the solver it acts on
        assert method_label(solver, changed) != method_label(solver, base), key


def test_each_window_ends_before_a_reflection_from_the_damping_layer_can_return(tmp_path):
    """The damping layer is not a perfect absorber: a run that has one is fitted only until a
    period before a reflection from the layer's start, travelling at the group velocity, can be
    back at the probe, (x + 2 (x_layer - x)) / cg - T; without a layer the end wall bounds it."""
    wavelength = synthetic_run(tmp_path / "wall.nc")
    ds = xr.load_dataset(tmp_path / "wall.nc")
    x_layer = 3.5 * wavelength  # half a wavelength before the wall at 4 L
    ds["damping_start"] = ((), x_layer)
    ds["damping_length"] = ((), 0.5 * wavelength)
    ds.to_netcdf(tmp_path / "layer.nc")
    wall, layer = compare(tmp_path / "wall.nc"), compare(tmp_path / "layer.nc")
    cg = float(wm.group_velocity(float(ds.wave_omega), DEPTH))
    elevation = lambda t: t[(t.quantity == "elevation") & (t.harmonic == 1)].set_index("probe")
    with_layer, with_wall = elevation(layer), elevation(wall)
    fitted = with_layer[np.isfinite(with_layer.window_end)]
    assert len(fitted) >= 2
    period = 2 * math.pi / float(ds.wave_omega)
    assert (fitted.window_end <= (fitted.x + 2 * (x_layer - fitted.x)) / cg - period + 1e-9).all()
    assert (fitted.window_end < with_wall.loc[fitted.index].window_end).all()
    # at 2 L the reflection is back 3 L / cg - T after the front: no two steady periods remain
    assert np.isnan(with_layer.loc["eta_2.00L"].amplitude) and "reflection" in with_layer.loc["eta_2.00L"].note
    assert fitted.amplitude_error.abs().max() < 1e-9
