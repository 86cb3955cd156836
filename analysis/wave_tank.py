"""Per-run comparison of a wave-tank run with linear (and second-order) piston wavemaker theory.

Reads one solver output file (netCDF) and returns a table with one row per compared quantity:

* ``elevation`` harmonic 1 at each gauge: amplitude and phase against the linear piston solution
  for the stroke the paddle actually ran (far field plus ``N_EVANESCENT`` local modes, so gauges
  near the paddle compare with the right near field);
* ``elevation`` harmonic 2 at each gauge: against the bound Stokes plus Madsen's free second
  harmonic of an uncorrected piston (quantitative only for kd <~ 0.5, see ``analysis.wavemaker``).
  The free harmonic travels at the group velocity of 2 omega, 0.43-0.70 of the first harmonic's
  at kd = 2-1, so the windows, which open after the first harmonic's front, may see only part of
  it: ``linear_window_bias`` and ``*_vs_transient`` carry theory over the window for this row
  too (``analysis.paddle_transient.free_second_harmonic_in_windows``; at kd = 2 and 2 L the
  window sees 0.19 of the steady free amplitude);
* ``u``, ``w`` and ``dynamic_pressure`` harmonic 1 at each velocity/pressure probe (the profile
  under a gauge). The dynamic pressure is p + rho g z at the probe's fixed position;
* ``height_decay_per_wavelength``: 1 - H(x + L)/H(x) from a least-squares fit of ln H against x
  over the gauges at x >= L/2 (theory: 0, linear theory has no dissipation); its
  ``amplitude_stderr_correlated`` is the error the gauges' own errors give it.

Every fitted row has two standard errors (``analysis.harmonics``): ``amplitude_stderr`` assumes
independent residuals; ``amplitude_stderr_correlated`` and ``phase_stderr_correlated_deg`` allow
for a residual correlated over up to a period, which a particle gauge's is. The latter are the
ones to read a target miss against: at d/dx = 40 the far gauges' windows hold two or three
periods, and WCSPH's surface jitters, so a height is known there to about 1-2% (one standard
error), ISPH's to about 0.5%.

Elevation rows also carry theory's own error over the fit's window
(``analysis.paddle_transient``: the run's ramped paddle motion carried to the gauge by linear
theory and fitted over the same window): ``linear_window_bias`` is how far that fit is from the
steady amplitude, the part of ``amplitude_error`` that an exact linear solver would show too, and
``amplitude_error_vs_transient`` / ``phase_error_vs_transient_deg`` are the errors against it. The
window starts one period after the front passes at the group velocity; at the far gauge the front's
ringing is still in it (kd = 2, 2 L: +0.76% in amplitude).

Each run's rows carry its Ursell number H L^2 / d^3. Where it is large the first harmonic is not
a linear quantity: at kd = 0.6 and H/L = 0.02 (U = 23) the second harmonic reaches 46% of the
first, and the first harmonic trades energy with the free second harmonic over their beat length
(2.5 L there), a third-order exchange that neither the linear nor the second-order theory has.

Each probe is fitted over its own steady window (``analysis.harmonics.steady_window``): from the
wave front's arrival at the group velocity, after the paddle's ramp, to the return of a reflection
from the start of the damping layer (or from the end wall in a tank without one), one period early
for the reflected front's precursors, or, for a packet (a run with ``paddle_stop_time``), to the arrival of the paddle's ramp down.
A probe without two whole periods in its window gets a row with NaN and the reason in ``note``.
The layer is not a perfect absorber: with the window ending at the wall's reflection instead, the
gauge at 2 L of an ISPH tank (kd = 2.5, d/dx = 20), whose window had begun after the layer's
reflection arrived, read 1.7 points more first harmonic than with the layer moved 2.5 m further.

Phases follow the paddle clock of ``analysis.wavemaker`` (X = (S/2) sin(omega t), t = 0 at the
start of the ramp); phase errors are wrapped to (-180, 180] degrees.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr

from analysis import wavemaker as wm
from analysis.harmonics import fit_harmonics, steady_window
from analysis.paddle_transient import free_second_harmonic_in_windows, window_bias
from analysis.outputs import table_command
from solver.motion import RampedSine
from solver.scenes.common import common_schema
from solver.scenes.wave_tank import REFLECTION_MARGIN_PERIODS

N_EVANESCENT = 40
N_HARMONICS = 3  # fitted, so that the third harmonic does not leak into the first two

COLUMNS = [
    "quantity", "probe", "x", "z", "harmonic", "amplitude", "amplitude_theory", "amplitude_error",
    "phase_deg", "phase_theory_deg", "phase_error_deg", "amplitude_stderr", "amplitude_stderr_correlated",
    "phase_stderr_correlated_deg", "window_start", "window_end",
    "residual_rms", "linear_window_bias", "amplitude_error_vs_transient", "phase_error_vs_transient_deg", "note",
]


def _wrap_deg(angle: float) -> float:
    return float(-((-angle + 180.0) % 360.0 - 180.0))


class WaveRun:
    """The numbers of one wave-tank run that the comparison needs."""

    def __init__(self, ds: xr.Dataset):
        if ds.attrs.get("scene") != "wave_tank":
            raise ValueError(f"not a wave_tank run (scene = {ds.attrs.get('scene')!r})")
        self.ds = ds
        self.omega = float(ds["wave_omega"])
        self.depth = float(ds["tank_depth"])
        self.stroke = float(ds["paddle_stroke"])
        self.ramp = float(ds["paddle_ramp_duration"])
        self.tank_length = float(ds["tank_length"])
        # the first place a reflection can come from: the start of the damping layer, else the wall
        has_layer = "damping_start" in ds and float(ds["damping_length"]) > 0.0
        self.reflector = float(ds["damping_start"]) if has_layer else self.tank_length
        self.g = float(ds["gravity"])
        self.rho = float(ds["density"])
        self.k = float(ds["wave_number"])
        self.height = float(ds["wave_height_target"])
        self.time = ds["time"].values
        self.t_end = float(self.time[-1])
        # runs made before the paddle could stop have no such variable: their paddle never stops
        self.stop = float(ds["paddle_stop_time"]) if "paddle_stop_time" in ds else math.nan
        self.paddle = RampedSine(amplitude=0.5 * self.stroke, omega=self.omega, ramp=self.ramp, stop=self.stop if math.isfinite(self.stop) else math.inf)

    def window(self, x: float):
        t_end = self.t_end
        if math.isfinite(self.stop):  # the steady train ends where the paddle's ramp down arrives
            t_end = min(t_end, self.stop + x / float(wm.group_velocity(self.omega, self.depth, self.g)))
        return steady_window(x, self.omega, self.depth, self.ramp, reflection_distance=self.reflector - x, t_end=t_end, g=self.g, reflection_margin_periods=REFLECTION_MARGIN_PERIODS)

    def fit(self, x: float, values: np.ndarray):
        """(HarmonicFit, None) or (None, reason)."""
        try:
            win = self.window(x)
        except ValueError as exc:
            return None, str(exc)
        ok = np.isfinite(values)
        sel = ok & (self.time >= win.start - 1e-9) & (self.time <= win.end + 1e-9)
        if sel.sum() < 4 * N_HARMONICS + 2:
            return None, f"only {int(sel.sum())} finite samples in the window {win.start:.3g}-{win.end:.3g} s"
        return fit_harmonics(self.time[sel], values[sel], self.omega, N_HARMONICS), None


def _row(quantity, probe, x, z, harmonic, fit, theory: complex, note="", transient: complex | None = None):
    """One comparison row. ``transient``: for an elevation harmonic, theory's own amplitude over
    the fit's window (the steady amplitude with the ramped front's share added; for the second
    harmonic, with the free part only as far as it has arrived: ``analysis.paddle_transient``),
    against which ``*_vs_transient`` errors are taken."""
    empty = dict(linear_window_bias=np.nan, amplitude_error_vs_transient=np.nan, phase_error_vs_transient_deg=np.nan)
    if fit is None:
        return dict(quantity=quantity, probe=probe, x=x, z=z, harmonic=harmonic, amplitude=np.nan,
                    amplitude_theory=abs(theory), amplitude_error=np.nan, phase_deg=np.nan,
                    phase_theory_deg=math.degrees(np.angle(theory)), phase_error_deg=np.nan,
                    amplitude_stderr=np.nan, amplitude_stderr_correlated=np.nan, phase_stderr_correlated_deg=np.nan,
                    window_start=np.nan, window_end=np.nan, residual_rms=np.nan, note=note, **empty)
    n = harmonic - 1
    amp, phase = float(fit.amplitude[n]), float(fit.phase[n])
    th_amp, th_phase = abs(theory), float(np.angle(theory))
    row = dict(
        quantity=quantity, probe=probe, x=x, z=z, harmonic=harmonic, amplitude=amp, amplitude_theory=th_amp,
        amplitude_error=amp / th_amp - 1.0 if th_amp > 0 else np.nan,
        phase_deg=math.degrees(phase), phase_theory_deg=math.degrees(th_phase),
        phase_error_deg=_wrap_deg(math.degrees(phase - th_phase)),
        amplitude_stderr=float(fit.amplitude_stderr[n]), amplitude_stderr_correlated=float(fit.amplitude_stderr_correlated[n]),
        phase_stderr_correlated_deg=math.degrees(float(fit.phase_stderr_correlated[n])), window_start=fit.window[0], window_end=fit.window[1],
        residual_rms=fit.residual_rms, note=note, **empty,
    )
    if transient is not None:
        row.update(
            linear_window_bias=abs(transient) / th_amp - 1.0 if th_amp > 0 else np.nan,
            amplitude_error_vs_transient=amp / abs(transient) - 1.0 if abs(transient) > 0 else np.nan,
            phase_error_vs_transient_deg=_wrap_deg(math.degrees(phase - float(np.angle(transient)))),
        )
    return row


def elevation_rows(run: WaveRun) -> list[dict]:
    ds, rows = run.ds, []
    fits = []
    for g in range(ds.sizes.get("gauge", 0)):
        name, x = str(ds["gauge_name"].values[g]), float(ds["gauge_x"].values[g])
        fits.append((name, x, *run.fit(x, ds["elevation"].values[:, g])))
    # the progressive mode's transient over each window; the evanescent modes are steady there
    fitted = {x: fit.window for _, x, fit, _ in fits if fit is not None}
    biases, free_seen = {}, {}
    if fitted:
        ratios = window_bias(list(fitted), run.time, list(fitted.values()), run.paddle, run.depth, n_harmonics=N_HARMONICS, g=run.g)
        biases = dict(zip(fitted, ratios))
        free = free_second_harmonic_in_windows(list(fitted), run.time, list(fitted.values()), run.paddle, run.depth, run.height, n_harmonics=N_HARMONICS, g=run.g)
        free_seen = dict(zip(fitted, free))
    for name, x, fit, reason in fits:
        first = complex(wm.elevation_amplitude(x, run.omega, run.depth, stroke=run.stroke, n_evanescent=N_EVANESCENT, g=run.g))
        second = complex(wm.second_harmonic_amplitude(x, run.height, run.omega, run.depth, g=run.g))
        transient = transient_second = None
        if fit is not None:
            progressive = complex(wm.elevation_amplitude(x, run.omega, run.depth, stroke=run.stroke, n_evanescent=0, g=run.g))
            transient = first + (biases[x] - 1.0) * progressive
            # the bound part rides on the first harmonic, steady in the window; the free part
            # travels at cg(2 omega) and may not have fully arrived
            transient_second = complex(wm.second_harmonic_amplitude(x, run.height, run.omega, run.depth, corrected=True, g=run.g)) + free_seen[x]
        rows.append(_row("elevation", name, x, 0.0, 1, fit, first, reason or "", transient=transient))
        rows.append(_row("elevation", name, x, 0.0, 2, fit, second, reason or "bound Stokes + Madsen free harmonic", transient=transient_second))
    return rows


def profile_rows(run: WaveRun) -> list[dict]:
    ds, rows = run.ds, []
    for v in range(ds.sizes.get("velocity_probe", 0)):
        name = str(ds["velocity_probe_name"].values[v])
        x, z = float(ds["velocity_probe_x"].values[v]), float(ds["velocity_probe_z"].values[v])
        theory_u, theory_w = wm.velocity_amplitude(x, z, run.omega, run.depth, stroke=run.stroke, n_evanescent=N_EVANESCENT, g=run.g)
        for comp, theory in (("u", theory_u), ("w", theory_w)):
            fit, reason = run.fit(x, ds[comp].values[:, v])
            rows.append(_row(comp, name, x, z, 1, fit, complex(theory), reason or ""))
    for q in range(ds.sizes.get("pressure_probe", 0)):
        name = str(ds["pressure_probe_name"].values[q])
        x, z = float(ds["pressure_probe_x"].values[q]), float(ds["pressure_probe_z"].values[q])
        theory = wm.dynamic_pressure_amplitude(x, z, run.omega, run.depth, stroke=run.stroke, n_evanescent=N_EVANESCENT, g=run.g, rho=run.rho)
        fit, reason = run.fit(x, ds["pressure"].values[:, q] + run.rho * run.g * z)
        rows.append(_row("dynamic_pressure", name, x, z, 1, fit, complex(theory), reason or ""))
    return rows


def decay_rows(run: WaveRun, elevation: list[dict]) -> list[dict]:
    """Height decay per wavelength from the first-harmonic gauge amplitudes at x >= L/2, each
    relative to linear theory's amplitude there. The evanescent near field has not quite gone at
    L/2 in deep water (exp(-k1 L/2): 3.7e-3 of the wave at kd = 1.5, 5.4e-2 at 2.5); relative to
    theory, which has it, the fit does not depend on where it still shows (at x = L/2 and L it
    happens to be in quadrature with the wave, 1.4e-4 of the height at kd = 2.5, at 0.75 L it
    would be -3.9e-3)."""
    wavelength = 2.0 * math.pi / run.k
    pts = [(r["x"], r["amplitude"] / r["amplitude_theory"], r["amplitude_stderr_correlated"] / r["amplitude_theory"]) for r in elevation
           if r["harmonic"] == 1 and r["x"] >= 0.5 * wavelength - 1e-9 and np.isfinite(r["amplitude"]) and r["amplitude"] > 0 and r["amplitude_theory"] > 0]
    decay_stderr = np.nan
    if len(pts) < 2:
        note = f"needs first-harmonic amplitudes at >= 2 gauges beyond L/2, has {len(pts)}"
        decay, span = np.nan, (np.nan, np.nan)
    else:
        xs, amps, errors = np.array(pts).T
        # the least-squares slope of ln H is sum(w_i ln H_i) with these weights, so its error from
        # the gauges' own (independent windows, independent errors) is sum(w_i^2 var(ln H_i))
        weights = (xs - xs.mean()) / np.sum((xs - xs.mean()) ** 2)
        slope = float(np.sum(weights * np.log(amps)))
        decay = 1.0 - math.exp(slope * wavelength)
        slope_stderr = math.sqrt(float(np.sum(weights**2 * (errors / amps) ** 2)))
        decay_stderr = math.exp(slope * wavelength) * wavelength * slope_stderr
        span, note = (float(xs.min()), float(xs.max())), f"fit of ln H over {len(pts)} gauges, x = {xs.min():.3g} to {xs.max():.3g} m"
    return [dict(quantity="height_decay_per_wavelength", probe="gauges", x=span[0], z=0.0, harmonic=1, amplitude=decay,
                 amplitude_theory=0.0, amplitude_error=np.nan, phase_deg=np.nan, phase_theory_deg=np.nan, phase_error_deg=np.nan,
                 amplitude_stderr=np.nan, amplitude_stderr_correlated=decay_stderr, phase_stderr_correlated_deg=np.nan,
                 window_start=np.nan, window_end=np.nan, residual_rms=np.nan, note=note)]


_SCHEMA = common_schema("wave_tank")  # the scene defaults, which a label leaves out
DEFAULT_KERNEL = _SCHEMA["kernel"].default
DEFAULT_H_OVER_DX = _SCHEMA["resolution"]["h_over_dx"].default
DEFAULT_CFL = _SCHEMA["time"]["cfl"].default
DEFAULT_VISCOSITY = _SCHEMA["fluid"]["viscosity"].default
DEFAULT_CONSISTENT_OPERATORS = _SCHEMA["isph"]["consistent_operators"].default
DEFAULT_WALL_STABILISATION = _SCHEMA["isph"]["wall_stabilisation"].default
DEFAULT_WALLS = _SCHEMA["wcsph"]["boundary"].default
DEFAULT_GRADIENT_CORRECTION = _SCHEMA["wcsph"]["gradient_correction"].default
DEFAULT_CORRECTION_MIN_DETERMINANT = _SCHEMA["wcsph"]["correction_min_determinant"].default
DEFAULT_CORRECTION_BLEND_WIDTH = _SCHEMA["wcsph"]["correction_blend_width"].default
DEFAULT_CORRECTION_REFRESH = _SCHEMA["wcsph"]["correction_refresh"].default
DEFAULT_PRESSURE_GRADIENT = _SCHEMA["wcsph"]["pressure_gradient"].default
DEFAULT_SPLIT_DEPTH = _SCHEMA["wcsph"]["split_depth"].default


def method_label(solver: str, config: dict) -> str:
    """The solver, with the kernel, h/dx, Courant number, viscosity model, (WCSPH) wall model,
    pressure-gradient correction (where it acts, how long its matrices are kept), pressure form and hydrostatic split depth, and (ISPH) operator
    set and wall stabilisation where they differ from the defaults: runs
    of one solver at two discretisations are two methods in the study's tables and figures."""
    kernel = config.get("kernel", DEFAULT_KERNEL)
    h_over_dx = float(config.get("resolution", {}).get("h_over_dx", DEFAULT_H_OVER_DX))
    cfl = float(config.get("time", {}).get("cfl", DEFAULT_CFL))
    viscosity = config.get("fluid", {}).get("viscosity", DEFAULT_VISCOSITY)
    label = solver
    if kernel != DEFAULT_KERNEL or not math.isclose(h_over_dx, DEFAULT_H_OVER_DX):
        label += f" {kernel} h={h_over_dx:g}dx"
    if not math.isclose(cfl, DEFAULT_CFL):
        label += f" cfl={cfl:g}"
    if viscosity != DEFAULT_VISCOSITY:
        label += f" {viscosity} viscosity"
    wcsph_options = config.get("wcsph", {})
    walls = wcsph_options.get("boundary", DEFAULT_WALLS)
    if solver == "wcsph" and walls != DEFAULT_WALLS:
        label += f" {walls} walls"
    corrected = bool(wcsph_options.get("gradient_correction", DEFAULT_GRADIENT_CORRECTION))
    if solver == "wcsph" and corrected != DEFAULT_GRADIENT_CORRECTION:
        label += " gradient correction" if corrected else " plain gradient"
    if solver == "wcsph" and corrected:  # where it acts: from det M = d0, fading in up to d0 + width
        d0 = float(wcsph_options.get("correction_min_determinant", DEFAULT_CORRECTION_MIN_DETERMINANT))
        width = float(wcsph_options.get("correction_blend_width", DEFAULT_CORRECTION_BLEND_WIDTH))
        if not (math.isclose(d0, DEFAULT_CORRECTION_MIN_DETERMINANT) and math.isclose(width, DEFAULT_CORRECTION_BLEND_WIDTH)):
            label += f" det M {d0:g}" + (f"-{d0 + width:g}" if width > 0 else "")
        refresh = float(wcsph_options.get("correction_refresh", DEFAULT_CORRECTION_REFRESH))
        if not math.isclose(refresh, DEFAULT_CORRECTION_REFRESH):
            label += " L rebuilt every evaluation" if refresh == 0.0 else f" L kept to {refresh:g}h"
    gradient_form = wcsph_options.get("pressure_gradient", DEFAULT_PRESSURE_GRADIENT)
    if solver == "wcsph" and gradient_form != DEFAULT_PRESSURE_GRADIENT:
        label += f" {gradient_form} pressure"
    split_depth = float(wcsph_options.get("split_depth", DEFAULT_SPLIT_DEPTH))
    if solver == "wcsph" and gradient_form == "hydrostatic_split" and not math.isclose(split_depth, DEFAULT_SPLIT_DEPTH):
        label += f" split over {split_depth:g}h"
    consistent = config.get("isph", {}).get("consistent_operators", DEFAULT_CONSISTENT_OPERATORS)
    if solver == "isph" and consistent != DEFAULT_CONSISTENT_OPERATORS:
        label += " consistent operators" if consistent else " plain operators"
    wall_stabilisation = float(config.get("isph", {}).get("wall_stabilisation", DEFAULT_WALL_STABILISATION))
    if solver == "isph" and not math.isclose(wall_stabilisation, DEFAULT_WALL_STABILISATION):
        label += f" wall stabilisation {wall_stabilisation:g}"
    return label


def compare(path: str | Path) -> pd.DataFrame:
    """The comparison table of one run (columns ``COLUMNS`` plus run metadata)."""
    with xr.open_dataset(path) as ds:
        ds.load()
    run = WaveRun(ds)
    elevation = elevation_rows(run)
    table = pd.DataFrame(elevation + profile_rows(run) + decay_rows(run, elevation), columns=COLUMNS)
    config = json.loads(ds.attrs["scene_json"])
    table.insert(0, "run", Path(path).stem)
    table.insert(1, "solver", ds.attrs["solver"])
    table.insert(2, "method", method_label(ds.attrs["solver"], config))
    table.insert(3, "kd", run.k * run.depth)
    table.insert(4, "steepness", run.height * run.k / (2.0 * math.pi))
    table.insert(5, "ursell_number", float(wm.ursell_number(run.height, run.omega, run.depth, run.g)))
    table.insert(6, "d_over_dx", run.depth / float(ds.attrs["dx"]))
    table["status"] = ds.attrs.get("status", "unknown")
    table["wall_time_loop_s"] = float(ds.attrs.get("wall_time_loop_s", np.nan))
    table["n_particles"] = int(ds.attrs.get("n_particles", 0))
    table["wcsph_pressure_gradient"] = config.get("wcsph", {}).get("pressure_gradient", "")
    return table


main = table_command("python -m analysis.wave_tank", "Compare wave-tank runs with piston wavemaker theory; one CSV row per quantity and probe.", "wave_tank netCDF outputs", compare)


if __name__ == "__main__":
    raise SystemExit(main())
