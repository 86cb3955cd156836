"""Thread pools of the libraries under numpy and scipy (OpenBLAS, MKL, OpenMP), and how numba's
OpenMP pool waits.

ISPH's pressure solve calls them. Uncapped, each run's pool takes every core, and runs side by
side with ``--threads 1`` oversubscribe the machine (measured on this 2-core machine: an ISPH tank
at d/dx = 20 beside a one-thread WCSPH run, its BLAS threads at 30-50% of a core each, took
1244 s; in the study, where Snakemake caps the pools per job, the same run took 180 s).

This module must not import numpy: the pools read the environment when numpy first loads.
"""

from __future__ import annotations

import os
import sys

LIBRARY_THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def cap_library_threads(threads: int) -> None:
    """Cap those pools at ``threads``, where the environment does not already set them. They
    read the environment when numpy is first imported, so this only acts before that (the
    command line; not a caller that has imported numpy)."""
    if "numpy" in sys.modules:
        return
    for name in LIBRARY_THREAD_VARIABLES:
        os.environ.setdefault(name, str(threads))


def capped_environment(threads: int) -> dict[str, str]:
    """This process's environment with the pools capped at ``threads`` where it sets none: for a
    child process, whose numpy loads afresh."""
    env = dict(os.environ)
    for name in LIBRARY_THREAD_VARIABLES:
        env.setdefault(name, str(threads))
    return env


def library_thread_cap() -> int | None:
    """The cap the pressure solve's BLAS pool runs under (None: uncapped, every core). OpenBLAS
    reads its own variable before OpenMP's."""
    for name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        value = os.environ.get(name, "").strip()
        if value.isdigit():
            return int(value)
    return None


def let_idle_openmp_threads_sleep() -> None:
    """Make numba's OpenMP threads sleep at a barrier instead of spinning, where the environment
    sets no policy. libgomp spins by default, so a run with more threads than free cores stalls at
    every parallel loop until a descheduled thread comes back. Measured on this 2-core machine
    (2026-12-23, two threads), spinning against sleeping:

    * a 0.3 s standing wave (1,658 particles) beside a one-thread solver run and the one-thread
      test suite: 105 s against 1.6 s of loop; beside two busy processes 8.1 s against 2.8 s;
    * the WCSPH benchmark beside three busy processes: 0.67 against 1.89 M evaluations/s at
      10k particles, 1.13 against 1.82 at 40k;
    * alone on the machine: the benchmark 5.6-5.9 against 5.1-5.2 M evaluations/s
      at 10k particles, 5.44-5.56 against 5.33-5.44 at 40k; a 62,208-particle tank 56.2 against
      52.6-54.2 s (sleeping faster).

    libgomp reads the variable when it loads, at the first parallel kernel, so this runs first."""
    os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")


def openmp_wait_policy() -> str:
    """The policy numba's OpenMP threads run under ("" where nothing set one: libgomp spins), as
    the environment gives it: a process that ran a parallel kernel before the command line set it
    (a caller of solver.cli.main, as in the tests) keeps the policy its pool loaded with."""
    return os.environ.get("OMP_WAIT_POLICY", "")
