"""Time integrators: one object per solver that advances a particle set by one time step.

An integrator owns its work arrays and the neighbour list; the kernels it calls are plain numba
functions in ``wcsph`` (and ``isph``). ``step(t, t_end)`` advances from t and returns the step.
"""

from __future__ import annotations

import time

import numpy as np
import pyamg
from scipy.sparse import linalg as splinalg

from . import isph, wcsph
from .energy_budget import EnergyBudget, fluid_kinetic_energy, shift_potential_energy
from .errors import HealthError
from .kernels import kernel_id
from .motion import apply_motions, set_accelerations, set_velocities
from .free_surface import arc_free_surface, divergence_free_surface, position_divergence
from .neighbours import VerletList, max_displacement
from .particles import FLUID
from .renormalisation import renormalisation_matrices
from .shifting import apply_shift, shifting_displacements


def step_to(dt: float, t: float, t_end: float) -> float:
    """The step to take from t towards t_end (the next sample time) with stable step ``dt``.

    Within two steps of t_end the remainder is split in two equal steps, so that no step is shorter
    than dt / 2. A sliver step (t_end - t << dt) is harmless for WCSPH but not for ISPH, whose
    projection pressure scales as 1 / dt: on a swaying section (T/dx = 5, CFL 0.1) a 4e-6 s sliver
    before a sample made pressures and accelerations spike and the time step collapse at
    t = 1.78 s; without slivers the same run completes.
    """
    remaining = t_end - t
    if remaining <= dt:
        return remaining
    if remaining < 2.0 * dt:
        return 0.5 * remaining
    return dt


class WcsphIntegrator:
    """Symplectic predictor-corrector WCSPH, two rate evaluations per step."""

    evaluations_per_step = 2
    #: the body force is the pair reaction: the momentum this solver's pair forces exchange with a body
    body_force_estimate = "pair"
    #: the compressibility the health check bounds (solver.timeloop.DENSITY_BOUNDS), as a series:
    #: how near a run came to failing, where the check only says that it did
    series = {"density_deviation_max": ("largest |rho / rho0 - 1| over the fluid particles", "1")}
    snapshot_variables: dict = {}

    @staticmethod
    def snapshot_fields():
        return {}

    def sampled_series(self) -> dict[str, float]:
        """``series`` at the current state (computed at the sample, so a resumed run reads the same)."""
        p = self.particles
        rho = p.rho[p.kind == FLUID]
        return {"density_deviation_max": float(np.abs(rho / self.rho0 - 1.0).max()) if rho.size else 0.0, **self.budget.totals}

    def __init__(self, scene, boundary_forces: bool = False):
        cfg = scene.config
        self.scene = scene
        self.particles = scene.particles
        self.h = scene.h
        self.kernel = kernel_id(cfg.kernel)
        self.c0 = scene.sound_speed
        self.rho0 = scene.rho0
        self.g = scene.gravity
        self.cfl = cfg.time.cfl
        self.viscosity = wcsph.VISCOSITY_IDS[cfg.fluid.viscosity]
        self.alpha = cfg.fluid.alpha
        self.nu = cfg.fluid.kinematic_viscosity if cfg.fluid.viscosity == "laminar" else 0.0
        self.diffusion = wcsph.DIFFUSION_IDS[cfg.wcsph.density_diffusion]
        self.delta = cfg.wcsph.delta
        self.boundary_forces = boundary_forces
        self.motions = list(scene.motions)
        self.neighbours = VerletList(self.h, cfg.wcsph.neighbour_skin * self.h)
        n = self.particles.n
        self.extrapolated_walls = cfg.wcsph.boundary == "extrapolated"
        self.split_depth = cfg.wcsph.split_depth * self.h if cfg.wcsph.pressure_gradient == "hydrostatic_split" else 0.0
        self.split_clearance = cfg.wcsph.split_clearance if cfg.wcsph.split_clearance is not None else scene.trough_depth
        self.damping = scene.damping
        # per-particle wall acceleration for the extrapolated dummy pressure: zero on fixed walls,
        # the prescribed acceleration on moving groups (DBC dummies do not use it)
        self.wall_ax, self.wall_az = np.zeros(n if self.extrapolated_walls else 1), np.zeros(n if self.extrapolated_walls else 1)
        self.ax, self.az, self.drho, self.mu_max = (np.zeros(n) for _ in range(4))
        if self.split_depth > 0.0:
            self.pair_pressure = np.zeros(n)
        self.x_n, self.z_n, self.u_n, self.w_n, self.rho_n = (np.zeros(n) for _ in range(5))
        self.gradient_correction = cfg.wcsph.gradient_correction
        self.correction_min_determinant = cfg.wcsph.correction_min_determinant
        self.correction_blend_width = cfg.wcsph.correction_blend_width
        # length-1 placeholders when off: the kernel reads them only with gradient correction on
        self.lxx, self.lxz, self.lzz = (np.full(n if self.gradient_correction else 1, v) for v in (1.0, 0.0, 1.0))
        self.volume = np.zeros(n)  # m / rho, refilled at every evaluation without allocating
        # L is kept until a particle has moved correction_refresh since it was built (positions of
        # that build in _l_x, _l_z), and rebuilt with the neighbour list, which re-sorts the particles
        self.correction_refresh = cfg.wcsph.correction_refresh * self.h
        self._l_x, self._l_z = np.zeros(n if self.gradient_correction else 1), np.zeros(n if self.gradient_correction else 1)
        self._l_list_build = -1  # the neighbour list's build count when L was built (-1: never)
        #: how many times L was built (None with the plain term: there is no L)
        self.correction_builds = 0 if self.gradient_correction else None
        self.shifting = cfg.shifting.coefficient if cfg.wcsph.shifting else 0.0
        self.max_shift = cfg.shifting.max_shift * scene.dx
        if self.shifting:
            self.shift_x, self.shift_z = np.zeros(n), np.zeros(n)
        self._half_move = 0.0
        self.budget = EnergyBudget(scene)

    def _rates(self, t: float):
        p = self.particles
        nl = self.neighbours
        wcsph.equation_of_state(p.rho, self.rho0, self.c0, p.p)
        if self.extrapolated_walls:
            if self.motions:
                set_accelerations(self.wall_ax, self.wall_az, p.group, self.motions, t)
            wcsph.extrapolate_wall_pressure(p.x, p.z, p.rho, p.p, p.kind, nl.start, nl.index, self.kernel, self.h, self.rho0, self.c0, self.g, self.wall_ax, self.wall_az)
        pair_pressure = p.p
        if self.split_depth > 0.0:
            pair_pressure = self.pair_pressure
            wcsph.subtract_reference_pressure(p.z, p.p, self.rho0, self.g, self.split_clearance, self.split_depth, pair_pressure)
        np.divide(p.mass, p.rho, out=self.volume)
        if self.gradient_correction and self._correction_stale():
            renormalisation_matrices(p.x, p.z, self.volume, p.kind, nl.start, nl.index, self.kernel, self.h, self.lxx, self.lxz, self.lzz, self.correction_min_determinant, self.correction_blend_width)
            self._l_x[:] = p.x
            self._l_z[:] = p.z
            self._l_list_build = nl.builds
            self.correction_builds += 1
        wcsph.rates(
            p.x, p.z, p.u, p.w, p.rho, pair_pressure, p.mass, p.kind, nl.start, nl.index,
            self.kernel, self.h, self.c0, self.rho0, self.g,
            self.viscosity, self.alpha, self.nu, self.diffusion, self.delta, self.boundary_forces, not self.extrapolated_walls, self.split_clearance, self.split_depth,
            self.gradient_correction, self.lxx, self.lxz, self.lzz, self.volume,
            self.ax, self.az, self.drho, self.mu_max,
        )

    def _correction_stale(self) -> bool:
        if self._l_list_build != self.neighbours.builds or self.correction_refresh == 0.0:
            return True
        p = self.particles
        return max_displacement(p.x, p.z, self._l_x, self._l_z) > self.correction_refresh

    def force_pressure(self) -> np.ndarray:
        """The pressure the pair term acts on (for body forces: see ``solver.body_force``)."""
        return self.pair_pressure if self.split_depth > 0.0 else self.particles.p

    def force_correction(self):
        """(lxx, lxz) of the renormalisation matrices the last evaluation's pair term carried, or
        None with the plain term (for body forces: see ``solver.body_force``)."""
        return (self.lxx, self.lxz) if self.gradient_correction else None

    def time_step(self) -> float:
        p = self.particles
        return self.cfl * min(wcsph.time_step_limits(self.ax, self.az, self.mu_max, p.kind, p.rho, self.rho0, self.h, self.c0, self.nu))

    def step(self, t: float, t_end: float) -> float:
        p, nl = self.particles, self.neighbours
        if nl.stale(p, self._half_move):
            nl.build(p)
        self._rates(t)
        dt = step_to(self.time_step(), t, t_end)
        half_move = 0.5 * dt * wcsph.max_speed(p.u, p.w)
        if nl.stale(p, half_move):
            nl.build(p)  # rare: this step moves faster than the last one predicted
            self._rates(t)
        self._half_move = 1.5 * half_move
        wcsph.predictor(p.x, p.z, p.u, p.w, p.rho, self.ax, self.az, self.drho, p.kind, self.rho0, 0.5 * dt, self.x_n, self.z_n, self.u_n, self.w_n, self.rho_n)
        if self.motions:
            apply_motions(p, self.motions, t + 0.5 * dt)
        self._rates(t + 0.5 * dt)
        wcsph.corrector(p.x, p.z, p.u, p.w, p.rho, self.ax, self.az, self.drho, p.kind, self.rho0, dt, self.x_n, self.z_n, self.u_n, self.w_n, self.rho_n)
        if self.motions:
            apply_motions(p, self.motions, t + dt)
        if self.damping is not None:
            self.budget.add("energy_damping_layers", self.damping.apply(p, dt))
        if self.shifting:
            self._shift(dt)
        return dt

    def checkpoint_state(self) -> dict:
        state = {**{f"nl_{k}": v for k, v in self.neighbours.state().items()}, "half_move": self._half_move, **self.budget.state()}
        if self.gradient_correction:
            state["l_builds"] = self.correction_builds
        if self.gradient_correction and self.correction_refresh > 0.0:
            # the kept L belongs to the state: rebuilding it on resume would change the run
            # (the volumes it was built from are not: every evaluation recomputes them first)
            state.update(l_xx=self.lxx, l_xz=self.lxz, l_zz=self.lzz, l_x=self._l_x, l_z=self._l_z, l_list_build=self._l_list_build)
        return state

    def restore_state(self, state: dict) -> None:
        self.neighbours.restore({k.removeprefix("nl_"): v for k, v in state.items() if k.startswith("nl_")})
        self._half_move = float(state["half_move"])
        self.budget.restore(state)
        if "l_builds" in state:
            self.correction_builds = int(state["l_builds"])
        if "l_xx" in state:  # saved exactly when L is kept (the resumed scene is the saved one)
            for name, array in (("l_xx", self.lxx), ("l_xz", self.lxz), ("l_zz", self.lzz), ("l_x", self._l_x), ("l_z", self._l_z)):
                array[:] = state[name]
            self._l_list_build = int(state["l_list_build"])

    def _shift(self, dt):
        p, nl = self.particles, self.neighbours
        surface, nx, nz = arc_free_surface(p.x, p.z, p.kind, nl.start, nl.index, self.h)
        shifting_displacements(p.x, p.z, p.u, p.w, p.mass / p.rho, p.kind, surface, nx, nz, nl.start, nl.index, self.kernel, self.h, self.scene.dx, self.shifting, dt, self.max_shift, self.shift_x, self.shift_z)
        apply_shift(p.x, p.z, self.shift_x, self.shift_z)
        self.budget.add("energy_shifting", shift_potential_energy(p, self.shift_z, self.g))


AMG_MAX_AGE = 50  # steps one AMG preconditioner serves at most


class IsphIntegrator:
    """Projection ISPH: predictor, PPE (BiCGSTAB + AMG, warm-started), corrector, shifting."""

    evaluations_per_step = 1
    #: ISPH renormalises at every step and keeps no matrices: nothing to count
    correction_builds = None
    #: the body force is the surface pressure integral: the renormalised gradient exchanges no
    #: pairwise momentum with the body's dummies (solver.body_force)
    body_force_estimate = "surface"
    series = {
        "ppe_iterations": ("BiCGSTAB iterations of the last pressure solve", "1"),
        "ppe_residual": ("relative residual of the last pressure solve", "1"),
        "free_surface_particles": ("number of fluid particles flagged as free surface", "1"),
        "ppe_fallbacks": ("pressure solves so far that fell back to the plain Shao-Lo rows", "1"),
    }

    def __init__(self, scene):
        cfg = scene.config
        self.scene = scene
        self.particles = scene.particles
        self.h = scene.h
        self.dx = scene.dx
        self.kernel = kernel_id(cfg.kernel)
        self.rho0 = scene.rho0
        self.g = scene.gravity
        self.cfl = cfg.time.cfl
        self.nu = cfg.fluid.kinematic_viscosity if cfg.fluid.viscosity == "laminar" else 0.0
        self.opts = cfg.isph
        self.shift_coefficient = cfg.shifting.coefficient
        self.max_shift = cfg.shifting.max_shift * scene.dx
        self.motions = list(scene.motions)
        self.neighbours = VerletList(self.h, cfg.isph.neighbour_skin * self.h)
        n = self.particles.n
        self.us, self.ws, self.u_old, self.w_old, self.div, self.ax, self.az = (np.zeros(n) for _ in range(7))
        self.lxx, self.lxz, self.lzz = np.ones(n), np.zeros(n), np.ones(n)
        self.identity_l = (np.ones(n), np.zeros(n), np.ones(n))  # L = I: the plain divergence
        self.divergence_l = (np.ones(n), np.zeros(n), np.ones(n))  # the consistent divergence's L
        self.du, self.dw, self.shift_x, self.shift_z = (np.zeros(n) for _ in range(4))
        self.damping = scene.damping
        self.wall_ax, self.wall_az = np.zeros(n), np.zeros(n)  # zero on fixed walls; moving groups' prescribed acceleration
        self.surface = np.zeros(n, dtype=np.int8)
        self.rho_sum = np.zeros(n)
        self.rho_reference = None
        self.normal_x, self.normal_z = np.zeros(n), np.zeros(n)
        self._move_speed, self._move_shift = 0.0, 0.0  # the next step's move is dt * speed + shift
        self.stats = {"ppe_iterations": 0, "ppe_residual": 0.0, "free_surface_particles": 0, "ppe_fallbacks": 0}
        self.ppe_seconds = 0.0
        self._amg = None
        self._amg_pid = None  # particle identities in the order the AMG hierarchy was built for
        self._amg_age = 0
        self._amg_iterations = None
        self.budget = EnergyBudget(scene)
        #: called as f(volume, dt, divergence_l) between the correction and collision control, when
        #: u*, u^n, u^{n+1}, the pressure and the step's operators are all at hand (analysis.step_energy)
        self.projection_observer = None

    def force_pressure(self) -> np.ndarray:
        return self.particles.p

    def force_correction(self):
        return None  # the renormalised gradient has no pairwise counterpart (solver.body_force)

    def time_step(self) -> float:
        p = self.particles
        fluid = p.kind == FLUID
        vmax = wcsph.max_speed(p.u[fluid], p.w[fluid])
        amax = max(self.g, wcsph.max_speed(self.ax, self.az))  # boundary entries are 0
        limits = [np.sqrt(self.h / amax) if amax > 0 else np.inf, self.h / vmax if vmax > 0 else np.inf]
        if self.nu > 0:
            limits.append(0.125 * self.h * self.h / self.nu)
        return self.cfl * min(limits)

    def detect_free_surface(self, volume):
        p, nl = self.particles, self.neighbours
        if self.opts.free_surface == "arc":
            self.surface, self.normal_x, self.normal_z = arc_free_surface(p.x, p.z, p.kind, nl.start, nl.index, self.h)
        else:
            div = position_divergence(p.x, p.z, p.kind, volume, nl.start, nl.index, self.h, self.kernel)
            self.surface = divergence_free_surface(div, p.kind)
            self.normal_x[:] = 0.0  # this detector gives no normal: shifting then skips surface particles
            self.normal_z[:] = 0.0

    def _density_source(self, dt):
        """Blended source (1 - gamma) rho0 div u*/dt + gamma (rho0 - rho_sum)/dt^2 (Lind et al.
        2012's density-invariant term) on particles with neither a free-surface nor a wall particle
        within 2h: near the surface the truncated summation density reads as a spurious expansion,
        and next to the dummies' layout (corners) it differs from the bulk lattice by up to 0.2%,
        which the 1/dt^2 factor turns into a pressure error of several percent (measured: +3% to
        +4% in still water with gamma = 0.1). None when gamma = 0."""
        gamma = self.opts.density_invariant_blend
        if gamma == 0.0:
            return None
        p, nl = self.particles, self.neighbours
        isph.summation_density(p.x, p.z, p.mass, p.kind, nl.start, nl.index, self.kernel, self.h, self.rho_sum)
        full = (p.kind == FLUID) & ~isph.surface_band(p.x, p.z, p.kind, self.surface, nl.start, nl.index, self.h) & ~isph.wall_band(p.x, p.z, p.kind, nl.start, nl.index, self.h)
        if not full.any():
            return None
        if self.rho_reference is None:
            # the summation density of the initial lattice is rho0 times the kernel's lattice sum
            # (0.99916 for the quartic at h = 1.3 dx): that, not rho0, is the invariant to keep
            self.rho_reference = float(np.median(self.rho_sum[full]))
        blended = (1.0 - gamma) * self.rho0 / dt * self.div + gamma * self.rho0 * (self.rho_reference - self.rho_sum) / (self.rho_reference * dt * dt)
        return np.where(full, blended, np.nan)

    def solve_pressure(self, volume, dt):
        """Solve the PPE; if the corrected system fails, solve the plain one (counted)."""
        try:
            self._solve_pressure(volume, dt, corrected=True)
        except HealthError:
            self._amg = None
            self._solve_pressure(volume, dt, corrected=False)
            self.stats["ppe_fallbacks"] += 1

    def _solve_pressure(self, volume, dt, corrected):
        p, nl = self.particles, self.neighbours
        # Dirichlet at the free surface itself, half a spacing outside the surface particle's
        # centre along its normal (where the wave gauge also puts the surface): p = rho0 g n_z dx/2
        surface_pressure = self.rho0 * self.g * 0.5 * self.dx * np.maximum(self.normal_z, 0.0)
        matrix, rhs = isph.assemble_ppe(p.x, p.z, volume, p.kind, self.surface, surface_pressure, nl.start, nl.index, self.kernel, self.h, self.rho0, dt, self.div, self.g, self.wall_ax, self.wall_az, self.lxx, self.lxz, self.lzz, self._density_source(dt), corrected, p.p, self.opts.consistent_operators, self.divergence_l, self.opts.wall_stabilisation)
        norm_b = float(np.linalg.norm(rhs))
        if norm_b == 0.0:
            p.p[:] = 0.0
            self.stats.update(ppe_iterations=0, ppe_residual=0.0)
            return
        iterations = [0]

        def count(_):
            iterations[0] += 1

        # The matrix changes little from step to step, so an AMG hierarchy stays a good
        # preconditioner for a while: rebuild it only when the solve slows down or it has served
        # AMG_MAX_AGE steps. A neighbour-list rebuild reorders the particles; the old hierarchy
        # then serves through the permutation (by particle identity) instead of being rebuilt.
        if self._amg is None or self._amg_age >= AMG_MAX_AGE:
            self._build_amg(matrix)
        solution, info = splinalg.bicgstab(matrix, rhs, x0=p.p.copy(), rtol=self.opts.ppe_tolerance, atol=0.0, maxiter=self.opts.ppe_max_iterations, M=self._preconditioner(), callback=count)
        if info != 0 and self._amg_age > 0:  # a stale preconditioner: rebuild once and retry
            self._build_amg(matrix)
            iterations[0] = 0
            solution, info = splinalg.bicgstab(matrix, rhs, x0=p.p.copy(), rtol=self.opts.ppe_tolerance, atol=0.0, maxiter=self.opts.ppe_max_iterations, M=self._preconditioner(), callback=count)
        self._amg_age += 1
        if self._amg_iterations is None:
            self._amg_iterations = iterations[0]
        elif iterations[0] > 2 * self._amg_iterations + 5:
            self._amg_age = AMG_MAX_AGE  # slowed down: rebuild next step
        residual = float(np.linalg.norm(rhs - matrix @ solution)) / norm_b
        if info != 0 or not np.isfinite(residual):
            raise HealthError(f"pressure Poisson solve did not converge: relative residual {residual:.3g} after {iterations[0]} iterations (isph.ppe_tolerance = {self.opts.ppe_tolerance:g})")
        if self.opts.pressure_floor is not None:
            isph.floor_fluid_pressure(solution, matrix, rhs, p.kind, self.opts.pressure_floor)
        p.p[:] = solution
        self.stats.update(ppe_iterations=iterations[0], ppe_residual=residual)

    def _build_amg(self, matrix):
        """pyamg estimates the spectral radius for its prolongation smoother from a random start
        vector (numpy's global generator). Unseeded, two runs of one scene got preconditioners
        that differ at 1e-9, solves that differ at 1e-10 of the pressure and, particle motion
        being chaotic, sway forces 1.5 deg and 2% apart: the build is seeded with the scene's
        ``isph.amg_seed``, so a run is bit-reproducible (on a given number of threads)."""
        outside = np.random.get_state()  # leave the caller's global generator as it was
        np.random.seed(self.opts.amg_seed)
        try:
            self._amg = pyamg.smoothed_aggregation_solver(matrix, symmetry="nonsymmetric", max_coarse=200).aspreconditioner()
        finally:
            np.random.set_state(outside)
        self._amg_pid = self.particles.pid.copy()
        self._amg_age, self._amg_iterations = 0, None

    def _preconditioner(self):
        """The AMG preconditioner in the current particle order."""
        pid = self.particles.pid
        if np.array_equal(pid, self._amg_pid):
            return self._amg
        position = np.empty_like(self._amg_pid)
        position[self._amg_pid] = np.arange(pid.shape[0])
        old = position[pid]  # old index of each current row
        amg, n = self._amg, pid.shape[0]

        def apply(r):
            r_old = np.empty_like(r)
            r_old[old] = r.ravel()
            return amg.matvec(r_old)[old]

        return splinalg.LinearOperator((n, n), matvec=apply, dtype=np.float64)

    def step(self, t: float, t_end: float) -> float:
        p, nl = self.particles, self.neighbours
        dt = step_to(self.time_step(), t, t_end)
        # this step's own dt: a step after one shortened to meet a sample is up to twice as long
        if nl.stale(p, dt * self._move_speed + self._move_shift):
            nl.build(p)
        volume = p.mass / p.rho
        self.detect_free_surface(volume)
        self.stats["free_surface_particles"] = int(self.surface.sum())
        self.u_old[:] = p.u
        self.w_old[:] = p.w
        if self.motions:
            # the projection imposes the walls' velocity at the end of the step (through the
            # dummies in the divergence of u*) and their acceleration in the dummy pressure rows
            set_velocities(p, self.motions, t + dt)
            set_accelerations(self.wall_ax, self.wall_az, p.group, self.motions, t + dt)
        isph.predict_velocity(p.x, p.z, p.u, p.w, volume, p.kind, nl.start, nl.index, self.kernel, self.h, self.nu, self.g, dt, self.us, self.ws)
        if self.opts.renormalisation:
            renormalisation_matrices(p.x, p.z, volume, p.kind, nl.start, nl.index, self.kernel, self.h, self.lxx, self.lxz, self.lzz)
        divergence_l = self.identity_l
        if self.opts.consistent_operators and self.opts.renormalisation:
            divergence_l = self.divergence_l
            renormalisation_matrices(p.x, p.z, volume, p.kind, nl.start, nl.index, self.kernel, self.h, *divergence_l, self.opts.divergence_min_determinant, self.opts.divergence_blend_width)
        isph.velocity_divergence(p.x, p.z, self.us, self.ws, volume, p.kind, nl.start, nl.index, self.kernel, self.h, *divergence_l, self.div)
        t0 = time.perf_counter()
        self.solve_pressure(volume, dt)
        self.ppe_seconds += time.perf_counter() - t0
        isph.correct_velocity(p.x, p.z, p.p, volume, p.kind, nl.start, nl.index, self.kernel, self.h, self.rho0, dt, self.lxx, self.lxz, self.lzz, self.us, self.ws, p.u, p.w, self.ax, self.az, self.u_old, self.w_old)
        if self.projection_observer is not None:
            self.projection_observer(volume, dt, divergence_l)
        if self.opts.collision_control:
            before = fluid_kinetic_energy(p)
            isph.collision_control(p.x, p.z, p.u, p.w, p.mass, p.kind, nl.start, nl.index, self.opts.collision_distance * self.dx, self.opts.restitution, self.du, self.dw)
            self.budget.add("energy_collision_control", fluid_kinetic_energy(p) - before)
        isph.advect(p.x, p.z, p.u, p.w, p.kind, dt)
        if self.motions:
            apply_motions(p, self.motions, t + dt)
        if self.damping is not None:
            self.budget.add("energy_damping_layers", self.damping.apply(p, dt))
        if self.opts.shifting:
            shifting_displacements(p.x, p.z, p.u, p.w, volume, p.kind, self.surface, self.normal_x, self.normal_z, nl.start, nl.index, self.kernel, self.h, self.dx, self.shift_coefficient, dt, self.max_shift, self.shift_x, self.shift_z)
            apply_shift(p.x, p.z, self.shift_x, self.shift_z)
            self.budget.add("energy_shifting", shift_potential_energy(p, self.shift_z, self.g))
        # the next step's move, predicted from this one's speed and shift with a 50% margin;
        # counting every shift at its cap (0.1 dx) rebuilt the list, and the AMG hierarchy with
        # it, almost every step once waves arrived (953 rebuilds in 1318 steps, measured on a
        # coarse kd = 0.6 tank)
        shift = wcsph.max_speed(self.shift_x, self.shift_z) if self.opts.shifting else 0.0
        self._move_speed, self._move_shift = 1.5 * wcsph.max_speed(p.u, p.w), 1.5 * min(shift, self.max_shift)
        return dt

    snapshot_variables = {
        "free_surface": ("i1", "particle on the free surface (1 yes, 0 no; PPE Dirichlet row)", "1"),
        "surface_normal_x": ("f4", "outward free-surface normal, x (arc method; 0 where none)", "1"),
        "surface_normal_z": ("f4", "outward free-surface normal, z (arc method; 0 where none)", "1"),
    }

    def snapshot_fields(self):
        return {"free_surface": self.surface, "surface_normal_x": self.normal_x, "surface_normal_z": self.normal_z}

    def sampled_series(self) -> dict[str, float]:
        """``series`` as of the last pressure solve and free-surface detection."""
        return {**{name: float(self.stats[name]) for name in self.series}, **self.budget.totals}

    def checkpoint_state(self) -> dict:
        return {
            **{f"nl_{k}": v for k, v in self.neighbours.state().items()},
            "move_speed": self._move_speed, "move_shift": self._move_shift, "ax": self.ax, "az": self.az,
            "rho_reference": np.nan if self.rho_reference is None else self.rho_reference,
            "ppe_fallbacks": self.stats["ppe_fallbacks"],
            **self.budget.state(),
        }

    def restore_state(self, state: dict) -> None:
        self.neighbours.restore({k.removeprefix("nl_"): v for k, v in state.items() if k.startswith("nl_")})
        if "move_speed" in state:
            self._move_speed, self._move_shift = float(state["move_speed"]), float(state["move_shift"])
        else:  # a checkpoint of 2026-12-22 or earlier: its whole predicted move, as it was used
            self._move_speed, self._move_shift = 0.0, float(state["last_move"])
        self.ax, self.az = state["ax"].copy(), state["az"].copy()
        ref = float(state["rho_reference"])
        self.rho_reference = None if np.isnan(ref) else ref
        self.stats["ppe_fallbacks"] = int(state["ppe_fallbacks"])
        self.budget.restore(state)


INTEGRATORS = {"wcsph": WcsphIntegrator, "isph": IsphIntegrator}


def make_integrator(scene):
    return INTEGRATORS[scene.config.solver](scene)
