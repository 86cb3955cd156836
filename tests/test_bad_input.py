"""Bad input: one line naming the field and what is allowed, exit status 2, no output file."""

import re
import subprocess
import sys

import pytest
import yaml

from solver.cli import main
from solver.config import ConfigError
from solver.scenes import default_scene_text, load_config, SCENES

CASES = [
    # (scene file text or None for a missing file, extra --set, expected words in the message)
    ("scene: still_water\nresolution: {dxx: 0.01}\n", [], ["resolution.dxx", "unknown key", "allowed here: dx, h_over_dx"]),
    ("scene: still_water\nresolution: {dx: fine}\n", [], ["resolution.dx", "must be a number"]),
    ("scene: still_water\nresolution: {dx: -0.01}\n", [], ["resolution.dx", "must be > 0"]),
    ("scene: still_water\nresolution: {dx: 0}\n", [], ["resolution.dx", "must be > 0"]),
    ("scene: still_water\nprobes:\n  pressure: [{name: a, x: 5.0, z: -0.1}]\n", [], ["probes.pressure[0].x", "inside the tank"]),
    ("scene: still_water\nprobes:\n  pressure: [{name: a, x: 0.5, z: -3}]\n", [], ["probes.pressure[0].z", "inside the tank"]),
    ("scene: still_water\nprobes:\n  gauges: [{x: 0.5}]\n", [], ["probes.gauges[0].name", "is required"]),
    ("scene: still_water\ntime: {cfl: 1.5}\n", [], ["time.cfl", "<= 1"]),
    ("scene: still_water\nfluid: {viscosity: magic}\n", [], ["fluid.viscosity", "allowed: artificial, laminar, none"]),
    ("scene: still_water\ntank: {depth: 0.5, height: 0.4}\n", [], ["tank.height", "must exceed tank.depth"]),
    ("scene: no_such_scene\n", [], ["scene", "unknown scene", "still_water"]),
    ("resolution: {dx: 0.01}\n", [], ["scene", "is required"]),
    ("scene: still_water\nresolution: [1, 2\n", [], ["not valid YAML", "line"]),
    ("scene: still_water\n", ["resolution.dx=-1"], ["resolution.dx", "must be > 0"]),
    ("scene: still_water\n", ["tank.width=1"], ["tank.width", "unknown key in --set"]),
    ("scene: still_water\nwcsph: {density_diffusion: true}\n", [], ["wcsph.density_diffusion", "must be text"]),
    ("scene: still_water\nresolution: {dx: 1.0e-6}\n", [], ["resolution.dx", "particles, more than 5,000,000", "use dx >="]),
    (None, [], ["does not exist"]),
    ("scene: still_water\nsolver: isph\nisph: {pressure_floor: 100.0}\n", [], ["isph.pressure_floor", "<= 0"]),
    ("scene: still_water\nsolver: isph\nisph: {wall_stabilisation: 1.5}\n", [], ["isph.wall_stabilisation", "<= 1"]),
    # wave tank: physically or geometrically impossible waves and tanks
    ("scene: wave_tank\nwave: {kd: 1.0, steepness: 0.15}\n", [], ["wave.steepness", "breaking limit 0.142 tanh(kd)", "use H <="]),
    ("scene: wave_tank\nwave: {kd: 1.0, steepness: null, height: 0.5}\n", [], ["wave.height", "breaking limit"]),
    ("scene: wave_tank\nwave: {period: 1.5}\n", [], ["wave.kd", "exactly one of wave.kd and wave.period"]),
    ("scene: wave_tank\nwave: {steepness: null}\n", [], ["wave.steepness", "exactly one of wave.steepness and wave.height"]),
    ("scene: wave_tank\ntank: {length: 4.0}\ndamping: {length: 5.0}\nstations: {gauges_wavelengths: [0.5], profile_wavelengths: null}\n", [], ["damping.length", "longer than the tank"]),
    ("scene: wave_tank\ndamping: {length: 1.0}\n", [], ["damping.length", "at least one wavelength"]),
    ("scene: wave_tank\nprobes:\n  gauges: [{name: near, x: 0.05}]\n", [], ["wave.steepness", "paddle stroke S =", "passes the first probe"]),
    ("scene: wave_tank\ntank: {length: 8.0}\nstations: {gauges_wavelengths: [0.5, 2.0]}\n", [], ["stations.gauges_wavelengths[1]", "lies in the damping layer"]),
    ("scene: wave_tank\nstations: {gauges_wavelengths: [0.5, -1.0]}\n", [], ["stations.gauges_wavelengths[1]", "must be > 0"]),
    ("scene: wave_tank\ntank: {height: 0.52}\n", [], ["tank.height", "depth + H + 2 dx"]),
    ("scene: wave_tank\nfluid: {gravity: 0}\n", [], ["fluid.gravity", "must be > 0 for a wave tank"]),
    ("scene: wave_tank\nwave: {ramp_periods: 2.0, stop_periods: 1.5}\n", [], ["wave.stop_periods", "at least wave.ramp_periods"]),
    ("scene: wave_tank\nwave: {ramp_periods: 0, stop_periods: 3.0}\n", [], ["wave.stop_periods", "must be > 0"]),
    ("scene: wave_tank\ntank: {length: 8.0}\nstations: {gauges_wavelengths: [0.5], profile_wavelengths: 1.8}\n", [], ["stations.profile_wavelengths", "in the damping layer"]),
    # an unresolvable wave is named by the field that set it, not by the stroke it would need
    ("scene: wave_tank\nwave: {kd: null, period: 1.0e-9}\n", [], ["wave.period", "a wavelength spans only"]),
    # sway section: faces off the lattice, an over-determined frequency, a section on the bottom
    ("scene: sway_section\nsection: {beam: 0.205}\n", [], ["section.beam", "whole multiple of resolution.dx"]),
    ("scene: sway_section\nmotion: {period: 1.0}\n", [], ["motion.omega_prime", "exactly one of motion.omega_prime and motion.period"]),
    ("scene: sway_section\nsection: {draft: 0.48}\n", [], ["section.draft", "of water under the section"]),
    ("scene: sway_section\ntank: {gap_wavelengths: 0.01}\nstations: {gauges_wavelengths: []}\n", [], ["tank.gap_wavelengths", "reach of its motion and kernel support"]),
    ("scene: sway_section\n", ["resolution.dx=1e-320"], ["resolution.dx", "spacings along"]),
    ("scene: sway_section\nprobes:\n  pressure: [{name: in_body, x: 0.0, z: -0.05}]\n", [], ["probes.pressure[0]", "where the section sweeps"]),
]


@pytest.mark.parametrize("text, overrides, words", CASES)
def test_bad_scene_is_one_line_exit_2_no_output(tmp_path, capsys, text, overrides, words):
    scene = tmp_path / "scene.yaml"
    if text is not None:
        scene.write_text(text)
    out = tmp_path / "run.nc"
    argv = ["run", str(scene), "-o", str(out), "--no-progress"]
    for o in overrides:
        argv += ["--set", o]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    assert err.startswith("error: ")
    for w in words:
        assert w in err, err
    assert list(tmp_path.iterdir()) == ([scene] if text is not None else [])


def test_exit_status_of_the_real_process(tmp_path):
    out = tmp_path / "run.nc"
    proc = subprocess.run([sys.executable, "-m", "solver", "run", "still_water", "-o", str(out), "--set", "resolution.dx=0"], capture_output=True, text=True)
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines() == ["error: scene field 'resolution.dx': must be > 0 m, got 0.0"]
    assert not out.exists()


def test_output_folder_must_exist(tmp_path, capsys):
    assert main(["run", "still_water", "-o", str(tmp_path / "nope" / "run.nc")]) == 2
    assert "does not exist" in capsys.readouterr().err


@pytest.mark.parametrize("name", list(SCENES))
def test_shown_default_scene_round_trips(tmp_path, name):
    """`scenes --show NAME` prints a scene file that loads back to exactly the defaults."""
    path = tmp_path / f"{name}.yaml"
    path.write_text(default_scene_text(name))
    assert load_config(str(path)).to_dict() == load_config(name).to_dict()
    text = path.read_text()
    body = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith(("#", "-"))]
    leaves = [ln for ln in body if not ln.rstrip().endswith(":")]
    assert all("#" in ln for ln in leaves), "every key is commented"
    assert yaml.safe_load(text)["scene"] == name


def test_numbers_written_without_a_dot_are_accepted(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text("scene: still_water\nfluid: {kinematic_viscosity: 1e-6}\n")
    assert load_config(str(path)).fluid.kinematic_viscosity == 1e-6


def test_an_override_fills_a_section_left_empty_in_the_file(tmp_path):
    """A bare "tank:" line is YAML's empty value, which the scene reads as an empty section;
    ``--set tank.depth=...`` must fill it, not call it "not a section"."""
    from solver.scenes import load_config

    scene = tmp_path / "scene.yaml"
    scene.write_text("scene: still_water\ntank:\n")
    assert load_config(str(scene), ["tank.depth=0.3"]).tank.depth == 0.3


@pytest.mark.parametrize("scene, overrides, field", [
    ("still_water", ["resolution.dx=0.03"], "tank.depth"),
    ("still_water", ["tank.length=1.01", "resolution.dx=0.02"], "tank.length"),
    ("standing_wave", ["tank.depth=0.505"], "tank.depth"),
    ("dam_break", ["column.height=0.47", "resolution.dx=0.025"], "column.height"),
    ("wave_tank", ["resolution.dx=0.03"], "tank.depth"),
    ("sway_section", ["tank.depth=0.51", "resolution.dx=0.02"], "tank.depth"),
])
def test_a_length_off_the_lattice_is_refused_by_name(scene, overrides, field):
    """Fluid particles fill whole cells from the wall lines: a depth of 16.67 spacings put the
    still-water surface 1 cm high (dx = 0.03 in 0.5 m), and a tank 0.5 spacings longer left a gap
    of 1.33 dx at the far wall, which nothing reported."""
    from solver.scenes import build_scene

    with pytest.raises(ConfigError, match=f"^scene field '{re.escape(field)}': must be a whole multiple of resolution.dx"):
        build_scene(load_config(scene, overrides))
