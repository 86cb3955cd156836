"""Write the scene file of one run of the study's stability grid (case, solver, swept value).

A case (``stability.cases.<name>`` of the study configuration) is a built-in scene, the keys it
sets away from that scene's defaults (``set``, dotted scene keys) and one swept key with its
values (``sweep``), run with each of its ``solvers``. The scene file is validated against the
scene's schema and built here, so a wrong key or value, or a scene that cannot be built, stops the
workflow at this rule with the field named.
"""

import argparse
import json
import sys
from pathlib import Path

import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))
from scene_file import write_scene_file  # noqa: E402

from solver.config import ConfigError, Section, set_dotted, validate  # noqa: E402
from solver.scenes import build_scene, scene_module  # noqa: E402

SOLVERS = ("wcsph", "isph")
CASE_KEYS = {"scene", "solvers", "set", "sweep"}


def case_settings(name: str, settings: dict) -> dict:
    """The case ``name`` of the ``stability`` settings, its structure checked."""
    cases = settings.get("cases") or {}
    where = f"stability.cases.{name}"
    if name not in cases:
        raise ValueError(f"stability.cases has no case {name!r}; defined: {', '.join(cases) or 'none'}")
    case = cases[name]
    if not isinstance(case, dict) or set(case) - CASE_KEYS or not {"scene", "solvers", "sweep"} <= set(case):
        raise ValueError(f"{where} needs scene, solvers and sweep, and allows only {', '.join(sorted(CASE_KEYS))}; got {', '.join(sorted(case)) if isinstance(case, dict) else case!r}")
    solvers = case["solvers"]
    if not isinstance(solvers, list) or not solvers or set(solvers) - set(SOLVERS) or len(set(solvers)) != len(solvers):
        raise ValueError(f"{where}.solvers must be a list of distinct solvers from {', '.join(SOLVERS)}; got {solvers!r}")
    sweep = case["sweep"]
    if not isinstance(sweep, dict) or len(sweep) != 1:
        raise ValueError(f"{where}.sweep must map exactly one dotted scene key to its values, e.g. {{time.cfl: [0.2, 0.5]}}; got {sweep!r}")
    (key, values), = sweep.items()
    if not isinstance(values, list) or not values or len({f"{v:g}" if isinstance(v, (int, float)) else v for v in values}) != len(values):
        raise ValueError(f"{where}.sweep.{key} must be a non-empty list of distinct values; got {values!r}")
    if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
        raise ValueError(f"{where}.sweep.{key} must be numbers (they name the run files); got {values!r}")
    if not isinstance(case.get("set") or {}, dict):
        raise ValueError(f"{where}.set must map dotted scene keys to values; got {case['set']!r}")
    return case


def value_label(value: float) -> str:
    """How a swept value appears in a run name: ``{value:g}``, as the Snakefile writes it."""
    return f"{value:g}"


def scene(name: str, solver: str, label: str, settings: dict) -> dict:
    """The validated scene document of the run (case ``name``, ``solver``, the swept value whose
    label is ``label``)."""
    case = case_settings(name, settings)
    if solver not in case["solvers"]:
        raise ValueError(f"stability.cases.{name}.solvers does not list {solver!r}")
    (key, values), = case["sweep"].items()
    matching = [v for v in values if value_label(v) == label]
    if not matching:
        raise ValueError(f"stability.cases.{name}.sweep.{key} has no value {label}; it has {', '.join(map(value_label, values))}")
    module = scene_module(case["scene"])
    document = {"scene": case["scene"], "solver": solver}
    try:
        for dotted, value in (case.get("set") or {}).items():
            set_dotted(document, dotted, value, module.SCHEMA)
        set_dotted(document, key, matching[0], module.SCHEMA)
        # building checks what the schema cannot (a wave too high for the walls, a probe outside
        # the tank): the grid's scenes are small, and a bad one then stops here, not mid-study
        build_scene(Section(validate(document, module.SCHEMA)))
    except ConfigError as exc:
        raise ValueError(f"stability.cases.{name}: {exc}") from None
    return document


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--case", required=True, help="a case name of stability.cases")
    parser.add_argument("--solver", required=True, choices=SOLVERS)
    parser.add_argument("--value", required=True, help="the swept value, as it appears in the run name ({value:g})")
    parser.add_argument("--settings", required=True, help="the study configuration's stability section, as JSON or YAML")
    parser.add_argument("-o", "--output", required=True, type=Path)
    args = parser.parse_args(argv)
    try:
        document = scene(args.case, args.solver, args.value, yaml.safe_load(args.settings))
    except ValueError as exc:
        raise SystemExit(f"error: {exc}")
    write_scene_file(args.output, document, f"generated by workflow/scripts/stability_scene.py for the stability grid: {json.dumps([args.case, args.solver, args.value])}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
