"""Harmonic fit and steady-window logic against synthetic signals and hand-computed times."""

import math

import numpy as np
import pytest

from analysis import wavemaker as wm
from analysis.harmonics import SteadyWindow, fit_harmonics, steady_window

OMEGA = 2 * math.pi / 1.3


def synth(t, mean, amps, phases, omega=OMEGA):
    n = np.arange(1, len(amps) + 1)
    terms = np.asarray(amps) * np.cos(omega * t[:, None] * n + np.asarray(phases))
    return mean + np.sum(terms, axis=1)


def test_exact_recovery_nonuniform_sampling():
    rng = np.random.default_rng(11)
    t = np.sort(rng.uniform(0.0, 20.0, 700))
    amps, phases = [0.03, 0.004, 0.0007], [0.4, -2.9, math.pi - 1e-3]
    y = synth(t, 0.012, amps, phases)
    fit = fit_harmonics(t, y, OMEGA, n_harmonics=3)
    # Noiseless linear least squares is exact up to round-off times cond(X) (~10 here).
    assert fit.mean == pytest.approx(0.012, abs=1e-12)
    assert fit.amplitude == pytest.approx(amps, abs=1e-12)
    assert fit.phase == pytest.approx(phases, abs=1e-9)
    expected = np.array(amps) * np.exp(1j * np.array(phases))
    assert fit.complex_amplitude == pytest.approx(expected, abs=1e-12)
    assert fit.residual_rms < 1e-14
    assert fit.n_samples == 700
    assert fit.evaluate(t) == pytest.approx(y, abs=1e-14)
    # An extra harmonic that is not in the signal is fitted as zero.
    fit4 = fit_harmonics(t, y, OMEGA, n_harmonics=4)
    assert fit4.amplitude[3] < 1e-13
    assert fit4.amplitude[:3] == pytest.approx(amps, abs=1e-12)


def test_window_selects_samples():
    # Outside the window the signal is something else entirely; inside it is exact.
    t = np.linspace(0.0, 30.0, 3001)
    y = synth(t, 0.0, [1.0, 0.2], [0.3, 1.1])
    y[t < 10.0] = 5.0 * np.sin(7.0 * t[t < 10.0])
    y[t > 23.0] = -3.0
    window = (10.0, 23.0)
    fit = fit_harmonics(t, y, OMEGA, n_harmonics=2, window=window)
    assert fit.amplitude == pytest.approx([1.0, 0.2], abs=1e-12)
    assert fit.phase == pytest.approx([0.3, 1.1], abs=1e-12)
    assert fit.window == window
    # Both end samples (10.0 and 23.0 lie on the grid) are inside a closed window.
    assert fit.n_samples == 1301
    sw = SteadyWindow(start=10.0, end=23.0, n_periods=10, period=1.3, limited_by="t_end")
    assert fit_harmonics(t, y, OMEGA, window=sw).amplitude == pytest.approx(fit.amplitude)


def test_phase_wrapped_to_half_open_interval():
    t = np.linspace(0.0, 13.0, 400, endpoint=False)
    for phi in (math.pi, -math.pi, 3 * math.pi):
        fit = fit_harmonics(t, np.cos(OMEGA * t + phi), OMEGA, n_harmonics=1)
        assert -math.pi < fit.phase[0] <= math.pi
        assert abs(fit.phase[0]) == pytest.approx(math.pi, abs=1e-12)
    fit = fit_harmonics(t, np.cos(OMEGA * t - 0.5), OMEGA, n_harmonics=1)
    assert fit.phase[0] == pytest.approx(-0.5, abs=1e-12)


def test_complex_amplitude_matches_wavemaker_convention():
    # A linear wave-maker time series fitted by this module must give back the theory's complex
    # amplitude: both use q(t) = Re(C exp(+i omega t)).
    omega, depth, stroke, x = 4.5, 0.5, 0.03, 0.7
    t = np.linspace(10.0, 30.0, 4001)
    kw = dict(omega=omega, depth=depth, stroke=stroke, n_evanescent=20)
    eta = wm.elevation(x, t, **kw)
    u, w = wm.velocity(x, -0.2, t, **kw)
    E = wm.elevation_amplitude(x, **kw)
    U, W = wm.velocity_amplitude(x, -0.2, **kw)
    for series, expected in ((eta, E), (u, U), (w, W)):
        fit = fit_harmonics(t, series, omega, n_harmonics=2)
        assert fit.complex_amplitude[0] == pytest.approx(expected, rel=1e-9)
        assert fit.amplitude[1] < 1e-12 * abs(expected)


def test_noise_errors_and_standard_errors_match_monte_carlo():
    rng = np.random.default_rng(2024)
    t = np.sort(rng.uniform(0.0, 26.0, 520))  # fixed non-uniform design, 20 periods
    amps, phases = np.array([0.05, 0.01]), np.array([1.0, -0.4])
    clean = synth(t, 0.003, amps, phases)
    sigma = 0.004
    trials = 60
    est_a, est_p, se_a, se_p = [], [], [], []
    for _ in range(trials):
        fit = fit_harmonics(t, clean + rng.normal(0.0, sigma, t.size), OMEGA, n_harmonics=2)
        # Each estimate within 4 of its own standard errors (Gaussian tail 6e-5 per check).
        assert np.all(np.abs(fit.amplitude - amps) < 4 * fit.amplitude_stderr)
        assert np.all(np.abs(fit.phase - phases) < 4 * fit.phase_stderr)
        est_a.append(fit.amplitude)
        est_p.append(fit.phase)
        se_a.append(fit.amplitude_stderr)
        se_p.append(fit.phase_stderr)
    mc_a = np.std(est_a, axis=0, ddof=1)
    mc_p = np.std(est_p, axis=0, ddof=1)
    # The sample standard deviation of 60 draws has a relative spread of 1/sqrt(2 * 59) = 9 %,
    # so 30 % is a > 3-sigma bound; the delta method itself is first order in se(A)/A, which is
    # 0.5 % (first harmonic) and 2.5 % (second harmonic) here.
    assert np.mean(se_a, axis=0) == pytest.approx(mc_a, rel=0.3)
    assert np.mean(se_p, axis=0) == pytest.approx(mc_p, rel=0.3)
    # Scale check against the textbook uniform-design result se(A) ~ sigma sqrt(2/M).
    assert np.mean(se_a, axis=0) == pytest.approx(sigma * math.sqrt(2 / t.size), rel=0.2)


def test_standard_errors_with_correlated_coefficients():
    # Samples clustered around omega t = pi/4 and 5 pi/4 make the cos and sin coefficients
    # strongly correlated, so the covariance term of the delta method matters here.
    rng = np.random.default_rng(99)
    cycles = rng.integers(0, 30, 400)
    centre = np.where(rng.random(400) < 0.5, 0.25 * np.pi, 1.25 * np.pi)
    t = np.sort((2 * np.pi * cycles + centre + rng.normal(0.0, 0.35, 400)) / OMEGA)
    X = np.column_stack([np.ones_like(t), np.cos(OMEGA * t), np.sin(OMEGA * t)])
    cov = np.linalg.inv(X.T @ X)
    assert abs(cov[1, 2]) / math.sqrt(cov[1, 1] * cov[2, 2]) > 0.7
    amp, phi, sigma = 0.05, 1.0, 0.004
    clean = synth(t, 0.0, [amp], [phi])
    est, se_a, se_p = [], [], []
    for _ in range(60):
        fit = fit_harmonics(t, clean + rng.normal(0.0, sigma, t.size), OMEGA, n_harmonics=1)
        est.append((fit.amplitude[0], fit.phase[0]))
        se_a.append(fit.amplitude_stderr[0])
        se_p.append(fit.phase_stderr[0])
    mc = np.std(est, axis=0, ddof=1)
    # Same 30 % bound as above (9 % sampling spread of a 60-draw standard deviation).
    assert np.mean(se_a) == pytest.approx(mc[0], rel=0.3)
    assert np.mean(se_p) == pytest.approx(mc[1], rel=0.3)


def ar1_noise(rng, size, rho, sigma):
    """Stationary AR(1) noise of standard deviation sigma and lag-one correlation rho."""
    out = np.empty(size)
    out[0] = rng.normal(0.0, sigma)
    innovation = rng.normal(0.0, sigma * math.sqrt(1.0 - rho * rho), size)
    for i in range(1, size):
        out[i] = rho * out[i - 1] + innovation[i]
    return out


def test_correlated_standard_errors_match_monte_carlo_where_the_plain_ones_fail():
    """A gauge's residual correlated over a few samples (AR(1), rho = 0.8 at 40 samples a period,
    correlation time 4.5 samples): the plain errors fall short of the scatter over draws by the
    square root of the noise spectrum's ratio at omega to its white level, (1 - 2 rho cos(2 pi /
    40) + rho^2) / (1 - rho^2), = 0.41 (measured 0.40); the correlated ones match it (measured
    0.95 for the amplitude, 0.99 for the phase). 200 draws: the Monte Carlo standard deviation is
    uncertain by 1/sqrt(2 * 199) = 5 %, the rms of the estimates by about as much; 20 % is a
    3-sigma bound on both. The plain errors are asserted below half the scatter."""
    rng = np.random.default_rng(7)
    samples_per_period, periods = 40, 20
    t = np.arange(samples_per_period * periods) * (2 * math.pi / OMEGA) / samples_per_period
    amp, phi, sigma, rho = 0.05, 0.7, 0.004, 0.8
    clean = synth(t, 0.0, [amp, 0.005], [phi, 0.2])
    est, se_plain, se_corr, pe_corr, est_p = [], [], [], [], []
    for _ in range(200):
        fit = fit_harmonics(t, clean + ar1_noise(rng, t.size, rho, sigma), OMEGA, n_harmonics=2)
        est.append(fit.amplitude[0])
        est_p.append(fit.phase[0])
        se_plain.append(fit.amplitude_stderr[0])
        se_corr.append(fit.amplitude_stderr_correlated[0])
        pe_corr.append(fit.phase_stderr_correlated[0])
    scatter, scatter_p = np.std(est, ddof=1), np.std(est_p, ddof=1)
    assert math.sqrt(np.mean(np.square(se_corr))) == pytest.approx(scatter, rel=0.2)
    assert math.sqrt(np.mean(np.square(pe_corr))) == pytest.approx(scatter_p, rel=0.2)
    assert np.mean(se_plain) < 0.5 * scatter


def test_correlated_standard_errors_agree_with_the_plain_ones_for_independent_noise():
    """Independent residuals: both estimates are of the same scatter. Measured: the correlated one
    is 0.98 of the plain one on average over 100 draws (0.95 before its scaling allowed for the
    fitted residual's own correlation), spread 0.14 between draws (0.014 on the mean), so the
    bound at 0.85 lies 9 of those below the measured mean."""
    rng = np.random.default_rng(8)
    t = np.sort(rng.uniform(0.0, 26.0, 520))  # non-uniform, 20 periods
    clean = synth(t, 0.0, [0.05], [1.0])
    ratios = []
    for _ in range(100):
        fit = fit_harmonics(t, clean + rng.normal(0.0, 0.004, t.size), OMEGA, n_harmonics=1)
        ratios.append(fit.amplitude_stderr_correlated[0] / fit.amplitude_stderr[0])
    assert np.mean(ratios) == pytest.approx(1.0, abs=0.15)
    noiseless = fit_harmonics(t, clean, OMEGA, n_harmonics=1)
    assert noiseless.amplitude_stderr_correlated[0] < 1e-12


@pytest.mark.parametrize("correlation_periods", [0.0, 0.1])
def test_correlated_standard_errors_hold_over_a_window_of_two_periods(correlation_periods):
    """The far gauges' windows at d/dx = 40 hold two or three periods. There the fitted residual's
    own correlation, -sigma^2 P_ij from the projection, reaches over the whole Bartlett lag: the
    raw sandwich's expectation is 0.57 of the true variance for independent noise. Scaled by the
    ratio of the true variance to that expectation, the errors match the scatter over draws:
    measured 1.01 / 0.96 (amplitude / phase) for independent noise and 0.95 / 0.94 for AR(1)
    noise correlated over a tenth of a period (0.76 / 0.72 and 0.71 / 0.71 with the per-sample
    factor M / (M - 2N - 1) used until 2026-12-23). 400 draws: the scatter is uncertain by 1 /
    sqrt(2 * 399) = 3.5 %, the rms of the estimates by about as much; 15 % is a 3-sigma bound
    that the old estimator misses by 9 points or more."""
    rng = np.random.default_rng(11)
    period = 2 * math.pi / OMEGA
    t = np.arange(2 * 40 + 1) * period / 40
    clean = synth(t, 0.0, [0.05, 0.005], [0.7, 0.2])
    rho = math.exp(-1.0 / (40 * correlation_periods)) if correlation_periods else 0.0
    est, est_p, se, pe = [], [], [], []
    for _ in range(400):
        noise = ar1_noise(rng, t.size, rho, 0.004) if rho else rng.normal(0.0, 0.004, t.size)
        fit = fit_harmonics(t, clean + noise, OMEGA, n_harmonics=3)
        est.append(fit.amplitude[0])
        est_p.append(fit.phase[0])
        se.append(fit.amplitude_stderr_correlated[0])
        pe.append(fit.phase_stderr_correlated[0])
    assert math.sqrt(np.mean(np.square(se))) == pytest.approx(np.std(est, ddof=1), rel=0.15)
    assert math.sqrt(np.mean(np.square(pe))) == pytest.approx(np.std(est_p, ddof=1), rel=0.15)


def test_fit_input_errors():
    t = np.linspace(0.0, 10.0, 200)
    y = np.cos(OMEGA * t)
    with pytest.raises(ValueError, match="samples"):
        fit_harmonics(t, y, OMEGA, n_harmonics=2, window=(0.0, 0.1))
    with pytest.raises(ValueError, match="separate"):
        # Sampling once per period: every harmonic aliases onto the mean.
        tp = np.arange(20) * 2 * math.pi / OMEGA
        fit_harmonics(tp, np.ones_like(tp), OMEGA, n_harmonics=1)
    with pytest.raises(ValueError, match="finite"):
        fit_harmonics(t, np.where(t > 5, np.nan, y), OMEGA)
    with pytest.raises(ValueError, match="equal length"):
        fit_harmonics(t, y[1:], OMEGA)
    with pytest.raises(ValueError):
        fit_harmonics(t, y, OMEGA, window=(5.0, 5.0))
    with pytest.raises(ValueError):
        fit_harmonics(t, y, -OMEGA)


# ---------------------------------------------------------------------------------------------
# Steady window: hand-computed example. depth 0.5 m, T = 1.2 s.
# ---------------------------------------------------------------------------------------------

DEPTH = 0.5
PERIOD = 1.2
OMEGA_W = 2 * math.pi / PERIOD


def hand_cg():
    # cg = (c/2)(1 + 2kd / sinh 2kd) with k from the dispersion relation (tested elsewhere).
    k = wm.wavenumber(OMEGA_W, DEPTH)
    return 0.5 * OMEGA_W / k * (1 + 2 * k * DEPTH / math.sinh(2 * k * DEPTH))


def test_steady_window_reflection_limited():
    cg = hand_cg()  # ~0.987 m/s at kd ~ 1.5
    x, ramp, L = 2.0, 3 * PERIOD, 6.0
    start = x / cg + ramp + PERIOD
    t_refl = (x + 2 * L) / cg
    n = math.floor((t_refl - start) / PERIOD)
    assert n >= 2
    win = steady_window(x, OMEGA_W, DEPTH, ramp, reflection_distance=L, t_end=100.0)
    assert win.start == pytest.approx(start, rel=1e-12)
    assert win.n_periods == n
    assert win.end == pytest.approx(start + n * PERIOD, rel=1e-12)
    assert win.end <= t_refl
    assert win.limited_by == "reflection"
    assert win.period == pytest.approx(PERIOD)
    assert win.as_tuple() == (win.start, win.end)


def test_steady_window_t_end_and_n_periods_limits():
    cg = hand_cg()
    x, ramp = 1.0, 2.0
    start = x / cg + ramp + PERIOD
    t_end = start + 5.5 * PERIOD
    win = steady_window(x, OMEGA_W, DEPTH, ramp, reflection_distance=50.0, t_end=t_end)
    assert (win.n_periods, win.limited_by) == (5, "t_end")
    win = steady_window(x, OMEGA_W, DEPTH, ramp, reflection_distance=50.0, n_periods=3)
    assert (win.n_periods, win.limited_by) == (3, "n_periods")
    assert win.end - win.start == pytest.approx(3 * PERIOD)
    # n_periods larger than what fits: the physical limit wins.
    win = steady_window(x, OMEGA_W, DEPTH, ramp, n_periods=50, t_end=start + 4.2 * PERIOD)
    assert (win.n_periods, win.limited_by) == (4, "t_end")
    # Exactly whole periods available: round-off must not drop one.
    win = steady_window(x, OMEGA_W, DEPTH, ramp, t_end=start + 7 * PERIOD)
    assert win.n_periods == 7
    win = steady_window(x, OMEGA_W, DEPTH, ramp, n_periods=6)
    assert (win.n_periods, win.limited_by) == (6, "n_periods")


def test_steady_window_too_short_names_the_reason():
    cg = hand_cg()
    x, ramp = 2.0, 3 * PERIOD
    start = x / cg + ramp + PERIOD
    # Reflection returns 1.5 periods after the window opens.
    L = 0.5 * ((start + 1.5 * PERIOD) * cg - x)
    with pytest.raises(ValueError, match="reflection from a boundary"):
        steady_window(x, OMEGA_W, DEPTH, ramp, reflection_distance=L, t_end=1e3)
    with pytest.raises(ValueError, match="t_end"):
        steady_window(x, OMEGA_W, DEPTH, ramp, reflection_distance=1e3, t_end=start + 1.9 * PERIOD)
    with pytest.raises(ValueError, match="nothing bounds"):
        steady_window(x, OMEGA_W, DEPTH, ramp)
    with pytest.raises(ValueError, match="n_periods"):
        steady_window(x, OMEGA_W, DEPTH, ramp, n_periods=1)


def test_steady_window_closes_a_margin_before_the_reflection():
    """``reflection_margin_periods`` closes the window that many periods before the reflected
    front's group-velocity arrival (its dispersive precursors come earlier); negative is refused."""
    cg = hand_cg()
    x, ramp, L = 2.0, 3 * PERIOD, 6.0
    start = x / cg + ramp + PERIOD
    t_refl = (x + 2 * L) / cg - PERIOD
    win = steady_window(x, OMEGA_W, DEPTH, ramp, reflection_distance=L, t_end=100.0, reflection_margin_periods=1.0)
    assert win.n_periods == math.floor((t_refl - start) / PERIOD)
    assert win.end <= t_refl and win.limited_by == "reflection"
    assert win.n_periods == steady_window(x, OMEGA_W, DEPTH, ramp, reflection_distance=L, t_end=100.0).n_periods - 1
    with pytest.raises(ValueError, match="reflection_margin_periods"):
        steady_window(x, OMEGA_W, DEPTH, ramp, reflection_distance=L, t_end=100.0, reflection_margin_periods=-1.0)
