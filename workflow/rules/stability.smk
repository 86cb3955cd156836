# Stiff and extreme cases: each case of stability.cases sweeps one scene key with each listed
# solver; the table says which runs completed and how near they came to failing.

#: the stability grid (stiff and extreme cases): (case, solver, swept value as in the run name)
STABILITY = config.get("stability") or {}
sys.path.insert(0, str(Path(workflow.current_basedir).parent / "scripts"))
import stability_scene  # noqa: E402  (validates the grid's structure before anything runs)


def stability_runs():
    grid = []
    for case in STABILITY.get("cases") or {}:
        settings = stability_scene.case_settings(case, STABILITY)
        (key, values), = settings["sweep"].items()
        grid += [(case, solver, stability_scene.value_label(v)) for solver in settings["solvers"] for v in values]
    return grid


STABILITY_RUNS = [f"results/runs/stability/{case}_{solver}_{value}.nc" for case, solver, value in stability_runs()]
STABILITY_TARGETS = ["results/tables/stability.csv"] if STABILITY_RUNS else []


rule stability_scene:
    input:
        script=SCENE_SCRIPTS["stability_scene"],
        imports=SCENE_SCRIPTS["scene_file"],
    output:
        "results/scenes/stability/{stability_case}_{solver}_{value}.yaml",
    wildcard_constraints:
        stability_case="|".join(STABILITY.get("cases") or {}) or "(?!)",
        solver="wcsph|isph",
        value="[-0-9.e+]+",
    params:
        settings=lambda wildcards: point_settings(STABILITY, cases=[wildcards.stability_case]),
    shell:
        "{PYTHON} {input.script} --case {wildcards.stability_case} --solver {wildcards.solver} --value {wildcards.value} --settings {params.settings} -o {output}"


rule run_stability:
    input:
        "results/scenes/stability/{name}.yaml",
    output:
        "results/runs/stability/{name}.nc",
    log:
        "results/logs/stability/{name}.log",
    benchmark:
        "results/benchmarks/stability/{name}.tsv"
    threads: 1
    resources:
        runtime=240,
        mem_mb=4000,
    # exit status 3 is the point of this grid: a run its health check stopped, written with that
    # status, is a row of the table (the case's stability limit), not a failed workflow
    shell:
        "{PYTHON} -m solver run {input} -o {output} --threads {threads} --no-progress 2> {log} || test $? -eq 3"


rule stability_table:
    input:
        STABILITY_RUNS,
    output:
        report("results/tables/stability.csv", caption="../report/stability.rst", category="Stability"),
    params:
        settings=shlex.quote(json.dumps(STABILITY)),
    shell:
        "{PYTHON} -m analysis.stability {input} --settings {params.settings} -o {output}"
