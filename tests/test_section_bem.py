"""Hybrid boundary-element potential flow for any symmetric section (analysis.section_bem),
checked against the rectangle's eigenfunction matching and Vugts' semicircle theory."""

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from analysis.radiation import dimensional_omega, nondimensional, rectangle_sway_coefficients
from analysis.section_bem import rectangle_wetted_surface, section_sway_coefficients, semicircle_wetted_surface
from analysis.sway_comparison import immersed_area, potential_flow, vugts_interpolated, vugts_semicircle

REFERENCE = Path(__file__).resolve().parents[1] / "reference_data"
BEAM, DRAFT, DEPTH = 0.2, 0.1, 0.5  # the study's rectangle: B/T = 2, h/T = 5


def primed(c, omega, beam, area):
    _, a, b = nondimensional(omega, c.added_mass, c.damping, beam, area)
    _, _, b_flux = nondimensional(omega, c.added_mass, c.damping_from_energy_flux, beam, area)
    return float(a), float(b), float(b_flux)


@pytest.mark.parametrize("omega_prime", [0.5, 1.0, 1.5])
def test_rectangle_agrees_with_eigenfunction_matching(omega_prime):
    """Two independent methods for one problem. Measured with 128 body panels: b22' to 0.03%,
    the radiated wave to 0.04%, a22' to 0.04% / 0.6% / 1.4% at omega' = 0.5 / 1 / 1.5: the bilge
    corner's singular velocity converges slowly in both, and a22 is the small part of the force
    at high frequency (0.077 against b22' = 0.466 at 1.5). Tolerances: twice those."""
    omega = float(dimensional_omega(omega_prime, BEAM))
    exact = rectangle_sway_coefficients(omega, BEAM, DRAFT, DEPTH)
    bem = section_sway_coefficients(rectangle_wetted_surface(BEAM, DRAFT, 128), DEPTH, omega)
    a, b, _ = primed(bem, omega, BEAM, BEAM * DRAFT)
    a0, b0, _ = primed(exact, omega, BEAM, BEAM * DRAFT)
    assert b == pytest.approx(b0, rel=1e-3)
    assert a == pytest.approx(a0, rel={0.5: 1e-3, 1.0: 1.2e-2, 1.5: 3e-2}[omega_prime])
    assert abs(bem.elevation(0.5 * 2 * math.pi / bem.wavenumbers[0])) == pytest.approx(abs(exact.elevation(0.5 * 2 * math.pi / exact.wavenumbers[0])), rel=1e-3)


@pytest.mark.parametrize("omega_prime", [0.4, 0.9, 1.4])
def test_semicircle_damping_from_pressure_equals_radiated_energy_flux(omega_prime):
    """Energy conservation inside the discretisation: the body pressure (all modes) against the
    propagating amplitude alone. Measured: within 0.15% at 64 panels."""
    omega = float(dimensional_omega(omega_prime, BEAM))
    c = section_sway_coefficients(semicircle_wetted_surface(0.5 * BEAM, 64), DEPTH, omega)
    assert c.damping > 0
    assert c.damping == pytest.approx(c.damping_from_energy_flux, rel=3e-3)


def test_semicircle_matches_vugts_deep_water_theory():
    """Vugts' (1968) potential-flow curves, digitised to about 0.01: our BEM at h/R = 20 (deep
    for omega' >= 0.25, where kh >= 1.25) over all 63 digitised points lies within 0.0094 (a22')
    and 0.0075 (b22') of them. 0.015 is 1.5 digitisation steps."""
    radius = 0.1
    ref = vugts_semicircle("potential_flow")
    ref = ref[ref.omega_prime >= 0.25]
    for row in ref.itertuples():
        omega = float(dimensional_omega(row.omega_prime, 2 * radius))
        c = section_sway_coefficients(semicircle_wetted_surface(radius, 64), 20 * radius, omega)
        a, b, _ = primed(c, omega, 2 * radius, immersed_area("semicircle", 2 * radius, radius))
        assert (a if row.quantity == "a22_prime" else b) == pytest.approx(row.value, abs=0.015), row


def test_semicircle_coefficients_converge_with_panels():
    """64, 128 and 256 body panels (256: where a self-term tolerance of 1e-14 panel lengths made
    a22' 0.556 and b22' 4.92 instead of 0.382 and 0.747). Measured: a22' 0.3815 / 0.3819 / 0.3823,
    b22' 0.7473 / 0.7475 / 0.7475."""
    omega = float(dimensional_omega(1.0, BEAM))
    coarse, fine, finer = (primed(section_sway_coefficients(semicircle_wetted_surface(0.1, n), DEPTH, omega), omega, BEAM, 1.0) for n in (64, 128, 256))
    assert coarse[0] == pytest.approx(fine[0], rel=3e-3) and fine[0] == pytest.approx(finer[0], rel=3e-3)
    assert coarse[1] == pytest.approx(fine[1], rel=1e-3) and fine[1] == pytest.approx(finer[1], rel=1e-3)


def test_potential_flow_dispatches_on_shape():
    omega = float(dimensional_omega(1.0, BEAM))
    assert potential_flow("rectangle", omega, BEAM, DRAFT, DEPTH).added_mass == pytest.approx(rectangle_sway_coefficients(omega, BEAM, DRAFT, DEPTH).added_mass)
    assert potential_flow("semicircle", omega, BEAM, DRAFT, DEPTH).damping > 0
    with pytest.raises(ValueError, match="shape"):
        potential_flow("triangle", omega, BEAM, DRAFT, DEPTH)


def test_vugts_experiments_are_interpolated_inside_their_range_only():
    exp = pd.read_csv(REFERENCE / "vugts1968_semicircle_sway_experiment.csv", comment="#")
    first = exp[exp.quantity == "b22_prime"].iloc[3]
    assert vugts_interpolated("b22_prime", first.omega_prime) == pytest.approx(first.value)
    assert np.isnan(vugts_interpolated("a22_prime", 1.5))  # digitised up to 1.36
    with pytest.raises(ValueError, match="quantity"):
        vugts_interpolated("c22_prime", 1.0)


@pytest.mark.parametrize("body, message", [
    (np.array([[0.1, 0.0], [0.0, -0.1]]), "n >= 3"),
    (np.array([[0.1, 0.05], [0.05, -0.05], [0.0, -0.1]]), "waterline"),
])
def test_malformed_sections_are_refused(body, message):
    with pytest.raises(ValueError, match=message):
        section_sway_coefficients(body, DEPTH, 5.0)


def test_section_touching_the_bottom_is_refused():
    with pytest.raises(ValueError, match="depth"):
        section_sway_coefficients(semicircle_wetted_surface(0.1), 0.1, 5.0)
