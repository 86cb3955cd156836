# The wave-tank grid (issue #4): each method of wave_tank.methods over kd and d/dx, plus the
# convergence runs; the comparison with linear wavemaker theory, the summary and the figure.

WAVE = config["wave_tank"]


def wave_runs():
    """(method, kd, d/dx) of the wave-tank grid plus the convergence runs, without repeats."""
    methods = list(WAVE["methods"])
    grid = {(m, float(kd), float(r)) for m in methods for kd in WAVE["kd"] for r in WAVE["depth_over_dx"]}
    conv = WAVE.get("convergence") or {}
    grid |= {(m, float(conv["kd"]), float(r)) for m in conv.get("methods", methods) for r in conv.get("depth_over_dx", [])}
    return sorted(grid)


def wave_run_name(method, kd, ddx):
    return f"{method}_kd{kd:g}_r{ddx:g}"


WAVE_RUNS = [f"results/runs/wave_tank/{wave_run_name(*r)}.nc" for r in wave_runs()]

def wave_point_settings(wildcards):
    """The wave_tank section for one scene: its method, its kd's steepness, no grid lists."""
    kd = float(wildcards.kd)
    return point_settings(WAVE, drop=("kd", "depth_over_dx", "convergence"), methods=[wildcards.method], steepness_by_kd=[k for k in WAVE.get("steepness_by_kd") or {} if abs(float(k) - kd) <= 1e-9 * kd])


rule wave_scene:
    input:
        script=SCENE_SCRIPTS["wave_scene"],
        imports=SCENE_SCRIPTS["scene_file"],
    output:
        "results/scenes/wave_tank/{method}_kd{kd}_r{ddx}.yaml",
    wildcard_constraints:
        method="|".join(WAVE["methods"]),
        kd="[0-9.]+",
        ddx="[0-9.]+",
    params:
        settings=wave_point_settings,
    shell:
        "{PYTHON} {input.script} --method {wildcards.method} --kd {wildcards.kd} --depth-over-dx {wildcards.ddx} --settings {params.settings} -o {output}"


rule run_wave_tank:
    input:
        "results/scenes/wave_tank/{name}.yaml",
    output:
        "results/runs/wave_tank/{name}.nc",
    log:
        "results/logs/wave_tank/{name}.log",
    benchmark:
        "results/benchmarks/wave_tank/{name}.tsv"
    # one thread each: these tanks are small enough that two runs side by side use two cores
    # better than one run on both
    threads: 1
    resources:
        runtime=1440,
        mem_mb=4000,
    # exit status 3: the run failed its health check and wrote its output with that status; the
    # comparison keeps its row with the status and no fit, and the study goes on
    shell:
        "{PYTHON} -m solver run {input} -o {output} --threads {threads} --no-progress 2> {log} || test $? -eq 3"


rule wave_comparison:
    input:
        WAVE_RUNS,
    output:
        report("results/tables/wave_tank_comparison.csv", caption="../report/wave_tank.rst", category="Wave tank"),
    shell:
        "{PYTHON} -m analysis.wave_tank {input} -o {output}"


rule wave_figures:
    input:
        "results/tables/wave_tank_comparison.csv",
    output:
        summary=report("results/tables/wave_tank_summary.csv", caption="../report/wave_tank.rst", category="Wave tank"),
        figure=report("results/figures/wave_tank.png", caption="../report/wave_tank.rst", category="Wave tank"),
    params:
        conv_kd=(WAVE.get("convergence") or {}).get("kd", 1.0),
    shell:
        "{PYTHON} -m analysis.wave_figures {input} --summary {output.summary} --figure {output.figure} --profile-kd {params.conv_kd} --convergence-kd {params.conv_kd}"
