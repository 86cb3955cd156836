# The radiation problem: forced sway of the rectangle and of Vugts' semicircle over omega' and
# a/T for each method, ISPH ensembles over isph.amg_seed, the comparison with potential flow and
# the experiments, and the figures.

#: the sway grids: the rectangle ("sway") and Vugts' semicircle ("semicircle_sway"), where configured
SWAY_CASES = {case: config[case] for case in ("sway", "semicircle_sway") if case in config}


def sway_runs(settings):
    """(method, omega', a/T, T/dx) of a sway grid: every frequency at the grid amplitudes, plus
    the amplitude sweep at one frequency."""
    methods = list(settings["methods"])
    grid = {(m, float(w), float(a), float(r)) for m in methods for w in settings["omega_prime"] for a in settings["amplitude_over_draft"] for r in settings["draft_over_dx"]}
    sweep = settings.get("amplitude_sweep") or {}
    grid |= {(m, float(sweep["omega_prime"]), float(a), float(r)) for m in methods for a in sweep.get("amplitude_over_draft", []) for r in settings["draft_over_dx"]}
    return sorted(grid)


def sway_run_name(method, omega_prime, amplitude, dx_ratio):
    return f"{method}_w{omega_prime:g}_a{amplitude:g}_r{dx_ratio:g}"


def sway_case_runs(wildcards):
    return [f"results/runs/{wildcards.case}/{sway_run_name(*r)}.nc" for r in sway_runs(SWAY_CASES[wildcards.case])]


def sway_ensemble(case):
    """(methods, seeds) of a sway grid's ensemble over ISPH's round-off (``ensemble``: every grid
    point of these ISPH methods is run again with each of these ``isph.amg_seed``); none if unset."""
    settings = SWAY_CASES[case]
    ensemble = settings.get("ensemble") or {}
    methods, seeds = list(ensemble.get("methods", [])), list(ensemble.get("seeds", []))
    for method in methods:
        if settings["methods"].get(method, {}).get("solver") != "isph":
            raise ValueError(f"{case}.ensemble.methods: {method!r} is not an ISPH method of {case}.methods; only ISPH has a seed to perturb")
    if any(not isinstance(seed, int) or seed < 0 for seed in seeds) or len(set(seeds)) != len(seeds):
        raise ValueError(f"{case}.ensemble.seeds: {seeds} must be distinct integers >= 0 (isph.amg_seed of each extra member)")
    return (methods, seeds) if methods and seeds else ([], [])


def sway_ensemble_runs(wildcards):
    """Every member of the case's ensembles: the grid run (the scene's default seed) and one run
    per extra seed."""
    methods, seeds = sway_ensemble(wildcards.case)
    grid = [r for r in sway_runs(SWAY_CASES[wildcards.case]) if r[0] in methods]
    return [f"results/runs/{wildcards.case}/{sway_run_name(*r)}{suffix}.nc" for r in grid for suffix in ["", *(f"_s{seed}" for seed in seeds)]]


ENSEMBLE_CASES = [case for case in SWAY_CASES if sway_ensemble(case)[0]]
SWAY_TARGETS = [path for case in SWAY_CASES for path in (f"results/tables/{case}_comparison.csv", f"results/figures/{case}.png")]
SWAY_TARGETS += [f"results/tables/{case}_ensemble.csv" for case in ENSEMBLE_CASES]
SWAY_METHODS = sorted({m for settings in SWAY_CASES.values() for m in settings["methods"]})


wildcard_constraints:
    case="|".join(SWAY_CASES),

SWAY_SCENE = "{PYTHON} {input.script} --method {wildcards.method} --omega-prime {wildcards.w} --amplitude-over-draft {wildcards.a} --draft-over-dx {wildcards.r} --settings {params.settings} -o {output}"
#: the grid point's wildcards: numbers only, so "wcsph_wendland_w1_..." must not parse as method
#: wcsph, w = "endland_w1"
SWAY_POINT = dict(method="|".join(SWAY_METHODS), w="[0-9.]+", a="[0-9.]+", r="[0-9.]+")


def sway_settings(wildcards):
    """The case's section for one scene: its method, no grid lists (the seed is an argument)."""
    return point_settings(SWAY_CASES[wildcards.case], drop=("omega_prime", "amplitude_over_draft", "amplitude_sweep", "draft_over_dx", "ensemble"), methods=[wildcards.method])


#: the sway scene script and what it imports (the study's shared method table is wave_scene's)
SWAY_SCENE_INPUT = dict(script=SCENE_SCRIPTS["sway_scene"], imports=[SCENE_SCRIPTS["wave_scene"], SCENE_SCRIPTS["scene_file"]])


rule sway_scene:
    input:
        **SWAY_SCENE_INPUT,
    output:
        "results/scenes/{case}/{method}_w{w}_a{a}_r{r}.yaml",
    wildcard_constraints:
        **SWAY_POINT,
    params:
        settings=sway_settings,
    shell:
        SWAY_SCENE


rule sway_member_scene:
    input:
        **SWAY_SCENE_INPUT,
    output:
        "results/scenes/{case}/{method}_w{w}_a{a}_r{r}_s{seed}.yaml",
    wildcard_constraints:
        **SWAY_POINT,
        seed="[0-9]+",
    params:
        settings=sway_settings,
    shell:
        SWAY_SCENE + " --seed {wildcards.seed}"


SWAY_RUN = "{PYTHON} -m solver run {input} -o {output} --threads {threads} --no-progress 2> {log}"


rule run_sway:
    input:
        "results/scenes/{case}/{name}.yaml",
    output:
        "results/runs/{case}/{name}.nc",
    log:
        "results/logs/{case}/{name}.log",
    benchmark:
        "results/benchmarks/{case}/{name}.tsv"
    wildcard_constraints:
        name=".*_r[0-9.]+",
    threads: 1
    resources:
        runtime=1440,
        mem_mb=4000,
    # exit status 3: the run failed its health check and wrote its output with that status; the
    # comparison keeps its grid point with the status and no fit (ISPH's semicircle at omega' = 1.2
    # failed so on 2026-12-17, one particle through the section at t = 3.69 s), and the study goes on
    shell:
        SWAY_RUN + " || test $? -eq 3"


rule run_sway_member:
    input:
        "results/scenes/{case}/{name}.yaml",
    output:
        "results/runs/{case}/{name}.nc",
    log:
        "results/logs/{case}/{name}.log",
    benchmark:
        "results/benchmarks/{case}/{name}.tsv"
    wildcard_constraints:
        name=".*_r[0-9.]+_s[0-9]+",
    threads: 1
    resources:
        runtime=1440,
        mem_mb=4000,
    # exit status 3 is a run that failed its health check and wrote its output with that status:
    # for an ensemble member that is a result (how often a seed fails), counted by sway_ensemble
    shell:
        SWAY_RUN + " || test $? -eq 3"


rule sway_comparison:
    input:
        sway_case_runs,
    output:
        report("results/tables/{case}_comparison.csv", caption="../report/sway.rst", category="Sway radiation"),
    shell:
        "{PYTHON} -m analysis.sway_comparison {input} -o {output}"


rule sway_ensemble:
    input:
        sway_ensemble_runs,
    output:
        summary=report("results/tables/{case}_ensemble.csv", caption="../report/sway.rst", category="Sway radiation"),
        members="results/tables/{case}_ensemble_members.csv",
    shell:
        "{PYTHON} -m analysis.sway_ensemble {input} --members {output.members} -o {output.summary}"


rule sway_figure:
    input:
        table="results/tables/{case}_comparison.csv",
        ensemble=lambda wildcards: [f"results/tables/{wildcards.case}_ensemble.csv"] if wildcards.case in ENSEMBLE_CASES else [],
    output:
        report("results/figures/{case}.png", caption="../report/sway.rst", category="Sway radiation"),
    params:
        ensemble=lambda wildcards, input: f"--ensemble {input.ensemble}" if input.ensemble else "",
    shell:
        "{PYTHON} -m analysis.sway_figures {input.table} {params.ensemble} -o {output}"
