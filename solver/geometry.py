"""Particle placement: fluid regions on a lattice, walls of dummy particles, hydrostatic state.

Fluid particles sit at the centres of dx-by-dx cells, so a fluid region [x0, x1] x [z0, z1] holds
particles from x0 + dx/2 to x1 - dx/2. Wall (dummy) particles continue the same lattice outward:
the first layer sits dx/2 outside the wall line, the n-th layer (n - 1/2) dx outside. The wall line
is therefore where the fluid region ends, and a closed tank of length L holds exactly L/dx columns.
"""

import numpy as np

from .config import ConfigError


#: more cells than this along one length is an absurd resolution.dx, refused before it overflows
MAX_CELLS_PER_LENGTH = 10**8


def lattice_count(length: float, dx: float) -> int:
    """Number of whole cells of size dx in ``length`` (rounded: lengths are multiples of dx).
    ``dx`` is the scene's resolution.dx."""
    cells = length / dx
    if not cells <= MAX_CELLS_PER_LENGTH:  # also inf and NaN
        raise ConfigError("resolution.dx", f"gives {cells:.3g} spacings along a length of {length:g} m; use a dx of at least {length / MAX_CELLS_PER_LENGTH:.3g} m")
    return max(int(round(cells)), 0)


def fill_rectangle(x0, x1, z0, z1, dx):
    """Cell-centred lattice points filling [x0, x1] x [z0, z1]."""
    nx, nz = lattice_count(x1 - x0, dx), lattice_count(z1 - z0, dx)
    xs = x0 + dx * (np.arange(nx) + 0.5)
    zs = z0 + dx * (np.arange(nz) + 0.5)
    X, Z = np.meshgrid(xs, zs, indexing="ij")
    return X.ravel(), Z.ravel()


def fill_under_surface(x0, x1, z_bottom, surface, dx):
    """Columns of particles from the bottom up to ``surface(x)``, stretched to fit each column.

    Each column at the cell centre x holds n = round((eta - z_bottom)/dx) particles evenly spaced so
    that the top particle sits half a spacing below eta. Returns x, z and the area each particle
    represents (dx times the column's vertical spacing), from which its mass follows.
    """
    nx = lattice_count(x1 - x0, dx)
    xs = x0 + dx * (np.arange(nx) + 0.5)
    eta = np.asarray(surface(xs), dtype=np.float64)
    X, Z, A = [], [], []
    for xc, top in zip(xs, eta):
        n = lattice_count(top - z_bottom, dx)
        if n == 0:
            continue
        dz = (top - z_bottom) / n
        X.append(np.full(n, xc))
        Z.append(z_bottom + dz * (np.arange(n) + 0.5))
        A.append(np.full(n, dx * dz))
    return np.concatenate(X), np.concatenate(Z), np.concatenate(A)


def box_walls(x_left, x_right, z_bottom, z_top, dx, layers=3, left=True, right=True, bottom=True):
    """Dummy-particle layers of an open-topped box whose inner faces are the given lines.

    The bottom layers extend under the side walls so that corners are filled.
    """
    X, Z = [], []
    nx = lattice_count(x_right - x_left, dx)
    nz = lattice_count(z_top - z_bottom, dx)
    if bottom:
        x_lo = -layers if left else 0
        x_hi = nx + layers if right else nx
        cols = x_left + dx * (np.arange(x_lo, x_hi) + 0.5)
        for k in range(layers):
            X.append(cols)
            Z.append(np.full(cols.shape, z_bottom - dx * (k + 0.5)))
    rows = z_bottom + dx * (np.arange(nz) + 0.5)
    for k in range(layers):
        if left:
            X.append(np.full(rows.shape, x_left - dx * (k + 0.5)))
            Z.append(rows)
        if right:
            X.append(np.full(rows.shape, x_right + dx * (k + 0.5)))
            Z.append(rows)
    return np.concatenate(X), np.concatenate(Z)


def hydrostatic_density(z, surface_level, rho0, gravity, sound_speed, gamma=7.0):
    """Density that makes the Tait pressure hydrostatic below ``surface_level`` (rho0 above).

    p = B ((rho/rho0)^gamma - 1), B = rho0 c0^2 / gamma, set to rho0 g (eta - z).
    """
    depth = np.maximum(np.asarray(surface_level) - np.asarray(z), 0.0)
    b = rho0 * sound_speed**2 / gamma
    return rho0 * (1.0 + rho0 * gravity * depth / b) ** (1.0 / gamma)


def lattice_boundary_faces(x, z, inside, dx, subdivisions=4):
    """The faces between a body's lattice cells and the cells around them, as quadrature points.

    ``x, z`` are cell centres of a lattice of spacing ``dx`` and ``inside`` marks the body's
    cells. Every side of an inside cell whose neighbour across it is not an inside cell is a
    boundary face (the staircase a lattice-built body presents to the fluid, which lies half a
    spacing from the outermost body particles). Each face is split into ``subdivisions`` equal
    parts; returns their midpoints, outward unit normals and lengths, so that sum f n ds is the
    midpoint rule for the surface integral of f n over the staircase. A closed staircase has
    sum n ds = 0.
    """
    x, z, inside = np.asarray(x, dtype=float), np.asarray(z, dtype=float), np.asarray(inside, dtype=bool)
    ix = np.rint((x - x.min()) / dx).astype(np.int64)
    iz = np.rint((z - z.min()) / dx).astype(np.int64)
    body = set(zip(ix[inside].tolist(), iz[inside].tolist()))
    n = int(subdivisions)
    offsets = ((np.arange(n) + 0.5) / n - 0.5) * dx
    px, pz, nx, nz = [], [], [], []
    for cx, cz, i, k in zip(x[inside], z[inside], ix[inside].tolist(), iz[inside].tolist()):
        for ex, ez in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            if (i + ex, k + ez) in body:
                continue
            # face centre, then points along the face (perpendicular to its normal)
            fx, fz = cx + 0.5 * dx * ex, cz + 0.5 * dx * ez
            px.append(fx + offsets * abs(ez))
            pz.append(fz + offsets * abs(ex))
            nx.append(np.full(n, float(ex)))
            nz.append(np.full(n, float(ez)))
    if not px:
        empty = np.zeros(0)
        return empty, empty.copy(), empty.copy(), empty.copy(), empty.copy()
    px, pz, nx, nz = (np.concatenate(a) for a in (px, pz, nx, nz))
    return px, pz, nx, nz, np.full(px.shape[0], dx / n)
