"""analysis.wave_figures.summary: the per-run verdict on issue #4's targets, on hand-made tables."""

import numpy as np
import pandas as pd
import pytest

from analysis.wave_figures import TARGETS, gauge_wavelengths, summary

Z = np.linspace(-0.49, -0.05, 8)


def run_table(run="r", status="ok", heights=None, phases=None, w_bottom_error=0.0, u_error=0.0, window_biases=None):
    """One run's comparison rows: first-harmonic gauges at 0.5 to 2 L (relative height errors and
    phase errors given per gauge) and u, w, p_dyn columns whose theory is cosh / sinh shaped."""
    heights = heights or {0.5: 0.0, 1.0: 0.0, 1.5: 0.0, 2.0: 0.0}
    phases = phases or {x: 0.0 for x in heights}
    window_biases = window_biases or {x: 0.0 for x in heights}
    rows = []
    base = dict(run=run, solver="isph", method="isph", kd=1.0, steepness=0.02, d_over_dx=40, wall_time_loop_s=10.0, n_particles=100, status=status)
    for x, e in heights.items():
        rows.append(dict(base, quantity="elevation", probe=f"eta_{x:.2f}L", harmonic=1, z=0.0, amplitude=0.01 * (1 + e), amplitude_theory=0.01, amplitude_error=e, phase_error_deg=phases[x],
                         amplitude_stderr_correlated=0.0001 * x,
                         linear_window_bias=window_biases[x], amplitude_error_vs_transient=(1 + e) / (1 + window_biases[x]) - 1))
        rows.append(dict(base, quantity="elevation", probe=f"eta_{x:.2f}L", harmonic=2, z=0.0, amplitude=0.001, amplitude_theory=0.0005, amplitude_error=1.0, phase_error_deg=90.0))
    k, d = 1.0 / 0.5, 0.5
    for q, shape in (("u", np.cosh(k * (Z + d))), ("w", np.sinh(k * (Z + d))), ("dynamic_pressure", np.cosh(k * (Z + d)))):
        theory = 0.1 * shape / shape.max()
        err = np.zeros_like(Z)
        if q == "w":
            err[0] = w_bottom_error
        if q == "u":
            err[:] = u_error
        for zz, th, e in zip(Z, theory, err):
            rows.append(dict(base, quantity=q, probe=f"{q}_{zz:.3f}", harmonic=1, z=zz, amplitude=th * (1 + e), amplitude_theory=th, amplitude_error=e, phase_error_deg=0.0,
                             amplitude_stderr_correlated=0.001 * (1 + zz)))
    rows.append(dict(base, quantity="height_decay_per_wavelength", probe="", harmonic=1, z=np.nan, amplitude=0.01, amplitude_theory=0.0, amplitude_error=np.nan, phase_error_deg=np.nan,
                     amplitude_stderr_correlated=0.004))
    return pd.DataFrame(rows)


def verdict(table):
    row = summary(table).iloc[0]
    return row, (bool(row.meets_height_target), bool(row.meets_phase_target), bool(row.meets_profile_target))


def test_gauge_names_give_their_distance_in_wavelengths():
    assert gauge_wavelengths("eta_1.50L") == 1.5
    assert np.isnan(gauge_wavelengths("centre")) and np.isnan(gauge_wavelengths("eta_farL"))


def test_a_run_inside_every_bound_meets_every_target():
    row, v = verdict(run_table(heights={0.5: 0.0, 1.0: 0.029, 1.5: -0.02, 2.0: 0.01}, phases={0.5: 0, 1.0: 9.9, 1.5: 0, 2.0: -3}))
    assert v == (True, True, True)
    assert row.worst_height_error_1to2L == 0.029 and row.worst_phase_error_deg_1to2L == 9.9


def test_height_and_phase_are_judged_over_one_to_two_wavelengths_only():
    # 10% and 30 deg at L/2 are outside the target's stations; -3.5% at 1.5 L is inside them
    row, v = verdict(run_table(heights={0.5: 0.10, 1.0: 0.0, 1.5: -0.035, 2.0: 0.0}, phases={0.5: 30.0, 1.0: 0, 1.5: -10.5, 2.0: 0}))
    assert v == (False, False, True)
    assert row.worst_height_error_1to2L == -0.035 and row.worst_phase_error_deg_1to2L == -10.5
    assert row.height_error_1L == 0.0  # the one-wavelength column is unchanged


def test_the_window_bias_is_reported_but_the_verdict_stays_on_the_steady_theory():
    # +3.5% at 2 L of which linear theory's own window reads +0.8%: against the transient it is
    # +2.68%, but the target is the steady wave, so the run misses it
    row, v = verdict(run_table(heights={0.5: 0.0, 1.0: 0.01, 1.5: 0.02, 2.0: 0.035}, window_biases={0.5: 0.0, 1.0: 0.0, 1.5: -0.002, 2.0: 0.008}))
    assert not v[0]
    assert row.worst_linear_window_bias_1to2L == 0.008
    assert row.worst_height_error_vs_transient_1to2L == pytest.approx(1.035 / 1.008 - 1, rel=1e-12)


def test_profiles_are_judged_against_the_columns_scale():
    # +50% at the bottom w probe, where w is 2% of the column's largest: pointwise it is the
    # worst error, as a profile deviation 1% of the scale, inside 5%
    row, v = verdict(run_table(w_bottom_error=0.5))
    assert v[2] and row.worst_w_error == 0.5
    assert 0.005 < row.w_profile_error < 0.02
    # u 6% high at every depth is 6% of the column's scale: outside
    row, v = verdict(run_table(u_error=0.06))
    assert not v[2] and np.isclose(row.u_profile_error, 0.06)
    assert TARGETS["profile"] == 0.05


def test_a_failed_or_unmeasured_run_meets_no_target():
    _, v = verdict(run_table(status="failed: time step collapsed"))
    assert v == (False, False, False)
    unfitted = {0.5: 0.0, 1.0: np.nan, 1.5: np.nan, 2.0: np.nan}  # no steady window at the far gauges
    row, v = verdict(run_table(heights=unfitted, phases=unfitted))
    assert v == (False, False, True) and np.isnan(row.worst_height_error_1to2L)


def test_one_missing_station_fails_its_target_although_the_others_meet_it():
    """The worst value is over what was measured, the verdict over every station it judges: the
    2 L gauge without a fit, or one profile point without one, leaves its target unmet."""
    heights = {0.5: 0.0, 1.0: 0.01, 1.5: 0.02, 2.0: np.nan}
    row, v = verdict(run_table(heights=heights, phases=heights))
    assert row.worst_height_error_1to2L == 0.02 and row.missing_measurements == 1
    assert v == (False, False, True)
    table = run_table()
    table.loc[table.index[(table.quantity == "w")][3], ["amplitude", "amplitude_error"]] = np.nan
    row, v = verdict(table)
    assert v == (True, True, False) and row.missing_measurements == 1


def test_summary_carries_the_surface_row_models_height_error():
    """The model's +0.89% at kd = 1, d/dx = 40 (README, "ISPH's excess height and the surface
    row"), as a number: the same function on both sides would check only the wiring."""
    row, _ = verdict(run_table())
    assert row.surface_row_model_height_error == pytest.approx(0.008901, abs=1e-6)


def test_the_worst_height_carries_its_own_gauges_standard_error():
    """The standard error reported with the worst height is that gauge's (here 1% of theory per
    wavelength of distance, so the 1.5 L gauge's is 1.5%), and the decay carries its own."""
    row, _ = verdict(run_table(heights={0.5: 0.09, 1.0: 0.01, 1.5: -0.04, 2.0: 0.02}))
    assert row.worst_height_error_1to2L == pytest.approx(-0.04)
    assert row.worst_height_error_stderr_1to2L == pytest.approx(0.015)
    assert row.height_decay_stderr_per_wavelength == pytest.approx(0.004)


def test_a_profile_error_carries_the_standard_error_of_the_point_that_sets_it():
    """u 4% off everywhere: the largest deviation is at the top point (z = -0.05), whose standard
    error is 0.001 (1 + z) = 0.00095 against a column scale of 0.1."""
    row, _ = verdict(run_table(u_error=0.04))
    assert row.u_profile_error == pytest.approx(0.04)
    assert row.u_profile_error_stderr == pytest.approx(0.0095)
