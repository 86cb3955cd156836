"""Least-squares harmonic analysis of a periodic signal over a steady time window.

Convention
----------
A signal sampled at times t (s) with known fundamental angular frequency omega is fitted as::

    y(t) = mean + sum_{n=1}^{N} A_n cos(n omega t + phi_n)

with amplitudes ``A_n >= 0`` and phases ``phi_n`` in (-pi, pi], measured against the absolute
time t (for wave-tank runs t = 0 is the start of the paddle motion, so phases are relative to the
paddle clock of :mod:`analysis.wavemaker`). Complex equivalent::

    y(t) = mean + sum_n Re(C_n exp(+i n omega t)),   C_n = A_n exp(i phi_n)

which is the convention of the complex amplitudes returned by :mod:`analysis.wavemaker`, so
``HarmonicFit.complex_amplitude[n-1]`` compares directly with the theoretical amplitudes.

Method: ordinary linear least squares on the basis ``1, cos(n omega t), sin(n omega t)``; with
coefficients ``c_n cos + s_n sin`` one has ``C_n = c_n - i s_n``. Standard errors come from the
residual variance ``s^2 = SSR / (M - 2N - 1)`` and the normal matrix, ``cov = s^2 (X^T X)^-1``,
propagated to amplitude and phase by the delta method (first order in noise/amplitude); they
assume independent residuals of equal variance. Sampling may be non-uniform.

A particle solver's gauge is not that: its residual is correlated over several samples (the
surface jitters at acoustic and particle time scales, the height wanders from period to period),
and then those errors are too small. ``*_stderr_correlated`` allow for it: the covariance is
Newey & West's (1987) heteroskedasticity- and autocorrelation-consistent sandwich
``(X^T X)^-1 X^T (r r^T o K) X (X^T X)^-1`` (o elementwise), whose weights ``K_ij = max(0,
1 - |t_i - t_j| / T)`` (Bartlett's, in time, so that they stay positive semi-definite for any
sampling) keep the residual products of samples up to one period T apart. A fitted residual is
not the noise: r = (I - P) e with P the fit's projection, so independent noise of variance
sigma^2 gives E[r_i r_j] = -sigma^2 P_ij off the diagonal, and the harmonics' own P_ij reach
over a period of lag. Over a short window that sum is large: the raw sandwich's expectation for
independent noise is 0.57 / 0.71 / 0.79 / 0.89 of the true variance at 2 / 3 / 4 / 8 periods
(about 1 - 0.87 / n), where a per-sample factor M / (M - 2N - 1), which corrects only the
diagonal, left it (the estimator until 2026-12-23). Each parameter's variance is therefore
scaled by ``[(X^T X)^-1]_kk / [(X^T X)^-1 X^T ((I - P) o K) X (X^T X)^-1]_kk``, the ratio of
the true variance to the sandwich's expectation for independent noise (covariances by the
geometric mean of their two factors): exact in expectation for independent residuals at any
window length. For residuals correlated over a tenth of a period the factor is not exact but
close (2 periods: 0.88 of the scatter, against 0.66 before). A correlation that outlasts a
period (a slow wander of the height) it still underestimates, and from a window of n periods it
is itself uncertain by roughly a third of itself for n = 2 to 4.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from analysis.wavemaker import G, group_velocity
from solver.scenes.wave_tank import FRONT_MARGIN_PERIODS

__all__ = ["HarmonicFit", "SteadyWindow", "fit_harmonics", "steady_window"]


@dataclass(frozen=True)
class SteadyWindow:
    """A time window of whole periods in which a probe sees the steady, unreflected wave."""

    start: float  #: s
    end: float  #: s, start + n_periods * period
    n_periods: int
    period: float  #: s
    limited_by: str  #: what set the end: "n_periods", "t_end" or "reflection"

    def as_tuple(self) -> tuple[float, float]:
        return (self.start, self.end)


@dataclass(frozen=True, eq=False)
class HarmonicFit:
    """Result of :func:`fit_harmonics`; arrays are indexed by harmonic n - 1."""

    omega: float  #: fundamental angular frequency used (rad/s)
    mean: float
    amplitude: np.ndarray  #: A_n >= 0
    phase: np.ndarray  #: phi_n in (-pi, pi] (rad)
    amplitude_stderr: np.ndarray
    phase_stderr: np.ndarray  #: rad
    mean_stderr: float
    residual_rms: float  #: sqrt(SSR / M)
    window: tuple[float, float]  #: (t_start, t_end) used (s)
    n_samples: int  #: M, samples inside the window
    amplitude_stderr_correlated: np.ndarray  #: allowing for residuals correlated up to a period apart (module docstring)
    phase_stderr_correlated: np.ndarray  #: rad, likewise

    @property
    def complex_amplitude(self) -> np.ndarray:
        """C_n = A_n exp(i phi_n), so that y = mean + sum Re(C_n exp(i n omega t))."""
        return self.amplitude * np.exp(1j * self.phase)

    @property
    def n_harmonics(self) -> int:
        return int(self.amplitude.size)

    def evaluate(self, t) -> np.ndarray:
        """Fitted signal at times t (s)."""
        t = np.asarray(t, dtype=float)
        n = np.arange(1, self.n_harmonics + 1)
        return self.mean + np.real(
            np.exp(1j * self.omega * t[..., None] * n) @ self.complex_amplitude
        )


def _wrap(phase: np.ndarray) -> np.ndarray:
    """Wrap to (-pi, pi]."""
    out = np.mod(phase + np.pi, 2 * np.pi) - np.pi
    return np.where(out == -np.pi, np.pi, out)


def fit_harmonics(
    t, y, omega: float, n_harmonics: int = 2, window=None
) -> HarmonicFit:
    """Fit ``y = mean + sum_n A_n cos(n omega t + phi_n)`` to the samples with t in ``window``.

    Parameters
    ----------
    t, y : 1-D arrays (s, any unit); sampling may be non-uniform.
    omega : fundamental angular frequency (rad/s), known (e.g. the paddle frequency).
    n_harmonics : N >= 1.
    window : ``(t_start, t_end)``, a :class:`SteadyWindow`, or None for all samples. Samples with
        ``t_start <= t <= t_end`` are used (the bounds are widened by 1e-9 of the window length
        so that samples on whole-period boundaries are not lost to round-off).

    Raises ``ValueError`` when the window holds too few samples (need more than 2N + 1), when
    the samples cannot separate the harmonics (rank-deficient basis, e.g. aliasing), or for
    non-finite data.
    """
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    if t.ndim != 1 or y.shape != t.shape:
        raise ValueError(f"t and y must be 1-D arrays of equal length, got {t.shape} and {y.shape}")
    if not (np.isfinite(omega) and omega > 0):
        raise ValueError(f"omega must be a positive number, got {omega!r}")
    n_harmonics = int(n_harmonics)
    if n_harmonics < 1:
        raise ValueError(f"n_harmonics must be >= 1, got {n_harmonics}")
    if window is None:
        if t.size == 0:
            raise ValueError("no samples")
        lo, hi = float(np.min(t)), float(np.max(t))
    else:
        lo, hi = window.as_tuple() if isinstance(window, SteadyWindow) else map(float, window)
        if not hi > lo:
            raise ValueError(f"window end must exceed its start, got {(lo, hi)}")
    slack = 1e-9 * (hi - lo)
    sel = (t >= lo - slack) & (t <= hi + slack)
    ts, ys = t[sel], y[sel]
    n_par = 2 * n_harmonics + 1
    if ts.size <= n_par:
        raise ValueError(
            f"window {(lo, hi)} holds {ts.size} samples; more than {n_par} are needed for "
            f"{n_harmonics} harmonics and a residual estimate"
        )
    if not (np.all(np.isfinite(ts)) and np.all(np.isfinite(ys))):
        raise ValueError("t and y must be finite inside the window")

    n = np.arange(1, n_harmonics + 1)
    arg = omega * ts[:, None] * n
    basis = np.column_stack([np.ones_like(ts), np.cos(arg), np.sin(arg)])
    # QR keeps the solve well conditioned; R also gives (X^T X)^-1 = R^-1 R^-T.
    q, r = np.linalg.qr(basis)
    diag = np.abs(np.diag(r))
    if np.min(diag) <= 1e-10 * np.max(diag):
        raise ValueError(
            "the samples cannot separate the requested harmonics (rank-deficient basis: "
            "aliasing or too short a window)"
        )
    coef = np.linalg.solve(r, q.T @ ys)
    resid = ys - basis @ coef
    ssr = float(resid @ resid)
    dof = ts.size - n_par
    r_inv = np.linalg.solve(r, np.eye(n_par))
    xtx_inv = r_inv @ r_inv.T
    cov = (ssr / dof) * xtx_inv

    c, s = coef[1 : n_harmonics + 1], coef[n_harmonics + 1 :]
    amplitude = np.hypot(c, s)
    phase = _wrap(np.arctan2(-s, c))
    var_a, var_p = _amplitude_phase_variance(cov, c, s, amplitude, n_harmonics)
    period = 2.0 * math.pi / omega
    sandwich = xtx_inv @ _correlated_meat(ts, basis, resid, period) @ xtx_inv
    expected = np.diag(xtx_inv @ _independent_noise_meat(ts, basis, q, period) @ xtx_inv)
    scale = np.sqrt(np.divide(np.diag(xtx_inv), expected, out=np.ones(n_par), where=expected > 0.0))
    cov_correlated = scale[:, None] * sandwich * scale[None, :]
    var_a_corr, var_p_corr = _amplitude_phase_variance(cov_correlated, c, s, amplitude, n_harmonics)
    return HarmonicFit(
        omega=float(omega),
        mean=float(coef[0]),
        amplitude=amplitude,
        phase=phase,
        amplitude_stderr=np.sqrt(np.abs(var_a)),
        phase_stderr=np.sqrt(np.abs(var_p)),
        mean_stderr=math.sqrt(cov[0, 0]),
        residual_rms=math.sqrt(ssr / ts.size),
        window=(lo, hi),
        n_samples=int(ts.size),
        amplitude_stderr_correlated=np.sqrt(np.abs(var_a_corr)),
        phase_stderr_correlated=np.sqrt(np.abs(var_p_corr)),
    )


def _amplitude_phase_variance(cov, c, s, amplitude, n_harmonics):
    """Delta method: A = hypot(c, s), phi = atan2(-s, c) => dphi = (s dc - c ds) / A^2."""
    ic = np.arange(1, n_harmonics + 1)
    is_ = ic + n_harmonics
    var_c, var_s, cov_cs = cov[ic, ic], cov[is_, is_], cov[ic, is_]
    with np.errstate(divide="ignore", invalid="ignore"):
        var_a = (c * c * var_c + s * s * var_s + 2 * c * s * cov_cs) / amplitude**2
        var_p = (s * s * var_c + c * c * var_s - 2 * c * s * cov_cs) / amplitude**4
    return var_a, var_p


def _bartlett_lags(t, lag):
    """(k, weights) for every lag k (in samples of the time-sorted ``t``) at which some pair of
    samples k apart is closer than ``lag`` in time: weights = max(0, 1 - (t[i + k] - t[i]) / lag)."""
    for k in range(1, t.size):
        weight = 1.0 - (t[k:] - t[:-k]) / lag
        if not np.any(weight > 0.0):
            return
        yield k, np.clip(weight, 0.0, None)


def _correlated_meat(ts, basis, resid, lag):
    """X^T (r r^T o K) X with Bartlett weights K_ij = max(0, 1 - |t_i - t_j| / lag), summed over
    sample pairs in time order without forming the M x M matrix."""
    order = np.argsort(ts, kind="stable")
    t, xr = ts[order], basis[order] * resid[order, None]
    meat = xr.T @ xr
    for k, weight in _bartlett_lags(t, lag):
        cross = (xr[k:] * weight[:, None]).T @ xr[:-k]
        meat += cross + cross.T
    return meat


def _independent_noise_meat(ts, basis, q, lag):
    """E[X^T (r r^T o K) X] / sigma^2 for independent residual noise of variance sigma^2:
    X^T ((I - P) o K) X, with the projection P_ij = q_i . q_j from the fit's thin QR factor."""
    order = np.argsort(ts, kind="stable")
    t, x, qs = ts[order], basis[order], q[order]
    meat = (x * (1.0 - np.einsum("ij,ij->i", qs, qs))[:, None]).T @ x
    for k, weight in _bartlett_lags(t, lag):
        cross = (x[k:] * (-weight * np.einsum("ij,ij->i", qs[k:], qs[:-k]))[:, None]).T @ x[:-k]
        meat += cross + cross.T
    return meat


def steady_window(
    x: float,
    omega: float,
    depth: float,
    ramp_duration: float,
    reflection_distance: float | None = None,
    n_periods: int | None = None,
    t_end: float | None = None,
    g: float = G,
    reflection_margin_periods: float = 0.0,
) -> SteadyWindow:
    """Window of whole periods in which a probe at ``x`` sees the steady, unreflected wave.

    With ``cg`` the linear group velocity and ``T = 2 pi / omega``:

    * start = x / cg + ramp_duration + T: the wave front (leaving the paddle at t = 0 and
      travelling at cg) reaches x, the ramped part of the train passes, plus one period of margin
      for the dispersive smearing of the front;
    * end = the earliest of ``t_end`` (end of the record) and, if ``reflection_distance`` (m, from
      x to a reflecting boundary further down the tank) is given, the return of the reflected
      front, ``(x + 2 reflection_distance) / cg``, less ``reflection_margin_periods`` periods
      (dispersion spreads the reflected front as it spreads the incident one: its precursors run
      ahead of the group velocity);
    * the length is cut down to whole periods, and to at most ``n_periods`` if given.

    Raises ``ValueError``, naming the limiting constraint, if fewer than 2 whole periods remain,
    and if nothing bounds the end (no ``reflection_distance``, ``n_periods`` or ``t_end``).
    """
    if not (np.isfinite(omega) and omega > 0):
        raise ValueError(f"omega must be a positive number, got {omega!r}")
    if x < 0 or ramp_duration < 0:
        raise ValueError("x and ramp_duration must be >= 0")
    period = 2 * math.pi / omega
    cg = float(group_velocity(omega, depth, g))
    start = x / cg + ramp_duration + FRONT_MARGIN_PERIODS * period

    limits: list[tuple[float, str]] = []
    if t_end is not None:
        limits.append((float(t_end), f"t_end = {float(t_end):.6g} s"))
    if reflection_distance is not None:
        if reflection_distance <= 0:
            raise ValueError(f"reflection_distance must be > 0, got {reflection_distance!r}")
        if reflection_margin_periods < 0:
            raise ValueError(f"reflection_margin_periods must be >= 0, got {reflection_margin_periods!r}")
        t_refl = (x + 2.0 * reflection_distance) / cg - reflection_margin_periods * period
        limits.append(
            (
                t_refl,
                f"reflection from a boundary {reflection_distance:.6g} m beyond x returns at "
                f"{t_refl:.6g} s (cg = {cg:.6g} m/s)",
            )
        )
    if n_periods is not None:
        n_periods = int(n_periods)
        if n_periods < 2:
            raise ValueError(f"n_periods must be >= 2, got {n_periods}")
    if not limits and n_periods is None:
        raise ValueError("nothing bounds the window: give t_end, reflection_distance or n_periods")

    if limits:
        end_time, reason = min(limits, key=lambda item: item[0])
        # Round-off in end - start must not drop a period that fits exactly.
        available = math.floor((end_time - start) / period + 1e-9)
        if available < 2:
            raise ValueError(
                f"steady window at x = {x:.6g} m is {max(end_time - start, 0.0) / period:.3g} "
                f"periods long (< 2): it opens at {start:.6g} s (front at cg = {cg:.6g} m/s, ramp "
                f"{ramp_duration:.6g} s, one period margin) and closes at {end_time:.6g} s, "
                f"set by {reason}"
            )
        limited_by = "reflection" if reason.startswith("reflection") else "t_end"
        if n_periods is not None and n_periods <= available:
            available, limited_by = n_periods, "n_periods"
    else:
        available, limited_by = n_periods, "n_periods"
    return SteadyWindow(
        start=start,
        end=start + available * period,
        n_periods=int(available),
        period=period,
        limited_by=limited_by,
    )
