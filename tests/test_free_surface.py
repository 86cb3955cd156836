"""Free-surface detection: arc method (Dilts 2000) and divergence of position.

Shapes whose surface is known: a tank of fluid on a square lattice with 3-layer walls and an open
top, a disc (lattice points and concentric rings), hand-checkable one- and four-neighbour cases,
and jittered lattices. Lattice spacing DX = 0.01 m, h = 1.3 DX, arc radius R = h.
"""

import math

import numpy as np
import pytest

from solver.free_surface import (
    ARC_TOLERANCE,
    arc_free_surface,
    divergence_free_surface,
    largest_uncovered_arc,
    position_divergence,
)
from solver.kernels import QUARTIC, kernel_gradient_factors
from solver.neighbours import cell_sort, neighbour_list
from solver.particles import BOUNDARY, FLUID

DX = 0.01
H = 1.3 * DX
R = H  # arc radius: R = h, see solver.free_surface
SKIN = 0.3 * DX
LIST_RADIUS = 2.0 * H + SKIN  # as the solver builds it: 2h + skin, so kernels must check d
NX_TANK, NZ_TANK = 30, 15
DISC_RADIUS = 15 * DX


# ---------------------------------------------------------------------------- shapes and helpers


def prepare(x, z, kind, radius=LIST_RADIUS):
    """Cell-sort the particles and build the CSR neighbour list, as the solver does."""
    x = np.asarray(x, dtype=np.float64)
    z = np.asarray(z, dtype=np.float64)
    kind = np.asarray(kind, dtype=np.int8)
    order, cell_start = cell_sort(x, z, radius)
    x, z, kind = (np.ascontiguousarray(a[order]) for a in (x, z, kind))
    start, index = neighbour_list(x, z, cell_start, radius)
    return x, z, kind, start, index


def tank(above=5, jitter=0.0, seed=0):
    """NX_TANK x NZ_TANK fluid lattice (cell centres, wall faces at x = 0, x = NX DX, z = 0),
    three dummy layers under the bottom and beside both sides, the side walls reaching ``above``
    rows above the fluid; open top. Returns x, z, kind (unsorted), fluid at rows 0..NZ-1."""
    fx, fz = np.meshgrid((np.arange(NX_TANK) + 0.5) * DX, (np.arange(NZ_TANK) + 0.5) * DX)
    fx, fz = fx.ravel(), fz.ravel()
    if jitter:
        rng = np.random.default_rng(seed)
        fx = fx + jitter * DX * rng.uniform(-1.0, 1.0, fx.size)
        fz = fz + jitter * DX * rng.uniform(-1.0, 1.0, fz.size)
    bx, bz = [], []
    for layer in range(3):
        xs = (np.arange(-3, NX_TANK + 3) + 0.5) * DX  # bottom, including the corners
        bx.append(xs)
        bz.append(np.full(xs.size, -(layer + 0.5) * DX))
        zs = (np.arange(NZ_TANK + above) + 0.5) * DX
        for xw in (-(layer + 0.5) * DX, NX_TANK * DX + (layer + 0.5) * DX):
            bx.append(np.full(zs.size, xw))
            bz.append(zs)
    bx, bz = np.concatenate(bx), np.concatenate(bz)
    kind = np.concatenate([np.full(fx.size, FLUID, np.int8), np.full(bx.size, BOUNDARY, np.int8)])
    return np.concatenate([fx, bx]), np.concatenate([fz, bz]), kind


def lattice_disc(jitter=0.0, seed=0):
    g = np.arange(-16, 17) * DX
    x, z = (a.ravel() for a in np.meshgrid(g, g))
    inside = np.hypot(x, z) <= DISC_RADIUS + 1e-9 * DX
    x, z = x[inside], z[inside]
    if jitter:
        rng = np.random.default_rng(seed)
        x = x + jitter * DX * rng.uniform(-1.0, 1.0, x.size)
        z = z + jitter * DX * rng.uniform(-1.0, 1.0, z.size)
    return x, z, np.full(x.size, FLUID, np.int8)


def ring_disc(jitter=0.0, seed=0):
    """Centre particle + rings of radius k DX (k = 1..15), round(2 pi k) particles each, odd rings
    rotated by half a step."""
    xs, zs = [np.zeros(1)], [np.zeros(1)]
    for k in range(1, 16):
        n = int(round(2.0 * math.pi * k))
        t = (0.5 * (k % 2) + np.arange(n)) * 2.0 * math.pi / n
        xs.append(k * DX * np.cos(t))
        zs.append(k * DX * np.sin(t))
    x, z = np.concatenate(xs), np.concatenate(zs)
    if jitter:
        rng = np.random.default_rng(seed)
        x = x + jitter * DX * rng.uniform(-1.0, 1.0, x.size)
        z = z + jitter * DX * rng.uniform(-1.0, 1.0, z.size)
    return x, z, np.full(x.size, FLUID, np.int8)


def angle_deg(ax, az, bx, bz):
    """Angle between vectors a and b (degrees), elementwise."""
    c = (ax * bx + az * bz) / (np.hypot(ax, az) * np.hypot(bx, bz))
    return np.degrees(np.arccos(np.clip(c, -1.0, 1.0)))


def lattice_exposed(x, z):
    """Lattice particles with at least one of their 4 nearest lattice sites empty."""
    ij = np.round(np.column_stack([x, z]) / DX).astype(int)
    occupied = set(map(tuple, ij))
    steps = ((1, 0), (-1, 0), (0, 1), (0, -1))
    return np.array([any((a + da, b + db) not in occupied for da, db in steps) for a, b in ij])


@pytest.fixture(scope="module")
def tank_case():
    x, z, kind, start, index = prepare(*tank())
    flag, nx, nz = arc_free_surface(x, z, kind, start, index, R)
    return x, z, kind, start, index, flag, nx, nz


# ------------------------------------------------------------------ interval logic, by hand


def test_largest_uncovered_arc_hand_cases():
    d = math.radians
    # no arcs: the whole circle is open
    gap, _ = largest_uncovered_arc(np.empty(0), np.empty(0), 0, ARC_TOLERANCE)
    assert gap == pytest.approx(2 * math.pi)
    # one arc straddling the -pi/pi cut: covers [170, 190] deg, open middle at 0 deg
    gap, mid = largest_uncovered_arc(np.array([math.pi]), np.array([d(10)]), 1, ARC_TOLERANCE)
    assert gap == pytest.approx(d(340), abs=1e-12)
    assert math.cos(mid) == pytest.approx(1.0, abs=1e-12)
    # two arcs meeting across the cut (centres -170 and +170, half-width 15): one gap [-155, 155]
    gap, mid = largest_uncovered_arc(np.array([d(-170), d(170)]), np.array([d(15), d(15)]), 2, ARC_TOLERANCE)
    assert gap == pytest.approx(d(310), abs=1e-12)
    assert math.cos(mid) == pytest.approx(1.0, abs=1e-12)
    # an arc wrapping past 2 pi ([300, 420] deg) hides the would-be gaps [20, 30] and [40, 60]:
    # true gaps are [60, 100] (largest, middle 80) and [290, 300]. A sweep that starts at the first
    # start angle without the wrapped tail would report [40, 100] instead.
    centre = np.array([d(0), d(15), d(35), d(150), d(240)])
    half = np.array([d(60), d(5), d(5), d(50), d(50)])
    gap, mid = largest_uncovered_arc(centre, half, 5, ARC_TOLERANCE)
    assert math.degrees(gap) == pytest.approx(40.0, abs=1e-9)
    assert math.degrees(mid) % 360 == pytest.approx(80.0, abs=1e-9)
    # four quarter arcs that overlap: covered
    c4 = np.radians([0.0, 90.0, 180.0, -90.0])
    gap, _ = largest_uncovered_arc(c4.copy(), np.full(4, d(46)), 4, ARC_TOLERANCE)
    assert gap == 0.0


def test_largest_uncovered_arc_against_dense_sampling():
    """Random arc sets (seeded) against a 0.01 degree sampling of the circle."""
    rng = np.random.default_rng(7)
    theta = np.linspace(-math.pi, math.pi, 36000, endpoint=False)
    step = theta[1] - theta[0]
    for _ in range(200):
        m = int(rng.integers(1, 9))
        centre = rng.uniform(-math.pi, math.pi, m)
        half = rng.uniform(0.05, 0.5 * math.pi, m)
        covered = np.zeros(theta.size, bool)
        for c, w in zip(centre, half):
            covered |= np.abs(np.angle(np.exp(1j * (theta - c)))) <= w
        gap, mid = largest_uncovered_arc(centre.copy(), half.copy(), m, ARC_TOLERANCE)
        if covered.all():
            # gaps narrower than the sampling step can hide between samples
            assert gap < step
            continue
        # longest cyclic run of uncovered samples: rotate a covered sample to the front, then
        # runs are the distances between consecutive covered samples
        closed = np.flatnonzero(covered)
        best = int(np.max(np.diff(np.append(closed, closed[0] + theta.size)))) - 1
        # a run of `best` open samples spans (best - 1) steps and lies inside a gap narrower
        # than (best + 1) steps (the samples beside it are covered)
        assert (best - 1) * step - 1e-12 <= gap <= (best + 1) * step + 1e-12
        # the reported middle is uncovered (it lies gap/2 >= step/2 inside an open arc)
        assert np.all(np.abs(np.angle(np.exp(1j * (mid - centre)))) > half)


# ----------------------------------------------------------- (d) tiny hand-checkable cases


@pytest.mark.parametrize("phi", [0.0, 0.7, math.pi, -math.pi / 2, 3.0])
@pytest.mark.parametrize("neighbour_kind", [FLUID, BOUNDARY])
def test_single_neighbour(phi, neighbour_kind):
    d = 1.1 * DX
    x = np.array([0.0, d * math.cos(phi)])
    z = np.array([0.0, d * math.sin(phi)])
    kind = np.array([FLUID, neighbour_kind], np.int8)
    xs, zs, ks, start, index = prepare(x, z, kind)
    flag, nx, nz = arc_free_surface(xs, zs, ks, start, index, R)
    i = int(np.flatnonzero((xs == 0.0) & (zs == 0.0))[0])
    j = 1 - i
    # the neighbour hides the arc of half-width arccos(d / 2R) around phi: the open arc is the
    # rest, centred on phi + pi, so the normal points straight away from the neighbour
    assert flag[i] == 1
    assert nx[i] == pytest.approx(-math.cos(phi), abs=1e-12)
    assert nz[i] == pytest.approx(-math.sin(phi), abs=1e-12)
    if neighbour_kind == BOUNDARY:
        assert flag[j] == 0 and nx[j] == 0.0 and nz[j] == 0.0
    else:
        assert flag[j] == 1
        assert nx[j] == pytest.approx(math.cos(phi), abs=1e-12)
    gap, _ = largest_uncovered_arc(np.array([phi]), np.array([math.acos(d / (2 * R))]), 1, ARC_TOLERANCE)
    assert gap == pytest.approx(2 * math.pi - 2 * math.acos(d / (2 * R)), abs=1e-12)


@pytest.mark.parametrize("factor, covered", [(0.99, True), (1.01, False)])
def test_four_neighbours_cover_iff_closer_than_sqrt2_R(factor, covered):
    """Four neighbours at 90 degree steps hide arcs of half-width arccos(d / 2R): they close the
    circle iff arccos(d / 2R) > 45 degrees, i.e. d < sqrt(2) R. +-1 % keeps the gaps or overlaps
    (~0.8 degree) far above ARC_TOLERANCE."""
    d = factor * math.sqrt(2.0) * R
    x = np.array([0.0, d, 0.0, -d, 0.0])
    z = np.array([0.0, 0.0, d, 0.0, -d])
    xs, zs, ks, start, index = prepare(x, z, np.full(5, FLUID, np.int8))
    flag, nx, nz = arc_free_surface(xs, zs, ks, start, index, R)
    i = int(np.flatnonzero((xs == 0.0) & (zs == 0.0))[0])
    if covered:
        assert flag[i] == 0 and nx[i] == 0.0 and nz[i] == 0.0
    else:
        # four equal gaps centred on the diagonals; any of them is a valid "largest"
        assert flag[i] == 1
        assert abs(nx[i]) == pytest.approx(math.sqrt(0.5), abs=1e-12)
        assert abs(nz[i]) == pytest.approx(math.sqrt(0.5), abs=1e-12)


def test_isolated_particle_and_skin():
    """A neighbour inside the list radius (2h + skin) but beyond 2R covers nothing: the particle
    counts as isolated, flagged with a zero normal."""
    d = 2.0 * R + 0.5 * SKIN
    assert d < LIST_RADIUS
    x, z, kind, start, index = prepare([0.0, d], [0.0, 0.0], np.full(2, FLUID, np.int8))
    assert np.all(np.diff(start) == 1)  # they are in each other's list
    flag, nx, nz = arc_free_surface(x, z, kind, start, index, R)
    assert np.all(flag == 1)
    assert np.all(nx == 0.0) and np.all(nz == 0.0)


def test_boundary_particles_never_flagged():
    x, z, kind, start, index = prepare([0.0, 5 * DX], [0.0, 0.0], np.full(2, BOUNDARY, np.int8))
    flag, nx, nz = arc_free_surface(x, z, kind, start, index, R)
    assert np.all(flag == 0) and np.all(nx == 0.0) and np.all(nz == 0.0)


# ----------------------------------------------------------------------- (a) tank, open top


def test_tank_flags_exactly_the_top_row(tank_case):
    x, z, kind, _, _, flag, nx, nz = tank_case
    fluid = kind == FLUID
    top = fluid & (z > (NZ_TANK - 1) * DX)
    assert np.array_equal(flag == 1, top)  # nothing interior, nothing on the walls
    assert top.sum() == NX_TANK
    # normals of the top row except the two wall corners: within 10 degrees of (0, 1) as asked;
    # by the lattice's mirror symmetry about each particle they are vertical to round-off
    mid = top & (x > DX) & (x < (NX_TANK - 1) * DX)
    assert angle_deg(nx[mid], nz[mid], 0.0, 1.0).max() < 10.0
    assert angle_deg(nx[mid], nz[mid], 0.0, 1.0).max() < 1e-6


@pytest.mark.parametrize("above", [0, 5])
def test_tank_corner_particles(above):
    """Top corner fluid particles (next to a wall) are free-surface particles. If the wall stops at
    the water line their normal is vertical. If the wall dummies reach above it, the dummy at
    (-dx, +dx) from the corner hides the arc up to 135 - arccos(sqrt2 dx / 2R) degrees while the
    fluid neighbour at (+dx, 0) hides up to arccos(dx / 2R): the open arc lies between, so the
    normal tilts away from the wall by 90 - its middle = 17.33 degrees (R = 1.3 dx)."""
    x, z, kind, start, index = prepare(*tank(above=above))
    flag, nx, nz = arc_free_surface(x, z, kind, start, index, R)
    top = (kind == FLUID) & (z > (NZ_TANK - 1) * DX)
    assert np.array_equal(flag == 1, top)
    left = top & (x < DX)
    right = top & (x > (NX_TANK - 1) * DX)
    if above == 0:
        expected = 0.0
    else:
        lo = math.degrees(math.acos(DX / (2 * R)))
        hi = 135.0 - math.degrees(math.acos(math.sqrt(2) * DX / (2 * R)))
        expected = 90.0 - 0.5 * (lo + hi)
        assert expected == pytest.approx(17.33, abs=0.01)
    # signed tilt from vertical, positive away from the wall
    tilt_left = np.degrees(np.arctan2(nx[left], nz[left]))
    tilt_right = -np.degrees(np.arctan2(nx[right], nz[right]))
    assert tilt_left == pytest.approx(expected, abs=1e-9)
    assert tilt_right == pytest.approx(expected, abs=1e-9)


# ----------------------------------------------------------------------------- (b) disc


def test_ring_disc_flags_outer_ring_with_radial_normals():
    x, z, kind, start, index = prepare(*ring_disc())
    flag, nx, nz = arc_free_surface(x, z, kind, start, index, R)
    r = np.hypot(x, z)
    outer = r > DISC_RADIUS - 0.5 * DX
    assert np.array_equal(flag == 1, outer)
    # asked: within 10 degrees of radial; measured 1.2e-6 degrees (rings are symmetric: what is
    # left is the arc method's round-off), so 1e-4 catches a regression far below the 10
    err = angle_deg(nx[outer], nz[outer], x[outer], z[outer])
    assert err.max() < 10.0
    assert err.max() < 1e-4


def test_lattice_disc_flags_rim():
    x, z, kind, start, index = prepare(*lattice_disc())
    flag, nx, nz = arc_free_surface(x, z, kind, start, index, R)
    depth = DISC_RADIUS - np.hypot(x, z)
    flagged = flag == 1
    # the rim of a lattice disc is a staircase; the flagged set is exactly the particles with an
    # empty nearest lattice site (measured: 84 particles, depth 0 to 0.96 dx)
    assert np.array_equal(flagged, lattice_exposed(x, z))
    assert depth[flagged].max() < 1.5 * DX  # nothing deeper than 1.5 dx
    assert np.all(flagged[depth < 0.75 * DX])  # the outermost layer is complete
    # normals: the staircase's local normal differs from the radial direction at the steps,
    # measured up to 16.4 degrees there (mean 8.9); 20 degrees bounds it with margin, and the
    # mean error stays below 10 degrees
    err = angle_deg(nx[flagged], nz[flagged], x[flagged], z[flagged])
    print(f"lattice disc normals: max {err.max():.2f} deg, mean {err.mean():.2f} deg")
    assert err.max() < 20.0
    assert err.mean() < 10.0


# ------------------------------------------------------------------ (c) divergence of position


def test_position_divergence_bulk(tank_case):
    x, z, kind, start, index, *_ = tank_case
    volume = np.full(x.size, DX * DX)
    div = position_divergence(x, z, kind, volume, start, index, H, QUARTIC)
    assert np.all(np.isnan(div[kind == BOUNDARY]))
    # interior: at least 2h from the open top; the walls continue the lattice, so particles next
    # to them have full support too
    interior = (kind == FLUID) & (z < NZ_TANK * DX - 2 * H)
    # independent check: the infinite-lattice sum -sum_j dx^2 F(r_j) r_j^2 in numpy
    g = np.arange(-3, 4)
    r = np.hypot(*np.meshgrid(g, g)).ravel() * DX
    r = r[r > 0]
    lattice_sum = -np.sum(DX * DX * kernel_gradient_factors(QUARTIC, r, H) * r * r)
    assert div[interior] == pytest.approx(np.full(interior.sum(), lattice_sum), rel=1e-12)
    # About 2: the continuous value is exactly 2, the square-lattice sum of the quartic kernel at
    # h = 1.3 dx is 1.9550 (-2.25 %; it oscillates with h/dx: 1.842 at 1.2, 1.992 at 1.33, 2.053 at
    # 1.4). A 2 % tolerance would fail on the lattice quadrature error itself, so 2.5 %.
    assert np.all(np.abs(div[interior] - 2.0) < 0.025 * 2.0)


def test_position_divergence_against_brute_force():
    """Irregular arrangement (rings, jittered) and a Wendland kernel against an O(N^2) numpy sum
    over all pairs within 2h (the list has a skin, so the kernel must cut at 2h itself)."""
    from solver.kernels import WENDLAND_C2

    x, z, kind, start, index = prepare(*ring_disc(jitter=0.1, seed=3))
    volume = np.linspace(0.9, 1.1, x.size) * DX * DX
    div = position_divergence(x, z, kind, volume, start, index, H, WENDLAND_C2)
    dxm = x[:, None] - x[None, :]
    dzm = z[:, None] - z[None, :]
    rm = np.hypot(dxm, dzm)
    f = kernel_gradient_factors(WENDLAND_C2, rm.ravel(), H).reshape(rm.shape)
    np.fill_diagonal(f, 0.0)
    ref = -(volume[None, :] * f * rm * rm).sum(axis=1)
    assert div == pytest.approx(ref, rel=1e-12, abs=1e-14)


def _agreement(shape):
    x, z, kind, start, index = prepare(*shape)
    arc, _, _ = arc_free_surface(x, z, kind, start, index, R)
    div = position_divergence(x, z, kind, np.full(x.size, DX * DX), start, index, H, QUARTIC)
    flag_div = divergence_free_surface(div, kind)
    fluid = kind == FLUID
    assert np.all(flag_div[~fluid] == 0)
    return float(np.mean(arc[fluid] == flag_div[fluid])), int(arc[fluid].sum()), int(flag_div[fluid].sum())


@pytest.mark.parametrize("name", ["tank", "lattice_disc", "ring_disc"])
def test_divergence_indicator_agrees_with_arc(name):
    """Fraction of fluid particles on which both detectors agree. Measured: tank 1.000 (30/30
    flags), lattice disc 0.994 (arc 84, divergence 88: four staircase particles one layer in
    have div < 1.5), rings 1.000 (94/94). They can only differ in the layer ~h thick below the
    surface (~12 % of the disc), where div crosses 1.5; 0.98 allows a few such particles more than
    measured while still failing if either detector flags the bulk."""
    shape = {"tank": tank, "lattice_disc": lattice_disc, "ring_disc": ring_disc}[name]()
    agreement, n_arc, n_div = _agreement(shape)
    print(f"{name}: arc/divergence agreement {agreement:.4f} (arc {n_arc}, divergence {n_div})")
    assert agreement >= 0.98


def test_divergence_free_surface_threshold():
    div = np.array([1.0, 1.49, 1.5, 2.0, np.nan, 1.0])
    kind = np.array([FLUID, FLUID, FLUID, FLUID, BOUNDARY, BOUNDARY], np.int8)
    flag = divergence_free_surface(div, kind)
    assert flag.dtype == np.int8
    assert flag.tolist() == [1, 1, 0, 0, 0, 0]
    assert divergence_free_surface(div, kind, threshold=1.6).tolist() == [1, 1, 1, 0, 0, 0]


# -------------------------------------------------------------------------- (e) jittered lattice


@pytest.mark.parametrize("seed", [1, 2])
def test_jitter_creates_no_interior_flags(seed):
    """Positions jittered by up to 0.05 dx (uniform, seeded). Measured margin: on a 60 x 30 block
    no interior flag appears up to 0.3 dx jitter. Jitter of 0.05 dx cannot sink a top particle by
    the ~0.46 dx needed to cover it, so the top row/outer ring stays flagged in full."""
    # tank: flags exactly the top row
    x, z, kind, start, index = prepare(*tank(jitter=0.05, seed=seed))
    flag, nx, nz = arc_free_surface(x, z, kind, start, index, R)
    top = (kind == FLUID) & (z > (NZ_TANK - 1) * DX)
    assert np.array_equal(flag == 1, top)
    # normals away from the corners: jitter tilts the local surface by up to ~atan(0.1 dx / dx)
    # ~ 6 degrees; measured at most 3.1 degrees; bound 10 as for the unperturbed tank
    mid = top & (x > DX) & (x < (NX_TANK - 1) * DX)
    assert angle_deg(nx[mid], nz[mid], 0.0, 1.0).max() < 10.0
    # rings: flags exactly the outer ring, normals still close to radial (measured at most 3.9
    # degrees; bound 10 as for the unperturbed disc)
    x, z, kind, start, index = prepare(*ring_disc(jitter=0.05, seed=seed))
    flag, nx, nz = arc_free_surface(x, z, kind, start, index, R)
    outer = np.hypot(x, z) > DISC_RADIUS - 0.5 * DX
    assert np.array_equal(flag == 1, outer)
    assert angle_deg(nx[outer], nz[outer], x[outer], z[outer]).max() < 10.0
    # lattice disc: nothing deeper than 1.5 dx (measured 1.01 dx at most: a rim particle one
    # lattice site in, pushed outwards)
    x, z, kind, start, index = prepare(*lattice_disc(jitter=0.05, seed=seed))
    flag, _, _ = arc_free_surface(x, z, kind, start, index, R)
    assert (DISC_RADIUS - np.hypot(x, z))[flag == 1].max() < 1.5 * DX


# --------------------------------------------------------------- cross-check against spokes


def test_arc_method_against_spoke_sampling():
    """Random cloud (seeded, mean spacing ~dx) against a brute-force spoke test: a particle is on
    the surface iff some point of its circle (3600 spokes) lies outside every neighbour's circle.
    Spokes can miss gaps narrower than 0.1 degree, never invent one, so: every spoke-surface
    particle is arc-flagged, and arc-only flags are rare."""
    rng = np.random.default_rng(11)
    n = 400
    x = rng.uniform(0.0, 20 * DX, n)
    z = rng.uniform(0.0, 20 * DX, n)
    kind = np.where(rng.uniform(size=n) < 0.2, BOUNDARY, FLUID).astype(np.int8)
    x, z, kind, start, index = prepare(x, z, kind)
    flag, nx, nz = arc_free_surface(x, z, kind, start, index, R)
    t = np.linspace(0.0, 2 * math.pi, 3600, endpoint=False)
    spoke = np.zeros(x.size, bool)
    for i in np.flatnonzero(kind == FLUID):
        px = x[i] + R * np.cos(t)
        pz = z[i] + R * np.sin(t)
        d = np.hypot(x - x[i], z - z[i])
        nb = (d < 2 * R) & (d > 0)
        inside = np.zeros(t.size, bool)
        for j in np.flatnonzero(nb):
            inside |= np.hypot(px - x[j], pz - z[j]) < R
        spoke[i] = not inside.all()
        if flag[i] and nb.any():
            # the point of the circle the normal points at is outside every neighbour's circle
            qx, qz = x[i] + R * nx[i], z[i] + R * nz[i]
            assert np.hypot(qx - x[nb], qz - z[nb]).min() >= R * (1.0 - 1e-9)
    assert np.all(flag[spoke] == 1)
    assert np.all(flag[kind == BOUNDARY] == 0)
    assert np.count_nonzero((flag == 1) & ~spoke) <= 0.01 * n
