# What each run of the study cost: the run files' provenance joined to the jobs' benchmarks.


def every_run():
    """Every run file the study makes: the foundation scenes, the wave-tank grid, each sway case's
    grid and ensemble members, and the stability grid."""
    from types import SimpleNamespace

    sway = set()
    for case in SWAY_CASES:
        sway |= set(sway_case_runs(SimpleNamespace(case=case))) | set(sway_ensemble_runs(SimpleNamespace(case=case)))
    return [path for scene in FOUNDATION_SCENES for path in runs(scene)] + WAVE_RUNS + sorted(sway) + STABILITY_RUNS


rule study_timing:
    input:
        every_run(),
    output:
        report("results/tables/study_timing.csv", caption="../report/timing.rst", category="Cost"),
    shell:
        "{PYTHON} -m analysis.study_timing {input} -o {output}"
