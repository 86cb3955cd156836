import shutil
import subprocess
import sys
from pathlib import Path

import pytest


ROOT = Path(__file__).resolve().parents[1]


def scene_generator(script="wave_scene", section="wave_tank", config="quick.yaml"):
    """One of the study's scene generator scripts as a module, and a section of the study's
    settings: quick.yaml's, or with ``config="full.yaml"`` full.yaml's on top of them, as
    ``--configfile`` extends the Snakefile's quick.yaml."""
    import importlib.util

    import yaml
    from snakemake.utils import update_config

    spec = importlib.util.spec_from_file_location(script, ROOT / "workflow" / "scripts" / f"{script}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    settings = yaml.safe_load((ROOT / "workflow" / "config" / "quick.yaml").read_text())[section]
    if config != "quick.yaml":
        update_config(settings, yaml.safe_load((ROOT / "workflow" / "config" / config).read_text())[section])
    return module, settings


def wave_scene_generator():
    return scene_generator()


def test_snakemake_dry_run_plans_every_scene():
    # snakemake is a dependency of the project: a missing one must fail here, not skip
    exe = str(Path(sys.executable).parent / "snakemake")
    if not Path(exe).exists():
        exe = shutil.which("snakemake") or exe
    proc = subprocess.run([exe, "-n", "--forceall", "--cores", "1", "--directory", str(ROOT), "--snakefile", str(ROOT / "Snakefile")], capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr
    log = proc.stdout + proc.stderr  # snakemake 9 writes the job plan to stderr
    for scene in ("still_water", "standing_wave", "dam_break"):
        for solver in ("wcsph", "isph"):
            assert f"results/runs/{scene}_{solver}.nc" in log
    assert "foundation_figure" in log and "foundation_accuracy" in log
    for method in ("isph", "wcsph"):
        assert f"results/runs/sway/{method}_w1_a0.1_r5.nc" in log
        assert f"results/runs/semicircle_sway/{method}_w0.9_a0.1_r5.nc" in log
    assert "sway_comparison" in log and "sway_figure" in log
    for target in ("results/tables/sway_comparison.csv", "results/figures/semicircle_sway.png", "results/tables/semicircle_sway_comparison.csv"):
        assert target in log
    # a method whose name extends another's is not split at the wrong underscore
    assert "wildcards: case=sway, method=wcsph_wendland, w=1, a=0.1, r=5" in log
    # the ISPH ensembles over isph.amg_seed: every ISPH grid point again with each extra seed
    # (the quick study has the semicircle's; the rectangle's is in full.yaml)
    assert "results/tables/semicircle_sway_ensemble.csv" in log and "results/tables/sway_ensemble.csv" not in log
    for w, seed in ((0.6, 1), (1.2, 2)):
        assert f"results/runs/semicircle_sway/isph_w{w}_a0.1_r5_s{seed}.nc" in log
    assert "wildcards: case=semicircle_sway, method=isph, w=0.6, a=0.1, r=5, seed=1" in log
    assert "run_sway_member" in log
    assert "results/runs/semicircle_sway/wcsph_w0.6_a0.1_r5_s1.nc" not in log  # WCSPH has no seed
    # the stability grid: every case, solver and swept value, and its table
    for run in ("time_step_isph_1", "sound_speed_wcsph_5", "steep_wave_wcsph_0.1", "sway_amplitude_isph_0.05"):
        assert f"results/runs/stability/{run}.nc" in log
    assert "results/runs/stability/sound_speed_isph_5.nc" not in log  # a WCSPH-only case
    assert "results/tables/stability.csv" in log
    # the timing table waits for every run, ensemble members included
    timing = log[log.index("rule study_timing"):]
    timing = timing[:timing.index("output:")]
    for run in ("results/runs/dam_break_isph.nc", "results/runs/wave_tank/wcsph_corrected_kd1_r20.nc", "results/runs/semicircle_sway/isph_w1.2_a0.1_r5_s2.nc", "results/runs/sway/wcsph_w1_a0.2_r5.nc", "results/runs/stability/time_step_wcsph_0.5.nc"):
        assert run in timing


def test_the_full_study_plans_with_no_total_core_count_as_on_a_cluster(tmp_path):
    """A cluster executor (the SLURM profile: jobs, no cores) leaves workflow.cores undefined; a
    rule that read it for its threads stopped the whole study before it planned anything. The
    dry-run executor with ``nodes`` and no ``cores`` is that situation without a cluster."""
    from snakemake.api import SnakemakeApi
    from snakemake.settings.types import ConfigSettings, OutputSettings, ResourceSettings

    for item in ("Snakefile", "workflow"):
        (shutil.copytree if (ROOT / item).is_dir() else shutil.copy)(ROOT / item, tmp_path / item)
    with SnakemakeApi(OutputSettings(quiet=None)) as api:
        workflow = api.workflow(resource_settings=ResourceSettings(nodes=100), config_settings=ConfigSettings(configfiles=[tmp_path / "workflow" / "config" / "full.yaml"]), snakefile=tmp_path / "Snakefile", workdir=tmp_path)
        workflow.dag().execute_workflow(executor="dryrun")


def test_a_new_grid_point_leaves_the_other_scenes_alone(tmp_path):
    """Snakemake re-runs a job whose params changed, and everything downstream of it. A scene's
    params are its own grid point's settings, so adding a frequency to the grid must not touch
    an existing scene (with the whole section as params, it re-made every scene and re-ran every
    run of the grid)."""
    import yaml

    exe = str(Path(sys.executable).parent / "snakemake")
    for item in ("Snakefile", "workflow"):
        (shutil.copytree if (ROOT / item).is_dir() else shutil.copy)(ROOT / item, tmp_path / item)
    target = "results/scenes/wave_tank/wcsph_corrected_kd1_r10.yaml"

    def snakemake(*args):
        proc = subprocess.run([exe, target, "--cores", "1", *args], capture_output=True, text=True, cwd=tmp_path)
        assert proc.returncode == 0, proc.stderr
        return proc.stdout + proc.stderr

    snakemake("-q")
    config = tmp_path / "workflow" / "config" / "quick.yaml"
    settings = yaml.safe_load(config.read_text())
    settings["wave_tank"]["kd"].append(2.0)
    settings["wave_tank"]["methods"]["wcsph_extra"] = {"solver": "wcsph"}
    config.write_text(yaml.safe_dump(settings))
    assert "Nothing to be done" in snakemake("-n")


def test_wave_scene_of_the_grid_loads_and_gives_the_steady_window(tmp_path):
    """The study's scene generator writes a valid wave_tank scene whose simulated time gives the
    farthest gauge the configured number of whole steady periods."""
    import math

    import yaml

    from analysis.harmonics import steady_window
    from analysis.wave_tank import REFLECTION_MARGIN_PERIODS
    from solver.scenes import build_scene, load_config

    module, settings = wave_scene_generator()
    out = tmp_path / "scene.yaml"
    assert module.main(["--method", "isph", "--kd", "0.6", "--depth-over-dx", "10", "--settings", yaml.safe_dump(settings), "-o", str(out)]) == 0
    cfg = load_config(str(out))
    assert cfg.solver == "isph" and cfg.wave.kd == 0.6 and math.isclose(cfg.tank.depth / cfg.resolution.dx, 10.0)
    scene = build_scene(cfg)
    omega = scene.attributes["wave_omega"][0]
    x_far = max(scene.probes.gauge_x)
    window = steady_window(x_far, omega, cfg.tank.depth, scene.attributes["paddle_ramp_duration"][0], reflection_distance=scene.attributes["damping_start"][0] - x_far, t_end=cfg.time.end, reflection_margin_periods=REFLECTION_MARGIN_PERIODS)
    assert window.n_periods >= settings["window_periods"], window


def test_wave_scene_method_sets_solver_kernel_and_support(tmp_path):
    """A study method is the solver plus, where given, kernel and h/dx; an unknown method or key
    stops the generator with a one-line error naming the method."""
    import pytest
    import yaml

    from solver.scenes import load_config

    module, settings = wave_scene_generator()
    out = tmp_path / "scene.yaml"
    assert module.main(["--method", "wcsph_wendland", "--kd", "1.0", "--depth-over-dx", "10", "--settings", yaml.safe_dump(settings), "-o", str(out)]) == 0
    cfg = load_config(str(out))
    assert (cfg.solver, cfg.kernel, cfg.resolution.h_over_dx) == ("wcsph", "wendland_c2", 1.7)
    assert module.main(["--method", "wcsph", "--kd", "1.0", "--depth-over-dx", "10", "--settings", yaml.safe_dump(settings), "-o", str(out)]) == 0
    cfg = load_config(str(out))
    assert (cfg.solver, cfg.kernel, cfg.resolution.h_over_dx) == ("wcsph", "quartic", 1.3)
    with pytest.raises(SystemExit, match="no method 'sph'"):
        module.main(["--method", "sph", "--kd", "1.0", "--depth-over-dx", "10", "--settings", yaml.safe_dump(settings), "-o", str(tmp_path / "x.yaml")])
    settings["methods"]["odd"] = {"solver": "wcsph", "alpha": 0.1}
    with pytest.raises(SystemExit, match="methods.odd"):
        module.main(["--method", "odd", "--kd", "1.0", "--depth-over-dx", "10", "--settings", yaml.safe_dump(settings), "-o", str(tmp_path / "x.yaml")])
    assert not (tmp_path / "x.yaml").exists()


def test_wave_scene_method_sets_the_viscosity_model(tmp_path):
    """A method's ``viscosity`` becomes the scene's fluid.viscosity (the scene default,
    artificial, where it is not given); a model the solver does not have is refused by name."""
    import pytest
    import yaml

    from solver.scenes import load_config

    module, settings = wave_scene_generator()
    settings["methods"]["wendland_laminar"] = {"solver": "wcsph", "kernel": "wendland_c2", "h_over_dx": 1.7, "viscosity": "laminar"}
    out = tmp_path / "scene.yaml"
    assert module.main(["--method", "wendland_laminar", "--kd", "1.0", "--depth-over-dx", "10", "--settings", yaml.safe_dump(settings), "-o", str(out)]) == 0
    assert load_config(str(out)).fluid.viscosity == "laminar"
    assert module.main(["--method", "wcsph", "--kd", "1.0", "--depth-over-dx", "10", "--settings", yaml.safe_dump(settings), "-o", str(out)]) == 0
    assert load_config(str(out)).fluid.viscosity == "artificial"
    settings["methods"]["sticky"] = {"solver": "wcsph", "viscosity": "turbulent"}
    with pytest.raises(SystemExit, match="methods.sticky.viscosity.*artificial, laminar, none"):
        module.main(["--method", "sticky", "--kd", "1.0", "--depth-over-dx", "10", "--settings", yaml.safe_dump(settings), "-o", str(tmp_path / "x.yaml")])
    assert not (tmp_path / "x.yaml").exists()


def test_wave_scene_method_sets_the_wcsph_wall_model(tmp_path):
    """A WCSPH method's ``boundary`` becomes the scene's wcsph.boundary (default dbc); an unknown
    model, or the key on an ISPH method (whose dummies are always extrapolated), is refused."""
    import pytest
    import yaml

    from solver.scenes import load_config

    module, settings = wave_scene_generator()
    settings["methods"]["adami"] = {"solver": "wcsph", "boundary": "extrapolated"}
    out = tmp_path / "scene.yaml"
    args = ["--kd", "1.0", "--depth-over-dx", "10", "--settings"]
    assert module.main(["--method", "adami", *args, yaml.safe_dump(settings), "-o", str(out)]) == 0
    assert load_config(str(out)).wcsph.boundary == "extrapolated"
    assert module.main(["--method", "wcsph", *args, yaml.safe_dump(settings), "-o", str(out)]) == 0
    assert load_config(str(out)).wcsph.boundary == "dbc"
    settings["methods"]["soft"] = {"solver": "wcsph", "boundary": "repulsive"}
    with pytest.raises(SystemExit, match="methods.soft.boundary.*dbc, extrapolated"):
        module.main(["--method", "soft", *args, yaml.safe_dump(settings), "-o", str(tmp_path / "x.yaml")])
    settings["methods"]["isph_walls"] = {"solver": "isph", "boundary": "dbc"}
    with pytest.raises(SystemExit, match="methods.isph_walls.boundary is a WCSPH wall model"):
        module.main(["--method", "isph_walls", *args, yaml.safe_dump(settings), "-o", str(tmp_path / "x.yaml")])
    assert not (tmp_path / "x.yaml").exists()


def test_wave_scene_method_sets_the_wcsph_gradient_correction(tmp_path):
    """A WCSPH method's ``gradient_correction`` becomes the scene's wcsph.gradient_correction
    (default off) next to its wall model; a non-boolean, or the key on an ISPH method, is refused."""
    import pytest
    import yaml

    from solver.scenes import load_config

    module, settings = wave_scene_generator()
    settings["methods"]["kgc"] = {"solver": "wcsph", "boundary": "extrapolated", "gradient_correction": True}
    out = tmp_path / "scene.yaml"
    args = ["--kd", "1.0", "--depth-over-dx", "10", "--settings"]
    assert module.main(["--method", "kgc", *args, yaml.safe_dump(settings), "-o", str(out)]) == 0
    config = load_config(str(out))
    assert config.wcsph.gradient_correction is True and config.wcsph.boundary == "extrapolated"
    assert module.main(["--method", "wcsph", *args, yaml.safe_dump(settings), "-o", str(out)]) == 0
    assert load_config(str(out)).wcsph.gradient_correction is False
    settings["methods"]["maybe"] = {"solver": "wcsph", "gradient_correction": "yes"}
    with pytest.raises(SystemExit, match="methods.maybe.gradient_correction is 'yes'; use true or false"):
        module.main(["--method", "maybe", *args, yaml.safe_dump(settings), "-o", str(tmp_path / "x.yaml")])
    settings["methods"]["isph_kgc"] = {"solver": "isph", "gradient_correction": True}
    with pytest.raises(SystemExit, match="methods.isph_kgc.gradient_correction is a WCSPH option"):
        module.main(["--method", "isph_kgc", *args, yaml.safe_dump(settings), "-o", str(tmp_path / "x.yaml")])
    assert not (tmp_path / "x.yaml").exists()


def test_wave_scene_method_sets_where_the_gradient_correction_acts(tmp_path):
    """``correction_min_determinant`` and ``correction_blend_width`` become the scene's; a value
    outside the schema's range is refused with the range, and neither key is taken on ISPH."""
    import pytest
    import yaml

    from solver.scenes import load_config

    module, settings = wave_scene_generator()
    settings["methods"]["blend"] = {"solver": "wcsph", "gradient_correction": True, "correction_min_determinant": 0.5, "correction_blend_width": 0.3}
    out = tmp_path / "scene.yaml"
    args = ["--kd", "1.0", "--depth-over-dx", "10", "--settings"]
    assert module.main(["--method", "blend", *args, yaml.safe_dump(settings), "-o", str(out)]) == 0
    config = load_config(str(out))
    assert (config.wcsph.correction_min_determinant, config.wcsph.correction_blend_width) == (0.5, 0.3)
    settings["methods"]["wide"] = {"solver": "wcsph", "gradient_correction": True, "correction_blend_width": 2.0}
    with pytest.raises(SystemExit, match=r"methods.wide.correction_blend_width is 2.0; use .*1"):
        module.main(["--method", "wide", *args, yaml.safe_dump(settings), "-o", str(tmp_path / "x.yaml")])
    settings["methods"]["isph_blend"] = {"solver": "isph", "correction_blend_width": 0.3}
    with pytest.raises(SystemExit, match="methods.isph_blend.correction_blend_width is a WCSPH option"):
        module.main(["--method", "isph_blend", *args, yaml.safe_dump(settings), "-o", str(tmp_path / "x.yaml")])
    assert not (tmp_path / "x.yaml").exists()


def test_wave_scene_method_sets_the_isph_wall_stabilisation_and_refuses_it_on_wcsph(tmp_path):
    """``wall_stabilisation`` becomes an ISPH method's ``isph.wall_stabilisation``; a WCSPH method,
    which solves no pressure equation, may not set it."""
    import pytest
    import yaml

    from solver.scenes import load_config

    module, settings = wave_scene_generator()
    settings["methods"]["held"] = {"solver": "isph", "wall_stabilisation": 0.5}
    out = tmp_path / "scene.yaml"
    args = ["--kd", "1.0", "--depth-over-dx", "10", "--settings"]
    assert module.main(["--method", "held", *args, yaml.safe_dump(settings), "-o", str(out)]) == 0
    assert load_config(str(out)).isph.wall_stabilisation == 0.5
    settings["methods"]["wcsph_held"] = {"solver": "wcsph", "wall_stabilisation": 0.5}
    with pytest.raises(SystemExit, match="methods.wcsph_held.wall_stabilisation is an ISPH option"):
        module.main(["--method", "wcsph_held", *args, yaml.safe_dump(settings), "-o", str(tmp_path / "x.yaml")])
    assert not (tmp_path / "x.yaml").exists()


def test_sway_scene_of_the_grid_gives_the_force_its_steady_window(tmp_path):
    """The sway generator writes a valid sway_section scene whose simulated time and tank give
    the force fit the configured number of whole periods before a reflection could return."""
    import math

    import yaml

    from analysis.harmonics import steady_window
    from solver.scenes import build_scene, load_config

    module, settings = scene_generator("sway_scene", "sway")
    out = tmp_path / "sway.yaml"
    for omega_prime in (0.5, 1.5):
        assert module.main(["--method", "isph", "--omega-prime", str(omega_prime), "--amplitude-over-draft", "0.2", "--draft-over-dx", "5", "--settings", yaml.safe_dump(settings), "-o", str(out)]) == 0
        cfg = load_config(str(out))
        assert cfg.solver == "isph" and cfg.motion.omega_prime == omega_prime
        assert math.isclose(cfg.motion.amplitude, 0.2 * cfg.section.draft) and math.isclose(cfg.section.draft / cfg.resolution.dx, 5.0)
        scene = build_scene(cfg)
        attrs = {k: v[0] for k, v in scene.attributes.items()}
        to_wall = attrs["tank_half_length"] - 0.5 * attrs["section_beam"]
        window = steady_window(0.0, attrs["sway_omega"], cfg.tank.depth, attrs["sway_ramp_duration"], reflection_distance=to_wall, t_end=cfg.time.end)
        assert window.n_periods >= settings["window_periods"], window


def test_semicircle_grid_builds_vugts_section(tmp_path):
    """The semicircle grid's scenes are semicircles of radius B/2 = T on the fluid's lattice."""
    import math

    import pytest
    import yaml

    from solver.scenes import build_scene, load_config

    module, settings = scene_generator("sway_scene", "semicircle_sway")
    out = tmp_path / "semicircle.yaml"
    assert module.main(["--method", "wcsph", "--omega-prime", "0.9", "--amplitude-over-draft", "0.1", "--draft-over-dx", "5", "--settings", yaml.safe_dump(settings), "-o", str(out)]) == 0
    cfg = load_config(str(out))
    assert cfg.section.shape == "semicircle" and cfg.section.draft == 0.5 * cfg.section.beam
    scene = build_scene(cfg)
    assert scene.attributes["section_area"][0] == pytest.approx(0.5 * math.pi * cfg.section.draft**2)


def test_steepness_by_kd_overrides_one_frequency_of_the_grid():
    """The full study runs kd = 0.6 at H/L = 0.005 (its Ursell number at 0.02 is 23); the other
    frequencies keep ``steepness``. The Snakefile hands the settings over as JSON, whose keys are
    strings: both spellings must select the same run."""
    import json

    import yaml

    module, _ = wave_scene_generator()
    full = yaml.safe_load((ROOT / "workflow" / "config" / "full.yaml").read_text())["wave_tank"]
    for settings in (full, json.loads(json.dumps(full))):
        assert module.scene({"solver": "isph"}, 0.6, 40, settings)["wave"]["steepness"] == 0.005
        assert module.scene({"solver": "isph"}, 1.0, 40, settings)["wave"]["steepness"] == full["steepness"]


def test_sway_ensemble_member_scene_sets_only_the_seed(tmp_path):
    """A member's scene is the grid run's scene plus isph.amg_seed; WCSPH, which has no seed, is
    refused with the reason."""
    import pytest
    import yaml

    from solver.scenes import load_config

    module, settings = scene_generator("sway_scene", "semicircle_sway")
    common = ["--omega-prime", "0.6", "--amplitude-over-draft", "0.1", "--draft-over-dx", "5", "--settings", yaml.safe_dump(settings)]
    grid, member = tmp_path / "grid.yaml", tmp_path / "member.yaml"
    assert module.main(["--method", "isph", *common, "-o", str(grid)]) == 0
    assert module.main(["--method", "isph", *common, "--seed", "3", "-o", str(member)]) == 0
    a, b = yaml.safe_load(grid.read_text()), yaml.safe_load(member.read_text())
    assert b.pop("isph") == {"amg_seed": 3} and a == b
    assert load_config(str(member)).isph.amg_seed == 3
    with pytest.raises(SystemExit, match="has no seed"):
        module.main(["--method", "wcsph", *common, "--seed", "3", "-o", str(tmp_path / "w.yaml")])
    assert not (tmp_path / "w.yaml").exists()


@pytest.mark.parametrize("config", ["quick.yaml", "full.yaml"])
def test_every_study_method_writes_a_scene_with_its_options(tmp_path, config):
    """Each wave-tank method of both study configurations (full.yaml as Snakemake reads it, on top
    of quick.yaml) writes a scene that loads, with the model options the method names: a method
    edited in a config is checked here, not first on the cluster."""
    import yaml

    from solver.scenes import load_config

    module, settings = scene_generator(config=config)
    assert settings["methods"]
    for name, method in settings["methods"].items():
        out = tmp_path / f"{name}.yaml"
        assert module.main(["--method", name, "--kd", "1.0", "--depth-over-dx", "10", "--settings", yaml.safe_dump(settings), "-o", str(out)]) == 0
        cfg = load_config(str(out))
        assert cfg.solver == method["solver"], name
        for key, (group, field) in module.METHOD_FIELDS.items():
            if key in method and not (cfg.solver == "isph" and group == "wcsph"):
                assert getattr(getattr(cfg, group), field) == method[key], (name, key)
