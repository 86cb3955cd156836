"""Command line: ``python -m solver run | scenes | bench``.

Exit status: 0 a completed run, 2 bad input (nothing written), 3 a run that failed its health
check (output written, status "failed: ..."), 130 interrupted by Ctrl-C or SIGTERM (output written,
status "interrupted").
"""

from __future__ import annotations

import argparse
import signal
import shlex
import sys
import threading
from pathlib import Path

from .library_threads import cap_library_threads, let_idle_openmp_threads_sleep, library_thread_cap, openmp_wait_policy

#: the names of solver.bench.VARIANTS (not imported here: that would load numba for --help)
BENCH_VARIANTS = ("wcsph", "wcsph_plain", "wcsph_every_l", "isph")

EXIT_BAD_INPUT = 2
EXIT_FAILED_RUN = 3
EXIT_INTERRUPTED = 130


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m solver",
        description="sphwave: 2D WCSPH/ISPH solver for free-surface hydrodynamics.",
    )
    sub = parser.add_subparsers(dest="command", required=True)

    run = sub.add_parser("run", help="run one scene and write a netCDF file", description="Run one scene and write its probe time series (and optional snapshots) to netCDF.")
    run.add_argument("scene", help="scene YAML file, or the name of a built-in scene (runs its defaults)")
    run.add_argument("-o", "--output", required=True, help="netCDF file to write (appears only when the run ends)")
    run.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE", help="override a scene field, e.g. --set resolution.dx=0.01 (repeatable)")
    run.add_argument("--threads", type=int, default=None, help="numba threads, and the cap on the numerical libraries' thread pools where the environment sets none (default: all cores)")
    run.add_argument("--checkpoint-every", type=float, default=None, metavar="SECONDS", help="write a checkpoint every SECONDS of simulated time (RUN.nc.checkpoint.*)")
    run.add_argument("--resume", action="store_true", help="continue from the checkpoint of --output")
    bar = run.add_mutually_exclusive_group()
    bar.add_argument("--progress", dest="progress", action="store_true", default=None, help="show the progress line even when not on a terminal")
    bar.add_argument("--no-progress", dest="progress", action="store_false", help="never show the progress line")

    scenes = sub.add_parser("scenes", help="list built-in scenes, or print one's full default scene file")
    scenes.add_argument("--show", metavar="NAME", help="print the commented default scene file of NAME")

    bench = sub.add_parser("bench", help="print solver throughput (particle-steps per second) and scaling")
    bench.add_argument("--json", action="store_true", help="one JSON object per line")
    bench.add_argument("--sizes", type=int, nargs="+", default=[10_000, 40_000, 160_000], help="approximate particle counts")
    bench.add_argument("--steps", type=int, default=None, help="time steps per measurement (default: scaled to size)")
    bench.add_argument("--threads", type=int, nargs="+", default=None, help="thread counts (default: 1 and all)")
    bench.add_argument("--repeats", type=int, default=3, help="timings per measurement, one after the other on the same run; the fastest is reported (default 3)")
    bench.add_argument("--solvers", nargs="+", choices=BENCH_VARIANTS, default=list(BENCH_VARIANTS), help="solvers to measure (wcsph: the scene default, with wcsph.gradient_correction and its matrices kept while the particles move less than correction_refresh; wcsph_plain: without the correction; wcsph_every_l: with the matrices rebuilt at every evaluation)")
    return parser


def _error(message: str) -> int:
    print(f"error: {message}", file=sys.stderr)
    return EXIT_BAD_INPUT


def _cmd_scenes(args) -> int:
    from .config import ConfigError
    from .scenes import SCENES, default_scene_text

    if args.show:
        try:
            sys.stdout.write(default_scene_text(args.show))
        except ConfigError as exc:
            return _error(str(exc))
        return 0
    width = max(map(len, SCENES))
    for name, module in SCENES.items():
        print(f"{name:<{width}}  {module.SUMMARY}")
    return 0


def _interrupt(signum, frame):
    raise KeyboardInterrupt(f"signal {signum}")


def _cmd_run(args) -> int:
    if args.threads is not None and args.threads < 1:
        return _error(f"--threads must be >= 1, got {args.threads}")
    if args.threads is not None:
        # before the scene modules load numpy, which sizes the pools then (after that import,
        # as until 2026-12-24, it capped nothing)
        cap_library_threads(args.threads)
    from .config import ConfigError
    from .scenes import build_scene, load_config

    out = Path(args.output)
    if out.suffix != ".nc":
        return _error(f"--output must name a .nc file, got {str(out)!r}")
    if not out.parent.exists():
        return _error(f"--output folder {str(out.parent)!r} does not exist; create it first")
    if args.checkpoint_every is not None and not args.checkpoint_every > 0:
        return _error(f"--checkpoint-every must be a positive number of simulated seconds, got {args.checkpoint_every}")
    try:
        cfg = load_config(args.scene, args.overrides)
        scene = build_scene(cfg)
    except ConfigError as exc:
        return _error(str(exc))

    import numba

    if args.threads is not None:
        numba.set_num_threads(min(args.threads, numba.config.NUMBA_NUM_THREADS))
    from .output import RunWriter
    from .timeloop import Progress, force_series, run

    from .energy_budget import budget_series
    from .integrators import INTEGRATORS

    integrator_class = INTEGRATORS[cfg.solver]
    series = {name: (d.long_name, d.units) for name, d in scene.diagnostics.items()}
    series.update(integrator_class.series)
    series.update(budget_series(scene))
    series.update(force_series(scene))
    show = sys.stderr.isatty() if args.progress is None else args.progress
    command = "python -m solver " + shlex.join(sys.argv[1:])  # quoted, so that it can be run again as written
    from . import checkpoint

    resume = None
    if args.resume:
        try:
            resume = checkpoint.load(out)
        except FileNotFoundError:
            return _error(f"--resume: no checkpoint for {str(out)!r} (expected {checkpoint.checkpoint_paths(out)[0].name}); run with --checkpoint-every first")
        if str(resume["scene_json"]) != cfg.to_json():
            return _error("--resume: the scene differs from the checkpointed run's; give the same scene file and --set options")
        for stale in out.parent.glob(f".{out.name}.tmp-*"):  # left by the run that was killed
            stale.unlink(missing_ok=True)
        writer = RunWriter.reopen(out, scene, series, resume["data_path"], int(resume["writer_samples"]), int(resume["writer_snapshots"]), fields=integrator_class.snapshot_variables, command=command)
    else:
        writer = RunWriter(out, scene, series, command=command, fields=integrator_class.snapshot_variables)
    # SIGTERM (a batch scheduler's time limit, a cancelled job) stops the run as Ctrl-C does: the
    # file is written with status "interrupted" and the checkpoint kept, instead of a dead process
    # leaving only its temporary file
    main_thread = threading.current_thread() is threading.main_thread()  # only it may set handlers
    previous = signal.signal(signal.SIGTERM, _interrupt) if main_thread else None
    try:
        summary = run(scene, writer, Progress(cfg.time.end) if show else None, args.checkpoint_every, resume)
    except BaseException as exc:
        writer.close(f"failed: internal error {type(exc).__name__}: {exc}")
        raise
    finally:
        if main_thread:
            signal.signal(signal.SIGTERM, previous)
    writer.close(
        summary.status,
        wall_time_loop_s=summary.wall_time_loop_s,
        compile_time_s=summary.compile_time_s,
        n_steps=summary.steps,
        t_final=summary.t,
        particle_steps_per_s=summary.particle_steps_per_s,
        neighbour_list_builds=summary.neighbour_builds,
        **({} if summary.correction_builds is None else {"correction_matrix_builds": summary.correction_builds}),
        numba_threads=numba.get_num_threads(),
        library_threads="uncapped" if library_thread_cap() is None else library_thread_cap(),
        openmp_wait_policy=openmp_wait_policy(),
    )
    print(
        f"{scene.name} ({cfg.solver}): status {summary.status}; {summary.steps} steps to t = {summary.t:.4g} s, "
        f"{summary.n_particles} particles, loop {summary.wall_time_loop_s:.2f} s "
        f"({summary.particle_steps_per_s:.3g} particle-steps/s), compile {summary.compile_time_s:.2f} s -> {out}",
        file=sys.stderr,
    )
    if summary.status == "ok":
        checkpoint.remove(out)
        return 0
    return EXIT_INTERRUPTED if summary.status == "interrupted" else EXIT_FAILED_RUN


def _cmd_bench(args) -> int:
    """One thread count: measured here, with the libraries' pools capped at it before numpy loads.
    Several: each in a child process of its own, since a pool cannot be resized once loaded (a
    one-thread ISPH figure would otherwise use every core in its pressure solve)."""
    if args.threads is not None and min(args.threads) < 1:
        return _error(f"--threads must be >= 1, got {min(args.threads)}")
    if args.repeats < 1:
        return _error(f"--repeats must be >= 1, got {args.repeats}")
    if args.steps is not None and args.steps < 1:
        return _error(f"--steps must be >= 1, got {args.steps}")
    if args.threads is not None and len(set(args.threads)) == 1:
        cap_library_threads(args.threads[0])
        from .bench import main as bench_main

        return bench_main(args)
    from .bench import main_per_thread_count

    return main_per_thread_count(args)


def main(argv=None) -> int:
    args = _parser().parse_args(argv)
    if args.command == "scenes":
        return _cmd_scenes(args)
    let_idle_openmp_threads_sleep()
    if args.command == "run":
        return _cmd_run(args)
    return _cmd_bench(args)


if __name__ == "__main__":
    sys.exit(main())
