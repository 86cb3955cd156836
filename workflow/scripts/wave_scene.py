"""Write the scene file of one wave-tank run of the study grid (method, kd, d/dx).

A method is a named entry of the study configuration's ``wave_tank.methods``: the solver and,
optionally, the kernel, h/dx, the Courant number, the viscosity model and (WCSPH) the wall model
and the kernel gradient correction of the pressure term (the scene defaults otherwise). Everything else comes from the
rest of the ``wave_tank`` section. The simulated time
is chosen so that the farthest gauge sees ``window_periods`` whole periods of steady wave: the
front, leaving the paddle at t = 0 at the group velocity, arrives at x / cg, the ramp and one
period of margin pass (as in analysis.harmonics.steady_window), then the window. The tank is made
long enough that a reflection from the start of the damping layer (which reflects a little; the
analysis ends each window where one could return) cannot reach that gauge before the window
ends: the layer starts ``reflection_free_gap`` beyond it (cg (ramp + 1 + window + margin) T / 2,
at least a wavelength) and is the scene's default one wavelength long.
"""

import argparse
import math
import sys
from pathlib import Path

import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))
from scene_file import write_scene_file  # noqa: E402

from solver.config import ConfigError, validate  # noqa: E402
from solver.scenes.common import common_schema  # noqa: E402
from solver.scenes.wave_tank import FRONT_MARGIN_PERIODS, reflection_free_gap  # noqa: E402
from solver.wave_theory import G, group_velocity  # noqa: E402


#: the scene field (section, key) each model option of a method sets; checked against the scene schema
METHOD_FIELDS = {
    "viscosity": ("fluid", "viscosity"),
    "boundary": ("wcsph", "boundary"),
    "gradient_correction": ("wcsph", "gradient_correction"),
    "correction_min_determinant": ("wcsph", "correction_min_determinant"),
    "correction_blend_width": ("wcsph", "correction_blend_width"),
    "correction_refresh": ("wcsph", "correction_refresh"),
    "split_depth": ("wcsph", "split_depth"),
    "wall_stabilisation": ("isph", "wall_stabilisation"),
}
METHOD_KEYS = {"solver", "kernel", "h_over_dx", "cfl", *METHOD_FIELDS}
#: the solver that reads each option of a solver's own scene section, and what to call it when a
#: method of the other solver sets it: ISPH's dummies always take the extrapolated pressure, as
#: rows of its PPE, and its gradients are always renormalised; WCSPH solves no pressure equation
SOLVER_OPTION = {"wcsph": "a WCSPH option (ISPH always renormalises its gradients)", "isph": "an ISPH option (a WCSPH run solves no pressure equation)"}
SOLVER_ONLY = {
    key: (group, "a WCSPH wall model" if key == "boundary" else SOLVER_OPTION[group])
    for key, (group, _) in METHOD_FIELDS.items() if group in SOLVER_OPTION
}
SCENE_SCHEMA = common_schema("wave_tank")


def method_keys(method: dict, dx: float) -> dict:
    """The scene keys a method sets: solver, and kernel, resolution and the model options where given."""
    resolution = {"dx": dx}
    if "h_over_dx" in method:
        resolution["h_over_dx"] = float(method["h_over_dx"])
    options: dict = {}
    for key, (group, field) in METHOD_FIELDS.items():
        if key in method:
            options.setdefault(group, {})[field] = method[key]
    return {
        "solver": method["solver"],
        **({"kernel": method["kernel"]} if "kernel" in method else {}),
        "resolution": resolution,
        **options,
    }


def method_time(method: dict) -> dict:
    """The time-section keys a method sets (its Courant number, where not the default)."""
    return {"cfl": float(method["cfl"])} if "cfl" in method else {}


def method_settings(name: str, settings: dict, section: str = "wave_tank") -> dict:
    methods = settings.get("methods") or {}
    if name not in methods:
        raise SystemExit(f"error: {section}.methods has no method {name!r}; defined: {', '.join(methods) or 'none'}")
    method = dict(methods[name])
    unknown = set(method) - METHOD_KEYS
    if unknown or "solver" not in method:
        raise SystemExit(f"error: {section}.methods.{name} needs 'solver' and allows only {', '.join(sorted(METHOD_KEYS))}; got {', '.join(sorted(method))}")
    for key, (solver, what) in SOLVER_ONLY.items():
        if key in method and method["solver"] != solver:
            raise SystemExit(f"error: {section}.methods.{name}.{key} is {what}; remove it from this {method['solver']} method")
    for key, (group, field) in METHOD_FIELDS.items():
        if key not in method:
            continue
        spec = SCENE_SCHEMA[group][field]
        try:  # the scene schema's own check, so that a method is refused before any scene file is written
            validate({field: method[key]}, {field: spec}, group)
        except ConfigError:
            allowed = "true or false" if spec.type is bool else spec.describe_range()
            raise SystemExit(f"error: {section}.methods.{name}.{key} is {method[key]!r}; use {allowed}") from None
    return method


def steepness_for(kd: float, settings: dict) -> float:
    """H/L of the run at ``kd``: ``steepness``, unless ``steepness_by_kd`` names this kd (its keys
    may be numbers, or strings once the settings have passed through JSON)."""
    for key, value in (settings.get("steepness_by_kd") or {}).items():
        if math.isclose(float(key), kd, rel_tol=1e-9):
            return float(value)
    return float(settings["steepness"])


def scene(method: dict, kd: float, depth_over_dx: float, settings: dict) -> dict:
    depth, g = float(settings["depth"]), G  # the scenes' default gravity
    k = kd / depth
    omega = math.sqrt(g * k * math.tanh(kd))
    period, wavelength = 2 * math.pi / omega, 2 * math.pi / k
    ramp_periods = float(settings["ramp_periods"])
    stations = [float(s) for s in settings["gauges_wavelengths"]]
    x_far = max(stations) * wavelength
    cg = float(group_velocity(omega, depth, g))
    window_periods = int(settings["window_periods"])
    end = math.ceil((x_far / cg + (ramp_periods + FRONT_MARGIN_PERIODS + window_periods) * period) * 1000.0) / 1000.0
    to_wall = reflection_free_gap(omega, depth, g, ramp_periods, window_periods) + wavelength  # the default layer: one wavelength
    dx = depth / depth_over_dx
    length = math.ceil((x_far + to_wall) / dx) * dx
    return {
        "scene": "wave_tank",
        **method_keys(method, dx),
        "tank": {"depth": depth, "length": round(length, 9), "height": depth * float(settings["height_over_depth"])},
        "wave": {"kd": kd, "period": None, "steepness": steepness_for(kd, settings), "height": None, "ramp_periods": ramp_periods},
        "stations": {"gauges_wavelengths": stations, "profile_wavelengths": float(settings["profile_wavelengths"]), "profile_points": int(settings["profile_points"])},
        "time": {"end": end, "probe_interval": round(period / 40, 5), **method_time(method)},
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--method", required=True, help="a name from the settings' methods")
    parser.add_argument("--kd", required=True, type=float)
    parser.add_argument("--depth-over-dx", required=True, type=float)
    parser.add_argument("--settings", required=True, help="the study configuration's wave_tank section, as YAML")
    parser.add_argument("-o", "--output", required=True, type=Path)
    args = parser.parse_args(argv)
    settings = yaml.safe_load(args.settings)
    write_scene_file(args.output, scene(method_settings(args.method, settings), args.kd, args.depth_over_dx, settings), "generated by workflow/scripts/wave_scene.py for the study grid")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
