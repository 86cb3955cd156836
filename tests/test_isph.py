"""ISPH: the pressure Poisson system, and the physics of the three foundation scenes."""

import json
import math

import numpy as np
import pytest
import xarray as xr

from analysis.oscillation import fit_damped_oscillation
from solver import isph
from solver.cli import main
from solver.free_surface import arc_free_surface
from solver.kernels import QUARTIC, WENDLAND_C2, kernel_gradient_factor, kernel_value
from solver.neighbours import cell_sort, neighbour_list
from solver.particles import BOUNDARY, FLUID
from solver.renormalisation import renormalisation_matrices

G, RHO = 9.81, 1000.0


def tiny_tank(dx=0.1, rows=6):
    """4 x 6 fluid lattice on a 3-layer floor with 3-layer side walls (24 + 66 particles)."""
    depth = rows * dx
    fx, fz = np.meshgrid((np.arange(4) + 0.5) * dx, -(np.arange(rows) + 0.5) * dx, indexing="ij")
    x, z, kind = [fx.ravel()], [fz.ravel()], [np.full(fx.size, FLUID)]
    for k in range(3):
        bx = (np.arange(-3, 7) + 0.5) * dx
        x.append(bx); z.append(np.full(bx.size, -depth - (k + 0.5) * dx)); kind.append(np.full(bx.size, BOUNDARY))
        for side in (-(k + 0.5) * dx, 0.4 + (k + 0.5) * dx):
            bz = -(np.arange(rows) + 0.5) * dx
            x.append(np.full(rows, side)); z.append(bz); kind.append(np.full(rows, BOUNDARY))
    x, z, kind = np.concatenate(x), np.concatenate(z), np.concatenate(kind).astype(np.int8)
    h = 1.3 * dx
    order, cell_start = cell_sort(x, z, 2 * h)
    x, z, kind = x[order], z[order], kind[order]
    start, index = neighbour_list(x, z, cell_start, 2 * h)
    return x, z, kind, start, index, h, dx


def hand_built_ppe(x, z, kind, surface, p_surface, h, dx, dt, div, L, consistent_operators=False):
    """The PPE written out pair by pair with dense matrices (independent of the sparse code)."""
    n = x.shape[0]
    V = dx * dx
    fluid = kind == FLUID
    pairs = [(i, j) for i in range(n) for j in range(n) if i != j and math.hypot(x[i] - x[j], z[i] - z[j]) < 2 * h]
    F = {(i, j): kernel_gradient_factor(QUARTIC, math.hypot(x[i] - x[j], z[i] - z[j]), h) for i, j in pairs}
    Gx, Gz, Dx, Dz, Lap = (np.zeros((n, n)) for _ in range(5))
    b = np.zeros((n, 2))
    for i, j in pairs:
        if not fluid[i]:
            continue
        rx, rz = x[i] - x[j], z[i] - z[j]
        gx, gz = L[i] @ np.array([V * F[i, j] * rx, V * F[i, j] * rz])
        Gx[i, j] += gx; Gx[i, i] -= gx; Gz[i, j] += gz; Gz[i, i] -= gz
        if fluid[j]:
            Dx[i, j] += V * F[i, j] * rx; Dz[i, j] += V * F[i, j] * rz
        Dx[i, i] -= V * F[i, j] * rx; Dz[i, i] -= V * F[i, j] * rz
        c = 2 * V * F[i, j] * (rx * rx + rz * rz) / (rx * rx + rz * rz + 0.01 * h * h)
        Lap[i, i] += c; Lap[i, j] -= c
        b[i] += c * np.array([rx, rz])
    near_surface = np.array([fluid[i] and (surface[i] or any(fluid[j] and surface[j] for (a, j) in pairs if a == i)) for i in range(n)])
    near_wall = np.array([fluid[i] and any(not fluid[j] for (a, j) in pairs if a == i) for i in range(n)])
    weight = np.where(near_wall, np.where(near_surface, 1.0 - isph.CORNER_NARROW_SHARE, 1.0), 0.0)
    if consistent_operators:  # tr(S L): row i of (Dx, Dz) mixed by L_i
        Dx, Dz = L[:, 0, 0, None] * Dx + L[:, 0, 1, None] * Dz, L[:, 0, 1, None] * Dx + L[:, 1, 1, None] * Dz
    A = np.zeros((n, n))
    rhs = np.zeros(n)
    composed = Dx @ Gx + Dz @ Gz
    corrected = Lap - b[:, :1] * Gx - b[:, 1:] * Gz
    if consistent_operators:  # each row exact for |r - r_i|^2, whose Laplacian is 4
        r2 = (x[None, :] - x[:, None]) ** 2 + (z[None, :] - z[:, None]) ** 2
        moment = (corrected * r2).sum(axis=1) / 4.0
        corrected = corrected / np.where(moment > isph.MIN_QUADRATIC_MOMENT, moment, 1.0)[:, None]
    for i in range(n):
        if fluid[i] and surface[i]:
            A[i, i] = 1.0
            rhs[i] = p_surface[i]
        elif fluid[i]:
            A[i] = weight[i] * composed[i] + (1.0 - weight[i]) * corrected[i]
            rhs[i] = RHO / dt * div[i]
        else:
            nb = [j for (a, j) in pairs if a == i and fluid[j]]
            w = np.array([kernel_value(WENDLAND_C2, math.hypot(x[i] - x[j], z[i] - z[j]), h) for j in nb])
            A[i, i] = 1.0
            if nb:
                A[i, nb] -= w / w.sum()
                rhs[i] = sum(wk * RHO * (-G) * (z[i] - z[j]) for wk, j in zip(w, nb)) / w.sum()
    known = np.where(fluid & (surface != 0), p_surface, 0.0)
    rows = fluid & (surface != 0)
    rhs[~rows] -= A[~rows] @ known
    A[np.ix_(~rows, rows)] = 0.0
    return A, rhs


@pytest.mark.parametrize("consistent_operators", [False, True], ids=["plain", "consistent"])
def test_ppe_matrix_equals_hand_built_and_holds_hydrostatics(consistent_operators):
    x, z, kind, start, index, h, dx = tiny_tank()
    volume = np.full(x.shape, dx * dx)
    surface, nx, nz = arc_free_surface(x, z, kind, start, index, h)
    assert surface[kind == FLUID].sum() == 4 and np.all(z[surface == 1] > -dx)  # the top row
    p_surface = RHO * G * 0.5 * dx * np.maximum(nz, 0.0)
    lxx, lxz, lzz = (np.empty(x.shape) for _ in range(3))
    renormalisation_matrices(x, z, volume, kind, start, index, QUARTIC, h, lxx, lxz, lzz)
    dt = 0.01
    us = np.where(kind == FLUID, 0.0, 0.0)
    ws = np.where(kind == FLUID, -G * dt, 0.0)  # u* of water released from rest
    div = np.empty(x.shape)
    ones, zeros = np.ones(x.shape), np.zeros(x.shape)
    isph.velocity_divergence(x, z, us, ws, volume, kind, start, index, QUARTIC, h, *((lxx, lxz, lzz) if consistent_operators else (ones, zeros, ones)), div)
    zeros = np.zeros(x.shape)
    A, rhs = isph.assemble_ppe(x, z, volume, kind, surface, p_surface, start, index, QUARTIC, h, RHO, dt, div, G, zeros, zeros, lxx, lxz, lzz, consistent_operators=consistent_operators)
    L = np.array([[[lxx[i], lxz[i]], [lxz[i], lzz[i]]] for i in range(x.shape[0])])
    A_hand, rhs_hand = hand_built_ppe(x, z, kind, surface, p_surface, h, dx, dt, div, L, consistent_operators)
    scale = np.abs(A_hand).max()
    np.testing.assert_allclose(A.toarray(), A_hand, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(rhs, rhs_hand, rtol=1e-12, atol=1e-9)
    # The hydrostatic field p = rho g (0 - z) solves exactly every row that is purely D G or
    # purely the corrected Laplacian, and every wall row with fluid neighbours: the projection
    # keeps water at rest at rest. (Blended corner rows are not exact: the narrow part counts
    # the wall twice.)
    p_exact = RHO * G * -z
    residual = A.toarray() @ p_exact - rhs
    weight = isph.composed_row_weight(x, z, kind, surface, start, index, h)
    pure = ((kind == FLUID) & ((weight == 0.0) | (weight == 1.0))) | ((kind != FLUID) & (np.abs(A.toarray()).sum(axis=1) > 1.0 + 1e-12))
    assert pure[kind == FLUID].sum() >= 12
    assert np.abs(residual[pure]).max() < 1e-8 * RHO * G * 0.6


def test_the_pressure_floor_raises_only_fluid_pressure_and_the_dummies_follow_their_rows():
    """isph.pressure_floor on the tiny tank's PPE: the hydrostatic solution lowered by 2 rho g dx
    puts the upper fluid rows under tension. The floor raises exactly those to 0 and leaves the
    rest of the fluid alone; every dummy row (the extrapolation of its fluid neighbours' pressure)
    holds again on the raised field; and the dummies themselves are not floored (beside the top
    row their extrapolated pressure stays negative)."""
    from scipy.sparse import linalg as splinalg

    x, z, kind, start, index, h, dx = tiny_tank()
    volume = np.full(x.shape, dx * dx)
    surface = np.zeros(x.shape, dtype=np.int8)
    lxx, lxz, lzz = (np.empty(x.shape) for _ in range(3))
    renormalisation_matrices(x, z, volume, kind, start, index, QUARTIC, h, lxx, lxz, lzz)
    zeros = np.zeros(x.shape)
    A, rhs = isph.assemble_ppe(x, z, volume, kind, surface, zeros, start, index, QUARTIC, h, RHO, 0.01, zeros, G, zeros, zeros, lxx, lxz, lzz, consistent_operators=True)
    fluid, walls = kind == FLUID, kind != FLUID
    tension = RHO * G * -z - 2 * RHO * G * dx
    p = tension.copy()
    p[walls] = splinalg.spsolve(A[walls][:, walls].tocsc(), rhs[walls] - A[walls][:, fluid] @ tension[fluid])  # dummy rows on this fluid field
    raised = fluid & (p < 0.0)
    assert raised.sum() == 8  # the top two of six rows of four
    before = p.copy()
    assert isph.floor_fluid_pressure(p, A, rhs, kind, 0.0) == 8
    assert np.all(p[fluid] >= 0.0) and np.all(p[raised] == 0.0)
    np.testing.assert_array_equal(p[fluid & ~raised], before[fluid & ~raised])
    np.testing.assert_allclose((A @ p - rhs)[walls], 0.0, atol=1e-9 * RHO * G * dx)
    assert np.any(p[walls] < 0.0) and np.any(p[walls] != before[walls])
    assert isph.floor_fluid_pressure(p, A, rhs, kind, 0.0) == 0  # idempotent


def test_renormalised_divergence_is_exact_for_linear_velocity_up_to_the_free_surface():
    """A linear velocity field u = A r has divergence tr A everywhere. The plain sum sees only the
    part of the support inside the fluid, so at the free surface it misses a large share of
    the vertical gradient (the projection then removes only that share); with L it is exact to
    round-off on every fluid particle, top row included."""
    x, z, kind, start, index, h, dx = tiny_tank()
    volume = np.full(x.shape, dx * dx)
    lxx, lxz, lzz = (np.empty(x.shape) for _ in range(3))
    renormalisation_matrices(x, z, volume, kind, start, index, QUARTIC, h, lxx, lxz, lzz)
    a = np.array([[0.3, -0.7], [1.1, 0.5]])  # du/dx, du/dz; dw/dx, dw/dz: tr A = 0.8
    u, w = a[0, 0] * x + a[0, 1] * z, a[1, 0] * x + a[1, 1] * z
    fluid = kind == FLUID
    plain, renormalised = np.empty(x.shape), np.empty(x.shape)
    isph.velocity_divergence(x, z, u, w, volume, kind, start, index, QUARTIC, h, np.ones(x.shape), np.zeros(x.shape), np.ones(x.shape), plain)
    isph.velocity_divergence(x, z, u, w, volume, kind, start, index, QUARTIC, h, lxx, lxz, lzz, renormalised)
    np.testing.assert_allclose(renormalised[fluid], np.trace(a), rtol=1e-10)
    top = fluid & (z > -dx)
    assert np.abs(plain[top] / np.trace(a) - 1.0).min() > 0.3  # measured: 0.587 of tr A in the top row, 0.913 in the next


def test_the_divergence_is_renormalised_only_where_the_support_is_full_enough():
    """``isph.divergence_min_determinant``: the scene defaults renormalise the divergence fully
    from det M = 0.8, so every fluid row under the top row of a still tank (det M 0.85 and more)
    stays exact for a linear field, while the top row (det M 0.37; a Dirichlet row of the PPE, so
    its divergence is not used there) keeps the plain sum, as would a splash particle whose near-
    singular L the gradient still accepts."""
    from solver.scenes.common import common_schema

    defaults = common_schema("dam_break")["isph"]
    threshold, width = defaults["divergence_min_determinant"].default, defaults["divergence_blend_width"].default
    x, z, kind, start, index, h, dx = tiny_tank()
    volume = np.full(x.shape, dx * dx)
    gradient_l = [np.empty(x.shape) for _ in range(3)]
    divergence_l = [np.empty(x.shape) for _ in range(3)]
    renormalisation_matrices(x, z, volume, kind, start, index, QUARTIC, h, *gradient_l)
    renormalisation_matrices(x, z, volume, kind, start, index, QUARTIC, h, *divergence_l, threshold, width)
    a = np.array([[0.3, -0.7], [1.1, 0.5]])
    u, w = a[0, 0] * x + a[0, 1] * z, a[1, 0] * x + a[1, 1] * z
    fluid = kind == FLUID
    top = fluid & (z > -dx)
    plain, windowed = np.empty(x.shape), np.empty(x.shape)
    isph.velocity_divergence(x, z, u, w, volume, kind, start, index, QUARTIC, h, np.ones(x.shape), np.zeros(x.shape), np.ones(x.shape), plain)
    isph.velocity_divergence(x, z, u, w, volume, kind, start, index, QUARTIC, h, *divergence_l, windowed)
    np.testing.assert_allclose(windowed[fluid & ~top], np.trace(a), rtol=1e-10)
    np.testing.assert_array_equal(windowed[top], plain[top])
    # the gradient's L still corrects the top row (its det M is above the gradient's 0.1)
    assert not np.allclose(gradient_l[0][top], 1.0)


@pytest.mark.parametrize("eps", [isph.WALL_STABILISATION, 0.5])
def test_wall_stabilisation_keeps_a_steady_pressure_and_removes_the_odd_even_mode(eps):
    """With the last step's pressure p_prev, the wall rows solve D G p + eps (N - D G)(p - p_prev)
    = source: a pressure that solved the unstabilised system is again the solution (the term
    vanishes for a steady pressure). The odd-even mode it removes appeared in a 12,731-particle
    wave tank (``isph.WALL_STABILISATION``), too large for a unit test. Both the default eps and the
    0.5 that the R/dx = 10 semicircle needs (``isph.wall_stabilisation``): the stabilised rows
    change by exactly eps (N - D G), so twice eps changes them twice as much."""
    from scipy.sparse import linalg as splinalg

    x, z, kind, start, index, h, dx = tiny_tank()
    volume = np.full(x.shape, dx * dx)
    surface, nx, nz = arc_free_surface(x, z, kind, start, index, h)
    p_surface = RHO * G * 0.5 * dx * np.maximum(nz, 0.0)
    lxx, lxz, lzz = (np.empty(x.shape) for _ in range(3))
    renormalisation_matrices(x, z, volume, kind, start, index, QUARTIC, h, lxx, lxz, lzz)
    dt = 0.01
    ws = np.where(kind == FLUID, -G * dt, 0.0)
    div = np.empty(x.shape)
    isph.velocity_divergence(x, z, np.zeros(x.shape), ws, volume, kind, start, index, QUARTIC, h, np.ones(x.shape), np.zeros(x.shape), np.ones(x.shape), div)
    zeros = np.zeros(x.shape)
    args = (x, z, volume, kind, surface, p_surface, start, index, QUARTIC, h, RHO, dt, div, G, zeros, zeros, lxx, lxz, lzz)
    A0, b0 = isph.assemble_ppe(*args)
    p0 = splinalg.spsolve(A0.tocsc(), b0)
    A1, b1 = isph.assemble_ppe(*args, previous_pressure=p0, wall_stabilisation=eps)
    assert abs(A1 - A0).max() > 1e-3 * abs(A0).max()  # the wall rows did change
    A2, _ = isph.assemble_ppe(*args, previous_pressure=p0, wall_stabilisation=2 * eps)
    np.testing.assert_allclose((A2 - A0).toarray(), 2 * (A1 - A0).toarray(), rtol=1e-9, atol=1e-12 * abs(A0).max())
    np.testing.assert_allclose(splinalg.spsolve(A1.tocsc(), b1), p0, rtol=1e-10, atol=1e-8 * RHO * G)
    # the stabilised rows are the pure D G rows: (1 - eps) D G + eps N, with eps (N - D G) p_prev as source
    weight = isph.composed_row_weight(x, z, kind, surface, start, index, h)
    rows = (kind == FLUID) & (surface == 0) & (weight == 1.0)
    assert rows.sum() >= 4
    np.testing.assert_allclose((b1 - b0)[~rows], 0.0, atol=1e-12 * np.abs(b0).max())
    np.testing.assert_allclose((b1 - b0)[rows], ((A1 - A0) @ p0)[rows], rtol=1e-9, atol=1e-9 * np.abs(b0).max())


def test_the_scene_s_wall_stabilisation_defaults_to_the_module_s():
    from solver.scenes.common import common_schema

    assert common_schema("sway_section")["isph"]["wall_stabilisation"].default == isph.WALL_STABILISATION


def run(tmp_path, scene, *overrides, name="run.nc", expect=0):
    out = tmp_path / name
    argv = ["run", scene, "-o", str(out), "--no-progress", "--set", "solver=isph"]
    for o in overrides:
        argv += ["--set", o]
    status = main(argv)
    assert expect is None or status == expect
    return xr.load_dataset(out)


def test_still_water(tmp_path):
    ds = run(tmp_path, "still_water", "output.snapshot_interval=2.0")
    assert ds.attrs["status"] == "ok"
    z = ds.pressure_probe_z.values
    ratio = ds.pressure.isel(time=-1).values / (RHO * G * -z)
    # issue target 1%; measured 0.009% to 0.04% (Dirichlet at the cell edge of surface particles)
    assert np.all(np.abs(ratio - 1.0) < 0.01), ratio
    kind = ds.particle_kind.values
    last = ds.isel(snapshot=-1)
    speed = np.hypot(last.particle_u.values, last.particle_w.values)[kind == 0]
    assert speed.max() < 0.01 * math.sqrt(G * 0.5)  # measured 0.25% (0.7% with the plain operators)
    flagged = last.particle_free_surface.values[kind == 0] == 1
    zf = last.particle_z.values[kind == 0]
    assert zf[flagged].min() > -ds.attrs["dx"]  # no spurious surface flags inside: top row only
    assert flagged.sum() == 40
    assert ds.ppe_residual.values[1:].max() < 1e-8 and ds.ppe_iterations.values[1:].min() >= 1


def test_standing_wave_period_within_one_percent(tmp_path):
    ds = run(tmp_path, "standing_wave", "time.end=3.0")
    assert ds.attrs["status"] == "ok"
    signal = ds.elevation.sel(gauge=0).values - ds.elevation.sel(gauge=1).values
    fit = fit_damped_oscillation(ds.time.values, signal)
    k = math.pi
    expected = 2 * math.pi / math.sqrt(G * k * math.tanh(k * 0.5))
    error = fit.period / expected - 1
    print(f"standing wave ISPH: T = {fit.period:.4f} s, error {100 * error:+.2f}%, decay/period {100 * fit.decay_per_period:+.2f}%")
    assert abs(error) < 0.01  # issue target; measured +0.37% (-0.26% with the plain operators)
    # amplitude: 2 a cos(pi/4) = 14.14 mm; measured 14.15 mm, and no growth or loss above 3%
    # per period (symplectic position update; measured -0.87%, a slight growth; -2.2% with the
    # plain operators, from the blended corner rows, see isph.CORNER_NARROW_SHARE)
    assert fit.amplitude == pytest.approx(2 * 0.01 * math.cos(math.pi / 4), rel=0.02)
    assert abs(fit.decay_per_period) < 0.03
    # Peak kinetic energy per half period: measured +1.0% after 2.5 periods (+8% with the plain
    # operators, from the blended corner rows: isph.CORNER_NARROW_SHARE); bound: the plain
    # operators' measured gain plus a margin.
    ke = ds.kinetic_energy.values
    peaks = [ke[(ds.time.values > a) & (ds.time.values < a + 0.59)].max() for a in (0.0, 1.1, 2.3)]
    assert max(peaks) / min(peaks) < 1.12


def test_dam_break_stable_to_T3(tmp_path):
    a, height = 0.25, 0.5
    t_end = 3 * math.sqrt(a / (2 * G))
    ds = run(tmp_path, "dam_break", f"time.end={t_end}")
    assert ds.attrs["status"] == "ok"
    front = ds.front_position.values
    assert np.isfinite(front).all()
    assert np.all(front <= a + 2 * math.sqrt(G * height) * ds.time.values + ds.attrs["dx"])
    assert front[-1] / a > 2.5  # measured 4.31 at T = 3 (3.96 with the plain operators)


def mechanical_energy_gain(ds):
    """Rise of kinetic plus potential energy over its initial value, as a share of what the
    dam-break column can release (``analysis.stability.energy_bound``, tested there)."""
    from analysis.stability import energy_bound

    released = energy_bound(json.loads(ds.attrs["scene_json"]))
    energy = ds.kinetic_energy.values + ds.potential_energy.values
    return (energy - energy[0]) / released


def test_dam_break_impact_makes_no_energy(tmp_path):
    """Through the impact on the far wall (t = 0.4 s) to t = 1 s, at a/dx = 10, in a box whose 2 m
    walls the run-up jet (ballistic, 1.6 m at a/dx = 20) cannot overtop. The box does no work, so
    the mechanical energy may only fall; allowance 5%, what the stability table allows (measured:
    +1.5% at most, before the impact, and -19.5% by t = 1 s). With the divergence renormalised
    wherever the gradient is (det M down to 0.1) the impact made energy and the run failed
    (measured +26% at t = 0.445 s, then 14 times the releasable energy and a particle out of the
    box at a/dx = 10; +18.5% at a/dx = 20): the bound for that run, 10% by t = 0.5 s, fails if the
    window stops mattering."""
    common = ("resolution.dx=0.025", "box.height=2.0")
    ds = run(tmp_path, "dam_break", *common, "time.end=1.0")
    assert ds.attrs["status"] == "ok"
    gain = mechanical_energy_gain(ds)
    assert gain.max() < 0.05 and gain[-1] < 0.0
    old = run(tmp_path, "dam_break", *common, "time.end=0.5", "isph.divergence_min_determinant=0.1", "isph.divergence_blend_width=0", name="old_window.nc", expect=None)
    assert mechanical_energy_gain(old).max() > 0.10


def test_unconverged_pressure_solve_stops_the_run(tmp_path, capsys):
    ds = run(tmp_path, "still_water", "isph.ppe_max_iterations=1", "isph.ppe_tolerance=1e-14", "time.end=0.1", expect=3)
    assert ds.attrs["status"].startswith("failed: pressure Poisson solve did not converge")
    assert "isph.ppe_tolerance" in ds.attrs["status"]


def test_density_invariant_blend_keeps_still_water(tmp_path):
    # gamma = 0.1 on particles with full support: measured within 0.04% of rho g |z|
    ds = run(tmp_path, "still_water", "isph.density_invariant_blend=0.1", "output.snapshot_interval=2.0")
    ratio = ds.pressure.isel(time=-1).values / (RHO * G * -ds.pressure_probe_z.values)
    assert ds.attrs["status"] == "ok" and np.all(np.abs(ratio - 1.0) < 0.01), ratio
    # the surface normals are in the snapshots: top row points up. Median n_z of the 40 flagged
    # particles measured 0.99998 (0.32 degrees off vertical; worst 0.950, 18 degrees), bound 0.99
    # (8.1 degrees), kept: a physics run whose normals could shift with small code changes
    last = ds.isel(snapshot=-1)
    flagged = last.particle_free_surface.values == 1
    assert np.median(last.particle_surface_normal_z.values[flagged]) > 0.99


def _pressure_and_x_after_four_sway_steps(*overrides):
    """The ISPH sway scene at dx = 0.02 after four steps: (pressure, x) of every particle."""
    from solver.integrators import make_integrator
    from solver.scenes import build_scene, load_config

    scene = build_scene(load_config("sway_section", ["solver=isph", "resolution.dx=0.02", *overrides]))
    integrator = make_integrator(scene)
    t = 0.0
    for _ in range(4):
        t += integrator.step(t, 1.0)
    return scene.particles.p.copy(), scene.particles.x.copy()


def test_runs_are_bit_reproducible():
    """One scene run twice gives identical particles: the AMG preconditioner's random spectral
    radius estimate is seeded (``isph.amg_seed``). Unseeded, the pressures of the first solve
    differed at 1e-10 relative, enough for a chaotic particle flow to move a sway force's
    phase by 1.5 deg over the run. The caller's global generator is left as it was."""
    state = np.random.get_state()
    runs = [_pressure_and_x_after_four_sway_steps() for _ in range(2)]
    np.testing.assert_array_equal(runs[0][0], runs[1][0])
    np.testing.assert_array_equal(runs[0][1], runs[1][1])
    after = np.random.get_state()
    assert after[0] == state[0] and np.array_equal(after[1], state[1]) and after[2:] == state[2:]


def test_another_amg_seed_changes_the_run_only_at_round_off():
    """``isph.amg_seed`` is what an ensemble varies: after four steps of the sway scene another
    seed leaves pressures that differ (the preconditioner is another one) by no more than the
    solver tolerance allows (1e-8 relative residual; measured: 6e-12 of the peak pressure)."""
    pressures = [_pressure_and_x_after_four_sway_steps(f"isph.amg_seed={seed}")[0] for seed in (20150901, 7)]
    difference = np.abs(pressures[0] - pressures[1]).max() / np.abs(pressures[0]).max()
    assert 0.0 < difference < 1e-6, difference


def test_pairs_at_the_edge_of_the_support_fill_exactly_the_entries_counted():
    """The CSR operators count each row's pairs inside 2h, then fill them in a second kernel
    that tests the distance again. With fastmath "contract" in the fill LLVM fused dx*dx + dz*dz
    into a multiply-add, which rounds differently, so a pair within an ulp of 2h was counted but
    not filled (garbage column indices, e.g. 21872 in a 2 x 2 matrix) or filled past its row.
    Pairs placed within 3 ulp of 2h, the first of them one that did that."""
    h = 0.013
    rng = np.random.default_rng(1)
    pairs = [(0.025576550599340768, 0.004673334937639429)]
    for dz in rng.uniform(0.1, 1.9, 40) * h:
        dx = math.sqrt(4.0 * h * h - dz * dz)
        pairs += [(dx + k * np.spacing(dx), dz) for k in range(-3, 4)]
    start, index = np.array([0, 1, 2]), np.array([1, 0], dtype=np.int32)
    fluid = np.array([FLUID, FLUID], dtype=np.int8)
    fluid_and_wall = np.array([FLUID, BOUNDARY], dtype=np.int8)
    volume, ones, zeros = np.full(2, 1e-4), np.ones(2), np.zeros(2)
    for dx, dz in pairs:
        x, z = np.array([0.0, dx]), np.array([0.0, dz])
        inside = dx * dx + dz * dz < 4.0 * h * h
        gx, gz = isph.gradient_operator(x, z, volume, fluid, start, index, QUARTIC, h, ones, zeros, ones)
        lap = isph.laplacian_operator(x, z, volume, fluid, start, index, QUARTIC, h)
        walls, _ = isph.wall_rows(x, z, fluid_and_wall, start, index, QUARTIC, h, 1000.0, 9.81, zeros, zeros)
        for matrix, rows in ((gx, 2), (gz, 2), (lap, 2), (walls, 1)):
            assert matrix.nnz == rows * (1 + inside), (dx, dz)
            assert set(matrix.indices.tolist()) <= {0, 1} and np.isfinite(matrix.data).all(), (dx, dz, matrix.indices)


def test_no_particle_outruns_the_neighbour_lists_skin_when_steps_are_cut_for_samples():
    """The list holds every pair within 2h while no particle has moved more than skin / 2 since
    its build; shifting and the sampler use it after the step's move. Samples every 3.05 time
    steps cut every third or fourth step to about half, and the step after is whole again: the
    move predicted from the shortened step's dt fell short (measured 1.07 x skin/2 within 4 s on
    this steep coarse tank), one predicted from the new step's own dt keeps it (0.90)."""
    from solver.integrators import make_integrator
    from solver.scenes import build_scene, load_config
    from solver.timeloop import next_time_on_grid

    scene = build_scene(load_config("wave_tank", ["solver=isph", "resolution.dx=0.05", "stations.gauges_wavelengths=[0.5]", "wave.steepness=0.06"]))
    integrator = make_integrator(scene)
    p, nl = scene.particles, integrator.neighbours
    nl.build(p)
    integrator.step(0.0, 1.0)
    interval = 3.05 * integrator.time_step()
    t, next_sample, worst = 0.0, interval, 0.0
    while t < 4.0:
        t += integrator.step(t, next_sample)
        if t >= next_sample - 1e-12:
            next_sample = next_time_on_grid(t, interval)
        moved = nl.moved(p) / (0.5 * nl.skin)
        assert np.isfinite(moved), t  # max() would drop a NaN, and no health check runs here
        worst = max(worst, moved)
    assert worst <= 1.0
