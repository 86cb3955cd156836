"""Incompressible SPH by projection: kernels for the predictor, the pressure Poisson equation (PPE)
and the corrector. Plain numba functions and sparse assembly on arrays; the step is orchestrated
in ``integrators.IsphIntegrator``.

Projection (Cummins & Rudman 1999; Lind et al. 2012), density constant rho0, volumes V = m/rho0,
all operators evaluated at r^n:

1. u* = u^n + dt (nu lap u + g)                       (laminar term, Morris et al. 1997)
2. lap(p)_i = (rho0/dt) div(u*)_i                      (divergence-free source)
   div(u*)_i = tr(S_i L_i), S_i = sum_j V_j (u*_j - u*_i) (x) grad_i W_ij, walls at their
   prescribed velocity (``isph.consistent_operators``; the plain sum tr S_i sees only the fluid
   side of a truncated support: 59% of a linear field's divergence in the top row of a lattice).
   The divergence's L fades in from det M = ``isph.divergence_min_determinant`` (0.5) to 0.8,
   where the gradient's is used down to 0.1: one row under a flat surface det M = 0.85, while a
   jet particle the surface detector misses can have 0.1 and an L that multiplies its
   divergence tenfold (with one L for both, the dam break's impact gained 18% of the energy the
   column can release and a particle left the box)
3. u^{n+1} = u* - (dt/rho0) G_i p,  G_i p = L_i sum_j V_j (p_j - p_i) grad_i W_ij
   (renormalised, exact for linear p)
4. r^{n+1} = r^n + dt u^{n+1} (symplectic Euler), then shifting and collision control.

Rows of the PPE (``assemble_ppe`` says why each is what it is):
* fluid particle whose support reaches a wall: (D G p)_i, the divergence of the correction;
* other fluid particle: the Shao & Lo (2003) Laplacian with a first-derivative correction,
  each row scaled to be exact for |r - r_i|^2 (with ``isph.consistent_operators``: on the
  lattice the plain row has 0.967 of it in the bulk and 0.909 one row under the surface);
* free-surface fluid particle (arc method): Dirichlet, p = rho0 g n_z dx/2, the hydrostatic
  pressure half a spacing below the surface along the normal n (the edge of the particle's
  cell, where the wave gauge puts the surface too); its column moves to the right-hand side;
* dummy (wall) particle: p_w - sum_f w_wf p_f = sum_f w_wf rho0 (g - a_w) . (r_w - r_f), with
  w_wf = W_wf / sum_f W_wf over fluid neighbours (Wendland weights, positive on the whole
  support): the pressure the fluid's momentum equation implies at the dummy (Adami et al.
  2012). A dummy particle without fluid neighbours gets p = 0.

The matrix is not symmetric; it is solved by BiCGSTAB preconditioned by smoothed-aggregation AMG
(pyamg), warm-started from the previous pressure.
"""

import math

import numba
import numpy as np
from scipy import sparse

from .kernels import kernel_gradient_factor, kernel_value
from .walls import extrapolation_pair
from .particles import FLUID

FASTMATH = {"reassoc", "contract"}
#: the CSR fills decide again which pairs are inside 2h, and must decide as their row counts did
#: (compiled without fastmath): with "contract" LLVM fuses dx*dx + dz*dz into a multiply-add,
#: whose rounding differs, so a pair within an ulp of 2h was counted and not filled, or the
#: reverse, leaving garbage entries or writing into the next row
FILL_FASTMATH = {"reassoc"}



@numba.njit(cache=True, parallel=True, fastmath=FASTMATH)
def predict_velocity(x, z, u, w, volume, kind, start, index, kernel, h, nu, gravity, dt, us, ws):
    """u* = u + dt (nu lap u + g) for fluid particles; boundary particles keep their velocity."""
    support2 = 4.0 * h * h
    eta2 = 0.01 * h * h
    for i in numba.prange(x.shape[0]):
        if kind[i] != FLUID:
            us[i] = u[i]
            ws[i] = w[i]
            continue
        lu = 0.0
        lw = 0.0
        if nu > 0.0:
            for k in range(start[i], start[i + 1]):
                j = index[k]
                dx = x[i] - x[j]
                dz = z[i] - z[j]
                r2 = dx * dx + dz * dz
                if r2 >= support2:
                    continue
                c = 2.0 * volume[j] * kernel_gradient_factor(kernel, math.sqrt(r2), h) * r2 / (r2 + eta2)
                lu += c * (u[i] - u[j])
                lw += c * (w[i] - w[j])
        us[i] = u[i] + dt * nu * lu
        ws[i] = w[i] + dt * (nu * lw - gravity)


@numba.njit(cache=True, parallel=True, fastmath=FASTMATH)
def velocity_divergence(x, z, us, ws, volume, kind, start, index, kernel, h, lxx, lxz, lzz, div):
    """tr(S_i L_i), S_i = sum_j V_j (u_j - u_i) (x) grad_i W_ij: with the renormalisation L_i, the
    divergence of the velocity gradient that L_i makes exact for a linear field; with L = I the
    plain sum, which sees only the part of the support inside the fluid."""
    support2 = 4.0 * h * h
    for i in numba.prange(x.shape[0]):
        sxx = 0.0
        sxz = 0.0
        szx = 0.0
        szz = 0.0
        if kind[i] == FLUID:
            for k in range(start[i], start[i + 1]):
                j = index[k]
                dx = x[i] - x[j]
                dz = z[i] - z[j]
                r2 = dx * dx + dz * dz
                if r2 >= support2:
                    continue
                f = volume[j] * kernel_gradient_factor(kernel, math.sqrt(r2), h)
                du = us[j] - us[i]
                dw = ws[j] - ws[i]
                sxx += f * du * dx
                sxz += f * du * dz
                szx += f * dw * dx
                szz += f * dw * dz
        div[i] = lxx[i] * sxx + lxz[i] * (sxz + szx) + lzz[i] * szz


@numba.njit(cache=True, parallel=True, fastmath=FASTMATH)
def summation_density(x, z, mass, kind, start, index, kernel, h, rho):
    """rho_i = sum_j m_j W_ij over all particles (itself included): the density-invariant measure."""
    support2 = 4.0 * h * h
    w0 = kernel_value(kernel, 0.0, h)
    for i in numba.prange(x.shape[0]):
        acc = mass[i] * w0
        for k in range(start[i], start[i + 1]):
            j = index[k]
            dx = x[i] - x[j]
            dz = z[i] - z[j]
            r2 = dx * dx + dz * dz
            if r2 < support2:
                acc += mass[j] * kernel_value(kernel, math.sqrt(r2), h)
        rho[i] = acc


@numba.njit(cache=True, parallel=True)
def _support_counts(x, z, kind, start, index, h):
    """Entries of each fluid row (itself and its neighbours within 2h); 0 for wall rows."""
    n = x.shape[0]
    support2 = 4.0 * h * h
    counts = np.zeros(n, dtype=np.int64)
    for i in numba.prange(n):
        if kind[i] != FLUID:
            continue
        c = 1
        for k in range(start[i], start[i + 1]):
            j = index[k]
            dx = x[i] - x[j]
            dz = z[i] - z[j]
            if dx * dx + dz * dz < support2:
                c += 1
        counts[i] = c
    return counts


def _check_filled(what: str, counts, filled) -> None:
    """The entries a fill kernel found per row must be those its counts reserved."""
    if not np.array_equal(counts, filled):
        bad = int(np.flatnonzero(counts != filled)[0])
        raise RuntimeError(f"{what} rows: row {bad} was counted with {int(counts[bad])} entries and filled with {int(filled[bad])} (the pair tests of the count and the fill disagree)")


def _indptr(counts):
    indptr = np.zeros(counts.shape[0] + 1, dtype=np.int64)
    np.cumsum(counts, out=indptr[1:])
    return indptr


@numba.njit(cache=True, parallel=True, fastmath=FILL_FASTMATH)
def _fill_gradient(x, z, volume, kind, start, index, kernel, h, lxx, lxz, lzz, indptr, indices, gx, gz, filled):
    support2 = 4.0 * h * h
    for i in numba.prange(x.shape[0]):
        if kind[i] != FLUID:
            continue
        row = indptr[i]
        indices[row] = i
        sx = 0.0
        sz = 0.0
        m = row + 1
        for k in range(start[i], start[i + 1]):
            j = index[k]
            dx = x[i] - x[j]
            dz = z[i] - z[j]
            r2 = dx * dx + dz * dz
            if r2 >= support2:
                continue
            if m == indptr[i + 1]:  # more than counted: never write into the next row
                m += 1
                break
            c = volume[j] * kernel_gradient_factor(kernel, math.sqrt(r2), h)
            cx = lxx[i] * c * dx + lxz[i] * c * dz
            cz = lxz[i] * c * dx + lzz[i] * c * dz
            indices[m] = j
            gx[m] = cx
            gz[m] = cz
            sx += cx
            sz += cz
            m += 1
        gx[row] = -sx
        gz[row] = -sz
        filled[i] = m - row


def gradient_operator(x, z, volume, kind, start, index, kernel, h, lxx, lxz, lzz):
    """Sparse (Gx, Gz) with (Gx p)_i = [L_i sum_j V_j (p_j - p_i) grad_i W_ij]_x on fluid rows.

    Wall rows are empty: walls are not corrected, their velocity is prescribed.
    """
    counts = _support_counts(x, z, kind, start, index, h)
    indptr = _indptr(counts)
    indices = np.empty(indptr[-1], dtype=np.int32)
    gx = np.empty(indptr[-1])
    gz = np.empty(indptr[-1])
    filled = np.zeros_like(counts)
    _fill_gradient(x, z, volume, kind, start, index, kernel, h, lxx, lxz, lzz, indptr, indices, gx, gz, filled)
    _check_filled("gradient", counts, filled)
    n = x.shape[0]
    return sparse.csr_matrix((gx, indices, indptr), shape=(n, n)), sparse.csr_matrix((gz, indices, indptr), shape=(n, n))


def divergence_operator(x, z, volume, kind, start, index, kernel, h):
    """Sparse (Dx, Dz): (Dx a + Dz b)_i = sum_j V_j ((a_j - a_i), (b_j - b_i)) . grad_i W_ij on fluid
    rows, for a vector field (a, b) that vanishes on wall particles (their columns carry zero)."""
    ones = np.ones(x.shape[0])
    zeros = np.zeros(x.shape[0])
    # the same stencil with L = I, signs flipped: sum_j V_j (a_j - a_i) F r_ij, r_ij = r_i - r_j
    return fluid_columns(gradient_operator(x, z, volume, kind, start, index, kernel, h, ones, zeros, ones), kind)


def fluid_columns(operators, kind):
    """The operators with the wall particles' columns zeroed (a field that vanishes on walls).
    Applied to the renormalised gradient (Gx, Gz) this is the renormalised divergence tr(S L) of
    ``velocity_divergence``."""
    fluid = (kind == FLUID).astype(np.float64)
    return tuple(scale_columns(op, fluid) for op in operators)


def scale_rows(matrix, factors):
    """diag(factors) @ matrix for a CSR matrix, rows with a zero factor dropped from the storage
    (scipy's general sparse product costs a matrix-matrix multiplication here)."""
    out = matrix.copy()
    out.data *= np.repeat(factors, np.diff(out.indptr))
    out.eliminate_zeros()
    return out


def scale_columns(matrix, factors):
    """matrix @ diag(factors) for a CSR matrix."""
    out = matrix.copy()
    out.data *= factors[out.indices]
    out.eliminate_zeros()
    return out


@numba.njit(cache=True, parallel=True)
def _wall_counts(x, z, kind, start, index, h):
    n = x.shape[0]
    support2 = 4.0 * h * h
    counts = np.zeros(n, dtype=np.int64)
    for i in numba.prange(n):
        if kind[i] == FLUID:
            continue
        c = 1
        for k in range(start[i], start[i + 1]):
            j = index[k]
            if kind[j] != FLUID:
                continue
            dx = x[i] - x[j]
            dz = z[i] - z[j]
            if dx * dx + dz * dz < support2:
                c += 1
        counts[i] = c
    return counts


@numba.njit(cache=True, parallel=True, fastmath=FILL_FASTMATH)
def _fill_wall_rows(x, z, kind, start, index, kernel, h, rho0, gravity, wall_ax, wall_az, indptr, indices, data, rhs, filled):
    support2 = 4.0 * h * h
    for i in numba.prange(x.shape[0]):
        if kind[i] == FLUID:
            continue
        row = indptr[i]
        indices[row] = i
        data[row] = 1.0
        sw = 0.0
        b = 0.0
        m = row + 1
        for k in range(start[i], start[i + 1]):
            j = index[k]
            if kind[j] != FLUID:
                continue
            dx = x[i] - x[j]
            dz = z[i] - z[j]
            r2 = dx * dx + dz * dz
            if r2 >= support2:
                continue
            if m == indptr[i + 1]:  # more than counted: never write into the next row
                m += 1
                break
            wv, hydro = extrapolation_pair(dx, dz, r2, h, rho0, wall_ax[i], wall_az[i], gravity)
            sw += wv
            b += wv * hydro
            indices[m] = j
            data[m] = -wv
            m += 1
        filled[i] = m - row
        if m > indptr[i + 1]:
            continue
        if sw > 0.0:
            for kk in range(row + 1, m):
                data[kk] /= sw
            rhs[i] = b / sw
        else:
            rhs[i] = 0.0


def wall_rows(x, z, kind, start, index, kernel, h, rho0, gravity, wall_ax, wall_az):
    """Rows p_w - sum_f w_wf p_f = b_w of the dummy particles (module docstring) and their b."""
    counts = _wall_counts(x, z, kind, start, index, h)
    indptr = _indptr(counts)
    indices = np.empty(indptr[-1], dtype=np.int32)
    data = np.empty(indptr[-1])
    rhs = np.zeros(x.shape[0])
    filled = np.zeros_like(counts)
    _fill_wall_rows(x, z, kind, start, index, kernel, h, rho0, gravity, wall_ax, wall_az, indptr, indices, data, rhs, filled)
    _check_filled("wall", counts, filled)
    n = x.shape[0]
    return sparse.csr_matrix((data, indices, indptr), shape=(n, n)), rhs


@numba.njit(cache=True, parallel=True, fastmath=FILL_FASTMATH)
def _fill_laplacian(x, z, volume, kind, start, index, kernel, h, indptr, indices, data, filled):
    support2 = 4.0 * h * h
    eta2 = 0.01 * h * h
    for i in numba.prange(x.shape[0]):
        if kind[i] != FLUID:
            continue
        row = indptr[i]
        indices[row] = i
        diag = 0.0
        m = row + 1
        for k in range(start[i], start[i + 1]):
            j = index[k]
            dx = x[i] - x[j]
            dz = z[i] - z[j]
            r2 = dx * dx + dz * dz
            if r2 >= support2:
                continue
            if m == indptr[i + 1]:  # more than counted: never write into the next row
                m += 1
                break
            c = 2.0 * volume[j] * kernel_gradient_factor(kernel, math.sqrt(r2), h) * r2 / (r2 + eta2)
            indices[m] = j
            data[m] = c  # lap p_i = sum_j c (p_i - p_j) with c < 0
            diag -= c
            m += 1
        data[row] = diag
        filled[i] = m - row


def laplacian_operator(x, z, volume, kind, start, index, kernel, h):
    """Sparse Shao & Lo Laplacian on fluid rows: (Lap p)_i = sum_j V_j 2 F r^2/(r^2+eta^2) (p_i - p_j)."""
    counts = _support_counts(x, z, kind, start, index, h)
    indptr = _indptr(counts)
    indices = np.empty(indptr[-1], dtype=np.int32)
    data = np.empty(indptr[-1])
    filled = np.zeros_like(counts)
    _fill_laplacian(x, z, volume, kind, start, index, kernel, h, indptr, indices, data, filled)
    _check_filled("Laplacian", counts, filled)
    n = x.shape[0]
    return -sparse.csr_matrix((data, indices, indptr), shape=(n, n))


@numba.njit(cache=True, parallel=True)
def wall_band(x, z, kind, start, index, h):
    """Fluid particles whose kernel support reaches a wall (dummy) particle."""
    support2 = 4.0 * h * h
    band = np.zeros(x.shape[0], dtype=np.bool_)
    for i in numba.prange(x.shape[0]):
        if kind[i] != FLUID:
            continue
        for k in range(start[i], start[i + 1]):
            j = index[k]
            if kind[j] == FLUID:
                continue
            dx = x[i] - x[j]
            dz = z[i] - z[j]
            if dx * dx + dz * dz < support2:
                band[i] = True
                break
    return band


@numba.njit(cache=True, parallel=True)
def surface_band(x, z, kind, surface, start, index, h):
    """Fluid particles that are, or have within 2h, a free-surface particle."""
    support2 = 4.0 * h * h
    band = np.zeros(x.shape[0], dtype=np.bool_)
    for i in numba.prange(x.shape[0]):
        if kind[i] != FLUID:
            continue
        if surface[i]:
            band[i] = True
            continue
        for k in range(start[i], start[i + 1]):
            j = index[k]
            if kind[j] != FLUID or not surface[j]:
                continue
            dx = x[i] - x[j]
            dz = z[i] - z[j]
            if dx * dx + dz * dz < support2:
                band[i] = True
                break
    return band


@numba.njit(cache=True, parallel=True, fastmath=FASTMATH)
def laplacian_first_moment(x, z, volume, kind, start, index, kernel, h, bx, bz):
    """b_i = sum_j c_ij r_ij with the Shao & Lo weights c_ij: zero in a full, symmetric support."""
    support2 = 4.0 * h * h
    eta2 = 0.01 * h * h
    for i in numba.prange(x.shape[0]):
        sx = 0.0
        sz = 0.0
        if kind[i] == FLUID:
            for k in range(start[i], start[i + 1]):
                j = index[k]
                dx = x[i] - x[j]
                dz = z[i] - z[j]
                r2 = dx * dx + dz * dz
                if r2 >= support2:
                    continue
                c = 2.0 * volume[j] * kernel_gradient_factor(kernel, math.sqrt(r2), h) * r2 / (r2 + eta2)
                sx += c * dx
                sz += c * dz
        bx[i] = sx
        bz[i] = sz


#: share of the corrected narrow Laplacian in rows that reach both a wall and the free surface
#: (tank corners, a surge tongue on the floor). With pure D G rows there, odd-even pressure modes
#: grew until the dam break failed (t = 0.18 s); the narrow rows count the wall twice and feed
#: energy into sloshing. Measured on the standing wave (peak kinetic energy after 2.5 periods):
#: share 0: +0.5%, but the dam break fails; 0.05: +5.5%; 0.15: +6.7%; 0.3: +8%, dam break stable
#: through the impact on the far wall. The period is unaffected (-0.17% to -0.29%). A compromise
#: to revisit, not a converged answer.
CORNER_NARROW_SHARE = 0.3

#: weight eps of the time-lagged stabilisation of the other wall rows: D G p + eps (N - D G)
#: (p - p_prev) = source, N the narrow rows, p_prev the last step's pressure. D G is blind to
#: odd-even modes, and next to a wall the fluid columns can drift into an arrangement where the
#: system is nearly singular: measured on a wave tank (d/dx = 20, kd = 1), in still water at the
#: end wall, the exact solution of the assembled system was a checkerboard of +-2.2e5 Pa (45 x
#: hydrostatic) in the last two columns, which blew particles through the wall within a step.
#: N penalises the mode; the lag makes the term vanish for a steady pressure, where a plain
#: blend (1 - eps) D G + eps N, which counts the wall twice, costs 1.5% of the hydrostatic
#: pressure at eps = 0.02 and 7% at 0.1. The default of ``isph.wall_stabilisation``: next to the
#: staircase of a moving body the mode grows at it (README, "Vugts' semicircle").
WALL_STABILISATION = 0.05

#: with ``isph.consistent_operators``, a narrow Laplacian row whose quadratic moment is below this
#: share of the exact one keeps its plain scale: as the renormalisation skips a near-singular L,
#: a support that truncated (a splash particle) is not worth amplifying
MIN_QUADRATIC_MOMENT = 0.3


def composed_row_weight(x, z, kind, surface, start, index, h):
    """Weight of D G in each fluid row: 1 near a wall, 1 - CORNER_NARROW_SHARE near a wall and
    the surface, 0 elsewhere (the rest of the row is the corrected narrow Laplacian)."""
    near_wall = wall_band(x, z, kind, start, index, h)
    near_surface = surface_band(x, z, kind, surface, start, index, h)
    return np.where(near_wall, np.where(near_surface, 1.0 - CORNER_NARROW_SHARE, 1.0), 0.0)


def quadratic_row_scale(matrix, x, z):
    """Per row i of the CSR ``matrix``, 4 / sum_j A_ij |r_j - r_i|^2: the factor that makes a Laplacian row exact for
    the isotropic quadratic |r - r_i|^2 (whose Laplacian is 4 in 2D). 1 where that sum is below
    ``MIN_QUADRATIC_MOMENT`` of its exact value (a support too truncated to be corrected)."""
    a = matrix
    rows = np.repeat(np.arange(a.shape[0]), np.diff(a.indptr))
    moment = np.bincount(rows, a.data * ((x[a.indices] - x[rows]) ** 2 + (z[a.indices] - z[rows]) ** 2), minlength=a.shape[0]) / 4.0
    usable = moment > MIN_QUADRATIC_MOMENT
    return np.where(usable, 1.0 / np.where(usable, moment, 1.0), 1.0)


def assemble_ppe(x, z, volume, kind, surface, surface_pressure, start, index, kernel, h, rho0, dt, div, gravity, wall_ax, wall_az, lxx, lxz, lzz, density_source=None, first_derivative_correction=True, previous_pressure=None, consistent_operators=False, divergence_l=None, wall_stabilisation=WALL_STABILISATION):
    """The PPE matrix (CSR) and right-hand side (module docstring).

    * Fluid rows whose support reaches a wall: the composition D G of the divergence and the
      renormalised gradient that corrects the velocity, so that the wall enters once, through the
      source and the dummies' rows, and the corrected velocity is discretely divergence-free
      (blended with the rows below where the free surface is within reach as well:
      ``composed_row_weight``).
    * Other fluid rows: the Shao & Lo Laplacian with the first-derivative correction of Schwaiger
      (2008) / Fatehi & Manzari (2011), sum_j c_ij [(p_i - p_j) - r_ij . grad p_i] with
      grad p_i = G_i p: exact for linear p even where the free surface cuts the support (the plain
      form is not, and lifts the surface), with the narrow stencil of the neighbours of i (the
      wide D G stencil admits odd-even pressure modes that grew unstable near the surface).
    Without ``first_derivative_correction`` the other rows are the plain Shao & Lo Laplacian, an
    M-matrix row that cannot make the system singular (the corrected rows can, in disordered
    arrangements: the integrator falls back to the plain rows when a solve fails).
    With ``previous_pressure`` (the last step's), the wall rows that are not also near the
    surface carry the time-lagged stabilisation of weight ``wall_stabilisation`` (the scene's
    ``isph.wall_stabilisation``) against D G's odd-even modes.
    With ``consistent_operators`` the D of the D G rows is the renormalised divergence (as ``div``
    must then be) and each narrow row is scaled by ``quadratic_row_scale``: divergence and
    gradient exact for linear fields, the Laplacian for |r - r_i|^2, up to the free surface. The
    divergence's renormalisation is ``divergence_l`` (the L of the velocity divergence ``div``,
    which may accept fewer particles than the gradient's: ``isph.divergence_min_determinant``),
    or the gradient's L where it is None.
    ``div`` is the discrete divergence of u* (walls at their own velocity); ``surface_pressure``
    the Dirichlet values of the free-surface particles; ``density_source``, if given, replaces the
    right-hand side of the rows it is finite on (the blended density-invariant source).
    """
    gx, gz = gradient_operator(x, z, volume, kind, start, index, kernel, h, lxx, lxz, lzz)
    fluid = kind == FLUID
    on_surface = fluid & (surface != 0)
    interior = fluid & ~on_surface
    weight = composed_row_weight(x, z, kind, surface, start, index, h) * interior
    eps = wall_stabilisation if previous_pressure is not None else 0.0
    stabilised = weight == 1.0  # the pure D G rows
    weight = weight - eps * stabilised
    if consistent_operators:
        # only the rows that carry D G use D; where the divergence's L is the gradient's on all of
        # them (the usual case: wall rows have full supports), D is G's own rows and needs no
        # assembly of its own
        rows = weight != 0.0
        same_l = divergence_l is None or all(np.array_equal(mine[rows], gradients[rows]) for mine, gradients in zip(divergence_l, (lxx, lxz, lzz)))
        divergence_gradient = (gx, gz) if same_l else gradient_operator(x, z, volume, kind, start, index, kernel, h, *divergence_l)
        dx_op, dz_op = fluid_columns(divergence_gradient, kind)
    else:
        dx_op, dz_op = divergence_operator(x, z, volume, kind, start, index, kernel, h)
    # only the rows near walls carry D G: weight the divergence's rows first, so the products
    # cost those rows alone
    composed = scale_rows(dx_op, weight) @ gx + scale_rows(dz_op, weight) @ gz
    bx, bz = np.empty(x.shape[0]), np.empty(x.shape[0])
    laplacian_first_moment(x, z, volume, kind, start, index, kernel, h, bx, bz)
    corrected = laplacian_operator(x, z, volume, kind, start, index, kernel, h)
    if first_derivative_correction:
        corrected = corrected - scale_rows(gx, bx) - scale_rows(gz, bz)
    corrected = corrected.tocsr()
    if consistent_operators:
        corrected = scale_rows(corrected, quadratic_row_scale(corrected, x, z))
    narrow = scale_rows(corrected, (1.0 - weight) * interior)
    walls, wall_rhs = wall_rows(x, z, kind, start, index, kernel, h, rho0, gravity, wall_ax, wall_az)
    unknown_rows = (composed + narrow + walls).tocsr()
    known = np.where(on_surface, surface_pressure, 0.0)
    source = rho0 / dt * div
    if density_source is not None:
        source = np.where(np.isfinite(density_source), density_source, source)
    rhs = np.where(interior, source, 0.0) + np.where(fluid, 0.0, wall_rhs) - unknown_rows @ known
    if eps > 0.0:
        # the lagged half of the stabilisation: eps (N - D G) p_prev on the stabilised wall rows
        lagged = corrected @ previous_pressure - (dx_op @ (gx @ previous_pressure) + dz_op @ (gz @ previous_pressure))
        rhs += np.where(stabilised, eps * lagged, 0.0)
    rhs[on_surface] = known[on_surface]
    matrix = scale_columns(unknown_rows, (~on_surface).astype(np.float64)) + sparse.diags(on_surface.astype(np.float64))
    return matrix.tocsr(), rhs


def floor_fluid_pressure(solution, matrix, rhs, kind, floor):
    """Raise the fluid pressures of a PPE solution that lie below ``floor`` to it, in place, so
    that where the flow asks for tension the particles separate instead of being pulled; then
    re-evaluate the dummies' rows on the raised fluid pressure (each dummy row is the
    extrapolation of its fluid neighbours' pressure and references no other dummy, so one pass
    satisfies it again). The dummies are not floored themselves: above the waterline their
    extrapolated pressure is negative by the hydrostatic head, and must stay so. Returns the
    number of fluid particles raised."""
    fluid = kind == FLUID
    low = fluid & (solution < floor)
    count = int(low.sum())
    if count:
        solution[low] = floor
        walls = ~fluid
        solution[walls] += (rhs - matrix @ solution)[walls] / matrix.diagonal()[walls]
    return count


@numba.njit(cache=True, parallel=True, fastmath=FASTMATH)
def correct_velocity(x, z, p, volume, kind, start, index, kernel, h, rho0, dt, lxx, lxz, lzz, us, ws, u, w, ax, az, u_old, w_old):
    """u^{n+1} = u* - dt/rho0 L grad p (fluid); also the step's acceleration (u^{n+1} - u^n)/dt."""
    support2 = 4.0 * h * h
    for i in numba.prange(x.shape[0]):
        if kind[i] != FLUID:
            ax[i] = 0.0
            az[i] = 0.0
            continue
        gx = 0.0
        gz = 0.0
        for k in range(start[i], start[i + 1]):
            j = index[k]
            dx = x[i] - x[j]
            dz = z[i] - z[j]
            r2 = dx * dx + dz * dz
            if r2 >= support2:
                continue
            c = volume[j] * (p[j] - p[i]) * kernel_gradient_factor(kernel, math.sqrt(r2), h)
            gx += c * dx
            gz += c * dz
        px = lxx[i] * gx + lxz[i] * gz
        pz = lxz[i] * gx + lzz[i] * gz
        u[i] = us[i] - dt / rho0 * px
        w[i] = ws[i] - dt / rho0 * pz
        ax[i] = (u[i] - u_old[i]) / dt
        az[i] = (w[i] - w_old[i]) / dt


@numba.njit(cache=True, parallel=True)
def advect(x, z, u, w, kind, dt):
    """r^{n+1} = r^n + dt u^{n+1} for fluid particles.

    With the pressure evaluated at r^n this is the symplectic Euler step, whose amplification for
    an oscillator has determinant 1. Averaging (u^n + u^{n+1})/2 instead makes the determinant
    1 + (omega dt)^2 / 2: measured on the standing wave, the amplitude then grew 9% per period.
    """
    for i in numba.prange(x.shape[0]):
        if kind[i] == FLUID:
            x[i] += dt * u[i]
            z[i] += dt * w[i]


@numba.njit(cache=True, parallel=True)
def collision_control(x, z, u, w, mass, kind, start, index, distance, restitution, du, dw):
    """Lee et al. (2011): fluid pairs closer than ``distance`` and approaching exchange momentum
    along their line of centres as in a collision with the given restitution coefficient.

    Each particle sums the velocity changes of its own collisions (race-free); against a boundary
    particle (infinite mass) the fluid particle takes the whole exchange.
    """
    d2max = distance * distance
    for i in numba.prange(x.shape[0]):
        du[i] = 0.0
        dw[i] = 0.0
        if kind[i] != FLUID:
            continue
        for k in range(start[i], start[i + 1]):
            j = index[k]
            dx = x[i] - x[j]
            dz = z[i] - z[j]
            r2 = dx * dx + dz * dz
            if r2 >= d2max or r2 == 0.0:
                continue
            r = math.sqrt(r2)
            vn = ((u[i] - u[j]) * dx + (w[i] - w[j]) * dz) / r
            if vn >= 0.0:
                continue  # separating
            share = 1.0 if kind[j] != FLUID else mass[j] / (mass[i] + mass[j])
            dv = -(1.0 + restitution) * share * vn
            du[i] += dv * dx / r
            dw[i] += dv * dz / r
    for i in numba.prange(x.shape[0]):
        u[i] += du[i]
        w[i] += dw[i]
