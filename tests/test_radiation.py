"""Sway radiation analysis: the potential-flow reference for a rectangle and the coefficients
from a force time series."""

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from analysis.radiation import (
    coefficients_from_harmonic,
    dimensional_omega,
    nondimensional,
    rectangle_sway_coefficients,
    sway_coefficients_from_force,
)

REFERENCE = Path(__file__).resolve().parents[1] / "reference_data" / "rectangle_BT2_sway_potential_flow_checkpoints.csv"
BEAM, DRAFT, DEPTH = 2.0, 1.0, 5.0  # B/T = 2, h/T = 5 (the checkpoints' geometry; results scale with T)


def nondimensional_rectangle(omega_prime, modes=400):
    omega = float(dimensional_omega(omega_prime, BEAM))
    c = rectangle_sway_coefficients(omega, BEAM, DRAFT, DEPTH, modes=modes)
    _, a, b = nondimensional(omega, c.added_mass, c.damping, BEAM, BEAM * DRAFT)
    _, _, b_flux = nondimensional(omega, c.added_mass, c.damping_from_energy_flux, BEAM, BEAM * DRAFT)
    return float(a), float(b), float(b_flux)


@pytest.mark.parametrize("row", list(pd.read_csv(REFERENCE, comment="#").itertuples()), ids=lambda r: f"omega'={r.omega_prime}")
def test_rectangle_matches_independent_eigenfunction_matching(row):
    """The checkpoints are printed to 4 decimals (rounding 5e-5); 1e-4 allows that plus our own
    truncation at 400 modes (the change from 400 to 800 modes is below 1e-5)."""
    a, b, _ = nondimensional_rectangle(row.omega_prime)
    assert a == pytest.approx(row.a22_prime, abs=1e-4)
    assert b == pytest.approx(row.b22_prime, abs=1e-4)


@pytest.mark.parametrize("omega_prime", [0.3, 0.8, 1.2, 2.0])
def test_damping_from_pressure_equals_radiated_energy_flux(omega_prime):
    """Energy conservation: the work of the pressure force is carried away by the two radiated
    waves. The two are computed from different parts of the solution (all modes' body pressure
    against the propagating amplitude alone)."""
    _, b, b_flux = nondimensional_rectangle(omega_prime)
    assert b == pytest.approx(b_flux, rel=1e-6)
    assert b > 0


def test_coefficients_converge_with_the_number_of_modes():
    """100 against 400 modes at omega' = 1: relative change of a22' measured 3.05e-4 and of b22'
    7.4e-6 (truncation error, far above round-off; the series is deterministic). Bounds tightened
    to about 3x those, from 2e-3 -> 1e-3 and 2e-4 -> 2.5e-5."""
    coarse = nondimensional_rectangle(1.0, modes=100)
    fine = nondimensional_rectangle(1.0, modes=400)
    assert coarse[0] == pytest.approx(fine[0], rel=1e-3)
    assert coarse[1] == pytest.approx(fine[1], rel=2.5e-5)


@pytest.mark.parametrize("bad", [dict(draft=5.0), dict(omega=0.0), dict(beam=-1.0), dict(depth=float("nan"))])
def test_rectangle_rejects_non_physical_geometry(bad):
    args = dict(omega=1.0, beam=BEAM, draft=DRAFT, depth=DEPTH) | bad
    with pytest.raises(ValueError, match=next(iter(bad))):
        rectangle_sway_coefficients(**args)


def test_coefficients_from_a_synthetic_force_are_exact():
    """F = -a22 x'' - b22 x' + a second harmonic and a mean, for x = a sin(omega t), sampled over
    whole periods: the fit returns a22 and b22 to round-off."""
    a22, b22, amplitude, omega = 1234.5, 321.0, 0.02, 3.0
    t = np.linspace(0.0, 6 * 2 * math.pi / omega, 1201)
    x_dot = amplitude * omega * np.cos(omega * t)
    x_ddot = -amplitude * omega**2 * np.sin(omega * t)
    force = -a22 * x_ddot - b22 * x_dot + 7.0 * np.cos(2 * omega * t + 0.3) + 2.0
    got_a, got_b, fit = sway_coefficients_from_force(t, force, amplitude, omega)
    assert got_a == pytest.approx(a22, rel=1e-9)
    assert got_b == pytest.approx(b22, rel=1e-9)
    assert coefficients_from_harmonic(a22 * amplitude * omega**2, -b22 * amplitude * omega, amplitude, omega) == pytest.approx((a22, b22), rel=1e-12)
