"""Linear theory of the wave a run's paddle actually made: the ramped start included.

The steady theory of ``analysis.wavemaker`` is what a gauge sees once the wave train is fully
established. A run's steady window (``analysis.harmonics.steady_window``) starts one period after
the front of the ramped train has passed at the group velocity, but a dispersive front is not a
step: behind it the amplitude overshoots and rings, and the ringing decays slowly (the front
spreads as t^(1/3)). Over a window of a few periods at the far gauges that ringing is still in the
signal, so even an exact linear solver would not fit the steady amplitude there. This module
gives the linear-theory signal of the run's own paddle motion, so that the window's share of a
measured error can be told apart from the solver's.

Method: the paddle displacement X(t) (the run's ``solver.motion.RampedSine``, tapered to rest
after the last sample time so the record is finite) is Fourier transformed on a record many
times longer than the run, so that nothing wraps around, and each frequency is carried to x by
the far-field piston solution: a component X e^{i w t} makes eta = i (H/S)(w) X e^{i (w t - k(w) x)},
which for X = (S/2) sin(w t) is the steady ``(H/2) cos(w t - k x)`` of ``analysis.wavemaker``.
Only the progressive mode is propagated. The evanescent modes are local and follow the paddle at
its own frequency, so they are steady once the ramp is over and add nothing to the window's bias;
the bias is therefore the ratio of the progressive transient's window fit to the steady
progressive amplitude. Frequencies above ``BAND_TOP`` times the carrier are dropped: the ramp's
spectrum (continuous position, velocity and acceleration) has fallen by more than 1e-6 there.

The free second harmonic of a first-order piston (Madsen 1971) is the wave that the motion
``-o2 sin(2 omega t)`` would radiate (``analysis.wavemaker.madsen_second_order_stroke``: adding
``+o2 sin(2 omega t)`` cancels it). It travels at the group velocity of 2 omega, 0.43 to 0.70 of
the first harmonic's at kd = 2 to 1, so a window that opens after the first harmonic's front may
see it only partly. ``free_second_harmonic_in_windows`` carries that motion, with the envelope
r(t)^2 of a second-order quantity of the ramped paddle, to the gauges the same way.
"""

from __future__ import annotations

import math

import numpy as np

from analysis.harmonics import fit_harmonics
from analysis.wavemaker import G, madsen_second_order_stroke, piston_height_to_stroke, wavenumber

__all__ = ["free_second_harmonic_in_windows", "progressive_elevation", "window_bias"]

BAND_TOP = 8.0  # highest propagated frequency, in carrier frequencies
SAMPLES_PER_PERIOD = 256
RECORD_LENGTHS = 40  # record length in run lengths: slow components cannot wrap around in time
TAPER_PERIODS = 2.0  # smooth end of the paddle motion after the last sample time


def _taper(t: np.ndarray, start: float, length: float) -> np.ndarray:
    """1 before ``start``, 0 after ``start + length``, a raised cosine between: the paddle's
    imposed stop, which is causal and so does not reach a gauge before ``start``."""
    s = np.clip((t - start) / length, 0.0, 1.0)
    return 0.5 * (1.0 + np.cos(math.pi * s))


def progressive_elevation(x, t, motion, depth: float, *, g: float = G) -> np.ndarray:
    """Linear free-surface elevation (m) at the positions x (m from the paddle's mean position;
    a number or a 1-D array) and times t (s) made by a piston following ``motion`` (anything
    with ``omega`` and ``displacement(t) -> (dx, dz)``, such as ``solver.motion.RampedSine``),
    progressive mode only; shape ``(len(x), len(t))``, or ``(len(t),)`` for a single x.

    Valid where the evanescent near field has decayed (x of half a wavelength or more) or, with
    it, for the window bias (see the module docstring). Raises ``ValueError`` for x < 0, a
    non-positive depth or an empty time array.
    """
    t = np.asarray(t, dtype=float)
    xs = np.asarray(x, dtype=float)
    if t.ndim != 1 or t.size == 0:
        raise ValueError(f"t must be a non-empty 1-D array, got shape {t.shape}")
    if xs.ndim > 1 or not (np.all(np.isfinite(xs)) and np.all(xs >= 0.0)):
        raise ValueError(f"x must be >= 0 (m from the paddle), a number or a 1-D array, got {x!r}")
    if not (math.isfinite(depth) and depth > 0.0):
        raise ValueError(f"depth must be > 0 m, got {depth!r}")
    omega = float(motion.omega)
    period = 2.0 * math.pi / omega
    t_last = max(float(t.max()), period)
    record = RECORD_LENGTHS * (t_last + TAPER_PERIODS * period)
    n = 1 << math.ceil(math.log2(record / period * SAMPLES_PER_PERIOD))
    dt = record / n
    grid = np.arange(n) * dt
    active = grid <= t_last + TAPER_PERIODS * period
    paddle = np.zeros(n)
    paddle[active] = [motion.displacement(tau)[0] for tau in grid[active]]
    paddle *= _taper(grid, t_last, TAPER_PERIODS * period)

    spectrum = np.fft.rfft(paddle)
    w = 2.0 * math.pi * np.fft.rfftfreq(n, dt)
    band = (w > 0.0) & (w <= BAND_TOP * omega)
    k = np.asarray(wavenumber(w[band], depth, g), dtype=float)
    forced = 1j * piston_height_to_stroke(k * depth) * spectrum[band]
    out = np.empty((xs.size, t.size))
    for i, xi in enumerate(xs.ravel()):
        shifted = np.zeros_like(spectrum)
        shifted[band] = forced * np.exp(-1j * k * xi)
        out[i] = np.interp(t, grid, np.fft.irfft(shifted, n))
    return out[0] if xs.ndim == 0 else out


def _windowed_samples(x, t, windows):
    """(positions, times, window bounds, mask of the times inside any window): only those
    times are propagated."""
    xs = np.atleast_1d(np.asarray(x, dtype=float))
    t = np.asarray(t, dtype=float)
    if t.ndim != 1:
        raise ValueError(f"t must be a 1-D array, got shape {t.shape}")
    if len(windows) != xs.size:
        raise ValueError(f"needs one window per position, got {len(windows)} for {xs.size}")
    bounds = [(w.start, w.end) if hasattr(w, "start") else tuple(w) for w in windows]
    keep = np.zeros(t.size, dtype=bool)
    for lo, hi in bounds:
        keep |= (t >= lo - 1e-9 * max(hi - lo, 1.0)) & (t <= hi + 1e-9 * max(hi - lo, 1.0))
    if not keep.any():
        raise ValueError(f"no sample times in the windows {bounds}")
    return xs, t, bounds, keep


def window_bias(x, t, windows, motion, depth: float, *, n_harmonics: int = 3, g: float = G) -> np.ndarray:
    """For each position x (1-D) and its window (``(start, end)`` or a
    ``analysis.harmonics.SteadyWindow``), the complex ratio of the first harmonic that a fit
    over the window (``analysis.harmonics.fit_harmonics``) finds in the linear transient there,
    sampled at the run's times t, to the steady progressive amplitude: 1 for a steady window;
    ``abs(r) - 1`` is the window's amplitude bias in linear theory and ``angle(r)`` its phase
    bias (rad)."""
    xs, t, bounds, keep = _windowed_samples(x, t, windows)
    eta = progressive_elevation(xs, t[keep], motion, depth, g=g)
    k = float(wavenumber(float(motion.omega), depth, g))
    amplitude = piston_height_to_stroke(k * depth) * float(motion.amplitude)
    ratios = np.empty(xs.size, dtype=complex)
    for i, (xi, (lo, hi)) in enumerate(zip(xs, bounds)):
        fit = fit_harmonics(t[keep], eta[i], float(motion.omega), n_harmonics, window=(lo, hi))
        ratios[i] = fit.complex_amplitude[0] / (amplitude * np.exp(-1j * k * xi))
    return ratios


class _FreeSecondHarmonicPaddle:
    """X(t) = amplitude r(t)^2 sin(omega t), r the envelope of the run's ramped paddle: the
    piston motion whose linear wave is that paddle's free second harmonic (omega twice the
    paddle's)."""

    def __init__(self, paddle, amplitude: float):
        self.paddle, self.amplitude, self.omega = paddle, float(amplitude), 2.0 * float(paddle.omega)

    def displacement(self, t: float) -> tuple[float, float]:
        return self.amplitude * self.paddle.envelope(t) ** 2 * math.sin(self.omega * t), 0.0


def free_second_harmonic_in_windows(x, t, windows, paddle, depth: float, height: float, *, n_harmonics: int = 3, g: float = G) -> np.ndarray:
    """For each position x (1-D) and its window, the complex second-harmonic amplitude (m, the
    convention of ``analysis.wavemaker.second_harmonic_amplitude``) that a fit of ``n_harmonics``
    harmonics of the paddle frequency over the window, sampled at the run's times t, finds in the
    free second harmonic of ``paddle`` (a ``solver.motion.RampedSine``) making first-order height
    ``height``: Madsen's steady ``F exp(-i k2 x)`` once the window is well behind the free
    wave's front, less where the window opens before that front has passed."""
    xs, t, bounds, keep = _windowed_samples(x, t, windows)
    o2 = float(madsen_second_order_stroke(height, float(paddle.omega), depth, g))
    eta = progressive_elevation(xs, t[keep], _FreeSecondHarmonicPaddle(paddle, -o2), depth, g=g)
    out = np.empty(xs.size, dtype=complex)
    for i, (lo, hi) in enumerate(bounds):
        out[i] = fit_harmonics(t[keep], eta[i], float(paddle.omega), n_harmonics, window=(lo, hi)).complex_amplitude[1]
    return out
