"""Thread pools of the libraries under numpy and scipy (OpenBLAS, MKL, OpenMP).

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
