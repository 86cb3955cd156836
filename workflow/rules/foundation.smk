# The foundation scenes (issue #2): still water, standing wave and dam break with each solver.

FOUNDATION_SCENES = ["still_water", "standing_wave", "dam_break"]


def runs(scene):
    return expand("results/runs/{scene}_{solver}.nc", scene=scene, solver=SOLVERS)


rule run_scene:
    output:
        "results/runs/{scene}_{solver}.nc",
    log:
        "results/logs/{scene}_{solver}.log",
    benchmark:
        "results/benchmarks/{scene}_{solver}.tsv"
    wildcard_constraints:
        scene="[a-z_]+",
        solver="wcsph|isph",
    # a number, not workflow.cores: a cluster executor leaves the total core count undefined,
    # and reading it stopped the SLURM profile before it planned anything (locally Snakemake
    # caps the count at --cores)
    threads: 2
    shell:
        "{PYTHON} -m solver run {wildcards.scene} -o {output} --set solver={wildcards.solver} --threads {threads} --no-progress 2> {log}"


rule foundation_figure:
    input:
        still=runs("still_water"),
        slosh=runs("standing_wave"),
        dam=runs("dam_break"),
    output:
        report("results/figures/foundation.png", caption="../report/foundation.rst", category="Foundation scenes"),
    shell:
        "{PYTHON} -m analysis.figures foundation --still {input.still} --slosh {input.slosh} --dam {input.dam} -o {output}"


rule foundation_accuracy:
    input:
        still=runs("still_water"),
        slosh=runs("standing_wave"),
    output:
        report("results/tables/foundation_accuracy.csv", caption="../report/foundation.rst", category="Foundation scenes"),
    shell:
        "{PYTHON} -m analysis.figures accuracy --still {input.still} --slosh {input.slosh} -o {output}"
