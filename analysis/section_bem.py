"""Linear potential-flow sway coefficients of a symmetric floating section of any shape, by a hybrid
boundary-element / eigenfunction method in water of finite depth.

Why a second method: ``analysis.radiation.rectangle_sway_coefficients`` solves the rectangle
exactly by eigenfunction matching, but Vugts' (1968) experiments are for a semicircle, whose
wetted surface is not a coordinate line. Here the fluid next to the body is solved by a boundary
integral equation and matched to the same exterior eigenfunction expansion; the rectangle then
serves as an independent check of both (tests/test_section_bem.py).

Conventions as in ``analysis.radiation``: time factor exp(-i omega t), unit sway velocity, the
potential odd in x, so only x >= 0 is solved. The inner domain is 0 < x < X (X: the control line,
a little outside the waterline half-beam b), -h < z < 0, minus the body. Its boundary, traversed
with the fluid on the left, and the condition on each part (q = d(phi)/dn, n out of the domain):

* bottom z = -h: q = 0;
* control line x = X: q = d(phi)/dx given by the exterior solution's Dirichlet-to-Neumann map:
  phi(X, z) = sum_m A_m Z_m(z) with Z_0 = cosh k(z+h)/cosh kh, Z_m = cos k_m(z+h) and
  d(phi)/dx = sum_m kappa_m A_m Z_m, kappa_0 = i k (outgoing), kappa_m = -k_m (decaying), the A_m
  the projections of phi on the orthogonal Z_m;
* free surface z = 0, b < x < X: q = K phi, K = omega^2 / g;
* wetted body surface: q = n_x (the body's normal velocity for a unit sway velocity);
* symmetry line x = 0 under the keel: phi = 0 (q unknown).

Green's second identity with G = ln(r) / (2 pi), constant values on straight panels, collocation at
the panel midpoints: phi_i / 2 = sum_j (phi_j H_ij - q_j G_ij), with the panel integrals of G and
dG/dn in closed form. The force per unit sway velocity is F = -2 i omega rho Q with
Q = int_{body, x > 0} phi n_x^body ds, so a22 = -2 rho Re Q and b22 = -2 rho omega Im Q; the damping
is returned from the radiated energy flux too, b22 = 2 rho omega k |A_0|^2 int Z_0^2 dz, and the two
agree to the discretisation error.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .radiation import G, SwayCoefficients, exterior_mode_norms, sinh_over_cosh
from .wavemaker import evanescent_wavenumbers, wavenumber

BOTTOM, CONTROL, SURFACE, BODY, SYMMETRY = range(5)
#: panels on the wetted half-section; the others follow from the panel size this sets
DEFAULT_BODY_PANELS = 64


@dataclass(frozen=True)
class Panels:
    """Straight panels: start points, ends, the part each belongs to."""

    start: np.ndarray  # (n, 2)
    end: np.ndarray
    part: np.ndarray  # one of BOTTOM ... SYMMETRY

    @property
    def midpoint(self):
        return 0.5 * (self.start + self.end)

    @property
    def length(self):
        return np.hypot(*(self.end - self.start).T)

    @property
    def normal(self):
        """Unit normal out of the fluid domain (the boundary runs with the fluid on its left)."""
        t = (self.end - self.start) / self.length[:, None]
        return np.column_stack((t[:, 1], -t[:, 0]))


def semicircle_wetted_surface(radius: float, panels: int = DEFAULT_BODY_PANELS) -> np.ndarray:
    """Points of the wetted half-section of a semicircle, from the waterline (R, 0) to the keel (0, -R)."""
    angle = np.linspace(0.0, -0.5 * math.pi, panels + 1)
    return np.column_stack((radius * np.cos(angle), radius * np.sin(angle)))


def rectangle_wetted_surface(beam: float, draft: float, panels: int = DEFAULT_BODY_PANELS) -> np.ndarray:
    """Points of the wetted half-section of a rectangle, from the waterline (B/2, 0) down the side and
    along the bottom to the keel (0, -T); panels cluster at the bilge corner, where the velocity is
    singular."""
    b = 0.5 * beam
    n_side = max(2, int(round(panels * draft / (draft + b))))
    n_bottom = max(2, panels - n_side)
    side = draft * _clustered(n_side, towards_end=True)
    bottom = b * (1.0 - _clustered(n_bottom, towards_end=False))
    side_points = np.column_stack((np.full(n_side + 1, b), -side))
    bottom_points = np.column_stack((bottom, np.full(n_bottom + 1, -draft)))
    return np.vstack((side_points, bottom_points[1:]))


def _clustered(n: int, towards_end: bool) -> np.ndarray:
    """n intervals on [0, 1], refined (half-cosine) towards the end or the start."""
    quarter = 0.5 * math.pi * np.arange(n + 1) / n
    return np.sin(quarter) if towards_end else 1.0 - np.cos(quarter)


def _line(p, q, n):
    s = np.linspace(0.0, 1.0, n + 1)[:, None]
    return p + s * (np.asarray(q, float) - p)


def _graded(p, q, first: float, n_max: int = 400):
    """Points from p to q whose spacing grows from ``first`` by 10% a panel, but by no more than
    ``4 first`` every ten panels: the long control and symmetry lines stay fine enough for the
    evanescent modes the Dirichlet-to-Neumann map keeps (half as many as the control panels)."""
    p, q = np.asarray(p, float), np.asarray(q, float)
    length = float(np.hypot(*(q - p)))
    steps = [first]
    while sum(steps) < length and len(steps) < n_max:
        steps.append(min(steps[-1] * 1.1, 4.0 * first * (1 + len(steps) // 10)))
    s = np.concatenate(([0.0], np.cumsum(steps)))
    s = s * (length / s[-1])
    return p + (s / length)[:, None] * (q - p)


def build_panels(body: np.ndarray, depth: float, control_x: float) -> Panels:
    """The boundary of the inner domain for a wetted half-section ``body`` (waterline first, keel
    last), with panels near the body about as long as the body's own."""
    body = np.asarray(body, float)
    b, keel = float(body[0, 0]), float(body[-1, 1])
    size = float(np.mean(np.hypot(*np.diff(body, axis=0).T)))
    corner_bottom = np.array([control_x, -depth])
    pieces = []
    # graded from the surface down, then reversed to run upwards: finest at the top
    control = _graded([control_x, 0.0], corner_bottom, size)[::-1]
    surface = _line(np.array([control_x, 0.0]), [b, 0.0], max(2, int(math.ceil((control_x - b) / size))))
    symmetry = _graded([0.0, keel], [0.0, -depth], size)  # keel to bottom, finest at the keel
    bottom = _line(np.array([0.0, -depth]), corner_bottom, max(4, int(math.ceil(control_x / (2.0 * size)))))
    for points, part in ((bottom, BOTTOM), (control, CONTROL), (surface, SURFACE), (body, BODY), (symmetry, SYMMETRY)):
        pieces.append((points[:-1], points[1:], np.full(len(points) - 1, part)))
    start, end, part = (np.concatenate(x) for x in zip(*pieces))
    return Panels(start, end, part)


def influence_matrices(panels: Panels):
    """G_ij = int_j ln r ds / (2 pi) and H_ij = int_j d(ln r)/dn ds / (2 pi), r from midpoint i."""
    x = panels.midpoint
    t = (panels.end - panels.start) / panels.length[:, None]
    n = panels.normal
    rel = panels.start[None, :, :] - x[:, None, :]  # P1_j - x_i
    a = np.einsum("ijk,jk->ij", rel, t)
    d = np.einsum("ijk,jk->ij", rel, n)
    length = panels.length[None, :]
    # a panel's own midpoint is on its line exactly; for the others the rounding of d goes with the
    # coordinates, not with the panel (a tolerance of 1e-14 panel lengths missed the self term of a
    # semicircle's panels from about 160 of them on, which then gave H_ii = +-1/2)
    scale = float(np.max(np.abs(np.concatenate((panels.start, panels.end)))))
    on_line = (np.abs(d) < 1e-12 * scale) | np.eye(len(length[0]), dtype=bool)
    d_safe = np.where(on_line, 1.0, d)

    def primitive(s):
        log_term = np.where(s == 0.0, 0.0, 0.5 * s * np.log(np.where(s == 0.0, 1.0, s * s + np.where(on_line, 0.0, d * d))))
        return log_term - s + np.where(on_line, 0.0, d_safe * np.arctan(s / d_safe))

    g = (primitive(a + length) - primitive(a)) / (2.0 * math.pi)
    h = np.where(on_line, 0.0, np.arctan((a + length) / d_safe) - np.arctan(a / d_safe)) / (2.0 * math.pi)
    return g, h


def section_sway_coefficients(body: np.ndarray, depth: float, omega: float, *, rho: float = 1000.0, g: float = G, control_margin: float | None = None, modes: int | None = None) -> SwayCoefficients:
    """Sway added mass and damping of the symmetric section whose wetted half is ``body``: points
    from the waterline (b, 0), b > 0, to the keel (0, -T), in metres. ``control_margin`` (default:
    the draft) is the distance of the control line from the waterline; ``modes`` (default: half the
    control line's panels) the exterior modes, the propagating one included."""
    body = np.asarray(body, float)
    if body.ndim != 2 or body.shape[1] != 2 or len(body) < 3:
        raise ValueError("body must be an (n >= 3, 2) array of points from the waterline to the keel")
    b, keel = float(body[0, 0]), float(body[-1, 1])
    if abs(body[0, 1]) > 1e-12 or b <= 0 or abs(body[-1, 0]) > 1e-12 or keel >= 0:
        raise ValueError("body must start on the waterline at x = b > 0 and end at the keel x = 0, z < 0")
    for name, value in (("omega", omega), ("depth", depth), ("rho", rho), ("g", g)):
        if not (math.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be finite and > 0, got {value!r}")
    if -keel >= depth:
        raise ValueError(f"the section's draft ({-keel} m) must be less than the depth ({depth} m)")
    margin = -keel if control_margin is None else float(control_margin)
    panels = build_panels(body, depth, b + margin)
    part = panels.part
    n_panels = len(part)
    control = np.flatnonzero(part == CONTROL)
    # more modes than half the control panels resolve only the panels' steps (measured on the
    # rectangle: 2x the panels put b22 10-20% off at omega' = 0.5)
    n_modes = max(2, len(control) // 2) if modes is None else int(modes)

    k = float(wavenumber(omega, depth, g))
    mu = np.asarray(evanescent_wavenumbers(omega, depth, n_modes - 1, g), dtype=float)
    kappa = np.concatenate(([1j * k], -mu))
    norm = exterior_mode_norms(k, mu, depth)
    z_mid = panels.midpoint[control, 1]
    z_lo = np.minimum(panels.start[control, 1], panels.end[control, 1])
    z_hi = np.maximum(panels.start[control, 1], panels.end[control, 1])
    # cosh k(z+h) / cosh kh, written so that it cannot overflow in deep water
    propagating = np.exp(k * z_mid) * (1.0 + np.exp(-2.0 * k * (z_mid + depth))) / (1.0 + math.exp(-2.0 * k * depth))
    profile = np.vstack((propagating, np.cos(np.outer(mu, z_mid + depth))))
    integral0 = (sinh_over_cosh(k * (z_hi + depth), k * depth) - sinh_over_cosh(k * (z_lo + depth), k * depth)) / k
    integrals = np.vstack((integral0, (np.sin(np.outer(mu, z_hi + depth)) - np.sin(np.outer(mu, z_lo + depth))) / mu[:, None]))
    projection = integrals / norm[:, None]  # A = projection @ phi_control
    dtn = profile.T @ (kappa[:, None] * projection)  # q_control = dtn @ phi_control

    gm, hm = influence_matrices(panels)
    system = -hm.astype(complex)
    system[np.diag_indices(n_panels)] += 0.5
    normal = panels.normal
    rhs = np.zeros(n_panels, dtype=complex)
    K = omega * omega / g
    surface, body_idx, symmetry = (np.flatnonzero(part == p) for p in (SURFACE, BODY, SYMMETRY))
    system[:, surface] += gm[:, surface] * K
    system[:, control] += gm[:, control] @ dtn
    rhs -= gm[:, body_idx] @ normal[body_idx, 0]
    # on the symmetry line the unknown is q (phi = 0): its column is G, and no phi/2 term
    system[:, symmetry] = gm[:, symmetry]
    solution = np.linalg.solve(system, rhs)
    phi = np.where(part == SYMMETRY, 0.0, solution)

    amplitudes = projection @ phi[control]
    q = complex(np.sum(phi[body_idx] * -normal[body_idx, 0] * panels.length[body_idx]))
    added_mass = -2.0 * rho * q.real
    damping = -2.0 * rho * omega * q.imag
    damping_flux = 2.0 * rho * omega * k * abs(amplitudes[0]) ** 2 * norm[0]
    # the exterior amplitudes refer to x = X; the radiation module's refer to the waterline x = b
    # (modes that decay by more than e^-600 over the margin carry nothing there: left out)
    shift = np.concatenate(([np.exp(-1j * k * margin)], np.where(mu * margin < 600.0, np.exp(np.minimum(mu * margin, 600.0)), 0.0)))
    surface_values = np.concatenate(([1.0], np.cos(mu * depth)))
    return SwayCoefficients(float(omega), added_mass, damping, damping_flux, np.concatenate(([k], mu)), amplitudes * shift, surface_values)
