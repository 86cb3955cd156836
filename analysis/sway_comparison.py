"""Per-run comparison of a ``sway_section`` run: added mass, damping, force and radiated wave
against linear potential flow at the run's own geometry, and, for Vugts' semicircle, against his
experiments.

Potential flow: the rectangle by eigenfunction matching (``analysis.radiation``), the semicircle
by the hybrid boundary-element method (``analysis.section_bem``), both at the run's depth.
Experiments: Vugts (1968), ``reference_data/vugts1968_semicircle_sway_experiment.csv``, linearly
interpolated at the run's omega' inside the digitised range (NaN outside it, and for the
rectangle). Vugts' own potential-flow curves are for deep water, and the digitised experiments
carry no tank depth. The scene's depth matters below omega' = 0.8: against h/R = 40, the study's
h/R = 5 changes the potential flow (a22', b22') by (+0.001, +0.023) at omega' = 0.3, (-0.046,
+0.023) at 0.4, (-0.064, +0.003) at 0.5, (-0.032, -0.020) at 0.6, (+0.004, -0.017) at 0.7 and
less than 0.004 from 0.9 on (64 body panels), which is why the potential flow here is the run's
own depth's.
"""

from __future__ import annotations

import json
import math
from functools import lru_cache
from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr

from .harmonics import fit_harmonics, steady_window
from .outputs import table_command
from .radiation import SwayCoefficients, nondimensional, rectangle_sway_coefficients, sway_coefficients_from_force
from .section_bem import section_sway_coefficients, semicircle_wetted_surface
from .wave_tank import method_label

REFERENCE_DATA = Path(__file__).resolve().parents[1] / "reference_data"
VUGTS_FILES = {
    "experiment": "vugts1968_semicircle_sway_experiment.csv",
    "potential_flow": "vugts1968_semicircle_sway_potential_flow.csv",
}
SHAPES = ("rectangle", "semicircle")
#: wetted half-section panels of the semicircle: a22' and b22' to 1e-3 (tests/test_section_bem.py)
SEMICIRCLE_PANELS = 64


def immersed_area(shape: str, beam: float, draft: float) -> float:
    """Vugts' normalising area: B T for the rectangle, pi R^2 / 2 for the semicircle."""
    if shape not in SHAPES:
        raise ValueError(f"shape must be one of {', '.join(SHAPES)}, got {shape!r}")
    return 0.5 * math.pi * (0.5 * beam) ** 2 if shape == "semicircle" else beam * draft


def potential_flow(shape: str, omega: float, beam: float, draft: float, depth: float, *, rho: float = 1000.0, g: float = 9.81) -> SwayCoefficients:
    """Linear potential-flow sway coefficients of a rectangle or semicircle (radius B/2)."""
    if shape == "semicircle":
        return section_sway_coefficients(semicircle_wetted_surface(0.5 * beam, SEMICIRCLE_PANELS), depth, omega, rho=rho, g=g)
    if shape == "rectangle":
        return rectangle_sway_coefficients(omega, beam, draft, depth, rho=rho, g=g)
    raise ValueError(f"shape must be one of {', '.join(SHAPES)}, got {shape!r}")


@lru_cache(maxsize=2)
def vugts_semicircle(kind: str = "experiment") -> pd.DataFrame:
    """Vugts' (1968) semicircle sway data as columns quantity (a22_prime / b22_prime), omega_prime,
    value; ``kind`` is "experiment" or "potential_flow" (his deep-water theory curve)."""
    if kind not in VUGTS_FILES:
        raise ValueError(f"kind must be one of {', '.join(VUGTS_FILES)}, got {kind!r}")
    table = pd.read_csv(REFERENCE_DATA / VUGTS_FILES[kind], comment="#")
    return table.sort_values(["quantity", "omega_prime"]).reset_index(drop=True)


def vugts_interpolated(quantity: str, omega_prime: float, kind: str = "experiment") -> float:
    """Vugts' value of a22_prime or b22_prime at omega_prime, linear between digitised points; NaN
    outside their range."""
    table = vugts_semicircle(kind)
    rows = table[table.quantity == quantity]
    if rows.empty:
        raise ValueError(f"quantity must be a22_prime or b22_prime, got {quantity!r}")
    w, v = rows.omega_prime.to_numpy(), rows.value.to_numpy()
    if not (w[0] <= omega_prime <= w[-1]):
        return float("nan")
    return float(np.interp(omega_prime, w, v))


#: one row per run; the coefficient pairs are non-dimensional (Vugts), the errors relative
SWAY_COLUMNS = [
    "shape", "omega", "omega_prime", "amplitude", "amplitude_over_draft", "beam", "draft", "depth",
    "a22_prime", "a22_prime_theory", "a22_error", "b22_prime", "b22_prime_theory", "b22_error",
    "a22_prime_experiment", "b22_prime_experiment", "a22_error_experiment", "b22_error_experiment",
    "radiated_amplitude_ratio", "radiated_amplitude_ratio_theory", "radiated_error",
    "force_amplitude_error", "force_phase_error_deg", "force_window_start", "force_window_end", "force_residual_rms", "force_first_harmonic",
    "force_estimate", "pair_force_amplitude_error", "pair_force_phase_error_deg", "surface_force_amplitude_error", "surface_force_phase_error_deg", "note",
]
#: the two estimates of the body force a run records besides its own (solver.body_force)
FORCE_ESTIMATES = ("pair", "surface")


def compare_sway(path) -> pd.DataFrame:
    """Added mass, damping and radiated wave amplitude of one ``sway_section`` run against potential
    flow at the run's own frequency, shape, beam, draft and depth (and Vugts' experiments for the
    semicircle).

    The force is fitted over whole periods from one period after the ramp to the return of the
    radiated front from an end wall (``analysis.harmonics.steady_window`` with the section side as
    the source: conservative, as if the damping layers reflected everything). The radiated wave
    amplitude ratio |eta| / a is the mean of the two sides' gauges nearest to the section, each over
    its own window; theory: the linear elevation at the gauge, evanescent modes included.
    """
    with xr.open_dataset(path) as ds:
        ds.load()
    if ds.attrs.get("scene") != "sway_section":
        raise ValueError(f"{path}: not a sway_section run (scene = {ds.attrs.get('scene')!r})")
    config = json.loads(ds.attrs["scene_json"])
    shape = config.get("section", {}).get("shape", "rectangle")
    omega, amplitude = float(ds["sway_omega"]), float(ds["sway_amplitude"])
    beam, draft, depth = float(ds["section_beam"]), float(ds["section_draft"]), float(ds["tank_depth"])
    rho, g = float(ds["density"]), float(ds["gravity"])
    ramp, half_length = float(ds["sway_ramp_duration"]), float(ds["tank_half_length"])
    theory = potential_flow(shape, omega, beam, draft, depth, rho=rho, g=g)
    area = immersed_area(shape, beam, draft)
    omega_prime, a_theory, b_theory = nondimensional(omega, theory.added_mass, theory.damping, beam, area, rho, g)
    if ds.attrs.get("status") != "ok":
        # a failed run (an ensemble member may fail where another seed does not) is a result, not
        # a fit: its row keeps the grid point, the theory and the status, and no measured value
        row = dict(shape=shape, omega=omega, omega_prime=float(omega_prime), amplitude=amplitude, amplitude_over_draft=amplitude / draft, beam=beam, draft=draft, depth=depth,
                   a22_prime_theory=float(a_theory), b22_prime_theory=float(b_theory), note="no fit: the run did not complete (see status)")
        return _with_run_columns(pd.DataFrame([row], columns=SWAY_COLUMNS), path, ds, config)
    t = ds["time"].values
    t_end = float(t[-1])
    to_wall = half_length - 0.5 * beam
    window = steady_window(0.0, omega, depth, ramp, reflection_distance=to_wall, t_end=t_end, g=g)
    a22, b22, fit = sway_coefficients_from_force(t, ds["force_x_section"].values, amplitude, omega, window)
    _, a_prime, b_prime = nondimensional(omega, a22, b22, beam, area, rho, g)
    if shape == "semicircle":
        a_exp, b_exp = (vugts_interpolated(q, float(omega_prime)) for q in ("a22_prime", "b22_prime"))
    else:
        a_exp = b_exp = float("nan")

    ratios, ratios_theory, note = [], [], []
    names = [str(n) for n in ds["gauge_name"].values]
    distances = {name: abs(float(x)) - 0.5 * beam for name, x in zip(names, ds["gauge_x"].values)}
    nearest = sorted(distances.items(), key=lambda item: item[1])[:2]
    for name, distance in nearest:
        try:
            w = steady_window(distance, omega, depth, ramp, reflection_distance=to_wall - distance, t_end=t_end, g=g)
        except ValueError as exc:
            note.append(f"{name}: {exc}")
            continue
        gauge = fit_harmonics(t, ds["elevation"].sel(gauge=names.index(name)).values, omega, 3, w)
        ratios.append(gauge.amplitude[0] / amplitude)
        ratios_theory.append(abs(theory.elevation(distance, g)) * omega)
    ratio = float(np.mean(ratios)) if ratios else float("nan")
    ratio_theory = float(np.mean(ratios_theory)) if ratios else float("nan")

    # the first force harmonic as a phasor (the harmonics module's convention: F1 = Re(C exp(i omega t)))
    # against theory's F1 = a omega^2 a22 sin - a omega b22 cos, i.e. C = -a omega b22 - i a omega^2 a22
    force_theory = -amplitude * omega * theory.damping - 1j * amplitude * omega**2 * theory.added_mass
    force_sph = fit.complex_amplitude[0]
    # both estimates, where the run recorded them (runs before 2026-12-15 hold the pair reaction only)
    estimates, primary = {}, "pair"
    for estimate in FORCE_ESTIMATES:
        name = f"{estimate}_force_x_section"
        if name in ds:
            if np.array_equal(ds[name].values, ds["force_x_section"].values):
                primary = estimate  # the series the run's own force is
            c = sway_coefficients_from_force(t, ds[name].values, amplitude, omega, window)[2].complex_amplitude[0]
            estimates[f"{estimate}_force_amplitude_error"] = float(abs(c) / abs(force_theory) - 1.0)
            estimates[f"{estimate}_force_phase_error_deg"] = float(np.degrees(np.angle(c / force_theory)))
    row = dict(
        shape=shape, omega=omega, omega_prime=float(omega_prime), amplitude=amplitude, amplitude_over_draft=amplitude / draft,
        beam=beam, draft=draft, depth=depth,
        a22_prime=float(a_prime), a22_prime_theory=float(a_theory), a22_error=float(a_prime / a_theory - 1.0),
        b22_prime=float(b_prime), b22_prime_theory=float(b_theory), b22_error=float(b_prime / b_theory - 1.0),
        a22_prime_experiment=a_exp, b22_prime_experiment=b_exp,
        a22_error_experiment=float(a_prime / a_exp - 1.0), b22_error_experiment=float(b_prime / b_exp - 1.0),
        radiated_amplitude_ratio=ratio, radiated_amplitude_ratio_theory=ratio_theory, radiated_error=ratio / ratio_theory - 1.0,
        force_amplitude_error=float(abs(force_sph) / abs(force_theory) - 1.0),
        force_phase_error_deg=float(np.degrees(np.angle(force_sph / force_theory))),
        force_window_start=window.start, force_window_end=window.end, force_residual_rms=fit.residual_rms,
        force_first_harmonic=float(fit.amplitude[0]),
        force_estimate=primary, **estimates, note="; ".join(note),
    )
    return _with_run_columns(pd.DataFrame([row], columns=SWAY_COLUMNS), path, ds, config)


def _with_run_columns(table: pd.DataFrame, path, ds, config: dict) -> pd.DataFrame:
    """The run's identity, resolution, seed (ISPH's ``isph.amg_seed``; empty for WCSPH), status
    and cost around its comparison row."""
    solver = ds.attrs["solver"]
    table.insert(0, "run", Path(path).stem)
    table.insert(1, "solver", solver)
    table.insert(2, "method", method_label(solver, config))
    table.insert(3, "draft_over_dx", float(ds["section_draft"]) / float(ds.attrs["dx"]))
    table["amg_seed"] = pd.array([config.get("isph", {}).get("amg_seed") if solver == "isph" else None], dtype="Int64")
    table["status"] = ds.attrs.get("status", "unknown")
    table["wall_time_loop_s"] = float(ds.attrs.get("wall_time_loop_s", np.nan))
    table["n_particles"] = int(ds.attrs.get("n_particles", 0))
    return table


main = table_command("python -m analysis.sway_comparison", "Sway added mass, damping and radiated waves of sway_section runs against linear potential flow (and Vugts' experiments for the semicircle); one CSV row per run.", "sway_section netCDF outputs", compare_sway)


if __name__ == "__main__":
    raise SystemExit(main())
