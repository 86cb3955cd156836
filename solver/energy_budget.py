"""Energy budget of the time step's non-Hamiltonian parts: what the damping layers, particle
shifting and collision control each do to the fluid's mechanical energy, summed over the run.

With the work W a driven body has done (analysis.stability.work_on_fluid), the mechanical energy's
change E(t) - E(0) splits into W, these terms, and the rest: what the integration of the
equations of motion itself made or lost (time stepping, the pressure solve, the discrete
operators). Each term is the change it makes in one step, exactly: the damping layers and
collision control change velocities only (kinetic energy before and after), shifting moves
particles without changing their velocity (g times the mass-weighted vertical shift). A scene
records only the terms of the parts it runs.
"""

from __future__ import annotations

import numpy as np

from .particles import FLUID

TERMS = {
    "energy_damping_layers": "kinetic energy the damping layers have given the fluid since the start (negative: taken out), per metre of span",
    "energy_shifting": "potential energy particle shifting has given the fluid since the start, per metre of span",
    "energy_collision_control": "kinetic energy collision control has given the fluid since the start (negative: taken out), per metre of span",
}


def budget_terms(scene) -> list[str]:
    """The terms this scene's time step has: a damping layer, shifting, collision control."""
    cfg = scene.config
    terms = []
    if scene.damping is not None:
        terms.append("energy_damping_layers")
    if (cfg.isph.shifting if cfg.solver == "isph" else cfg.wcsph.shifting):
        terms.append("energy_shifting")
    if cfg.solver == "isph" and cfg.isph.collision_control:
        terms.append("energy_collision_control")
    return terms


def budget_series(scene) -> dict[str, tuple[str, str]]:
    """Output series of the scene's terms: name -> (long_name, units)."""
    return {name: (TERMS[name], "J m-1") for name in budget_terms(scene)}


def fluid_kinetic_energy(particles) -> float:
    p = particles
    fluid = p.kind == FLUID
    return 0.5 * float(np.sum(p.mass[fluid] * (p.u[fluid] ** 2 + p.w[fluid] ** 2)))


def fluid_potential_energy(particles, gravity: float) -> float:
    """Gravitational potential energy of the fluid relative to z = 0."""
    p = particles
    fluid = p.kind == FLUID
    return gravity * float(np.sum(p.mass[fluid] * p.z[fluid]))


def shift_potential_energy(particles, shift_z, gravity: float) -> float:
    """Potential energy a shift adds (non-fluid shifts are zero)."""
    return gravity * float(np.dot(particles.mass, shift_z))


class EnergyBudget:
    """Running sums of the scene's terms (J/m)."""

    def __init__(self, scene):
        self.totals = {name: 0.0 for name in budget_terms(scene)}

    def add(self, name: str, energy: float) -> None:
        self.totals[name] += energy

    def state(self) -> dict[str, float]:
        return {f"budget_{k}": v for k, v in self.totals.items()}

    def restore(self, state: dict) -> None:
        for name in self.totals:
            self.totals[name] = float(state[f"budget_{name}"])
