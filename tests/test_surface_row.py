"""The surface-row model of a particle tank (analysis.surface_row) against its analytic limits."""

import math

import pytest

from analysis.surface_row import surface_row_prediction


def test_vanishes_as_the_spacing_goes_to_zero():
    # both corrections are first order in dx: at d/dx = 1e6 they are below 1e-5
    p = surface_row_prediction(1.0, 1.0e6)
    assert abs(p.height_error) < 1e-5 and abs(p.wavenumber_error) < 1e-5


def test_shallow_water_limit_is_the_depth_change():
    # H/S -> k' d' (1 + s/d') = k' d, and k' / k -> sqrt(d / d') for k d -> 0
    kd, depth_over_dx = 1e-4, 20.0
    ratio_depth = 1.0 / (1.0 - 0.5 / depth_over_dx)
    p = surface_row_prediction(kd, depth_over_dx)
    assert p.height_error == pytest.approx(math.sqrt(ratio_depth) - 1.0, rel=1e-3)
    assert p.wavenumber_error == pytest.approx(math.sqrt(ratio_depth) - 1.0, rel=1e-3)


def test_deep_water_limit_is_the_surface_flux():
    # H/S -> 2 (1 + k s) with k' = k = omega^2 / g: the top half cells' flux alone
    kd, depth_over_dx = 12.0, 40.0
    p = surface_row_prediction(kd, depth_over_dx)
    ks = kd * 0.5 / depth_over_dx
    assert p.height_error == pytest.approx(ks, rel=1e-6)
    assert abs(p.wavenumber_error) < 1e-8


def test_is_dimensionless_and_first_order():
    a = surface_row_prediction(2.0, 40.0, depth=0.5)
    b = surface_row_prediction(2.0, 40.0, depth=3.0)
    assert a.height_error == pytest.approx(b.height_error, rel=1e-9)
    c = surface_row_prediction(2.0, 80.0)
    # halving dx halves the error to within its second-order part: measured 0.33% of it at kd = 2,
    # d/dx = 40 -> 80 (deterministic closed form); bound tightened from 3% to 1% (about 3x)
    assert c.height_error == pytest.approx(a.height_error / 2.0, rel=0.01)
    assert a.phase_error_deg_per_wavelength == pytest.approx(-360.0 * a.wavenumber_error)


@pytest.mark.parametrize("kd, depth_over_dx, field", [(0.0, 40.0, "kd"), (1.0, 0.5, "depth_over_dx")])
def test_rejects_non_physical_input(kd, depth_over_dx, field):
    with pytest.raises(ValueError, match=field):
        surface_row_prediction(kd, depth_over_dx)
