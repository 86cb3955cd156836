"""Linear (Havelock/Biesel) and second-order (Madsen 1971) theory of a piston wavemaker.

Coordinates and units
---------------------
x along the tank with the paddle's mean position at x = 0 and waves travelling to +x; z up with the
still-water level at z = 0 and the bottom at z = -d (``depth``). SI units throughout; ``g`` defaults
to 9.81 m/s^2 and the density ``rho`` to 1000 kg/m^3.

Paddle and phase convention
---------------------------
The paddle position is ``X(t) = (S/2) sin(omega t)`` (stroke S, peak to peak), so its velocity is
``U(t) = (S omega / 2) cos(omega t)``. With this motion the linear far field is::

    eta(x, t) = (H/2) cos(k x - omega t)

i.e. a crest passes the (extrapolated) paddle position x = 0 when the paddle crosses its mean
position moving forward. Phases of every wave quantity are measured relative to this paddle clock
(t = 0 at the start of the sine).

Complex amplitudes: every first-harmonic quantity q(t) is returned as a complex amplitude Q with::

    q(t) = Re(Q exp(+i omega t))        (so |Q| is the amplitude and arg Q the phase)

This is the convention of :mod:`analysis.harmonics`: a fit ``A cos(omega t + phi)`` has
``Q = A exp(i phi)``, so fitted and theoretical complex amplitudes compare directly. The far-field
elevation is ``Q = (H/2) exp(-i k x)`` (a phase lag k x growing down the tank). Second-harmonic
amplitudes use ``exp(+2 i omega t)`` in the same way.

Linear theory (Havelock 1929; Biesel & Suquet 1951; Dean & Dalrymple 1991, Water Wave Mechanics
for Engineers and Scientists, chapter 6)
---------------------------------------------------------------------------------------------
Velocity potential ``phi = Re(Phi(x, z) exp(i omega t))`` with::

    Phi = (i g a / omega) cosh(k (z + d)) / cosh(k d) exp(-i k x)
          + sum_{n >= 1} B_n cos(k_n (z + d)) exp(-k_n x)

where ``omega^2 = g k tanh(k d)`` (propagating root) and ``omega^2 = -g k_n tan(k_n d)`` with
``k_n d`` in ((n - 1/2) pi, n pi) (evanescent roots). Imposing ``u(0, z, t) = U(t)`` for
-d < z < 0 and projecting on the orthogonal depth functions gives::

    a = H/2 = (S/2) * 2 (cosh 2kd - 1) / (sinh 2kd + 2kd)            (Biesel transfer function)
    B_n = -4 U0 sin(k_n d) / (k_n (2 k_n d + sin 2 k_n d)),   U0 = S omega / 2

Linear kinematics and pressure: ``u = d phi/dx``, ``w = d phi/dz``,
``eta = -(1/g) d phi/dt`` at z = 0 and the dynamic pressure ``p_d = p + rho g z = -rho d phi/dt``.
With N evanescent modes the paddle condition u(0, z) = U converges fast in the interior (error
falling roughly like N^-2 or faster) and slowly next to the surface, where the constant paddle
profile violates the free-surface condition the depth functions satisfy.

Second order
------------
* Bound (Stokes) second harmonic of a progressive wave of amplitude a (Stokes second-order
  theory, e.g. Dean & Dalrymple 1991, ``(k H^2 / 16) cosh kd (2 + cosh 2kd) / sinh^3 kd`` written
  for the amplitude a = H/2): ``a2 = (k a^2 / 4) cosh(kd) (2 + cosh 2kd) / sinh^3(kd)``,
  riding as ``a2 cos(2 (k x - omega t))``; deep-water limit ``k a^2 / 2``, shallow-water limit
  ``3 a^2 / (4 k^2 d^3)``.
* Free second harmonic from a purely sinusoidal piston: Madsen (1971), "On the generation of long
  waves", J. Geophys. Res. 76(36), 8672-8683. His second-order paddle correction for regular
  waves, in the form used for DualSPHysics' second-order piston generation (Altomare et al. 2017,
  "Long-crested wave generation and absorption for SPH-based DualSPHysics model", Coastal
  Engineering 127, 37-54), is (taken from that secondary use; Madsen's paper itself was not
  available to check, hence the independent checks listed below)::

      X(t) = (S/2) sin(omega t) + o2 sin(2 omega t),
      o2 = (H^2 / (32 d)) (3 cosh(kd) / sinh^3(kd) - 2 / m1),   m1 = H/S (Biesel, above),

  valid for ``H L^2 / d^3 < 8 pi^2 / 3`` (Madsen's Ursell-number limit). The correction is the
  2-omega paddle motion whose own linear wave cancels the spurious free wave, so an uncorrected
  paddle radiates the free wave ``F cos(k2 x - 2 omega t)`` with::

      F = -o2 * m1(k2 d),    (2 omega)^2 = g k2 tanh(k2 d)

  (m1 at k2 d: the 2-omega wave made by the 2-omega paddle motion). Madsen's theory keeps only
  the progressive first-order mode in the second-order forcing; Schaffer (1996, Ocean Eng. 23(1),
  47-88) adds the evanescent-mode interactions, which matter for larger kd. The tests check the
  shallow-water limit F -> -a2 (bound and free cancel at the paddle), agreement with an
  independent depth-integrated volume balance at the paddle (exact kinematics, progressive
  first-order mode only) through the first two orders in kd (they differ by ~0.6 (kd)^4
  relative), and F/a2 -> 1/(2kd) -> 0 in deep water. The two estimates part for kd > ~0.5 (by
  2 % at kd = 0.4, 30 % at kd = 0.8): treat F as quantitative only in shallow-to-intermediate
  water. Bound and free waves beat with wavenumber ``k2 - 2k``.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from solver.wave_theory import G, _positive, group_velocity, piston_height_to_stroke, wavenumber

__all__ = [
    "G",
    "RHO",
    "MADSEN_URSELL_LIMIT",
    "wavenumber",
    "angular_frequency",
    "evanescent_wavenumbers",
    "wavelength",
    "phase_speed",
    "group_velocity",
    "piston_height_to_stroke",
    "stroke_for_wave",
    "height_for_stroke",
    "paddle_position",
    "paddle_velocity",
    "PistonModes",
    "piston_modes",
    "elevation_amplitude",
    "velocity_amplitude",
    "dynamic_pressure_amplitude",
    "elevation",
    "velocity",
    "dynamic_pressure",
    "stokes_second_harmonic",
    "madsen_second_order_stroke",
    "free_second_harmonic",
    "second_harmonic_amplitude",
    "second_harmonic_beat_length",
    "ursell_number",
]

RHO = 1000.0
#: Madsen's (1971) validity limit on the Ursell number H L^2 / d^3
MADSEN_URSELL_LIMIT = 8.0 * math.pi**2 / 3.0

# --------------------------------------------------------------------------------------------
# Dispersion relation (wavenumber, group_velocity and piston_height_to_stroke come from
# solver.wave_theory, which the solver needs to set up its paddle)
# --------------------------------------------------------------------------------------------


def angular_frequency(k, depth, g: float = G):
    """Angular frequency (rad/s) of wavenumber k from ``omega^2 = g k tanh(k d)``."""
    k = _positive("k", k)
    return np.sqrt(g * k * np.tanh(k * np.asarray(depth, dtype=float)))


@functools.lru_cache(maxsize=256)
def _evanescent_kd(w: float, n_modes: int) -> np.ndarray:
    """k_n d for ``(k_n d) tan(k_n d) = -w``, n = 1..n_modes."""
    out = np.empty(n_modes)
    for n in range(1, n_modes + 1):
        npi = n * math.pi
        # k_n d = n pi - delta, delta in (0, pi/2): (n pi - delta) tan(delta) = w. Solving for the
        # small offset delta keeps full relative precision when k_n d -> n pi (large n or small w).
        # Multiplying by cos(delta) removes the pole at pi/2 and keeps one sign change.
        def f(delta, npi=npi):
            return (npi - delta) * math.sin(delta) - w * math.cos(delta)

        delta = brentq(
            f, 0.0, 0.5 * math.pi, xtol=1e-300, rtol=4 * np.finfo(float).eps, maxiter=500
        )
        out[n - 1] = npi - delta
    out.setflags(write=False)
    return out


def evanescent_wavenumbers(omega, depth, n_modes: int, g: float = G) -> np.ndarray:
    """Evanescent wavenumbers k_n (rad/m), n = 1..n_modes, of ``omega^2 = -g k_n tan(k_n d)``.

    Each root is bracketed in ((n - 1/2) pi/d, n pi/d), where ``k tan(k d)`` runs monotonically
    from -inf to 0, and found by Brent's method on the offset from n pi/d. ``omega`` and ``depth``
    are scalars; the result has shape ``(n_modes,)``. The modes decay as exp(-k_n x).
    """
    omega = float(_positive("omega", omega))
    depth = float(_positive("depth", depth))
    n_modes = int(n_modes)
    if n_modes < 0:
        raise ValueError(f"n_modes must be >= 0, got {n_modes}")
    if n_modes == 0:
        return np.empty(0)
    return _evanescent_kd(omega**2 * depth / g, n_modes) / depth


def wavelength(omega, depth, g: float = G):
    """Wavelength L = 2 pi / k (m)."""
    return 2.0 * np.pi / wavenumber(omega, depth, g)


def phase_speed(omega, depth, g: float = G):
    """Phase speed c = omega / k (m/s)."""
    return np.asarray(omega, dtype=float) / wavenumber(omega, depth, g)


# --------------------------------------------------------------------------------------------
# Piston transfer function and paddle motion
# --------------------------------------------------------------------------------------------


def stroke_for_wave(height, omega, depth, g: float = G):
    """Paddle stroke S (m, peak to peak) that makes a far-field wave of height H (linear theory)."""
    kd = wavenumber(omega, depth, g) * np.asarray(depth, dtype=float)
    return np.asarray(height, dtype=float) / piston_height_to_stroke(kd)


def height_for_stroke(stroke, omega, depth, g: float = G):
    """Far-field wave height H (m) made by a paddle stroke S (linear theory)."""
    kd = wavenumber(omega, depth, g) * np.asarray(depth, dtype=float)
    return np.asarray(stroke, dtype=float) * piston_height_to_stroke(kd)


def paddle_position(t, omega, stroke):
    """Paddle position X(t) = (S/2) sin(omega t) (m): the convention of this module."""
    return 0.5 * stroke * np.sin(omega * np.asarray(t, dtype=float))


def paddle_velocity(t, omega, stroke):
    """Paddle velocity U(t) = dX/dt = (S omega / 2) cos(omega t) (m/s)."""
    return 0.5 * stroke * omega * np.cos(omega * np.asarray(t, dtype=float))


# --------------------------------------------------------------------------------------------
# Linear field (propagating mode + evanescent modes)
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class PistonModes:
    """Modal solution of the linear piston problem (see the module docstring).

    ``evanescent_coefficients`` are the B_n (m^2/s) of ``B_n cos(k_n (z + d)) exp(-k_n x)`` in the
    complex potential amplitude Phi (convention ``phi = Re(Phi exp(i omega t))``).
    """

    omega: float
    depth: float
    g: float
    stroke: float  #: S (m), peak to peak
    height: float  #: H (m) of the far-field wave
    k: float  #: propagating wavenumber (rad/m)
    evanescent_k: np.ndarray  #: k_n (rad/m), shape (N,)
    evanescent_coefficients: np.ndarray  #: B_n (m^2/s), shape (N,)

    @property
    def amplitude(self) -> float:
        """Far-field elevation amplitude a = H/2 (m)."""
        return 0.5 * self.height


def piston_modes(
    omega: float,
    depth: float,
    *,
    height: float | None = None,
    stroke: float | None = None,
    n_evanescent: int = 0,
    g: float = G,
) -> PistonModes:
    """Solve the linear piston problem for paddle ``X = (S/2) sin(omega t)``.

    Give exactly one of ``height`` (far-field H) or ``stroke`` (S); the other follows from the
    Biesel transfer function. ``n_evanescent`` local modes are included (0: far field only).
    """
    omega = float(_positive("omega", omega))
    depth = float(_positive("depth", depth))
    if (height is None) == (stroke is None):
        raise ValueError("give exactly one of height= or stroke=")
    k = wavenumber(omega, depth, g)
    m1 = float(piston_height_to_stroke(k * depth))
    if height is not None:
        height = float(height)
        if not math.isfinite(height) or height < 0:
            raise ValueError(f"height must be finite and >= 0, got {height!r}")
        stroke = height / m1
    else:
        stroke = float(stroke)
        if not math.isfinite(stroke) or stroke < 0:
            raise ValueError(f"stroke must be finite and >= 0, got {stroke!r}")
        height = stroke * m1
    kn = evanescent_wavenumbers(omega, depth, n_evanescent, g)
    u0 = 0.5 * stroke * omega
    knd = kn * depth
    bn = -4.0 * u0 * np.sin(knd) / (kn * (2.0 * knd + np.sin(2.0 * knd)))
    return PistonModes(omega, depth, g, stroke, height, k, kn, bn)


def _modes(omega, depth, height, stroke, n_evanescent, g) -> PistonModes:
    return piston_modes(omega, depth, height=height, stroke=stroke, n_evanescent=n_evanescent, g=g)


def _vertical_profiles(k, depth, z):
    """cosh(k(z+d))/cosh(kd) and sinh(k(z+d))/cosh(kd), overflow-free for large kd."""
    e_top = np.exp(k * z)
    e_bot = np.exp(-k * (z + 2.0 * depth))
    norm = 1.0 + np.exp(-2.0 * k * depth)
    return (e_top + e_bot) / norm, (e_top - e_bot) / norm


def _potential_derivatives(m: PistonModes, x, z):
    """Complex amplitudes (Phi, dPhi/dx, dPhi/dz) at broadcast (x, z)."""
    x, z = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(z, dtype=float))
    a, k, d, w = m.amplitude, m.k, m.depth, m.omega
    ch, sh = _vertical_profiles(k, d, z)
    ex = np.exp(-1j * k * x)
    c0 = 1j * m.g * a / w
    phi = c0 * ch * ex
    phi_x = -1j * k * c0 * ch * ex
    phi_z = k * c0 * sh * ex
    if m.evanescent_k.size:
        kn = m.evanescent_k
        arg = kn * (z[..., None] + d)
        decay = m.evanescent_coefficients * np.exp(-kn * x[..., None])
        cos_part = decay * np.cos(arg)
        phi = phi + cos_part.sum(axis=-1)
        phi_x = phi_x - (kn * cos_part).sum(axis=-1)
        phi_z = phi_z - (kn * decay * np.sin(arg)).sum(axis=-1)
    return phi, phi_x, phi_z


def elevation_amplitude(
    x, omega, depth, *, height=None, stroke=None, n_evanescent: int = 0, g: float = G
):
    """Complex elevation amplitude E(x) (m): ``eta(x, t) = Re(E exp(i omega t))``.

    ``E = -(i omega / g) Phi(x, 0)``; the far field is ``(H/2) exp(-i k x)``.
    """
    m = _modes(omega, depth, height, stroke, n_evanescent, g)
    phi, _, _ = _potential_derivatives(m, x, 0.0)
    return -1j * m.omega / m.g * phi


def velocity_amplitude(
    x, z, omega, depth, *, height=None, stroke=None, n_evanescent: int = 0, g: float = G
):
    """Complex velocity amplitudes (U, W) (m/s) at (x, z): ``u = Re(U exp(i omega t))``, same w."""
    m = _modes(omega, depth, height, stroke, n_evanescent, g)
    _, phi_x, phi_z = _potential_derivatives(m, x, z)
    return phi_x, phi_z


def dynamic_pressure_amplitude(
    x,
    z,
    omega,
    depth,
    *,
    height=None,
    stroke=None,
    n_evanescent: int = 0,
    g: float = G,
    rho: float = RHO,
):
    """Complex amplitude P (Pa) of the linear dynamic pressure ``p + rho g z = -rho dphi/dt``."""
    m = _modes(omega, depth, height, stroke, n_evanescent, g)
    phi, _, _ = _potential_derivatives(m, x, z)
    return -1j * m.omega * rho * phi


def _real(amplitude, omega, t):
    amplitude, t = np.broadcast_arrays(amplitude, np.asarray(t, dtype=float))
    return np.real(amplitude * np.exp(1j * omega * t))


def elevation(x, t, omega, depth, *, height=None, stroke=None, n_evanescent: int = 0, g: float = G):
    """Linear free-surface elevation eta(x, t) (m); x and t broadcast."""
    amp = elevation_amplitude(
        x, omega, depth, height=height, stroke=stroke, n_evanescent=n_evanescent, g=g
    )
    return _real(amp, omega, t)


def velocity(
    x, z, t, omega, depth, *, height=None, stroke=None, n_evanescent: int = 0, g: float = G
):
    """Linear velocity (u, w)(x, z, t) (m/s); x, z and t broadcast."""
    u, w = velocity_amplitude(
        x, z, omega, depth, height=height, stroke=stroke, n_evanescent=n_evanescent, g=g
    )
    return _real(u, omega, t), _real(w, omega, t)


def dynamic_pressure(
    x,
    z,
    t,
    omega,
    depth,
    *,
    height=None,
    stroke=None,
    n_evanescent: int = 0,
    g: float = G,
    rho: float = RHO,
):
    """Linear dynamic pressure ``p - rho g (-z) = -rho dphi/dt`` (Pa); x, z and t broadcast."""
    p = dynamic_pressure_amplitude(
        x, z, omega, depth, height=height, stroke=stroke, n_evanescent=n_evanescent, g=g, rho=rho
    )
    return _real(p, omega, t)


# --------------------------------------------------------------------------------------------
# Second order
# --------------------------------------------------------------------------------------------


def stokes_second_harmonic(amplitude, omega, depth, g: float = G):
    """Bound second-harmonic amplitude a2 (m) of a progressive wave of first-order amplitude a.

    ``a2 = (k a^2 / 4) cosh(kd) (2 + cosh 2kd) / sinh^3(kd)`` (Dean & Dalrymple 1991), so that
    ``eta = a cos(theta) + a2 cos(2 theta)``, theta = k x - omega t. Evaluated as
    ``(k a^2 / 4) 2 (1 + q)(1 + 4q + q^2) / (1 - q)^3`` with q = exp(-2kd).
    """
    k = wavenumber(omega, depth, g)
    kd = k * np.asarray(depth, dtype=float)
    q = np.exp(-2.0 * kd)
    ratio = 2.0 * (1.0 + q) * (1.0 + 4.0 * q + q * q) / (-np.expm1(-2.0 * kd)) ** 3
    return 0.25 * k * np.asarray(amplitude, dtype=float) ** 2 * ratio


def madsen_second_order_stroke(height, omega, depth, g: float = G):
    """Madsen's (1971) second-harmonic paddle amplitude o2 (m): add ``o2 sin(2 omega t)`` to X(t).

    ``o2 = (H^2 / (32 d)) (3 cosh(kd) / sinh^3(kd) - 2 / m1)``, m1 = H/S (see module docstring).
    Suppresses the free second harmonic of a first-order piston signal (to Madsen's accuracy).
    """
    depth = np.asarray(depth, dtype=float)
    kd = wavenumber(omega, depth, g) * depth
    q = np.exp(-2.0 * kd)
    cosh_over_sinh3 = 4.0 * q * (1.0 + q) / (-np.expm1(-2.0 * kd)) ** 3
    m1 = piston_height_to_stroke(kd)
    h2 = np.asarray(height, dtype=float) ** 2
    return h2 / (32.0 * depth) * (3.0 * cosh_over_sinh3 - 2.0 / m1)


def free_second_harmonic(height, omega, depth, g: float = G):
    """Signed amplitude F (m) of the free second harmonic of an uncorrected piston.

    The paddle ``X = (S/2) sin(omega t)`` making first-order height H radiates, besides the bound
    Stokes harmonic, the free wave ``F cos(k2 x - 2 omega t)`` with
    ``(2 omega)^2 = g k2 tanh(k2 d)``
    and ``F = -o2 m1(k2 d)`` (Madsen 1971; see the module docstring). F < 0 in shallow water,
    where F -> -a2: bound and free harmonics cancel at the paddle.
    """
    depth = np.asarray(depth, dtype=float)
    k2d = wavenumber(2.0 * np.asarray(omega, dtype=float), depth, g) * depth
    return -madsen_second_order_stroke(height, omega, depth, g) * piston_height_to_stroke(k2d)


def second_harmonic_amplitude(x, height, omega, depth, *, corrected: bool = False, g: float = G):
    """Complex second-harmonic elevation amplitude E2(x) (m): ``eta_2 = Re(E2 exp(2 i omega t))``.

    ``E2 = a2 exp(-2 i k x) + F exp(-i k2 x)``: bound Stokes harmonic plus, for an uncorrected
    paddle (``corrected=False``), Madsen's free harmonic; with ``corrected=True`` (paddle motion
    including ``madsen_second_order_stroke``) only the bound part remains. |E2| beats between
    |a2 - |F|| and a2 + |F| over :func:`second_harmonic_beat_length`. Far-field result: the
    second-order evanescent near field is not included.
    """
    x = np.asarray(x, dtype=float)
    k = wavenumber(omega, depth, g)
    a2 = stokes_second_harmonic(0.5 * height, omega, depth, g)
    out = a2 * np.exp(-2j * k * x)
    if not corrected:
        k2 = wavenumber(2.0 * omega, depth, g)
        out = out + free_second_harmonic(height, omega, depth, g) * np.exp(-1j * k2 * x)
    return out


def second_harmonic_beat_length(omega, depth, g: float = G):
    """Distance 2 pi / |k2 - 2k| (m) over which bound and free second harmonics beat."""
    k = wavenumber(omega, depth, g)
    k2 = wavenumber(2.0 * np.asarray(omega, dtype=float), depth, g)
    return 2.0 * np.pi / np.abs(k2 - 2.0 * k)


def ursell_number(height, omega, depth, g: float = G):
    """Ursell number ``H L^2 / d^3``; Madsen's theory needs it below ``MADSEN_URSELL_LIMIT``."""
    depth = np.asarray(depth, dtype=float)
    return np.asarray(height, dtype=float) * wavelength(omega, depth, g) ** 2 / depth**3
