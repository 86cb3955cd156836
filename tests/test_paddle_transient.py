"""The linear transient of a ramped piston (analysis.paddle_transient) against its analytic limits:
the steady Biesel wave long after the front, the non-dispersive shallow-water wave, causality."""

import math

import numpy as np
import pytest

from analysis import wavemaker as wm
from analysis.harmonics import steady_window
from analysis.paddle_transient import free_second_harmonic_in_windows, progressive_elevation, window_bias
from solver.motion import RampedSine

DEPTH, G = 0.5, 9.81


def _wave(kd: float):
    k = kd / DEPTH
    omega = float(wm.angular_frequency(k, DEPTH, G))
    return k, omega, 2.0 * math.pi / omega


@pytest.mark.parametrize("kd", [0.6, 1.0, 2.5])
def test_window_long_after_the_front_sees_the_steady_wave(kd):
    # Five periods after the ramped front has passed, the front's ringing is gone (measured: below
    # 3e-5 at 5, 10, 20 and 40 periods). What is left is the record's linear interpolation,
    # (2 pi / 256)^2 / 8 = 7.5e-5 at most, so 2e-4 in amplitude and 1e-3 rad in phase.
    k, omega, period = _wave(kd)
    x = 1.5 * 2.0 * math.pi / k
    start = x / float(wm.group_velocity(omega, DEPTH, G)) + 2 * period + 5 * period
    t = np.arange(0.0, start + 4 * period, period / 40)
    motion = RampedSine(amplitude=0.01, omega=omega, ramp=2 * period)
    ratio = window_bias([x], t, [(start, start + 4 * period)], motion, DEPTH, g=G)[0]
    assert abs(abs(ratio) - 1.0) < 2e-4
    assert abs(np.angle(ratio)) < 1e-3


def test_shallow_water_wave_is_the_paddle_velocity_carried_at_sqrt_gd():
    # Long-wave limit: eta(x, t) = (d / c) U(t - x / c), c = sqrt(g d). At kd = 0.05 the phase
    # speed of the carrier is low by (kd)^2 / 6, which after two wavelengths (4 pi of phase)
    # shifts the wave by 4 pi (kd)^2 / 6 = 0.5% of its amplitude; measured 0.6%, bound 1.5%.
    kd = 0.05
    k, omega, period = _wave(kd)
    c = math.sqrt(G * DEPTH)
    x = 2 * 2.0 * math.pi / k
    motion = RampedSine(amplitude=0.01, omega=omega, ramp=2 * period)
    t = np.arange(0.0, x / c + 6 * period, period / 100)
    eta = progressive_elevation(x, t, motion, DEPTH, g=G)
    expected = np.array([DEPTH / c * motion.velocity(s - x / c)[0] if s > x / c else 0.0 for s in t])
    assert np.max(np.abs(eta - expected)) < 1.5e-2 * np.max(np.abs(expected))


@pytest.mark.parametrize("kd", [0.6, 2.5])
def test_nothing_arrives_before_the_shallow_water_speed(kd):
    # Linear water waves in depth d travel no faster than sqrt(g d). The record is band-limited
    # (8 carrier frequencies) and linearly interpolated, which smears that edge: measured
    # 4-7e-4 of the wave height before 0.9 x / sqrt(g d), bound 2e-3.
    k, omega, period = _wave(kd)
    x = 1.5 * 2.0 * math.pi / k
    motion = RampedSine(amplitude=0.01, omega=omega, ramp=2 * period)
    arrival = x / math.sqrt(G * DEPTH)
    t = np.arange(0.0, 0.9 * arrival, period / 40)
    eta = progressive_elevation(x, t, motion, DEPTH, g=G)
    height = float(wm.piston_height_to_stroke(kd)) * 2 * motion.amplitude
    assert np.max(np.abs(eta)) < 2e-3 * height


def test_several_positions_at_once_equal_one_at_a_time():
    k, omega, period = _wave(1.3)
    motion = RampedSine(amplitude=0.01, omega=omega, ramp=2 * period)
    t = np.arange(0.0, 12 * period, period / 40)
    xs = [0.5 * 2 * math.pi / k, 1.7 * 2 * math.pi / k]
    both = progressive_elevation(xs, t, motion, DEPTH, g=G)
    assert both.shape == (2, t.size)
    for row, x in zip(both, xs):
        np.testing.assert_allclose(row, progressive_elevation(x, t, motion, DEPTH, g=G), rtol=0, atol=1e-15)


@pytest.mark.parametrize("kd", [1.0, 2.0])
def test_free_second_harmonic_long_after_its_front_is_madsens(kd):
    # Five periods after the free wave's own front (at the group velocity of 2 omega) the window
    # sees Madsen's steady F exp(-i k2 x): measured within 2e-5 in amplitude and 1e-6 rad; the
    # bounds are those of the first harmonic's steady limit above.
    k, omega, period = _wave(kd)
    height = 0.02 * 2 * math.pi / k
    motion = RampedSine(amplitude=0.5 * height / float(wm.piston_height_to_stroke(kd)), omega=omega, ramp=2 * period)
    x = 2 * math.pi / k
    start = x / float(wm.group_velocity(2 * omega, DEPTH, G)) + 2 * period + 5 * period
    t = np.arange(0.0, start + 4 * period, period / 40)
    seen = free_second_harmonic_in_windows([x], t, [(start, start + 4 * period)], motion, DEPTH, height, g=G)[0]
    steady = float(wm.free_second_harmonic(height, omega, DEPTH, G)) * np.exp(-1j * float(wm.wavenumber(2 * omega, DEPTH, G)) * x)
    assert abs(abs(seen / steady) - 1.0) < 2e-4
    assert abs(np.angle(seen / steady)) < 1e-3


def test_a_window_behind_the_first_harmonics_front_sees_part_of_the_free_wave():
    # kd = 2: the free second harmonic travels at 0.43 of the first harmonic's group velocity.
    # The wave-tank windows (3 periods from one period after the ramped front) see all of it at
    # L/2 (measured 1.004) and a fifth of it at 2 L (measured 0.195), where the steady theory
    # would be compared with a wave that has not arrived.
    k, omega, period = _wave(2.0)
    wavelength, height = 2 * math.pi / k, 0.02 * 2 * math.pi / k
    motion = RampedSine(amplitude=0.5 * height / float(wm.piston_height_to_stroke(2.0)), omega=omega, ramp=2 * period)
    xs = [0.5 * wavelength, 2.0 * wavelength]
    windows = [steady_window(x, omega, DEPTH, 2 * period, n_periods=3, g=G) for x in xs]
    t = np.arange(0.0, windows[-1].end + period, period / 40)
    seen = free_second_harmonic_in_windows(xs, t, windows, motion, DEPTH, height, g=G)
    steady = abs(float(wm.free_second_harmonic(height, omega, DEPTH, G)))
    assert abs(seen[0]) / steady == pytest.approx(1.0, abs=0.01)
    assert abs(seen[1]) / steady < 0.3


def test_bad_input_names_the_argument():
    motion = RampedSine(amplitude=0.01, omega=5.0, ramp=2.0)
    t = np.linspace(0.0, 10.0, 100)
    with pytest.raises(ValueError, match="x must be >= 0"):
        progressive_elevation(-1.0, t, motion, DEPTH)
    with pytest.raises(ValueError, match="depth must be > 0"):
        progressive_elevation(1.0, t, motion, 0.0)
    with pytest.raises(ValueError, match="non-empty"):
        progressive_elevation(1.0, np.array([]), motion, DEPTH)
    with pytest.raises(ValueError, match="one window per position"):
        window_bias([1.0, 2.0], t, [(5.0, 8.0)], motion, DEPTH)
    with pytest.raises(ValueError, match="no sample times"):
        window_bias([1.0], t, [(20.0, 30.0)], motion, DEPTH)
